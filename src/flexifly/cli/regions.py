"""``flexifly regions IMAGE``: show the crops a region method proposes for any photo."""

from __future__ import annotations

import time
from pathlib import Path

import typer

from flexifly.cli.output import emit, log
from flexifly.vision.regions import DEFAULT_METHOD, REGION_METHODS, needs_features, propose_regions
from flexifly.vision.segmentation import DEFAULT_SEGMENTER, create_segmenter, mask_set, read_image


def regions(
    image: Path = typer.Argument(..., help="photo or mosaic (PNG, JPEG)"),
    method: str = typer.Option(DEFAULT_METHOD, help=f"region method ({', '.join(REGION_METHODS)})"),
    k: int = typer.Option(5, help="crop budget"),
    segmenter: str = typer.Option(DEFAULT_SEGMENTER, help="segmenter address (graph://, sam://PATH)"),
    out: Path | None = typer.Option(None, help="write the image with crops drawn on it (PNG)"),
    as_json: bool = typer.Option(False, "--json", help="print one JSON document"),
) -> None:
    """Segment IMAGE, propose at most K crops with METHOD and report them (boxes are x0, y0, x1, y1 px)."""
    img = read_image(image)
    h, w = img.shape[:2]
    t0 = time.perf_counter()
    masks = mask_set(create_segmenter(segmenter), img, features=needs_features(method))
    t1 = time.perf_counter()
    crops = propose_regions(masks, k, method)
    t2 = time.perf_counter()
    doc = {
        "image": str(image),
        "width_px": w,
        "height_px": h,
        "method": method,
        "k": k,
        "masks": len(masks),
        "segment_ms": round((t1 - t0) * 1000, 2),
        "regions_ms": round((t2 - t1) * 1000, 3),
        "regions": [
            {"box": list(r.box), "aspect": round(r.aspect, 3), "masks": len(r.members)} for r in crops
        ],
    }
    if out is not None:
        import cv2

        canvas = img[:, :, ::-1].copy()
        colours = [(0, 0, 255), (0, 200, 0), (255, 0, 0), (0, 200, 255), (255, 0, 255), (255, 255, 0)]
        for i, r in enumerate(crops):
            c = colours[i % len(colours)]
            cv2.rectangle(canvas, r.box[:2], (r.box[2] - 1, r.box[3] - 1), c, 2)
            cv2.putText(canvas, str(i), (r.box[0] + 4, r.box[1] + 18), cv2.FONT_HERSHEY_SIMPLEX, 0.6, c, 2)
        if not cv2.imwrite(str(out), canvas):
            from flexifly.errors import ConfigError

            raise ConfigError(f"cannot write {out}")
        doc["out"] = str(out)
        log(f"wrote {out}")
    emit(
        doc,
        as_json,
        lambda d: "\n".join(f"{i}: {r['box']} aspect {r['aspect']}" for i, r in enumerate(d["regions"])),
    )
