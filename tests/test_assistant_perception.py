"""Change-gated crops: a watch re-segments only when the layout changes (a spill appears), not for noise or light."""

from __future__ import annotations

import numpy as np

from flexifly.assistant.perception import Perception, layout_changed
from flexifly.cameras.render import _noise_window
from flexifly.sim.space import SimSpace
from flexifly.world.generator import make_trial


def _watch(seed: int) -> tuple[SimSpace, Perception, float]:
    trial = make_trial("chemical_spill", seed, "office")
    space = SimSpace.build(trial.world, 1)
    return space, Perception(space.plan, space.cameras, sim=space.sim), trial.truth.event_s


def test_same_layout_keeps_crops_and_a_spill_resegments() -> None:
    space, per, event_s = _watch(99)
    assert event_s is not None and 60.0 < event_s < 120.0
    first = per.snapshot()
    crops = per.regions(first, "arck-window")
    assert crops and first._masks is not None
    space.drone.clock.advance(30.0)  # noise differs, layout the same
    same = per.snapshot()
    assert not np.array_equal(same.floor_map.image, first.floor_map.image)
    assert not layout_changed(first, same)
    assert same._masks is first._masks and per.regions(same, "arck-window") == crops
    space.drone.clock.advance(event_s + 10.0 - space.drone.clock.now_s())  # the puddle is there now
    spilled = per.snapshot()
    assert layout_changed(first, spilled)
    assert spilled._masks is None  # segmented afresh
    per.regions(spilled, "arck-window")
    assert spilled._masks is not None and spilled._masks is not first._masks


def test_whole_image_crop_needs_no_segmentation() -> None:
    _, per, _ = _watch(99)
    snap = per.snapshot()
    (crop,) = per.regions(snap, "whole")
    assert crop.box == (0, 0, *snap.floor_map.size_px)
    assert snap._masks is None


def test_frame_noise_is_standard_normal_and_differs_per_frame() -> None:
    def draws_for(seed: list[int]) -> np.ndarray:
        window, negate = _noise_window(np.random.default_rng(seed), (720, 1280, 3))
        return -window if negate else window

    draws = [draws_for([7, i]) for i in range(3)]
    for d in draws:
        assert abs(float(d.mean())) < 0.01 and abs(float(d.std()) - 1.0) < 0.01
    assert not np.array_equal(draws[0], draws[1]) and not np.array_equal(draws[1], draws[2])
    again = draws_for([7, 0])
    assert np.array_equal(again, draws[0])  # deterministic for a seed
