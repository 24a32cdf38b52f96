"""Calibration of a real deployment: each camera's pose from ArUco markers laid on the floor at known positions, and
intrinsics from a ChArUco board.

Extrinsics: lay paper markers (DICT_4X4_50, ids from 10 so they never clash with the drone's 0-3) flat on the floor,
measure their centres and yaw, and each camera that sees at least ``MIN_MARKERS`` of them gets its pose from
``solvePnP`` on all their corners (IPPE for the initial guess, then Levenberg-Marquardt). Intrinsics: photograph a
ChArUco board from several angles; ``calibrateCamera`` on the interpolated chessboard corners gives K and distortion.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import cv2
import numpy as np
from numpy.typing import NDArray

from flexifly.cameras.base import Calibration, Frame
from flexifly.cameras.localize import detect_markers, make_detector
from flexifly.errors import ConfigError
from flexifly.world.world import World

MIN_MARKERS = 2  # 8 coplanar corners: a well-posed pose (one marker's 4 corners are ambiguous at a distance)
FIRST_FLOOR_ID = 10


@dataclass(frozen=True)
class FloorMarker:
    """A marker on the floor: id (DICT_4X4_50), centre (m, world), side of the black square (m), yaw (deg)."""

    id: int
    x_m: float
    y_m: float
    size_m: float = 0.3
    yaw_deg: float = 0.0

    def corners_m(self) -> NDArray[np.float64]:
        """(4, 3) world corners in ArUco's order (top-left, top-right, bottom-right, bottom-left of the image)."""
        h = self.size_m / 2
        c, s = math.cos(math.radians(self.yaw_deg)), math.sin(math.radians(self.yaw_deg))
        local = np.array([[-h, h], [h, h], [h, -h], [-h, -h]])
        xy = local @ np.array([[c, s], [-s, c]]) + [self.x_m, self.y_m]
        return np.column_stack([xy, np.zeros(4)])


@dataclass(frozen=True)
class PoseCalibration:
    """A camera's solved calibration, the markers it used and the RMS reprojection error (px)."""

    camera_id: str
    calibration: Calibration
    marker_ids: tuple[int, ...]
    reproj_px: float


def floor_marker_layout(world: World, spacing_m: float = 1.25, size_m: float = 0.3) -> list[FloorMarker]:
    """A grid of floor markers over the free floor of ``world`` (skipping furniture footprints), ids from 10."""
    b = world.scenario.bounds
    out: list[FloorMarker] = []
    y = b.y0 + spacing_m / 2
    while y < b.y1 and len(out) < 40:
        x = b.x0 + spacing_m / 2
        while x < b.x1 and len(out) < 40:
            clear = all(not f.rect.contains(x, y, size_m) for f in world.scenario.furniture)
            if clear and world.scenario.room_of(x, y) is not None:
                out.append(FloorMarker(FIRST_FLOOR_ID + len(out), round(x, 3), round(y, 3), size_m))
            x += spacing_m
        y += spacing_m
    return out


def solve_camera_pose(
    frame: Frame,
    markers: Sequence[FloorMarker],
    K: NDArray[np.float64] | None = None,
    dist: NDArray[np.float64] | None = None,
) -> PoseCalibration:
    """The pose of the camera that took ``frame`` from the floor markers it sees (intrinsics ``K``, ``dist``, default
    the frame's calibration). Raises ConfigError when fewer than ``MIN_MARKERS`` known markers are found."""
    if frame.origin_px != (0, 0):
        raise ConfigError(f"calibration needs whole frames; camera {frame.camera_id} gave a crop")
    k = frame.calibration.K if K is None else np.asarray(K, np.float64)
    d = frame.calibration.dist if dist is None else np.asarray(dist, np.float64)
    known = {m.id: m for m in markers}
    found = {i: c for i, c in detect_markers(make_detector(), frame.image).items() if i in known}
    if len(found) < MIN_MARKERS:
        raise ConfigError(
            f"camera {frame.camera_id}: found {len(found)} of the floor markers (ids {sorted(found) or 'none'}); "
            f"calibration needs at least {MIN_MARKERS} in view"
        )
    ids = sorted(found)
    obj = np.vstack([known[i].corners_m() for i in ids])
    img = np.vstack([found[i] for i in ids])
    ok, rvec, tvec = cv2.solvePnP(obj, img, k, d, flags=cv2.SOLVEPNP_IPPE)
    if not ok:
        raise ConfigError(f"camera {frame.camera_id}: solvePnP found no pose from markers {ids}")
    rvec, tvec = cv2.solvePnPRefineLM(obj, img, k, d, rvec, tvec)
    proj, _ = cv2.projectPoints(obj, rvec, tvec, k, d)
    err = float(np.sqrt(np.mean(np.sum((proj.reshape(-1, 2) - img) ** 2, axis=1))))
    cal = Calibration.from_extrinsics(k, d, rvec, tvec, frame.calibration.size)
    return PoseCalibration(frame.camera_id, cal, tuple(ids), err)


@dataclass(frozen=True)
class CharucoSpec:
    """A ChArUco board: squares (x, y), square side (m), marker side (m), dictionary DICT_4X4_50."""

    squares: tuple[int, int] = (7, 5)
    square_m: float = 0.04
    marker_m: float = 0.03

    def board(self) -> cv2.aruco.CharucoBoard:
        d = cv2.aruco.getPredefinedDictionary(cv2.aruco.DICT_4X4_50)
        return cv2.aruco.CharucoBoard(self.squares, self.square_m, self.marker_m, d)


def calibrate_intrinsics(
    images: Sequence[NDArray[np.uint8]], spec: CharucoSpec = CharucoSpec()
) -> tuple[NDArray[np.float64], NDArray[np.float64], float]:
    """K, distortion and RMS reprojection error (px) from photos of a ChArUco board (at least 4 usable views)."""
    if not images:
        raise ConfigError("intrinsic calibration needs photos of the ChArUco board")
    board = spec.board()
    det = cv2.aruco.CharucoDetector(board)
    obj_pts, img_pts = [], []
    size = (images[0].shape[1], images[0].shape[0])
    for im in images:
        gray = im if im.ndim == 2 else cv2.cvtColor(im, cv2.COLOR_BGR2GRAY)
        ch_corners, ch_ids, _, _ = det.detectBoard(gray)
        if ch_ids is None or len(ch_ids) < 6:
            continue
        o, i = board.matchImagePoints(ch_corners, ch_ids)
        obj_pts.append(o.astype(np.float32))
        img_pts.append(i.astype(np.float32))
    if len(obj_pts) < 4:
        raise ConfigError(
            f"the ChArUco board was found in {len(obj_pts)} of {len(images)} photos; need at least 4"
        )
    rms, k, dist, _, _ = cv2.calibrateCamera(obj_pts, img_pts, size, None, None)
    return k, dist.reshape(-1), float(rms)
