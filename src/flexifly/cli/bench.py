"""``flexifly bench NAME``: run a registered benchmark; print its JSON document with ``--json``, else a readable
summary (the benchmark's own text where the registry names one), with progress bars on stderr for a person."""

from __future__ import annotations

import inspect
from pathlib import Path

import typer

from flexifly.bench.registry import BENCHES, get_bench, get_text
from flexifly.cli.output import emit, log, progress_bars
from flexifly.cli.summary import summary
from flexifly.errors import ConfigError


def bench(
    name: str = typer.Argument(..., help=f"benchmark name ({', '.join(sorted(BENCHES))})"),
    seed: int = typer.Option(0, min=0, help="random seed"),
    quick: bool = typer.Option(False, help="smaller run (for smoke tests)"),
    out: Path | None = typer.Option(None, help="folder for tables and plots"),
    as_json: bool = typer.Option(False, "--json", help="print one JSON document"),
    images: Path | None = typer.Option(None, help="image folder, for benchmarks that read photos (regions)"),
    annotations: Path | None = typer.Option(None, help="COCO annotations JSON, with --images"),
    trials: int | None = typer.Option(None, help="trials per scenario (tasks; default 70)"),
    scenarios: str | None = typer.Option(None, help="comma-separated scenarios or groups (tasks)"),
    systems: str | None = typer.Option(
        None, help="comma-separated systems: flexifly,camera,arck,sensor,trivial (tasks)"
    ),
    workers: int | None = typer.Option(None, help="worker processes (tasks; default: the CPUs available)"),
    spaces: str | None = typer.Option(
        None, help="comma-separated built-in spaces: office,home,lab (tasks; default all three)"
    ),
    protocol: str | None = typer.Option(
        None, help="natural (default: each trial's own scene, staged once) or restaged (tasks)"
    ),
) -> None:
    """Run benchmark NAME and report its measurements."""
    fn = get_bench(name)
    log(f"running benchmark {name} (seed {seed}{', quick' if quick else ''})")
    given = (
        ("images", images),
        ("annotations", annotations),
        ("trials", trials),
        ("scenarios", scenarios),
        ("systems", systems),
        ("workers", workers),
        ("spaces", spaces),
        ("protocol", protocol),
    )
    extra = {key: val for key, val in given if val is not None}
    takes = inspect.signature(fn).parameters
    open_ended = any(p.kind is inspect.Parameter.VAR_KEYWORD for p in takes.values())
    unknown = [] if open_ended else [key for key in extra if key not in takes]
    if unknown:
        accepted = [f"--{key}" for key, _ in given if key in takes]
        raise ConfigError(
            f"benchmark '{name}' takes no {', '.join(f'--{key}' for key in unknown)}"
            f" (its own options: {', '.join(accepted) or 'none beyond --seed, --quick, --out, --json'})"
        )
    if out is not None:
        _check_out(out)
    with progress_bars(as_json):
        result = fn(seed=seed, quick=quick, out=out, **extra)
    emit(result, as_json, get_text(name) or summary)


def _check_out(out: Path) -> None:
    """Refuse an --out that cannot hold the tables before the run, not after it (the results would be lost)."""
    if out.exists() and not out.is_dir():
        raise ConfigError(f"--out {out}: exists and is not a folder")
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise ConfigError(f"--out {out}: cannot create the folder ({exc.strerror or exc})") from exc
