"""``flexifly bench render-speed``: the ceiling-camera renderer's cost per static layer and per frame.

Each generated trial's six office cameras render their static layer twice in the same run: with ``cache=False``
(everything rasterised and shaded from scratch, as before the room-layer cache) and with the process cache warm
(the room layer reused, only the trial's objects, people and station drawn on top). Both must give the same
pixels; the benchmark checks it and reports the largest difference. Frames (drone composited, sensor noise) do not
depend on the cache and are timed once per camera.
"""

from __future__ import annotations

import time
from pathlib import Path
from typing import Any

import numpy as np

from flexifly.cameras.base import Calibration
from flexifly.cameras.render import CameraRenderer, DronePose, StaticLayer
from flexifly.progress import track
from flexifly.world.generator import make_trial

#: the generated tasks whose worlds are rendered (staged objects on surfaces, a heater by a seat, a stove, a waving
#: person, a spill): one trial each with ``quick``, three each otherwise
TASKS = ("find_phone", "sit_temperature", "stove", "medicine", "chemical_spill")
#: frames per trial in ``bench tasks`` (a profile of 14 trials rendered 351 frames: about 25 per trial)
FRAMES_PER_TRIAL = 25
_DRONE = DronePose(2.6, 2.1, 1.0, 30.0, 0.3, 0.1, 0.0)


def _static(renderer: CameraRenderer) -> tuple[StaticLayer, float]:
    t0 = time.perf_counter()
    layer = renderer.static(0.0)
    return layer, time.perf_counter() - t0


def _diff(a: StaticLayer, b: StaticLayer) -> tuple[float, bool]:
    """Largest colour difference (DN) and whether labels, inverse depth and label tables agree exactly."""
    same = (
        np.array_equal(a.labels, b.labels) and np.array_equal(a.inv_depth, b.inv_depth) and a.info == b.info
    )
    return float(np.abs(a.color - b.color).max()), same


def speed(seed: int = 0, quick: bool = False, out: Path | None = None) -> dict[str, Any]:
    """Milliseconds per static layer (fresh vs cached, with the renderer's set-up) and per frame, on generated
    office trials; ``out`` is unused (nothing to plot)."""
    per_task = 1 if quick else 3
    trials = [make_trial(task, seed * 1000 + i, "office") for i in range(per_task) for task in TASKS]
    warm = make_trial("find_phone", seed * 1000 + 999, "office")
    for _ in range(2):  # the cache admits a view on its second request
        for i, m in enumerate(warm.world.scenario.cameras):
            CameraRenderer(warm.world, Calibration.from_mount(m), seed=i).static(0.0)
    fresh_s: list[float] = []
    cached_s: list[float] = []
    frame_s: list[float] = []
    roi_s: list[float] = []
    worst_dn, identical = 0.0, True
    for trial in track(trials, "bench render-speed: trials"):
        for i, m in enumerate(trial.world.scenario.cameras):
            cal = Calibration.from_mount(m)
            rs = trial.seed * 1009 + i
            t0 = time.perf_counter()
            ref = CameraRenderer(trial.world, cal, seed=rs, cache=False)
            layer_ref, _ = _static(ref)
            fresh_s.append(time.perf_counter() - t0)
            t0 = time.perf_counter()
            fast = CameraRenderer(trial.world, cal, seed=rs)
            layer, _ = _static(fast)
            cached_s.append(time.perf_counter() - t0)
            dn, same = _diff(layer_ref, layer)
            worst_dn, identical = max(worst_dn, dn), identical and same
            for k in range(3):
                t0 = time.perf_counter()
                fast.render(0.0, _DRONE, None, k)
                frame_s.append(time.perf_counter() - t0)
                t0 = time.perf_counter()
                fast.render(0.0, _DRONE, (500, 300, 700, 500), k)
                roi_s.append(time.perf_counter() - t0)
    ms = 1000.0
    fresh, cached, frame = ms * np.mean(fresh_s), ms * np.mean(cached_s), ms * np.mean(frame_s)
    cams = len(trials[0].world.scenario.cameras)
    trial_fresh = cams * fresh + FRAMES_PER_TRIAL * frame
    trial_cached = cams * cached + FRAMES_PER_TRIAL * frame
    return {
        "bench": "render-speed",
        "seed": seed,
        "trials": len(trials),
        "cameras_per_trial": cams,
        "resolution_px": list(trials[0].world.scenario.cameras[0].resolution),
        "static_ms": {
            "fresh": round(fresh, 2),
            "cached": round(cached, 2),
            "speedup": round(fresh / cached, 2),
        },
        "frame_ms": {"full_with_drone": round(frame, 2), "roi_200px": round(ms * float(np.mean(roi_s)), 2)},
        "trial_ms": {
            "frames_per_trial": FRAMES_PER_TRIAL,
            "fresh": round(trial_fresh, 1),
            "cached": round(trial_cached, 1),
            "speedup": round(trial_fresh / trial_cached, 2),
        },
        "same_as_fresh": {"max_abs_color_dn": worst_dn, "labels_depth_info_identical": identical},
    }
