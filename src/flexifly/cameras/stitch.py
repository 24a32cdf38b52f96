"""The floor map: all cameras' frames resampled into one top-down, height-correct mosaic in metres, north up.

Mosaic pixel (u, v) shows the floor plan's SURFACE point (x, y, h(x, y)): h is the top of the furniture under
(x, y) (0 on the floor). Each pixel is sampled (``cv2.remap``) from the one camera that sees that surface point
best: the camera whose ray to it is nearest to straight down among those that see it unoccluded and not too
obliquely (MAX_LEAN). Occlusion is known from the floor plan alone (:class:`SurfacePlan`: furniture blocks with
CLUTTER_M of possible clutter on their tops, full-height room walls), never from the frames, as on a real system
without depth. Because every camera samples the same 3-D surface point, desk tops line
up across cameras like the floor does; only things standing above a surface (a kettle's upper half, a person) keep a
little parallax, and a narrow feathered seam (SEAM_FEATHER_PX) hides the cut between two cameras instead of a wide
blend that would ghost them. The label layer of simulated frames is sampled from the same camera as the pixels
(nearest neighbour), so labels and pixels always agree. A world position is then simply the pixel's (x, y) at
height h; :meth:`FloorMap.px_to_world` follows the providing camera's ray for things at another height (the drone).

The per-camera sampling maps and weights depend only on the calibrations, the floor plan and the mosaic geometry,
so they are computed once and cached (the floor plan does not change between trials of a scenario).
"""

from __future__ import annotations

import threading
from collections import OrderedDict
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import TypeVar

import cv2
import numpy as np
from numpy.typing import NDArray

from flexifly.cameras.base import Calibration, Frame, LabelInfo
from flexifly.errors import ConfigError
from flexifly.world.catalog import FURNITURE_KINDS
from flexifly.world.model import Scenario
from flexifly.world.plan import FloorPlan

#: a floor coordinate (m) or pixel coordinate, of one point or an array of them
_Coord = TypeVar("_Coord", float, NDArray[np.float64])

DEFAULT_PX_PER_M = (
    100.0  # 1 cm per pixel: a phone (7.5 x 15 cm) covers ~110 px, the vision layer's smallest target
)
#: width (px, 1 cm each) of the cross-fade between two cameras at a seam: wide enough that the graph segmenter does
#: not see the cut as an edge (the cameras' exposures differ by a few DN), narrow enough not to ghost an object that
#: straddles it (residual parallax of a 25 cm kettle is up to ~15 cm)
SEAM_FEATHER_PX = 7
#: height (m) above a furniture top that may hold things (the catalogue's desk items: a kettle or bottle 0.25 m, a
#: monitor 0.4 m): a camera whose ray to a point passes this low over another surface may see that surface's clutter
#: instead of the point (an object there would smear over the point, far beyond the object), so it counts as occluded
CLUTTER_M = 0.4
#: steepest view (tan of the angle from straight down, 1.2 = 50°) that counts as seeing a point: beyond it anything
#: standing between the camera and the point smears far over it (a 1.7 m person seen at 50° covers 2 m of floor), so
#: such a view is used only where nothing better sees the point. The built-in office has a camera within it almost
#: everywhere (desk 3's west end: 1.1); its far corners (the sink: 1.3) take the nearest miss
MAX_LEAN = 1.2


@dataclass(frozen=True)
class Block:
    """A solid of the floor plan: footprint x0..x1, y0..y1 (m, world frame), from the floor up to ``top_m``;
    ``surface`` whether things are put on it (desks, tables, counters; not chairs or fridges)."""

    x0_m: float
    y0_m: float
    x1_m: float
    y1_m: float
    top_m: float
    surface: bool = True


