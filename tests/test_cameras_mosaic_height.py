"""The height-correct floor mosaic: surface points sampled from the camera that sees them best (floor plan only)."""

from __future__ import annotations

import numpy as np
import pytest

from flexifly.assistant.perception import Perception
from flexifly.cameras.base import Frame
from flexifly.cameras.sim import SimScene
from flexifly.cameras.stitch import FloorMap, SurfacePlan, stitch
from flexifly.errors import ConfigError
from flexifly.world.model import Scenario
from flexifly.world.plan import FloorPlan
from flexifly.world.world import World


def _room_with_shelf() -> World:
    """A 5 x 4 m room: a kettle on a desk; camera A is nearer to straight above it but a 2 m shelf stands between
    them, camera B (slightly further off) sees it."""
    return World(
        Scenario.model_validate(
            {
                "name": "shelf_room",
                "rooms": [{"id": "r", "box": [0, 0, 5, 4]}],
                "furniture": [
                    {"id": "desk1", "kind": "desk", "center": [2.75, 2.0], "size": [0.7, 0.7]},
                    {
                        "id": "shelf1",
                        "kind": "shelf",
                        "center": [2.32, 2.0],
                        "size": [0.1, 1.0],
                        "height_m": 2.0,
                    },
                ],
                "objects": [{"id": "kettle1", "cls": "kettle", "at": [2.5, 2.0], "on": "desk1"}],
                "cameras": [
                    {"id": "camA", "at": [2.05, 2.0, 2.95], "hfov_deg": 120, "resolution": [640, 360]},
                    {"id": "camB", "at": [3.0, 2.0, 2.95], "hfov_deg": 120, "resolution": [640, 360]},
                ],
            }
        )
    )


def _frames(world: World) -> list[Frame]:
    cams = SimScene(world).cameras()
    for c in cams:
        c.connect()
    return [c.read() for c in cams]


def _stitch(world: World, frames: list[Frame], plan: SurfacePlan | None = None) -> FloorMap:
    b = world.scenario.bounds
    return stitch(frames, (b.x0, b.y0, b.x1, b.y1), plan=plan or SurfacePlan.from_scenario(world.scenario))


def _blob(fm: FloorMap, frames: list[Frame], ident: str) -> tuple[int, tuple[int, int, int, int]]:
    lid = next(k for k, v in fm.label_info.items() if v.id == ident)
    assert fm.labels is not None
    ys, xs = np.nonzero(fm.labels == lid)
    if not len(xs):
        return 0, (0, 0, 0, 0)
    return len(xs), (int(xs.min()), int(ys.min()), int(xs.max()) + 1, int(ys.max()) + 1)


@pytest.fixture(scope="module")
def office() -> World:
    return World.load("office")


@pytest.fixture(scope="module")
def office_frames(office: World) -> list[Frame]:
    return _frames(office)


def test_kettle_hidden_from_the_nearest_camera_comes_from_the_one_that_sees_it() -> None:
    world = _room_with_shelf()
    frames = _frames(world)
    kettle = world.objects_by_id["kettle1"]
    per_cam = []
    for f in frames:
        assert f.labels is not None
        lid = next(k for k, v in f.labels.info.items() if v.id == "kettle1")
        per_cam.append(int((f.labels.labels == lid).sum()))
    assert per_cam[0] == 0 and per_cam[1] > 300  # the shelf hides it from camA; camB sees it
    fm = _stitch(world, frames)
    n, box = _blob(fm, frames, "kettle1")
    assert n > 300  # in the label layer, with its pixels
    u, v = fm.floor_to_px(*kettle.at)
    assert fm.camera_at(u, v) == 1  # from camB, though camA is nearer to straight above it
    x, y = fm.box_to_world(box)
    assert np.hypot(x - kettle.at[0], y - kettle.at[1]) < 0.05
    assert fm.surface_m(u, v) == pytest.approx(0.75)
    # labels and pixels agree: the kettle's (bright steel) pixels are where its labels are
    assert fm.labels is not None
    lid = next(k for k, v in fm.label_info.items() if v.id == "kettle1")
    inside = fm.image[fm.labels == lid].astype(float).mean()
    desk = fm.labels == next(k for k, v in fm.label_info.items() if v.id == "desk1")
    assert inside > fm.image[desk].astype(float).mean() + 20
    # the perception layer puts it there too, on the desk top
    perception = Perception(FloorPlan.from_scenario(world.scenario), SimScene(world).cameras())
    xyz = perception._to_world(fm, box)
    assert xyz is not None and np.hypot(xyz[0] - 2.5, xyz[1] - 2.0) < 0.05 and xyz[2] == pytest.approx(0.75)


