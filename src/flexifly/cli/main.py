"""The ``flexifly`` command: each layer contributes a sub-command module under ``flexifly.cli``."""

from __future__ import annotations

import sys

import typer

from flexifly.cli import ask as ask_cli
from flexifly.cli import bench as bench_cli
from flexifly.cli import cameras as cameras_cli
from flexifly.cli import db as db_cli
from flexifly.cli import locate as locate_cli
from flexifly.cli import plan as plan_cli
from flexifly.cli import regions as regions_cli
from flexifly.cli import scenario as scenario_cli
from flexifly.cli import serve as serve_cli
from flexifly.cli import train as train_cli
from flexifly.errors import FlexiFlyError

app = typer.Typer(
    name="flexifly",
    help="FlexiFly: ask a smart space a question; it zooms in with cameras and a reconfigurable drone.",
    no_args_is_help=True,
    add_completion=False,
    pretty_exceptions_enable=False,
)


def _version(show: bool) -> None:
    if show:
        import flexifly

        typer.echo(f"flexifly {flexifly.__version__}")
        raise typer.Exit()


@app.callback()
def _root(
    version: bool = typer.Option(
        False, "--version", help="print the version and exit", is_eager=True, callback=_version
    ),
) -> None:
    """FlexiFly: ask a smart space a question; it zooms in with cameras and a reconfigurable drone."""


app.command("ask")(ask_cli.ask)
app.command("locate")(locate_cli.locate)
app.add_typer(scenario_cli.app, name="scenario")
app.add_typer(cameras_cli.app, name="cameras")
app.add_typer(db_cli.app, name="db")
app.command("bench")(bench_cli.bench)
app.command("plan")(plan_cli.plan)
app.command("regions")(regions_cli.regions)
app.command("serve")(serve_cli.serve)
app.command("token")(serve_cli.token)
app.add_typer(train_cli.app, name="train")


def main() -> None:
    """Entry point: typed errors become a one-line message and a non-zero exit, never a traceback."""
    try:
        rc = app(standalone_mode=False)  # click returns the exit code of typer.Exit here
        if isinstance(rc, int) and rc:
            sys.exit(rc)
    except FlexiFlyError as exc:
        sys.stderr.write(f"error: {exc}\n")
        sys.exit(exc.exit_code)
    except typer.Exit as exc:
        sys.exit(exc.exit_code)
    except typer.Abort:
        sys.stderr.write("aborted\n")
        sys.exit(130)
    except KeyboardInterrupt:
        sys.stderr.write("interrupted\n")
        sys.exit(130)
    except Exception as exc:  # click usage errors and the like (typer may vendor its own click: duck-typed)
        show, code = getattr(exc, "show", None), getattr(exc, "exit_code", None)
        if callable(show) and isinstance(code, int):
            show()
            sys.exit(code)
        raise


if __name__ == "__main__":
    main()