@dataclass(frozen=True)
class SurfacePlan:
    """What the mosaic needs of the floor plan: furniture blocks and room boxes (x0, y0, x1, y1 m).

    A block's top is the surface the mosaic shows inside its footprint (the highest one where blocks overlap, as
    ``World.surface_height_m``). Tall furniture (shelves, fridges) too shows its top: that is what a ceiling camera
    sees there, and an object put on a shelf then maps to its true place; the floor under it is invisible anyway.
    Blocks also hide what lies behind them, surfaces with ``clutter_m`` of possible clutter on top. Rooms are walled
    to the ceiling, so a camera inside a room sees only that room (walls are not blocks: a camera at 2.95 m under a
    3 m ceiling sees no wall top). An empty plan is a bare floor (z = 0 everywhere, nothing hidden): the plain
    floor-plane mosaic.
    """

    blocks: tuple[Block, ...] = ()
    rooms: tuple[tuple[float, float, float, float], ...] = ()
    clutter_m: float = CLUTTER_M

    @classmethod
    def from_scenario(cls, scenario: Scenario | FloorPlan) -> SurfacePlan:
        """The furniture and rooms of a scenario or floor plan (objects move between trials and are not part of the
        plan)."""
        blocks = tuple(
            Block(
                float(r.x0),
                float(r.y0),
                float(r.x1),
                float(r.y1),
                float(f.top_m),
                FURNITURE_KINDS[f.kind].surface,
            )
            for f in scenario.furniture
            for r in (f.rect,)
        )
        rooms = tuple(
            (float(x0), float(y0), float(x1), float(y1)) for x0, y0, x1, y1 in (r.box for r in scenario.rooms)
        )
        return cls(blocks, rooms)

    def height_at(self, x_m: float, y_m: float) -> float:
        """Surface height (m) at floor point (x, y): the highest block top over it, 0 on the floor."""
        return max(
            (b.top_m for b in self.blocks if b.x0_m <= x_m <= b.x1_m and b.y0_m <= y_m <= b.y1_m),
            default=0.0,
        )

    def heights(self, xs_m: NDArray[np.float64], ys_m: NDArray[np.float64]) -> NDArray[np.float32]:
        """Surface heights (m) on the grid of column centres ``xs_m`` (W,) and row centres ``ys_m`` (H,): H x W."""
        h = np.zeros((len(ys_m), len(xs_m)), np.float32)
        for b in self.blocks:
            cols = (xs_m >= b.x0_m) & (xs_m <= b.x1_m)
            rows = (ys_m >= b.y0_m) & (ys_m <= b.y1_m)
            if cols.any() and rows.any():
                sub = np.ix_(rows, cols)
                h[sub] = np.maximum(h[sub], b.top_m)
        return h

    def room_index(self, xs_m: NDArray[np.float64], ys_m: NDArray[np.float64]) -> NDArray[np.int16]:
        """Index of the room containing each grid point (H x W, the first room listed wins), -1 outside rooms."""
        out = np.full((len(ys_m), len(xs_m)), -1, np.int16)
        for i in range(len(self.rooms) - 1, -1, -1):
            x0, y0, x1, y1 = self.rooms[i]
            cols = (xs_m >= x0) & (xs_m <= x1)
            rows = (ys_m >= y0) & (ys_m <= y1)
            out[np.ix_(rows, cols)] = i
        return out

    def room_of(self, x_m: float, y_m: float) -> int:
        """Index of the room containing (x, y), -1 if none."""
        return next(
            (i for i, (x0, y0, x1, y1) in enumerate(self.rooms) if x0 <= x_m <= x1 and y0 <= y_m <= y1), -1
        )


