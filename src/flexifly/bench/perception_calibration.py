"""``flexifly bench perception-calibration``: how the simulated VLM/detector's one free parameter was set, reproducibly.

DESIGN.md: calibrate the simulated perception on the find-phone scenario only (seed: recall 26 % for the camera
baseline on the whole view, 84 % with ARCK-Means crops), then leave it alone. Every other number of the model comes
from published behaviour (docs/world.md). This sweeps the size curve's midpoint (``size50_px``) over staged find-phone
trials (snapshots and crops computed once per trial), wide enough that the recalls bracket the seed's pair
(``brackets``), and reports the recall of both systems for each setting and the setting closest to the seed's pair.
"""

from __future__ import annotations

import itertools
import math
from dataclasses import replace
from pathlib import Path
from typing import Any

import numpy as np

from flexifly.assistant.degraded import TolerantDetector, TolerantVlm
from flexifly.assistant.perception import Perception
from flexifly.assistant.tasks.context import METHOD_BY_SYSTEM
from flexifly.models.sim_perception import PARAMS, SimDetector, SimVlm, _Perception
from flexifly.progress import track
from flexifly.sim.space import SimSpace
from flexifly.world.generator import make_trial

SEED_RECALL = {"camera": 0.26, "arck": 0.84}
#: the sweep of ``size50_px`` (px at the model's input): the earlier 10..18 px stopped at its lowest value
SIZE50_SWEEP_PX: tuple[float, ...] = (1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 8.0, 10.0, 12.0, 16.0)


def calibrate(
    seed: int = 0, quick: bool = False, out: Path | None = None, trials: int | None = None
) -> dict[str, Any]:
    n = trials or (6 if quick else 40)
    cases = []
    for i in track(range(n), "perception-calibration: trials"):
        trial = make_trial("find_phone", seed + i)
        space = SimSpace.build(trial.world, seed + i)
        perc = Perception(space.plan, space.cameras, sim=space.sim, seed=seed + i)
        snap = perc.snapshot()
        for system in ("camera", "arck"):
            perc.regions(snap, METHOD_BY_SYSTEM[system])
        cases.append((trial, perc, snap))
    size50 = SIZE50_SWEEP_PX if not quick else (4.0, 10.0)
    clutter = [PARAMS.clutter_per_object]
    slope = PARAMS.size_slope_px
    rows: list[dict[str, Any]] = []
    for s50, clut in track(list(itertools.product(size50, clutter)), "perception-calibration: settings"):
        params = replace(PARAMS, size50_px=s50, clutter_per_object=clut)
        recall = {}
        for system in ("camera", "arck"):
            hits = 0
            for k, (trial, perc, snap) in enumerate(cases):
                rng = np.random.default_rng([seed, k, 7])
                perc.vlm = TolerantVlm(SimVlm(_Perception(params, rng)), perc.blind)
                perc.detector = TolerantDetector(SimDetector(_Perception(params, rng)), perc.blind)
                places = perc.locate(snap, ["phone"], METHOD_BY_SYSTEM[system])
                tx, ty = trial.truth.target_xy_m[0]
                hits += any(math.hypot(p.x_m - tx, p.y_m - ty) < 0.5 for p in places)
            recall[system] = hits / len(cases)
        err = math.hypot(recall["camera"] - SEED_RECALL["camera"], recall["arck"] - SEED_RECALL["arck"])
        rows.append(
            {
                "size50_px": s50,
                "size_slope_px": slope,
                "clutter_per_object": clut,
                "recall": recall,
                "distance_to_seed": err,
            }
        )
    best = min(rows, key=lambda r: r["distance_to_seed"])
    brackets = {
        system: min(r["recall"][system] for r in rows)
        <= SEED_RECALL[system]
        <= max(r["recall"][system] for r in rows)
        for system in SEED_RECALL
    }
    return {
        "trials": n,
        "seed_recall": SEED_RECALL,
        "current": {
            "input_side_px": PARAMS.input_side_px,
            "size50_px": PARAMS.size50_px,
            "size_slope_px": PARAMS.size_slope_px,
            "clutter_per_object": PARAMS.clutter_per_object,
        },
        "best": best,
        "brackets": brackets,
        "sweep": rows,
    }
