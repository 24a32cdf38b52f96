"""The floor map: all cameras' frames stitched into one top-down mosaic in metres, north up.

Each frame is projected onto the floor plane (z = 0) through its calibration (an exact homography for a pinhole
camera), so floor features line up across cameras while things above the floor lean away from the camera that saw
them (parallax). Overlaps are blended with feathered weights (distance to the image border x cosine of the view
angle) and every mosaic pixel records which camera it came from (``provenance``). To turn a mosaic box into a world
position, :meth:`FloorMap.box_to_world` follows the providing camera's ray through the box to the height of the
surface it lies on (a phone on a 0.75 m desk lands on the desk, not 30 cm beside it). The label layer of simulated
frames is stitched alongside (nearest camera, no blending).
"""

from __future__ import annotations

import threading
from collections import OrderedDict
from collections.abc import Sequence
from dataclasses import dataclass, field

import cv2
import numpy as np
from numpy.typing import NDArray

from flexifly.cameras.base import Calibration, Frame, LabelInfo
from flexifly.errors import ConfigError

DEFAULT_PX_PER_M = (
    100.0  # 1 cm per pixel: a phone (7.5 x 15 cm) covers ~110 px, the vision layer's smallest target
)


@dataclass(frozen=True)
class FloorMap:
    """A stitched floor mosaic.

    ``image`` H x W x 3 BGR uint8; pixel (u, v) is centred on floor point (x0_m + (u + 0.5) / px_per_m,
    y1_m - (v + 0.5) / px_per_m) at z = 0; ``provenance`` int16 H x W index into ``camera_ids`` (-1: no camera);
    ``calibrations`` per camera, for mapping pixels at other heights; ``labels`` the stitched label layer (sim only).
    """

    image: NDArray[np.uint8]
    provenance: NDArray[np.int16]
    camera_ids: tuple[str, ...]
    calibrations: tuple[Calibration, ...]
    x0_m: float
    y1_m: float
    px_per_m: float
    labels: NDArray[np.int32] | None = None
    label_info: dict[int, LabelInfo] = field(default_factory=dict)

    @property
    def size_px(self) -> tuple[int, int]:
        return (self.image.shape[1], self.image.shape[0])

    def px_to_floor(self, u: float, v: float) -> tuple[float, float]:
        """The floor point (m, z = 0) at mosaic pixel (u, v)."""
        return (self.x0_m + (u + 0.5) / self.px_per_m, self.y1_m - (v + 0.5) / self.px_per_m)

    def floor_to_px(self, x_m: float, y_m: float) -> tuple[float, float]:
        """Mosaic pixel of floor point (x, y) at z = 0."""
        return ((x_m - self.x0_m) * self.px_per_m - 0.5, (self.y1_m - y_m) * self.px_per_m - 0.5)

    def camera_at(self, u: float, v: float) -> int:
        """Index of the camera that provided mosaic pixel (u, v), or -1."""
        w, h = self.size_px
        iu, iv = int(np.clip(round(u), 0, w - 1)), int(np.clip(round(v), 0, h - 1))
        return int(self.provenance[iv, iu])

    def px_to_world(self, u: float, v: float, z_m: float = 0.0) -> tuple[float, float]:
        """World (x, y) of something at height ``z_m`` that appears at mosaic pixel (u, v).

        The mosaic shows it where the providing camera's ray through it meets the floor; follow that ray back up to
        ``z_m``. Raises ConfigError where no camera saw the pixel.
        """
        c = self.camera_at(u, v)
        if c < 0:
            raise ConfigError(f"mosaic pixel ({u:.0f}, {v:.0f}) was seen by no camera")
        fx, fy = self.px_to_floor(u, v)
        cam = self.calibrations[c].t
        if z_m >= cam[2]:
            raise ConfigError(f"height {z_m} m is at or above camera {self.camera_ids[c]} ({cam[2]:.2f} m)")
        s = (cam[2] - z_m) / cam[2]  # fraction of the way from the camera down to the floor point
        return (float(cam[0] + (fx - cam[0]) * s), float(cam[1] + (fy - cam[1]) * s))

    def box_to_world(
        self, box_px: tuple[float, float, float, float], surface_m: float = 0.0
    ) -> tuple[float, float]:
        """World (x, y) of an object whose mosaic box is ``box_px`` (x0, y0, x1, y1) resting on a surface at
        ``surface_m`` (0 floor, 0.75 desk): the box centre followed along its camera's ray to that height."""
        x0, y0, x1, y1 = box_px
        return self.px_to_world((x0 + x1) / 2, (y0 + y1) / 2, surface_m)

    def world_to_px(self, x_m: float, y_m: float, z_m: float = 0.0) -> tuple[float, float] | None:
        """Where world point (x, y, z) appears in the mosaic (through the camera that provides that area), or None."""
        for c, cal in enumerate(self.calibrations):
            uv, front = cal.project(np.array([[x_m, y_m, z_m]]))
            w, h = cal.size
            if not (front[0] and 0 <= uv[0, 0] < w and 0 <= uv[0, 1] < h):
                continue
            cam = cal.t
            s = cam[2] / (cam[2] - z_m)
            fx, fy = cam[0] + (x_m - cam[0]) * s, cam[1] + (y_m - cam[1]) * s
            u, v = self.floor_to_px(fx, fy)
            w, h = self.size_px
            iu, iv = int(np.clip(round(u), 0, w - 1)), int(np.clip(round(v), 0, h - 1))
            near = self.provenance[max(iv - 3, 0) : iv + 4, max(iu - 3, 0) : iu + 4]
            if (near == c).any():  # provided by this camera here (or right beside, at a seam)
                return (u, v)
        return None


