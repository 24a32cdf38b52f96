"""``flexifly train objectness --out FILE``: fit the learned object-evidence model of the ``arck-learned`` crops."""

from __future__ import annotations

from pathlib import Path

import typer

from flexifly.cli.output import emit, log
from flexifly.errors import ConfigError

app = typer.Typer(help="Train the learned parts of the pipeline.", no_args_is_help=True)

_DATA = Path(__file__).resolve().parents[3].parent / "shared" / "data"


@app.command("objectness")
def objectness(
    out: Path = typer.Option(
        ..., "--out", help="model file to write (.npz); the training images go beside it (.txt)"
    ),
    images: list[Path] = typer.Option(
        None,
        "--images",
        help="image folder(s); default: coco-objectness-train and coco-indoor-dev in shared/data",
    ),
    annotations: list[Path] = typer.Option(
        None, "--annotations", help="COCO instances JSON, one per --images"
    ),
    segmenter: str = typer.Option(
        "graph://",
        "--segmenter",
        help="whose masks to score: graph:// (its own features) or any other, e.g. sam://PATH (per-mask features)",
    ),
    seed: int = typer.Option(0, min=0, help="learner seed (the same images and seed give the same file)"),
    as_json: bool = typer.Option(False, "--json", help="print one JSON document"),
) -> None:
    """Segment every annotated photo (graph:// by default), label each segment by box IoU >= 0.5 with any annotated
    instance, fit gradient-boosted trees and write them as plain arrays (no scikit-learn needed to use them)."""
    from flexifly.vision.objectness_train import read_coco, train
    from flexifly.vision.segmentation import create_segmenter

    folders = list(images or [])
    anns = list(annotations or [])
    if not folders and not anns:
        folders = [_DATA / "coco-objectness-train" / "images", _DATA / "coco-indoor-dev" / "images"]
        if not all(f.is_dir() for f in folders):
            folders = [Path("/work/shared/data") / f.parent.name / "images" for f in folders]
        anns = [f.parent / "instances.json" for f in folders]
    if len(folders) != len(anns):
        raise ConfigError(
            f"give one --annotations per --images ({len(folders)} image folders, {len(anns)} files)"
        )
    if out.suffix != ".npz":
        raise ConfigError(f"--out {out}: the model file must end in .npz")
    create_segmenter(segmenter)  # a bad address fails here, before any photo is read
    sources = [read_coco(f, a) for f, a in zip(folders, anns, strict=True)]
    log(f"training objectness on {sum(len(s.images) for s in sources)} photos")
    doc = train(sources, out, segmenter=segmenter, seed=seed)
    emit(
        doc,
        as_json,
        lambda d: f"wrote {d['out']} ({d['bytes']} bytes, {d['images']} photos; sources in {d['sources']})",
    )
