"""Mount geometry of ceiling cameras: the one convention every layer uses.

Camera frame is OpenCV's (x right, y down, z forward along the optical axis). A mount's ``yaw_deg`` turns the image
counter-clockwise about the world z axis; ``pitch_deg`` is the optical axis' angle above the horizontal (-90 looks
straight down). With yaw 0 and pitch -90 the image's right is east and its top is north, like a floor plan.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np
from numpy.typing import NDArray

from flexifly.world.model import CameraMount, Scenario


def camera_rotation(cam: CameraMount) -> NDArray[np.float64]:
    """3 x 3 rotation whose columns are the camera's right, down and forward axes in the world frame."""
    yaw, pitch = math.radians(cam.yaw_deg), math.radians(cam.pitch_deg)
    right = np.array([math.cos(yaw), math.sin(yaw), 0.0])
    forward = np.array([-math.sin(yaw) * math.cos(pitch), math.cos(yaw) * math.cos(pitch), math.sin(pitch)])
    down = np.cross(forward, right)
    return np.column_stack([right, down, forward])


def camera_matrix(cam: CameraMount) -> NDArray[np.float64]:
    """Ideal pinhole intrinsics K (px) from the horizontal field of view, principal point at the image centre."""
    w, h = cam.resolution
    f = (w / 2) / math.tan(math.radians(cam.hfov_deg) / 2)
    return np.array([[f, 0.0, w / 2], [0.0, f, h / 2], [0.0, 0.0, 1.0]])


def project(cam: CameraMount, points_m: NDArray[np.float64]) -> tuple[NDArray[np.float64], NDArray[np.bool_]]:
    """Pixel coordinates (N, 2) of world points (N, 3) and whether each lies in front of the camera."""
    rot = camera_rotation(cam)
    pc = (np.asarray(points_m, dtype=np.float64) - np.asarray(cam.at)) @ rot
    front = pc[:, 2] > 1e-6
    z = np.where(front, pc[:, 2], 1.0)
    k = camera_matrix(cam)
    uv = np.column_stack([k[0, 0] * pc[:, 0] / z + k[0, 2], k[1, 1] * pc[:, 1] / z + k[1, 2]])
    return uv, front


def pixel_rays(cam: CameraMount, uv_px: NDArray[np.float64]) -> NDArray[np.float64]:
    """Unit world-frame ray directions (N, 3) through pixels (N, 2)."""
    k = camera_matrix(cam)
    uv = np.asarray(uv_px, dtype=np.float64)
    d = np.column_stack([(uv[:, 0] - k[0, 2]) / k[0, 0], (uv[:, 1] - k[1, 2]) / k[1, 1], np.ones(len(uv))])
    d = d @ camera_rotation(cam).T
    return d / np.linalg.norm(d, axis=1, keepdims=True)


def pixel_to_plane(cam: CameraMount, uv_px: NDArray[np.float64], z_m: float = 0.0) -> NDArray[np.float64]:
    """World points (N, 3) where pixel rays meet the horizontal plane at height ``z_m`` (NaN where they miss)."""
    rays = pixel_rays(cam, uv_px)
    origin = np.asarray(cam.at, dtype=np.float64)
    with np.errstate(divide="ignore", invalid="ignore"):
        s = (z_m - origin[2]) / rays[:, 2]
    s = np.where(s > 0, s, np.nan)
    return origin + s[:, None] * rays


def footprint_m(cam: CameraMount, z_m: float = 0.0) -> NDArray[np.float64]:
    """The (4, 2) floor polygon the camera sees at height ``z_m`` (image corners, clockwise from top-left)."""
    w, h = cam.resolution
    corners = np.array([[0, 0], [w, 0], [w, h], [0, h]], dtype=np.float64)
    return pixel_to_plane(cam, corners, z_m)[:, :2]


#: heights the drone flies at (m): sensing at seats and surfaces, the 1.2 m cruise, stools' seat points
FLIGHT_HEIGHTS_M = (1.0, 1.3)


def covered(cams: Sequence[CameraMount], points_m: NDArray[np.float64], z_m: float) -> NDArray[np.bool_]:
    """Which (N, 2) floor points some camera sees at height ``z_m`` (inside its image, in front of it): where the
    ceiling cameras can localise the drone."""
    pts = np.asarray(points_m, dtype=np.float64).reshape(-1, 2)
    xyz = np.column_stack([pts, np.full(len(pts), z_m)])
    seen = np.zeros(len(pts), dtype=bool)
    for cam in cams:
        uv, front = project(cam, xyz)
        w, h = cam.resolution
        seen |= front & (uv[:, 0] >= 0) & (uv[:, 0] < w) & (uv[:, 1] >= 0) & (uv[:, 1] < h)
    return seen


def room_coverage(scenario: Scenario, z_m: float, step_m: float = 0.1) -> dict[str, float]:
    """Fraction of each room's floor (a ``step_m`` grid) that some ceiling camera sees at height ``z_m``."""
    out = {}
    for room in scenario.rooms:
        x0, y0, x1, y1 = room.box
        xs = np.arange(x0 + step_m / 2, x1, step_m)
        ys = np.arange(y0 + step_m / 2, y1, step_m)
        gx, gy = np.meshgrid(xs, ys)
        pts = np.column_stack([gx.ravel(), gy.ravel()])
        out[room.id] = float(covered(scenario.cameras, pts, z_m).mean()) if len(pts) else 1.0
    return out