def _floor_homography(cal: Calibration, x0_m: float, y1_m: float, px_per_m: float) -> NDArray[np.float64]:
    """Mosaic pixel -> camera image pixel, through the floor plane z = 0."""
    r_cw = cal.R.T
    t_cw = -r_cw @ cal.t
    h_world = cal.K @ np.column_stack([r_cw[:, 0], r_cw[:, 1], t_cw])
    m = np.array(
        [[1 / px_per_m, 0, x0_m + 0.5 / px_per_m], [0, -1 / px_per_m, y1_m - 0.5 / px_per_m], [0, 0, 1]]
    )
    return h_world @ m


def _weights(cal: Calibration) -> NDArray[np.float32]:
    """Feathering weight of each camera pixel: distance to the nearest image border (px) x cos(view angle)."""
    w, h = cal.size
    u, v = np.meshgrid(np.arange(w, dtype=np.float32), np.arange(h, dtype=np.float32))
    border = np.minimum(np.minimum(u + 1, w - u), np.minimum(v + 1, h - v))
    step = 8  # the view angle varies slowly: compute it on a coarse grid
    gu, gv = np.meshgrid(np.arange(0, w, step, dtype=np.float64), np.arange(0, h, step, dtype=np.float64))
    rays = cal.rays(np.column_stack([gu.ravel(), gv.ravel()])).reshape(gu.shape[0], gu.shape[1], 3)
    cos = cv2.resize(
        np.clip(-rays[..., 2], 0.0, 1.0).astype(np.float32), (w, h), interpolation=cv2.INTER_LINEAR
    )
    return (np.minimum(border, 200.0) * cos).astype(np.float32)


#: warped feathering weights by (calibration, mosaic geometry), with the box where they are non-zero: a camera's
#: weights on the mosaic never change, so they are warped once
_WARPED_WEIGHTS: OrderedDict[tuple, tuple[NDArray[np.float32], tuple[slice, slice]]] = OrderedDict()
_WARPED_WEIGHTS_MAX = 48
_WARPED_LOCK = threading.Lock()


