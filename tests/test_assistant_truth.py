"""Scoring "spot" answers: any point of the surface that was staged as the extreme counts, nowhere else does."""

from __future__ import annotations

import math

import numpy as np

from flexifly.assistant.result import LegOutcome, Location
from flexifly.sim.truth import HIT_RADIUS_M, score
from flexifly.world.generator import _SPOT_SURFACES, SEAT_MARGIN, _surface_points, make_trial


def _at(x: float, y: float) -> LegOutcome:
    return LegOutcome(
        index=0,
        task_class="id",
        modality="temperature",
        status="done",
        summary="",
        locations=[Location(x_m=x, y_m=y, z_m=0.75, label="desk")],
    )


def test_spot_truth_is_the_extreme_surface_by_a_margin_and_any_point_on_it_scores() -> None:
    trial = make_trial("poison_warmest", 3, "office")
    warm, drop = trial.truth.legs
    (x0, y0, x1, y1) = warm.target_areas_m[0]
    (tx, ty) = warm.target_xy_m[0]
    assert x0 <= tx <= x1 and y0 <= ty <= y1
    assert drop.target_areas_m == warm.target_areas_m
    # measured, not written in: the staged surface leads every point of every other surface
    world = trial.world
    q = warm.quantity
    own = next(
        f for f in world.scenario.furniture if f.kind in _SPOT_SURFACES and (f.rect.x0, f.rect.y0) == (x0, y0)
    )
    best_own = world.sample(q, np.array([[tx, ty, own.top_m + 0.3]]), 0.0)[0]
    others = [f for f in world.scenario.furniture if f.kind in _SPOT_SURFACES and f.id != own.id]
    best_other = max(float(world.sample(q, _surface_points(f), 0.0).max()) for f in others)
    assert best_own - best_other >= SEAT_MARGIN[q]
    # a far corner of the right surface counts; a point off it beyond the hit radius does not
    corner = (x1 - 0.05, y1 - 0.05) if math.hypot(x1 - tx, y1 - ty) > HIT_RADIUS_M else (x0 + 0.05, y0 + 0.05)
    legs = [_at(*corner), _at(*corner)]
    assert score(legs, trial.truth, [])["legs"][0]["correct"]
    off = (x1 + 0.6, y1 + 0.6)
    res = score([_at(*off), _at(*off)], trial.truth, [])
    assert not res["legs"][0]["correct"] and res["legs"][0]["fp"] == 1 and res["legs"][0]["fn"] == 1
