"""``flexifly db check``: is the store sound (SQLite's integrity check), and ``--repair`` (a backup first)."""

from __future__ import annotations

import typer

from flexifly.cli.options import DB_HELP, db_path
from flexifly.cli.output import emit, log
from flexifly.errors import ConfigError

app = typer.Typer(help="The SQLite store: check it, repair it.", no_args_is_help=True)


@app.command("check")
def check(
    db: str = typer.Option("flexifly.db", "--db", help=DB_HELP),
    repair: bool = typer.Option(
        False,
        "--repair",
        help="when damaged: copy it to <db>.bak-<time>, then keep every row that can be read",
    ),
    as_json: bool = typer.Option(False, "--json", help="print one JSON document"),
) -> None:
    """Run SQLite's integrity check on DB; exit 1 when it is damaged (and not repaired)."""
    from flexifly.store import check as dbcheck

    path = db_path(db)
    if not path.exists():
        raise ConfigError(f"database {path} does not exist")
    why = dbcheck.problem(path)
    problems = dbcheck.check(path) if why is None else [why.removeprefix("is damaged (").rstrip(")")]
    doc: dict = {"db": str(path), "ok": not problems, "problems": problems}
    if problems and repair:
        if path.stat().st_size == 0 or (why is not None and "not an SQLite" in why):
            raise ConfigError(
                f"database {path} {why}: nothing in it to repair; start anew with serve --new-db"
            )
        report = dbcheck.repair(path)
        doc.update(
            repaired=True,
            backup=str(report.backup),
            kept=report.kept,
            lost=report.lost,
            ok=not report.problems_after,
            problems_after=report.problems_after,
        )
    emit(doc, as_json, _text)
    if not doc["ok"]:
        raise typer.Exit(1)


def _text(doc: dict) -> str:
    if "repaired" in doc:
        kept = ", ".join(f"{t} {n}" for t, n in doc["kept"].items())
        lost = sum(doc["lost"].values())
        lines = [f"{doc['db']}: repaired; the original is kept as {doc['backup']}", f"  rows kept: {kept}"]
        lines.append(f"  rows that could not be read: {lost}" if lost else "  no row was lost")
        if doc["problems_after"]:
            lines.append("  still damaged: " + "; ".join(doc["problems_after"]))
        return "\n".join(lines)
    if doc["ok"]:
        return f"{doc['db']}: ok (integrity check passed)"
    log(f"{doc['db']} is damaged:")
    return (
        "\n".join(f"  {p}" for p in doc["problems"])
        + "\n(flexifly db check --repair keeps a backup and salvages)"
    )