def _warped_weights(
    cal: Calibration, hmat: NDArray[np.float64], size: tuple[int, int], flags: int
) -> tuple[NDArray[np.float32], tuple[slice, slice]]:
    """``_weights(cal)`` warped onto the mosaic by ``hmat`` (read-only) and the (rows, columns) box of its support."""
    key = (
        cal.K.tobytes(),
        cal.dist.tobytes(),
        cal.R.tobytes(),
        cal.t.tobytes(),
        cal.size,
        hmat.tobytes(),
        size,
        flags,
    )
    with _WARPED_LOCK:
        hit = _WARPED_WEIGHTS.get(key)
        if hit is not None:
            _WARPED_WEIGHTS.move_to_end(key)
            return hit
    wt = cv2.warpPerspective(_weights(cal), hmat, size, flags=flags, borderMode=cv2.BORDER_CONSTANT)
    wt.setflags(write=False)
    rows, cols = np.flatnonzero(wt.any(axis=1)), np.flatnonzero(wt.any(axis=0))
    box = (
        (slice(int(rows[0]), int(rows[-1]) + 1), slice(int(cols[0]), int(cols[-1]) + 1))
        if len(rows)
        else (slice(0, 0), slice(0, 0))
    )
    with _WARPED_LOCK:
        _WARPED_WEIGHTS[key] = (wt, box)
        while len(_WARPED_WEIGHTS) > _WARPED_WEIGHTS_MAX:
            _WARPED_WEIGHTS.popitem(last=False)
    return wt, box


def stitch(
    frames: Sequence[Frame], bounds_m: tuple[float, float, float, float], px_per_m: float = DEFAULT_PX_PER_M
) -> FloorMap:
    """Stitch full frames into a floor map over ``bounds_m`` (x0, y0, x1, y1 m, e.g. the scenario's bounds)."""
    if not frames:
        raise ConfigError("stitching needs at least one frame")
    x0, y0, x1, y1 = bounds_m
    if x1 <= x0 or y1 <= y0 or px_per_m <= 0:
        raise ConfigError(
            f"mosaic bounds must be x0 < x1, y0 < y1 and px_per_m > 0; got {bounds_m}, {px_per_m}"
        )
    wm, hm = round((x1 - x0) * px_per_m), round((y1 - y0) * px_per_m)
    acc = np.zeros((hm, wm, 3), np.float32)
    wsum = np.zeros((hm, wm), np.float32)
    best = np.zeros((hm, wm), np.float32)
    prov = np.full((hm, wm), -1, np.int16)
    labels = np.zeros((hm, wm), np.int32) if all(f.labels is not None for f in frames) else None
    info: dict[int, LabelInfo] = {}
    for i, fr in enumerate(frames):
        if fr.origin_px != (0, 0) or (fr.image.shape[1], fr.image.shape[0]) != fr.calibration.size:
            raise ConfigError(f"stitching needs whole frames; camera {fr.camera_id} gave a crop {fr.box_px}")
        hmat = _floor_homography(fr.calibration, x0, y1, px_per_m)
        flags = cv2.INTER_LINEAR | cv2.WARP_INVERSE_MAP
        img = cv2.warpPerspective(fr.image, hmat, (wm, hm), flags=flags, borderMode=cv2.BORDER_CONSTANT)
        wt, (ys, xs) = _warped_weights(fr.calibration, hmat, (wm, hm), flags)
        # only where this camera has weight (elsewhere it adds exactly zero and is never "better")
        img, wt_c = img[ys, xs], wt[ys, xs]
        acc[ys, xs] += img.astype(np.float32) * wt_c[..., None]
        wsum[ys, xs] += wt_c
        better_c = wt_c > best[ys, xs]
        best[ys, xs] = np.where(better_c, wt_c, best[ys, xs])
        better = np.zeros((hm, wm), bool)
        better[ys, xs] = better_c
        prov[better] = i
        if labels is not None and fr.labels is not None:
            lab = cv2.warpPerspective(
                fr.labels.labels,
                hmat,
                (wm, hm),
                flags=cv2.INTER_NEAREST | cv2.WARP_INVERSE_MAP,
                borderMode=cv2.BORDER_CONSTANT,
            )
            labels[better] = lab[better]
            info.update(fr.labels.info)
    image = np.where(wsum[..., None] > 0, acc / np.maximum(wsum, 1e-6)[..., None], 0).astype(np.uint8)
    return FloorMap(
        image=image,
        provenance=prov,
        camera_ids=tuple(f.camera_id for f in frames),
        calibrations=tuple(f.calibration for f in frames),
        x0_m=x0,
        y1_m=y1,
        px_per_m=px_per_m,
        labels=labels,
        label_info=info,
    )
