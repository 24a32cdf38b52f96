"""``flexifly bench NAME``: run a registered benchmark and print its JSON document."""

from __future__ import annotations

from pathlib import Path

import typer

from flexifly.bench.registry import BENCHES, get_bench
from flexifly.cli.output import emit, log


def bench(
    name: str = typer.Argument(..., help=f"benchmark name ({', '.join(sorted(BENCHES))})"),
    seed: int = typer.Option(0, help="random seed"),
    quick: bool = typer.Option(False, help="smaller run (for smoke tests)"),
    out: Path | None = typer.Option(None, help="folder for tables and plots"),
    as_json: bool = typer.Option(False, "--json", help="print one JSON document"),
    images: Path | None = typer.Option(None, help="image folder, for benchmarks that read photos (regions)"),
    annotations: Path | None = typer.Option(None, help="COCO annotations JSON, with --images"),
) -> None:
    """Run benchmark NAME and report its measurements."""
    fn = get_bench(name)
    log(f"running benchmark {name} (seed {seed}{', quick' if quick else ''})")
    extra = {key: val for key, val in (("images", images), ("annotations", annotations)) if val is not None}
    result = fn(seed=seed, quick=quick, out=out, **extra)
    emit(result, as_json)