@dataclass(frozen=True)
class FloorMap:
    """A stitched, height-correct floor mosaic.

    ``image`` H x W x 3 BGR uint8; pixel (u, v) shows the surface point (x0_m + (u + 0.5) / px_per_m,
    y1_m - (v + 0.5) / px_per_m, heights_m[v, u]); ``heights_m`` float32 H x W surface height (m) under each pixel
    (None: the bare floor, z = 0; 0 also where no camera sees the furniture top); ``provenance`` int16 H x W index
    into ``camera_ids`` of the camera the pixel and its label were sampled from (-1: no camera); ``calibrations``
    per camera, for mapping things at other heights;
    ``labels`` the label layer sampled from the same camera as the pixels (sim only).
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
    heights_m: NDArray[np.float32] | None = None

    @property
    def size_px(self) -> tuple[int, int]:
        return (self.image.shape[1], self.image.shape[0])

    def _index(self, u: float, v: float) -> tuple[int, int]:
        w, h = self.size_px
        return int(np.clip(round(u), 0, w - 1)), int(np.clip(round(v), 0, h - 1))

    def px_to_floor(self, u: float, v: float) -> tuple[float, float]:
        """World (x, y) (m) of the surface point mosaic pixel (u, v) shows (its height: :meth:`surface_m`)."""
        return (self.x0_m + (u + 0.5) / self.px_per_m, self.y1_m - (v + 0.5) / self.px_per_m)

    def floor_to_px(self, x_m: _Coord, y_m: _Coord) -> tuple[_Coord, _Coord]:
        """Mosaic pixel showing the surface point above floor point (x, y) (m); of one point or of arrays of them."""
        return ((x_m - self.x0_m) * self.px_per_m - 0.5, (self.y1_m - y_m) * self.px_per_m - 0.5)

    def surface_m(self, u: float, v: float) -> float:
        """Height (m) of the surface mosaic pixel (u, v) shows: a furniture top, or 0 on the floor."""
        if self.heights_m is None:
            return 0.0
        iu, iv = self._index(u, v)
        return float(self.heights_m[iv, iu])

    def camera_at(self, u: float, v: float) -> int:
        """Index of the camera that provided mosaic pixel (u, v), or -1."""
        iu, iv = self._index(u, v)
        return int(self.provenance[iv, iu])

    def px_to_world(self, u: float, v: float, z_m: float | None = None) -> tuple[float, float]:
        """World (x, y) (m) of something at height ``z_m`` that appears at mosaic pixel (u, v).

        ``z_m`` None (or the surface's own height): the pixel's own (x, y), the surface point it shows. Otherwise
        the thing lies on the providing camera's ray to that surface point; follow it to ``z_m`` (up for the drone,
        down for something below the surface). Raises ConfigError where no camera saw the pixel.
        """
        c = self.camera_at(u, v)
        if c < 0:
            raise ConfigError(f"mosaic pixel ({u:.0f}, {v:.0f}) was seen by no camera")
        fx, fy = self.px_to_floor(u, v)
        h = self.surface_m(u, v)
        if z_m is None or abs(z_m - h) < 1e-9:
            return (fx, fy)
        cam = self.calibrations[c].t
        if z_m >= cam[2]:
            raise ConfigError(f"height {z_m} m is at or above camera {self.camera_ids[c]} ({cam[2]:.2f} m)")
        s = (cam[2] - z_m) / (cam[2] - h)  # fraction of the way from the camera to the surface point
        return (float(cam[0] + (fx - cam[0]) * s), float(cam[1] + (fy - cam[1]) * s))

    def box_to_world(
        self, box_px: tuple[float, float, float, float], z_m: float | None = None
    ) -> tuple[float, float]:
        """World (x, y) of the centre of mosaic box ``box_px`` (x0, y0, x1, y1): the surface point there, or, with
        ``z_m``, the point at that height on the providing camera's ray (:meth:`px_to_world`)."""
        x0, y0, x1, y1 = box_px
        return self.px_to_world((x0 + x1) / 2, (y0 + y1) / 2, z_m)

    def world_to_px(self, x_m: float, y_m: float, z_m: float = 0.0) -> tuple[float, float] | None:
        """Where world point (x, y, z) appears in the mosaic, or None where no camera shows it there.

        A point on (or below) the surface under it appears at its own (x, y). A point above it (the drone, an
        object's top) appears where the ray of the camera that provides that area, continued through the point, hits
        the surface (marched at 1 px steps over ``heights_m``); None where that pixel comes from another camera.
        """
        u0, v0 = self.floor_to_px(x_m, y_m)
        w, h = self.size_px
        if not (-0.5 <= u0 < w - 0.5 and -0.5 <= v0 < h - 0.5):
            return None
        if z_m <= self.surface_m(u0, v0) + 1e-6:
            return (u0, v0) if self.camera_at(u0, v0) >= 0 else None
        for c, cal in enumerate(self.calibrations):
            uv, front = cal.project(np.array([[x_m, y_m, z_m]]))
            cw, ch = cal.size
            cam = cal.t
            if not (front[0] and 0 <= uv[0, 0] < cw and 0 <= uv[0, 1] < ch) or z_m >= cam[2]:
                continue
            hit = self._march(cam, np.array([x_m, y_m, z_m]))
            if hit is not None and self.camera_at(*hit) == c:  # shown there by this very camera
                return hit
        return None

    def _march(self, cam: NDArray[np.float64], p: NDArray[np.float64]) -> tuple[float, float] | None:
        """Mosaic pixel where the ray from ``cam`` through ``p`` (both m) first meets the surface beyond ``p``, or None
        where it first meets a block's side (the mosaic shows only tops) or leaves the map."""
        s_floor = cam[2] / (cam[2] - p[2])  # ray parameter (cam + s (p - cam)) where it reaches z = 0
        run_px = float(np.hypot(*(p[:2] - cam[:2]))) * (s_floor - 1.0) * self.px_per_m
        s = np.linspace(1.0, s_floor, max(int(run_px) + 2, 2))
        pts = cam + s[:, None] * (p - cam)
        u, v = self.floor_to_px(pts[:, 0], pts[:, 1])
        w, h = self.size_px
        iu = np.clip(np.rint(u), 0, w - 1).astype(int)
        iv = np.clip(np.rint(v), 0, h - 1).astype(int)
        hs = self.heights_m[iv, iu] if self.heights_m is not None else np.zeros(len(s))
        below = np.flatnonzero(pts[:, 2] <= hs + 1e-6)
        if not len(below):
            return None
        k = int(below[0])
        step_z = abs(pts[1, 2] - pts[0, 2]) if len(pts) > 1 else 0.0
        if hs[k] - pts[k, 2] > 1.5 * step_z + 1e-6 or not (-0.5 <= u[k] < w - 0.5 and -0.5 <= v[k] < h - 0.5):
            return None
        return (float(u[k]), float(v[k]))


