"""``flexifly bench NAME``: run a registered benchmark and print its JSON document."""

from __future__ import annotations

from pathlib import Path

import typer

from flexifly.bench.registry import BENCHES, get_bench
from flexifly.cli.output import emit, log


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
        None, help="comma-separated systems: flexifly,camera,arck,sensor (tasks)"
    ),
    workers: int | None = typer.Option(None, help="worker processes (tasks; default: the CPUs available)"),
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
    )
    extra = {key: val for key, val in given if val is not None}
    result = fn(seed=seed, quick=quick, out=out, **extra)
    emit(result, as_json)