def test_floor_plane_mosaic_loses_what_the_height_correct_one_keeps(office: World) -> None:
    """A kettle on the counter near the north edge: the floor homography throws its image outside the map."""
    world = World(office.scenario)
    frames = _frames(world)
    flat = _stitch(world, frames, SurfacePlan())
    tall = _stitch(world, frames)
    assert _blob(flat, frames, "kettle1")[0] == 0
    n, box = _blob(tall, frames, "kettle1")
    assert n > 500
    x, y = tall.box_to_world(box)
    assert np.hypot(x - 8.4, y - 7.7) < 0.15  # box centre of a 25 cm tall kettle seen 1.4 m off the vertical


def test_desk_objects_land_in_place_and_labels_match_their_camera(
    office: World, office_frames: list[Frame]
) -> None:
    fm = _stitch(office, office_frames)
    for oid in ("laptop5", "book1", "laptop1"):  # flat objects on desks: no parallax left
        obj = office.objects_by_id[oid]
        _, box = _blob(fm, office_frames, oid)
        x, y = fm.box_to_world(box)
        assert np.hypot(x - obj.at[0], y - obj.at[1]) < 0.03
    # every labelled mosaic pixel carries the label its providing camera sees at that surface point
    assert fm.labels is not None and fm.heights_m is not None
    rng = np.random.default_rng(0)
    vs, us = np.nonzero(fm.labels > 0)
    pick = rng.choice(len(us), 300, replace=False)
    agree = 0
    for i in pick:
        u, v = int(us[i]), int(vs[i])
        c = fm.camera_at(u, v)
        x, y = fm.px_to_floor(u, v)
        uv, _ = fm.calibrations[c].project(np.array([[x, y, fm.heights_m[v, u]]]))
        lab = office_frames[c].labels
        assert lab is not None
        agree += int(lab.labels[round(uv[0, 1]), round(uv[0, 0])] == fm.labels[v, u])
    assert agree == len(pick)


def test_choice_uses_the_floor_plan_only_and_is_cached(office: World, office_frames: list[Frame]) -> None:
    a = _stitch(office, office_frames)
    kept = [o for o in office.scenario.objects if o.id not in ("book1", "cup1", "laptop5")]
    other = World(office.scenario.model_copy(update={"objects": kept}))
    b = _stitch(other, _frames(other))
    assert a.provenance is b.provenance  # the same cached layout: objects never decide which camera is used
    assert _stitch(office, office_frames).provenance is a.provenance  # speed: `flexifly bench render-speed`
    cams = office.scenario.cameras
    # nearest to straight down where nothing is in the way: the open floor under each camera is its own
    for i, m in enumerate(cams):
        u, v = a.floor_to_px(m.at[0] + 0.05, m.at[1] - 0.3)
        if a.surface_m(u, v) == 0.0:
            assert a.camera_at(u, v) == i


def test_points_above_the_surface_map_both_ways(office: World, office_frames: list[Frame]) -> None:
    fm = _stitch(office, office_frames)
    for x, y, z in ((3.0, 1.7, 1.2), (7.2, 3.8, 1.3), (8.0, 3.0, 0.0), (3.6, 3.2, 0.75)):
        uv = fm.world_to_px(x, y, z)
        assert uv is not None
        back = fm.px_to_world(*uv, z)
        assert np.hypot(back[0] - x, back[1] - y) < 0.02
    with pytest.raises(ConfigError, match="above camera"):
        fm.px_to_world(500, 400, 3.5)
    crop = Frame(office_frames[0].image[:100, :100].copy(), 0.0, "cam0", office_frames[0].calibration, (0, 0))
    with pytest.raises(ConfigError, match="whole frames"):
        _stitch(office, [crop])