@dataclass(frozen=True)
class _CameraSampling:
    """How one camera contributes to the mosaic: inside the mosaic box (rows, cols) where its weight is non-zero,
    the fixed-point remap maps into its image, its per-pixel weight (weights of all cameras sum to 1), and the
    mosaic-box mask and image pixels of where it is the providing camera (pixels and labels are taken from it)."""

    box: tuple[slice, slice]
    map1: NDArray[np.int16]
    map2: NDArray[np.uint16]
    #: (h, w, 3): the per-pixel weight repeated per colour channel (blending is then a plain product, no broadcast)
    weight: NDArray[np.float32]
    mask: NDArray[np.bool_]
    src_idx: NDArray[np.intp]


@dataclass(frozen=True)
class _Sampling:
    """The cached layout of one mosaic: per-camera samplings, provenance and surface heights."""

    cameras: tuple[_CameraSampling, ...]
    provenance: NDArray[np.int16]
    heights: NDArray[np.float32]


def _cal_key(cal: Calibration) -> tuple:
    return (cal.K.tobytes(), cal.dist.tobytes(), cal.R.tobytes(), cal.t.tobytes(), cal.size)


_SAMPLINGS: OrderedDict[tuple, _Sampling] = OrderedDict()
_SAMPLINGS_MAX = 8
_SAMPLINGS_LOCK = threading.Lock()


def _project_grid(
    cal: Calibration, xs: NDArray[np.float64], ys: NDArray[np.float64], heights: NDArray[np.float32]
) -> tuple[NDArray[np.float32], NDArray[np.float32], NDArray[np.bool_]]:
    """Image pixels (u, v: H x W each) of the mosaic's surface points through ``cal`` (with its lens distortion)
    and whether each lies in front of the camera. Separable in x and y, so no N x 3 point list is built."""
    r, t = cal.R, cal.t
    dx = (xs - t[0]).astype(np.float32)[None, :]
    dy = (ys - t[1]).astype(np.float32)[:, None]
    dz = heights - np.float32(t[2])
    pc = [dx * np.float32(r[0, k]) + dy * np.float32(r[1, k]) + dz * np.float32(r[2, k]) for k in range(3)]
    front = pc[2] > 1e-6
    z = np.where(front, pc[2], np.float32(1.0))
    if np.any(cal.dist != 0):
        pts = np.stack([pc[0] / z, pc[1] / z, np.ones_like(z)], axis=-1).reshape(-1, 1, 3).astype(np.float64)
        uv, _ = cv2.projectPoints(pts, np.zeros(3), np.zeros(3), cal.K, cal.dist)
        uv = uv.reshape(*z.shape, 2).astype(np.float32)
        return uv[..., 0], uv[..., 1], front
    k = cal.K
    u = np.float32(k[0, 0]) * pc[0] / z + np.float32(k[0, 2])
    v = np.float32(k[1, 1]) * pc[1] / z + np.float32(k[1, 2])
    return u, v, front


