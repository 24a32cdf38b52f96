"""The ``flexifly`` command: each layer contributes a sub-command module under ``flexifly.cli``."""

from __future__ import annotations

import importlib
import os
import sys
from functools import cache

import typer

from flexifly.errors import FlexiFlyError

#: the sub-commands in help order: (name, module, attribute, whether it is a group of sub-commands). Each module is
#: imported only when its command runs (or for the full help), so that ``flexifly ask`` does not import the
#: benchmarks, the web server and the trainers first.
COMMANDS: tuple[tuple[str, str, str, bool], ...] = (
    ("ask", "flexifly.cli.ask", "ask", False),
    ("locate", "flexifly.cli.locate", "locate", False),
    ("scenario", "flexifly.cli.scenario", "app", True),
    ("cameras", "flexifly.cli.cameras", "app", True),
    ("db", "flexifly.cli.db", "app", True),
    ("bench", "flexifly.cli.bench", "bench", False),
    ("plan", "flexifly.cli.plan", "plan", False),
    ("regions", "flexifly.cli.regions", "regions", False),
    ("serve", "flexifly.cli.serve", "serve", False),
    ("token", "flexifly.cli.serve", "token", False),
    ("train", "flexifly.cli.train", "app", True),
)
_NAMES = frozenset(c[0] for c in COMMANDS)


def _version(show: bool) -> None:
    if show:
        import flexifly

        typer.echo(f"flexifly {flexifly.__version__}")
        raise typer.Exit()


def _root(
    version: bool = typer.Option(
        False, "--version", help="print the version and exit", is_eager=True, callback=_version
    ),
) -> None:
    """FlexiFly: ask a smart space a question; it zooms in with cameras and a reconfigurable drone."""


@cache
def build_app(only: str | None = None) -> typer.Typer:
    """The ``flexifly`` app with every sub-command, or with ``only`` that one (what ``main`` runs: the same command
    line parsed the same way, without importing the other commands' modules)."""
    app = typer.Typer(
        name="flexifly",
        help="FlexiFly: ask a smart space a question; it zooms in with cameras and a reconfigurable drone.",
        no_args_is_help=True,
        add_completion=False,
        pretty_exceptions_enable=False,
    )
    app.callback()(_root)
    for name, module, attr, group in COMMANDS:
        if only is not None and name != only:
            continue
        target = getattr(importlib.import_module(module), attr)
        if group:
            app.add_typer(target, name=name)
        else:
            app.command(name)(target)
    return app


def __getattr__(name: str) -> typer.Typer:
    """``flexifly.cli.main.app``: the app with every sub-command (built on first use)."""
    if name == "app":
        return build_app()
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


def _command_of(argv: list[str]) -> str | None:
    """The sub-command ``argv`` runs when its first argument names one (None: the root's help, version or an
    unknown command, which need them all)."""
    return argv[1] if len(argv) > 1 and argv[1] in _NAMES else None


#: the commands that run once and exit, for which numba's start-up costs as much as its kernels save
ONE_SHOT = frozenset({"ask"})


def _numpy_for_one_shot(command: str | None, argv: list[str]) -> None:
    """A one-shot command (:data:`ONE_SHOT`) takes the numpy paths of :mod:`flexifly.accel` unless
    ``FLEXIFLY_NUMBA`` says otherwise: importing numba and loading its cached kernels costs about 0.65 s of CPU in a
    fresh process (measured: 0.25 s the import, 0.4 s the first kernel load), about what the kernels save in one ask
    of the simulator (the answer's CPU is the same either way, the whole run's 0.3 s less without); the numpy
    paths give the same numbers (:mod:`flexifly.accel`). Only in a process that has not
    imported :mod:`flexifly.accel` yet (so that every module of it sees the same choice); the variable is set only
    while it is imported, so that no child process inherits it. Not with ``--config``: a deployment file may name
    a compiled implementation (``graph://?impl=numba``), which must keep working."""
    if command not in ONE_SHOT or "FLEXIFLY_NUMBA" in os.environ or "flexifly.accel" in sys.modules:
        return
    if any(a == "--config" or a.startswith("--config=") for a in argv):
        return
    os.environ["FLEXIFLY_NUMBA"] = "0"
    try:
        importlib.import_module("flexifly.accel")
    finally:
        del os.environ["FLEXIFLY_NUMBA"]


def main() -> None:
    """Entry point: typed errors become a one-line message and a non-zero exit, never a traceback."""
    command = _command_of(sys.argv)
    _numpy_for_one_shot(command, sys.argv)
    try:
        rc = build_app(command)(standalone_mode=False)  # click returns the exit code of typer.Exit here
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
