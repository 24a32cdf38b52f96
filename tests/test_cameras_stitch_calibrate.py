"""Floor-map stitching onto the floor plan's surfaces, and calibration from floor markers and a ChArUco board."""

from __future__ import annotations

import cv2
import numpy as np
import pytest

from flexifly.cameras.calibrate import (
    CharucoSpec,
    FloorMarker,
    calibrate_intrinsics,
    floor_marker_layout,
    solve_camera_pose,
)
from flexifly.cameras.sim import SimScene
from flexifly.cameras.stitch import SurfacePlan, stitch
from flexifly.errors import ConfigError
from flexifly.world.world import World


@pytest.fixture(scope="module")
def office() -> World:
    return World.load("office")


def test_mosaic_maps_desk_objects_to_their_place(office: World) -> None:
    cams = SimScene(office).cameras()
    for c in cams:
        c.connect()
    b = office.scenario.bounds
    frames = [c.read() for c in cams]
    fm = stitch(frames, (b.x0, b.y0, b.x1, b.y1), plan=SurfacePlan.from_scenario(office.scenario))
    flat = stitch(frames, (b.x0, b.y0, b.x1, b.y1))  # the bare-floor mosaic: desk tops lean away from cameras
    assert fm.size_px == (1000, 800)
    assert set(np.unique(fm.provenance)) == set(range(len(cams)))
    mapped = 0
    for oid in ("cup2", "book1", "laptop5"):
        obj = office.objects_by_id[oid]
        boxes = []
        for m in (fm, flat):
            lid = next(k for k, v in m.label_info.items() if v.id == oid)
            ys, xs = np.nonzero(m.labels == lid)
            boxes.append((xs.min(), ys.min(), xs.max() + 1, ys.max() + 1))
        box = boxes[0]
        x, y = fm.box_to_world(box)  # the pixel's own (x, y): the mosaic shows the desk top there
        err = np.hypot(x - obj.at[0], y - obj.at[1])
        assert err < 0.06
        assert fm.surface_m((box[0] + box[2]) / 2, (box[1] + box[3]) / 2) == pytest.approx(0.75)
        fx, fy = flat.box_to_world(boxes[1])  # the floor assumption is off
        assert np.hypot(fx - obj.at[0], fy - obj.at[1]) > 2 * err + 0.05
        uv = fm.world_to_px(*obj.at, office.object_base_m(obj))
        if uv is not None:
            mapped += 1
            u, v = uv
            assert box[0] - 2 <= u <= box[2] + 2 and box[1] - 2 <= v <= box[3] + 2
    assert mapped == 3


def test_pose_from_floor_markers(office: World) -> None:
    markers = floor_marker_layout(office)
    cams = SimScene(office, floor_markers=markers).cameras()
    for cam in cams[:2]:
        cam.connect()
        r = solve_camera_pose(cam.read(), markers)
        assert np.linalg.norm(r.calibration.t - cam.calibration.t) < 0.01
        cosang = (np.trace(r.calibration.R.T @ cam.calibration.R) - 1) / 2
        assert np.degrees(np.arccos(np.clip(cosang, -1, 1))) < 0.2
    lone = [FloorMarker(10, 2.5, 1.0)]
    cam = SimScene(office, floor_markers=lone).cameras()[0]
    cam.connect()
    with pytest.raises(ConfigError, match="at least 2"):
        solve_camera_pose(cam.read(), lone)


def test_intrinsics_from_charuco_views() -> None:
    spec = CharucoSpec()
    board_img = spec.board().generateImage((700, 500), marginSize=20)
    k_true = np.array([[800.0, 0, 320], [0, 800.0, 240], [0, 0, 1]])
    rng = np.random.default_rng(0)
    views = []
    for i in range(8):  # the board printed 0.3 m wide, seen from several angles
        rvec = np.array([rng.uniform(-0.4, 0.4), rng.uniform(-0.4, 0.4), rng.uniform(-0.3, 0.3)])
        tvec = np.array([rng.uniform(-0.05, 0.05), rng.uniform(-0.05, 0.05), 0.55 + 0.05 * i])
        s = spec.squares[0] * spec.square_m / (700 - 40)
        corners = np.array([[0, 0], [700, 0], [700, 500], [0, 500]], np.float64)
        obj = np.column_stack([(corners[:, 0] - 350) * s, (corners[:, 1] - 250) * s, np.zeros(4)])
        img_pts, _ = cv2.projectPoints(obj, rvec, tvec, k_true, np.zeros(5))
        h = cv2.getPerspectiveTransform(corners.astype(np.float32), img_pts.reshape(4, 2).astype(np.float32))
        v = cv2.warpPerspective(board_img, h, (640, 480), borderValue=255)
        views.append(np.clip(v + rng.normal(0, 2, v.shape), 0, 255).astype(np.uint8))
    k, _dist, rms = calibrate_intrinsics(views, spec)
    assert rms < 1.0
    assert abs(k[0, 0] - 800) < 24 and abs(k[0, 2] - 320) < 12
    with pytest.raises(ConfigError, match="found in"):
        calibrate_intrinsics(views[:2], spec)