def _first_hit(
    cam: NDArray[np.float64],
    plan: SurfacePlan,
    xs: NDArray[np.float64],
    ys: NDArray[np.float64],
    heights: NDArray[np.float32],
) -> NDArray[np.float32]:
    """H x W: where the segment ``cam + t (p - cam)`` from camera centre ``cam`` to the surface point ``p`` of each
    mosaic pixel first enters a block (raised by the plan's clutter height if it is a surface) other than the one
    the point lies on: t in [0, 1), or 1 where nothing is in the way (the point is seen).

    Slab test per block, only inside the block's shadow from the camera (where it can hide anything)."""
    hm, wm = heights.shape
    first = np.ones((hm, wm), np.float32)
    px_per_m = 1.0 / (xs[1] - xs[0]) if len(xs) > 1 else DEFAULT_PX_PER_M
    for b in plan.blocks:
        top = b.top_m + (plan.clutter_m if b.surface else 0.0)
        if top >= cam[2]:  # as tall as the camera: it could hide anything beyond it
            cols, rows = slice(0, wm), slice(0, hm)
        else:  # its shadow from the camera onto the floor bounds where it can hide something
            cx = np.array([b.x0_m, b.x1_m, b.x0_m, b.x1_m])
            cy = np.array([b.y0_m, b.y0_m, b.y1_m, b.y1_m])
            s = cam[2] / (cam[2] - top)
            ax = np.concatenate([cx, cam[0] + (cx - cam[0]) * s])
            ay = np.concatenate([cy, cam[1] + (cy - cam[1]) * s])
            c0 = max(int(np.floor((ax.min() - xs[0]) * px_per_m)), 0)
            c1 = min(int(np.ceil((ax.max() - xs[0]) * px_per_m)) + 2, wm)
            r0 = max(int(np.floor((ys[0] - ay.max()) * px_per_m)), 0)
            r1 = min(int(np.ceil((ys[0] - ay.min()) * px_per_m)) + 2, hm)
            if c1 <= c0 or r1 <= r0:
                continue
            cols, rows = slice(c0, c1), slice(r0, r1)
        hz = heights[rows, cols].astype(np.float64)
        bx, by = xs[cols], ys[rows]
        own = ((by >= b.y0_m) & (by <= b.y1_m))[:, None] & ((bx >= b.x0_m) & (bx <= b.x1_m))[None, :]
        lower = (hz < top - 1e-6) & ~own
        if not lower.any():
            continue
        # the segment cam + t (p - cam), t in [0, 1]; x and y slabs are separable (1-D per column / row)
        tx0, tx1 = _slab(bx - cam[0], b.x0_m - cam[0], b.x1_m - cam[0])
        ty0, ty1 = _slab(by - cam[1], b.y0_m - cam[1], b.y1_m - cam[1])
        tz0, tz1 = _slab(hz - cam[2], -cam[2], top - cam[2])
        t0 = np.maximum(np.maximum(tx0[None, :], ty0[:, None]), np.maximum(tz0, 0.0))
        t1 = np.minimum(np.minimum(tx1[None, :], ty1[:, None]), np.minimum(tz1, 1.0))
        hit = lower & (t0 < t1 - 1e-9)
        sub = first[rows, cols]
        sub[hit] = np.minimum(sub[hit], t0[hit])
    return first


