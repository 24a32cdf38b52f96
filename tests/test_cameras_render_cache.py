"""The renderer's room-layer cache: a cached static layer is bit-identical to one rendered from scratch.

The room (floor, ceiling, walls, furniture) of a view is rasterised and shaded once per calibration and floor plan;
each trial's objects, people and station are drawn on top. These tests compare against ``cache=False`` (every face
rasterised and every pixel shaded from scratch), for staged trials, objects added and removed, objects appearing
over time, and a changed furniture set (which must not reuse the old room).
"""

from __future__ import annotations

import numpy as np
import pytest

from flexifly.cameras import render
from flexifly.cameras.base import Calibration
from flexifly.cameras.render import CameraRenderer, DronePose, StaticLayer, clear_caches
from flexifly.world.generator import make_trial
from flexifly.world.model import Person, WorldObject
from flexifly.world.world import World

CAMS = (0, 3)  # two of the office's six views: one over the desks, one over the kitchen side


def _cached(world: World, cam: int, t_s: float = 0.0, seed: int = 5) -> CameraRenderer:
    r = CameraRenderer(world, Calibration.from_mount(world.scenario.cameras[cam]), seed=seed)
    r.static(t_s)
    return r


def _fresh(world: World, cam: int, t_s: float = 0.0, seed: int = 5) -> StaticLayer:
    r = CameraRenderer(world, Calibration.from_mount(world.scenario.cameras[cam]), seed=seed, cache=False)
    return r.static(t_s)


def _in_cache(r: CameraRenderer) -> bool:
    """Whether ``r``'s room layer is in the process cache (a peek that does not count as a request)."""
    return r._room_key is not None and render._ROOMS.get(r._room_key) is not None


def _assert_identical(a: StaticLayer, b: StaticLayer) -> None:
    assert np.array_equal(a.color, b.color)
    assert np.array_equal(a.labels, b.labels)
    assert np.array_equal(a.inv_depth, b.inv_depth)
    assert a.info == b.info


@pytest.fixture(scope="module")
def trial_world() -> World:
    clear_caches()
    world = make_trial("find_phone", 4, "office").world
    for cam in CAMS:  # a view is cached on its second request
        for _ in range(2):
            _cached(world, cam)
    return world


def test_cached_layer_equals_fresh_render(trial_world: World) -> None:
    for cam in CAMS:
        r = _cached(trial_world, cam)
        assert _in_cache(r)  # this render went through the room layer
        _assert_identical(r.static(0.0), _fresh(trial_world, cam))
    other = make_trial("stove", 9, "office").world  # another trial on the same floor plan: the room is reused
    r = _cached(other, CAMS[1], seed=77)
    _assert_identical(r.static(0.0), _fresh(other, CAMS[1], seed=77))


def test_objects_added_and_removed(trial_world: World) -> None:
    sc = trial_world.scenario
    desk = next(f for f in sc.furniture if f.kind == "desk")
    kept = [o for o in sc.objects if o.on != desk.id]
    added = WorldObject(id="added_box", cls="box", at=desk.center, on=desk.id, yaw_deg=20.0)
    late = WorldObject(
        id="late_cup", cls="cup", at=(desk.center[0] + 0.3, desk.center[1]), on=desk.id, appear_s=90.0
    )
    people = [*sc.people, Person(id="visitor", at=(desk.center[0], desk.center[1] - 0.9), posture="waving")]
    world = World(sc.model_copy(update={"objects": [*kept, added, late], "people": people}))
    removed = {o.id for o in sc.objects} - {o.id for o in kept}
    assert removed
    for cam in range(len(sc.cameras)):
        r = _cached(world, cam)
        st = r.static(0.0)
        _assert_identical(st, _fresh(world, cam))
        ids = {st.info[i].id for i in np.unique(st.labels) if i}
        assert not ids & removed
        later = r.static(120.0)  # the late cup has appeared: re-rendered on the room layer
        _assert_identical(later, _fresh(world, cam, 120.0))
    seen = set()
    for cam in range(len(sc.cameras)):
        st = _fresh(world, cam, 120.0)
        seen |= {st.info[i].id for i in np.unique(st.labels) if i}
    assert {"added_box", "late_cup", "visitor"} <= seen


