"""``flexifly locate "<object>"``: where the ceiling cameras' zoom-in perception puts an object, on the simulator."""

from __future__ import annotations

import math
from pathlib import Path

import typer

from flexifly.cli.output import emit, log
from flexifly.errors import BackendError


def locate(
    target: str = typer.Argument(..., help='what to look for, e.g. "phone"'),
    scenario: str = typer.Option("office", help="built-in scenario name or YAML file"),
    seed: int = typer.Option(
        0, min=0, help="seed of the staged trial (a find-the-object trial for catalogue classes)"
    ),
    method: str = typer.Option(
        "arck-window", help="crops: whole | grid | kmeans | hierarchical | arck | arck-*"
    ),
    k: int = typer.Option(5, help="number of crops"),
    vlm: str = typer.Option("sim://", help="vision-language model address"),
    detector: str = typer.Option("sim://", help="open-vocabulary detector address"),
    stage: bool = typer.Option(
        True, help="stage a seeded find trial for the object (else use the space as it is)"
    ),
    out: Path | None = typer.Option(None, help="PNG of the mosaic with the crops and candidates"),
    as_json: bool = typer.Option(False, "--json", help="print one JSON document"),
) -> None:
    """Snapshot the cameras, cut the mosaic into crops, ask the VLM and the detector, map boxes to the floor."""
    import cv2

    from flexifly.assistant.degraded import gaps_words
    from flexifly.assistant.perception import Perception
    from flexifly.sim.space import SimSpace
    from flexifly.world import World
    from flexifly.world.catalog import OBJECT_CLASSES
    from flexifly.world.generator import make_find_trial

    label = target.strip().lower()
    truth_xy = None
    if stage and label in OBJECT_CLASSES:
        trial = make_find_trial(label, seed, scenario)
        world, truth_xy = trial.world, trial.truth.target_xy_m[0]
    else:
        world = World.load(scenario)
    space = SimSpace.build(world, seed)
    perception = Perception(
        space.plan, space.cameras, sim=space.sim, vlm=vlm, detector=detector, k=k, seed=seed
    )
    snap = perception.snapshot()
    places = perception.locate(snap, [label], method)
    regions = perception.regions(snap, method)
    calls = perception.stats.vlm_calls + perception.stats.detector_calls
    if perception.blind.log and len(perception.blind.log) >= calls:  # not one model call answered
        raise BackendError(f"nothing could be seen: {gaps_words(perception.blind.log)}")
    fmap = snap.floor_map
    doc = {
        "target": label,
        "scenario": world.name,
        "method": method,
        "regions_px": [list(r.box) for r in regions],
        "candidates": [
            {"x_m": p.x_m, "y_m": p.y_m, "z_m": p.z_m, "score": p.score, "box_px": list(p.box_px)}
            for p in places
        ],
        "vlm_calls": perception.stats.vlm_calls,
        "detector_calls": perception.stats.detector_calls,
        "unseen": [u.model_dump() for u in perception.blind.log],  # what a failing model could not look at
        "truth_xy_m": list(truth_xy) if truth_xy else None,
        "found": any(math.hypot(p.x_m - truth_xy[0], p.y_m - truth_xy[1]) < 0.5 for p in places)
        if truth_xy
        else None,
    }
    if out is not None:
        img = fmap.image.copy()
        for r in regions:
            cv2.rectangle(img, r.box[:2], r.box[2:], (255, 140, 0), 2)
        for p in places:
            x0, y0, x1, y1 = (round(v) for v in p.box_px)
            cv2.rectangle(img, (x0, y0), (x1, y1), (0, 0, 255), 2)
        if truth_xy:
            u, v = fmap.floor_to_px(*truth_xy)
            cv2.drawMarker(img, (round(u), round(v)), (0, 200, 0), cv2.MARKER_CROSS, 24, 2)
        out.parent.mkdir(parents=True, exist_ok=True)
        cv2.imwrite(str(out), img)
        log(f"wrote {out}")
    emit(
        doc,
        as_json,
        lambda d: "\n".join(
            [f"{len(d['candidates'])} candidate(s) for '{label}':"]
            + [
                f"  ({c['x_m']:.2f}, {c['y_m']:.2f}) m on a {c['z_m']:.2f} m surface, score {c['score']:.2f}"
                for c in d["candidates"]
            ]
            + ([f"Not everything could be seen: {gaps_words(perception.blind.log)}."] if d["unseen"] else [])
        ),
    )