def _slab(d: NDArray[np.float64], lo: float, hi: float) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Entry and exit parameters t of ``t * d`` through the interval [lo, hi] (per element; d = 0: all or nothing)."""
    with np.errstate(divide="ignore", invalid="ignore"):
        ta, tb = lo / d, hi / d
    inside = (lo <= 0.0) & (hi >= 0.0)
    zero = d == 0
    t0 = np.where(zero, -np.inf if inside else np.inf, np.minimum(ta, tb))
    t1 = np.where(zero, np.inf if inside else -np.inf, np.maximum(ta, tb))
    return t0, t1


def _sampling(
    cals: Sequence[Calibration],
    plan: SurfacePlan,
    x0: float,
    y1: float,
    px_per_m: float,
    size: tuple[int, int],
) -> _Sampling:
    """The mosaic layout for these cameras and floor plan (cached: it depends on nothing that changes per frame)."""
    key = (tuple(_cal_key(c) for c in cals), plan, x0, y1, px_per_m, size)
    with _SAMPLINGS_LOCK:
        hit = _SAMPLINGS.get(key)
        if hit is not None:
            _SAMPLINGS.move_to_end(key)
            return hit
    out = _build_sampling(cals, plan, x0, y1, px_per_m, size)
    with _SAMPLINGS_LOCK:
        _SAMPLINGS[key] = out
        while len(_SAMPLINGS) > _SAMPLINGS_MAX:
            _SAMPLINGS.popitem(last=False)
    return out


def _build_sampling(
    cals: Sequence[Calibration],
    plan: SurfacePlan,
    x0: float,
    y1: float,
    px_per_m: float,
    size: tuple[int, int],
) -> _Sampling:
    wm, hm = size
    xs = x0 + (np.arange(wm) + 0.5) / px_per_m
    ys = y1 - (np.arange(hm) + 0.5) / px_per_m
    heights = plan.heights(xs, ys)
    # where no camera has the surface point in its field of view (the top corners of a 1.8 m shelf by a wall) show
    # the floor point (x, y, 0) below it instead, as a floor-plane mosaic would; heights_m says 0 there
    unseen = np.ones(heights.shape, bool)
    for cal in cals:
        u, v, front = _project_grid(cal, xs, ys, heights)
        w, h = cal.size
        unseen &= ~(front & (u >= 0) & (u <= w - 1) & (v >= 0) & (v <= h - 1))
    heights[unseen & (heights > 0)] = 0.0
    heights.setflags(write=False)
    rooms = plan.room_index(xs, ys) if plan.rooms else None
    n = len(cals)
    maps = np.zeros((n, hm, wm, 2), np.float32)
    in_view = np.zeros((n, hm, wm), bool)
    clear = np.zeros((n, hm, wm), bool)
    cosine = np.zeros((n, hm, wm), np.float32)
    miss = np.zeros((n, hm, wm), np.float32)  # floor distance (m) from the point to where the ray is stopped
    for i, cal in enumerate(cals):
        u, v, front = _project_grid(cal, xs, ys, heights)
        w, h = cal.size
        in_view[i] = front & (u >= 0) & (u <= w - 1) & (v >= 0) & (v <= h - 1)
        maps[i, ..., 0], maps[i, ..., 1] = u, v
        dx = (cal.t[0] - xs).astype(np.float32)[None, :]
        dy = (cal.t[1] - ys).astype(np.float32)[:, None]
        dz = np.float32(cal.t[2]) - heights
        run = np.sqrt(dx * dx + dy * dy)
        cosine[i] = dz / np.sqrt(run * run + dz * dz)
        t_hit = _first_hit(cal.t, plan, xs, ys, heights)
        steep = run <= MAX_LEAN * dz
        vis = in_view[i] & (t_hit >= 1.0) & steep
        miss[i] = np.where(steep, (1.0 - t_hit) * run, run)  # too oblique: as bad as stopped at the camera
        if rooms is not None:
            room = plan.room_of(float(cal.t[0]), float(cal.t[1]))
            if room >= 0:  # walls to the ceiling: a camera in a room sees only that room
                vis &= rooms == room
                miss[i] = np.where(rooms == room, miss[i], run)  # a wall stops it: count the whole way
        clear[i] = vis
    # the best camera: nearest to straight down among those that see the point (unoccluded, within MAX_LEAN); where
    # none does (a gap between a chair and a desk), the one whose view is the nearest miss, the least floor distance
    # from the point to where its ray meets an occluder, so the pixel shows the occluder's edge beside it and not a
    # desk top (and what is on it) from far away
    score = np.where(in_view, np.where(clear, 2.0 + cosine, -miss), -np.inf)
    best = np.argmax(score, axis=0).astype(np.int16)
    seen = in_view.any(axis=0)
    best[~seen] = -1
    best.setflags(write=False)
    any_clear = clear.any(axis=0)
    k = SEAM_FEATHER_PX
    weights = np.zeros((n, hm, wm), np.float32)
    for i in range(n):
        allowed = in_view[i] & (clear[i] | ~any_clear)
        onehot = (best == i).astype(np.float32)
        soft = cv2.blur(onehot, (k, k), borderType=cv2.BORDER_REPLICATE) if k > 1 else onehot
        weights[i] = np.where(allowed, soft, 0.0)
    total = weights.sum(axis=0)
    weights = np.where(total > 0, weights / np.maximum(total, 1e-9), 0.0).astype(np.float32)
    cams: list[_CameraSampling] = []
    for i, cal in enumerate(cals):
        rows, cols = np.flatnonzero(weights[i].any(axis=1)), np.flatnonzero(weights[i].any(axis=0))
        if not len(rows):
            box = (slice(0, 0), slice(0, 0))
        else:
            box = (slice(int(rows[0]), int(rows[-1]) + 1), slice(int(cols[0]), int(cols[-1]) + 1))
        sub = maps[i][box]
        m1, m2 = cv2.convertMaps(
            np.ascontiguousarray(sub[..., 0]), np.ascontiguousarray(sub[..., 1]), cv2.CV_16SC2
        )
        mask = best[box] == i
        w, h = cal.size
        iu = np.clip(np.rint(sub[..., 0][mask]), 0, w - 1).astype(np.intp)
        iv = np.clip(np.rint(sub[..., 1][mask]), 0, h - 1).astype(np.intp)
        for a in (m1, m2, mask, iu):
            a.setflags(write=False)
        wt = np.ascontiguousarray(np.repeat(weights[i][box][..., None], 3, axis=2))
        wt.setflags(write=False)
        cams.append(_CameraSampling(box, m1, m2, wt, mask, iv * w + iu))
    return _Sampling(tuple(cams), best, heights)


def stitch(
    frames: Sequence[Frame],
    bounds_m: tuple[float, float, float, float],
    px_per_m: float = DEFAULT_PX_PER_M,
    plan: SurfacePlan | None = None,
) -> FloorMap:
    """Stitch full frames into a height-correct floor map over ``bounds_m`` (x0, y0, x1, y1 m, e.g. the scenario's
    bounds) on the surfaces of ``plan`` (``SurfacePlan.from_scenario``; None: the bare floor, z = 0)."""
    if not frames:
        raise ConfigError("stitching needs at least one frame")
    x0, y0, x1, y1 = bounds_m
    if x1 <= x0 or y1 <= y0 or px_per_m <= 0:
        raise ConfigError(
            f"mosaic bounds must be x0 < x1, y0 < y1 and px_per_m > 0; got {bounds_m}, {px_per_m}"
        )
    for fr in frames:
        if fr.origin_px != (0, 0) or (fr.image.shape[1], fr.image.shape[0]) != fr.calibration.size:
            raise ConfigError(f"stitching needs whole frames; camera {fr.camera_id} gave a crop {fr.box_px}")
    wm, hm = round((x1 - x0) * px_per_m), round((y1 - y0) * px_per_m)
    layout = _sampling([f.calibration for f in frames], plan or SurfacePlan(), x0, y1, px_per_m, (wm, hm))
    acc = np.zeros((hm, wm, 3), np.float32)
    labels = np.zeros((hm, wm), np.int32) if all(f.labels is not None for f in frames) else None
    info: dict[int, LabelInfo] = {}
    for fr, cs in zip(frames, layout.cameras, strict=True):
        if cs.weight.size == 0:
            continue
        img = cv2.remap(fr.image, cs.map1, cs.map2, cv2.INTER_LINEAR, borderMode=cv2.BORDER_REPLICATE)
        # the same float32 products as img.astype(np.float32) * weight[..., None], without the slow broadcast
        acc[cs.box] += np.multiply(img, cs.weight, dtype=np.float32)
        if labels is not None and fr.labels is not None:
            sub = labels[cs.box]
            sub[cs.mask] = fr.labels.labels.reshape(-1)[cs.src_idx]
            info.update(fr.labels.info)
    acc += 0.5
    image = np.clip(acc, 0, 255, out=acc).astype(np.uint8)
    return FloorMap(
        image=image,
        provenance=layout.provenance,
        camera_ids=tuple(f.camera_id for f in frames),
        calibrations=tuple(f.calibration for f in frames),
        x0_m=x0,
        y1_m=y1,
        px_per_m=px_per_m,
        labels=labels,
        label_info=info,
        heights_m=layout.heights,
    )