def test_changed_furniture_invalidates_the_room(trial_world: World) -> None:
    sc = trial_world.scenario
    moved = [
        f.model_copy(update={"center": (f.center[0] + 0.6, f.center[1])}) if f.kind == "desk" else f
        for f in sc.furniture
    ]
    objects = [o for o in sc.objects if o.on is None]  # nothing left standing on a moved desk
    world = World(sc.model_copy(update={"furniture": moved, "objects": objects}))
    moved_in_view = 0
    for cam in CAMS:
        r = _cached(world, cam)
        assert not _in_cache(r)  # a new floor plan: not the old room, and not cached on first sight
        assert r._room_key != _cached(trial_world, cam)._room_key
        _assert_identical(r.static(0.0), _fresh(world, cam))
        again = _cached(world, cam)
        assert _in_cache(again)
        _assert_identical(again.static(0.0), _fresh(world, cam))
        before = _cached(trial_world, cam).static(0.0)
        desk_ids = {f.id for f in sc.furniture if f.kind == "desk"}
        desk_labels = [i for i, v in before.info.items() if v.id in desk_ids]
        desks_before = np.isin(before.labels, desk_labels)
        desks_after = np.isin(again.static(0.0).labels, desk_labels)
        moved_in_view += bool(desks_before.any()) and not np.array_equal(desks_before, desks_after)
    assert moved_in_view  # the moved desks show where they now stand, not where the cached room had them


def test_frames_equal_fresh_frames(trial_world: World) -> None:
    cal = Calibration.from_mount(trial_world.scenario.cameras[0])
    fast = CameraRenderer(trial_world, cal, seed=3)
    ref = CameraRenderer(trial_world, cal, seed=3, cache=False)
    for k, pose in enumerate((DronePose(2.6, 2.1, 1.0, 30.0, 0.4, 0.1, 0.0), None)):
        for roi in (None, (500, 300, 700, 500)):
            a, b = fast.render(0.0, pose, roi, k), ref.render(0.0, pose, roi, k)
            assert np.array_equal(a[0], b[0]) and np.array_equal(a[1], b[1]) and a[2] == b[2]


def test_one_off_views_are_not_cached(trial_world: World) -> None:
    mount = trial_world.scenario.cameras[1].model_copy(update={"id": "closeup", "at": (3.1, 2.2, 1.4)})
    once = CameraRenderer(trial_world, Calibration.from_mount(mount), seed=1)
    once.static(0.0)
    assert not _in_cache(once)  # a close-up seen once does not take a place in the cache
    twice = CameraRenderer(trial_world, Calibration.from_mount(mount), seed=2)
    twice.static(0.0)
    assert _in_cache(twice)
    clear_caches()
    assert not _in_cache(twice)


def test_trials_with_other_blinds_share_the_room_and_equal_fresh_renders() -> None:
    """Blinds (drawn per natural trial) change the daylight, not the faces: one room layer serves every trial of a
    floor plan, and its renders stay bit-identical to fresh ones, light and all."""
    worlds = [make_trial("sit_light", seed, "office", "natural").world for seed in range(12)]
    shadings = {tuple(w.shading for r in wd.scenario.rooms for w in r.windows) for wd in worlds}
    assert len(shadings) > 1  # the blinds differ between these trials
    for cam in CAMS:
        keys = {_cached(wd, cam)._room_key for wd in worlds}
        assert len(keys) == 1
        for wd in worlds[:3]:
            r = _cached(wd, cam, seed=11)
            assert _in_cache(r)
            _assert_identical(r.static(0.0), _fresh(wd, cam, seed=11))
