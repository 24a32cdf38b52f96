"""Pinhole rendering of the world from a ceiling camera: z-buffered faces, textures, light field, drone, noise, blur.

Pixel convention: OpenCV's (pixel (i, j) is centred at integer coordinates), so the camera's K maps world points to
exactly the coordinates ArUco and ``solvePnP`` use. The static scene (floor, walls, furniture, objects, people,
station) is rendered once per lighting interval into a lit colour image, an inverse-depth buffer and a label layer;
each frame then composites the drone (supersampled, motion-blurred, depth-tested) into the window asked for and adds
sensor noise there. Brightness follows the scenario's light field: pixel = albedo x tone(lux / exposure_lux).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Protocol

import cv2
import numpy as np
from numpy.typing import NDArray

from flexifly.cameras.base import BoxPx, Calibration, LabelInfo, clip_box
from flexifly.cameras.params import DEFAULT_SIM, CameraSimParams, DroneLook, SensorParams
from flexifly.cameras.scene import AXIS_TOP, AXIS_X, Face, scene_faces, static_key
from flexifly.errors import ConfigError
from flexifly.world.quantities import Quantity
from flexifly.world.world import World

DRONE_LABEL_KIND = "drone"
_NEAR_M = 0.01
_TEX = 512
#: standard normal draws shared by every frame's sensor noise: each frame reads a window at a random offset with a
#: random sign (drawing 2.8 M fresh normals per 1280x720 frame cost 28 ms, most of a frame's time); per pixel the
#: noise is still N(0, 1) and independent of its neighbours, only frames far apart in the bank are independent of
#: each other, which nothing downstream averages over
_NOISE_BANK_SIZE = 1 << 23
_noise_bank: NDArray[np.float32] | None = None


def _noise_draws(rng: np.random.Generator, shape: tuple[int, ...]) -> NDArray[np.float32]:
    """``shape`` standard normal values for one frame, from the shared bank (fresh draws when larger than it)."""
    global _noise_bank
    n = int(np.prod(shape))
    if n > _NOISE_BANK_SIZE // 2:
        return rng.standard_normal(shape, dtype=np.float32)
    if _noise_bank is None:
        _noise_bank = np.random.default_rng(20261212).standard_normal(_NOISE_BANK_SIZE, dtype=np.float32)
    off = int(rng.integers(0, _NOISE_BANK_SIZE - n + 1))
    out = _noise_bank[off : off + n].reshape(shape)
    return -out if rng.random() < 0.5 else out.copy()


class FloorMarkerLike(Protocol):
    """An ArUco marker (DICT_4X4_50) printed on paper and laid on the floor: centre (m), side (m), yaw (deg)."""

    id: int
    x_m: float
    y_m: float
    size_m: float
    yaw_deg: float


@dataclass(frozen=True)
class DronePose:
    """The simulated drone's true state: position (m, world frame; z of the body centre), yaw (deg, counter-clockwise
    from +x) and velocity (m/s), from which motion blur follows."""

    x_m: float
    y_m: float
    z_m: float
    yaw_deg: float = 0.0
    vx_mps: float = 0.0
    vy_mps: float = 0.0
    vz_mps: float = 0.0

    @classmethod
    def of(cls, pose: object) -> DronePose:
        """From any pose-like object with ``x_m``, ``y_m``, ``z_m`` (and optionally ``yaw_deg``, velocities)."""
        if isinstance(pose, DronePose):
            return pose
        try:
            return cls(
                float(pose.x_m),
                float(pose.y_m),
                float(pose.z_m),
                float(getattr(pose, "yaw_deg", 0.0)),
                float(getattr(pose, "vx_mps", 0.0)),
                float(getattr(pose, "vy_mps", 0.0)),
                float(getattr(pose, "vz_mps", 0.0)),
            )
        except AttributeError:
            raise ConfigError(f"a drone pose needs x_m, y_m, z_m; got {type(pose).__name__}") from None


def tone(e: NDArray[np.float32], knee: float) -> NDArray[np.float32]:
    """Sensor response to relative exposure ``e`` = lux / exposure_lux: linear up to 1, then compressed towards
    ``knee`` (an exponential shoulder), so bright sun patches saturate smoothly."""
    e = np.asarray(e, dtype=np.float32)
    k = knee - 1.0
    return np.where(e <= 1.0, e, 1.0 + k * (1.0 - np.exp(-(e - 1.0) / k))).astype(np.float32)


def _value_noise(seed: int) -> NDArray[np.float32]:
    """A tileable 512 x 512 texture in about [-1, 1]: value noise at two scales (2 cm and 8 cm at 100 px/m)."""
    rng = np.random.default_rng(seed)
    out = np.zeros((_TEX, _TEX), np.float32)
    for cells, weight in ((64, 0.4), (256, 0.6)):
        g = rng.uniform(-1, 1, (cells, cells)).astype(np.float32)
        g = np.tile(g, (3, 3))
        big = cv2.resize(g, (3 * _TEX, 3 * _TEX), interpolation=cv2.INTER_CUBIC)
        out += weight * big[_TEX : 2 * _TEX, _TEX : 2 * _TEX]
    return np.clip(out, -1.0, 1.0)


def marker_plate(look: DroneLook, px_per_m: float = 1920.0) -> tuple[NDArray[np.uint8], float]:
    """The drone's top plate as a grey image (white with the 2 x 2 ArUco markers) and its side in metres.

    Texture (u right, v down) is the plate seen from above with the drone's +x to the right and +y up.
    """
    d = cv2.aruco.getPredefinedDictionary(cv2.aruco.DICT_4X4_50)
    side = round(look.plate_m * px_per_m)
    tex = np.full((side, side), 255, np.uint8)
    m = round(look.marker_m * px_per_m)
    for mid, (cx, cy) in zip(look.marker_ids, look.marker_centers_m(), strict=True):
        img = cv2.aruco.generateImageMarker(d, mid, m)
        u0 = round(side / 2 + cx * px_per_m - m / 2)
        v0 = round(side / 2 - cy * px_per_m - m / 2)
        tex[v0 : v0 + m, u0 : u0 + m] = img
    return tex, side / px_per_m


def _clip_near(pc: NDArray[np.float64]) -> NDArray[np.float64]:
    """Clip a camera-frame polygon to z >= near (Sutherland-Hodgman against one plane)."""
    inside = pc[:, 2] >= _NEAR_M
    if inside.all():
        return pc
    out: list[NDArray[np.float64]] = []
    n = len(pc)
    for i in range(n):
        a, b = pc[i], pc[(i + 1) % n]
        ia, ib = a[2] >= _NEAR_M, b[2] >= _NEAR_M
        if ia:
            out.append(a)
        if ia != ib:
            s = (_NEAR_M - a[2]) / (b[2] - a[2])
            out.append(a + s * (b - a))
    return np.array(out) if len(out) >= 3 else np.zeros((0, 3))


@dataclass
class StaticLayer:
    """The lit static scene of one camera: colour (H, W, 3) float32, inverse depth (H, W) 1/m, labels, label table."""

    color: NDArray[np.float32]
    inv_depth: NDArray[np.float32]
    labels: NDArray[np.int32]
    info: dict[int, LabelInfo]


@dataclass
class _Surfaces:
    """The light-independent part of a static layer (which face each pixel sees, its albedo, texture gain, labels)
    for one set of existing objects; relit when only the lighting interval changes."""

    objects: tuple[str, ...]
    inv_depth: NDArray[np.float32]
    on_floor: NDArray[np.bool_]
    albedo: NDArray[np.float32]  # (H, W, 3) albedo of the face seen at each pixel
    gain: NDArray[np.float32]  # (H, W) shading x texture (x floor tiles)
    emissive: NDArray[np.bool_]
    labels: NDArray[np.int32]
    coarse_pts: NDArray[np.float32]  # visible surface points on the light-sampling grid
    info: dict[int, LabelInfo]


class CameraRenderer:
    """Renders what one calibrated camera sees of ``world``; deterministic for a given ``seed`` and frame index."""

    def __init__(
        self,
        world: World,
        calibration: Calibration,
        params: CameraSimParams = DEFAULT_SIM,
        seed: int = 0,
        floor_markers: Sequence[FloorMarkerLike] = (),
    ) -> None:
        self.world = world
        self.floor_markers = list(floor_markers)
        self.cal = calibration
        self.params = params
        self.seed = seed
        w, h = calibration.size
        k = calibration.K
        u, v = np.meshgrid(np.arange(w, dtype=np.float32), np.arange(h, dtype=np.float32))
        rays = np.stack([(u - k[0, 2]) / k[0, 0], (v - k[1, 2]) / k[1, 1], np.ones_like(u)], axis=-1)
        #: per-pixel world direction scaled so that its camera-frame z is 1 (world point = t + D * depth)
        self.D = (rays @ calibration.R.T.astype(np.float32)).astype(np.float32)
        self._tex = _value_noise(seed + 7)
        plate, self.plate_side_m = marker_plate(params.drone)
        self._plate_levels = [plate]
        while self._plate_levels[-1].shape[0] > 64:
            self._plate_levels.append(cv2.pyrDown(self._plate_levels[-1]))
        self._static: StaticLayer | None = None
        self._static_key: tuple[tuple[str, ...], int] | None = None
        self._surfaces: _Surfaces | None = None

    # --- static scene -------------------------------------------------------------------------------------------
    def static(self, t_s: float) -> StaticLayer:
        """The static layer valid at ``t_s`` (re-rendered when objects appear/vanish or the lighting interval ends)."""
        key = static_key(self.world, t_s, self.params.lighting_refresh_s)
        if self._static is None or key != self._static_key:
            light_t_s = key[1] * self.params.lighting_refresh_s
            if self._surfaces is not None and self._surfaces.objects == key[0]:
                self._static = self._light(self._surfaces, light_t_s)  # same geometry: relight only
            else:
                self._static = self._render_static(light_t_s, t_s)
            self._static_key = key
        return self._static

    def _render_static(self, light_t_s: float, t_s: float) -> StaticLayer:
        """The static layer from scratch: rasterise the faces, shade them, light them."""
        look = self.params.look
        objects = tuple(o.id for o in self.world.objects_at(t_s))
        faces, info = scene_faces(self.world, t_s, look)
        w, h = self.cal.size
        cam = self.cal.t.astype(np.float64)
        ceiling = self.world.scenario.ceiling_m
        dz = self.D[..., 2]
        with np.errstate(divide="ignore", invalid="ignore"):
            floor_inv = np.where(dz < 0, -dz / cam[2], 0.0)
            ceil_inv = np.where(dz > 0, dz / max(ceiling - cam[2], 1e-3), 0.0)
        inv = np.maximum(floor_inv, ceil_inv).astype(np.float32)
        fid = np.where(floor_inv >= ceil_inv, 0, 1).astype(np.int32)
        drawn: list[Face] = []
        r = self.cal.R
        for face in faces:
            if float(face.normal @ (cam - face.poly[0])) <= 1e-9:
                continue  # back face
            pc = _clip_near((face.poly - cam) @ r)
            if len(pc) < 3:
                continue
            uv = np.column_stack(
                [
                    self.cal.K[0, 0] * pc[:, 0] / pc[:, 2] + self.cal.K[0, 2],
                    self.cal.K[1, 1] * pc[:, 1] / pc[:, 2] + self.cal.K[1, 2],
                ]
            )
            x0, y0 = max(int(np.floor(uv[:, 0].min())), 0), max(int(np.floor(uv[:, 1].min())), 0)
            x1, y1 = min(int(np.ceil(uv[:, 0].max())) + 1, w), min(int(np.ceil(uv[:, 1].max())) + 1, h)
            if x1 <= x0 or y1 <= y0:
                continue
            mask = np.zeros((y1 - y0, x1 - x0), np.uint8)
            pts = np.round((uv - [x0, y0]) * 16).astype(np.int32)
            cv2.fillConvexPoly(mask, pts, 1, cv2.LINE_8, 4)
            n = face.normal.astype(np.float32)
            denom = float(face.normal @ face.poly[0] - face.normal @ cam)
            if abs(denom) < 1e-9:
                continue
            finv = (self.D[y0:y1, x0:x1] @ n) / denom
            sub = inv[y0:y1, x0:x1]
            sel = (mask > 0) & (finv > sub)
            if not sel.any():
                continue
            sub[sel] = finv[sel]
            fid[y0:y1, x0:x1][sel] = len(drawn) + 2
            drawn.append(face)
        self._surfaces = self._shade(fid, inv, drawn, info, objects)
        return self._light(self._surfaces, light_t_s)

    def _shade(
        self,
        fid: NDArray[np.int32],
        inv: NDArray[np.float32],
        faces: list[Face],
        info: dict[int, LabelInfo],
        objects: tuple[str, ...],
    ) -> _Surfaces:
        """Per-pixel albedo, texture and tile gain, emissive flags and labels: everything but the light."""
        look = self.params.look
        nf = len(faces) + 2
        albedo = np.zeros((nf, 3), np.float32)
        shade = np.ones(nf, np.float32)
        axis = np.zeros(nf, np.int8)
        amp = np.zeros(nf, np.float32)
        label = np.zeros(nf, np.int32)
        emissive = np.zeros(nf, bool)
        albedo[0], amp[0] = look.floor_bgr, look.texture_amp
        albedo[1] = look.ceiling_bgr
        for i, f in enumerate(faces, start=2):
            albedo[i], shade[i], axis[i], amp[i], label[i], emissive[i] = (
                f.bgr,
                f.shade,
                f.axis,
                f.tex_amp,
                f.label,
                f.emissive,
            )
        depth = 1.0 / np.maximum(inv, 1e-6)
        pts = self.cal.t.astype(np.float32) + self.D * depth[..., None]
        ax = axis[fid]
        a = np.where(ax == AXIS_X, pts[..., 1], pts[..., 0])
        b = np.where(ax == AXIS_TOP, pts[..., 1], pts[..., 2])
        ppm = look.texture_px_per_m
        ia = np.floor(a * ppm).astype(np.int64) & (_TEX - 1)
        ib = np.floor(b * ppm).astype(np.int64) & (_TEX - 1)
        gain = shade[fid] * (1.0 + amp[fid] * self._tex[ib, ia])
        on_floor = fid == 0
        tx, ty = pts[..., 0] / look.tile_m, pts[..., 1] / look.tile_m
        ix, iy = np.floor(tx), np.floor(ty)
        tile_hash = np.sin(ix * 12.9898 + iy * 78.233) * 43758.5453
        tile_tone = 1.0 + look.tile_variation * (2.0 * (tile_hash - np.floor(tile_hash)) - 1.0)
        seam = look.seam_m / look.tile_m / 2
        fx, fy = tx - ix, ty - iy
        on_seam = (fx < seam) | (fx > 1 - seam) | (fy < seam) | (fy > 1 - seam)
        floor_gain = tile_tone * np.where(on_seam, look.seam_factor, 1.0)
        gain = np.where(on_floor, gain * floor_gain, gain).astype(np.float32)
        g = self.params.light_grid_px
        coarse = pts[g // 2 :: g, g // 2 :: g].copy()
        return _Surfaces(objects, inv, on_floor, albedo[fid], gain, emissive[fid], label[fid], coarse, info)

    def _light(self, s: _Surfaces, light_t_s: float) -> StaticLayer:
        """Light the surfaces: the light field sampled on a coarse grid at the visible surfaces, interpolated."""
        h, w = s.on_floor.shape
        coarse = s.coarse_pts
        lux = self.world.fields.sample(Quantity.LIGHT, coarse.reshape(-1, 3).astype(np.float64), light_t_s)
        lux_img = cv2.resize(
            lux.reshape(coarse.shape[:2]).astype(np.float32), (w, h), interpolation=cv2.INTER_LINEAR
        )
        sensor = self.params.sensor
        response = tone(lux_img / sensor.exposure_lux, sensor.highlight_knee)
        response = np.where(s.emissive, 1.0, response).astype(np.float32)
        color = s.albedo * (s.gain * response)[..., None]
        if self.floor_markers:
            self._paint_floor_markers(color, s.on_floor, response)
        return StaticLayer(
            color=color.astype(np.float32, copy=False), inv_depth=s.inv_depth, labels=s.labels, info=s.info
        )

    def _paint_floor_markers(
        self, color: NDArray[np.float32], on_floor: NDArray[np.bool_], response: NDArray[np.float32]
    ) -> None:
        """Paper markers on the floor (white paper with a one-cell margin), lit like the floor, hidden where occluded."""
        d = cv2.aruco.getPredefinedDictionary(cv2.aruco.DICT_4X4_50)
        r_cw = self.cal.R.T
        h_world = self.cal.K @ np.column_stack([r_cw[:, 0], r_cw[:, 1], -r_cw @ self.cal.t])
        w, h = self.cal.size
        paper = float(self.params.look.ceiling_bgr[0])
        for m in self.floor_markers:
            px = 8  # texture px per marker cell (about twice the on-image size: little aliasing)
            side = 6 * px
            tex = np.full((side + 2 * px, side + 2 * px), 255, np.uint8)
            tex[px : px + side, px : px + side] = cv2.aruco.generateImageMarker(d, int(m.id), side)
            n = tex.shape[0]
            scale = m.size_m / side
            c, s_ = math.cos(math.radians(m.yaw_deg)), math.sin(math.radians(m.yaw_deg))
            # texture px (u right, v down) -> world: centred, +u along the marker's x, +v along its -y
            t_w = np.array([[c * scale, s_ * scale, 0], [s_ * scale, -c * scale, 0], [0, 0, 1.0]])
            off = (n - 1) / 2
            t_w[:2, 2] = [m.x_m - (c * off + s_ * off) * scale, m.y_m - (s_ * off - c * off) * scale]
            hm = h_world @ t_w
            warped = cv2.warpPerspective(tex, hm, (w, h), flags=cv2.INTER_LINEAR, borderValue=0)
            mask = (
                cv2.warpPerspective(np.ones_like(tex), hm, (w, h), flags=cv2.INTER_NEAREST, borderValue=0) > 0
            )
            sel = mask & on_floor
            val = warped.astype(np.float32) / 255.0 * paper * response
            color[sel] = val[sel][:, None]

    # --- frames -------------------------------------------------------------------------------------------------
    def render(
        self,
        t_s: float,
        drone: DronePose | None,
        roi: BoxPx | None = None,
        frame_index: int = 0,
        with_labels: bool = True,
    ) -> tuple[NDArray[np.uint8], NDArray[np.int32] | None, dict[int, LabelInfo], BoxPx]:
        """The image (and labels) inside ``roi`` (whole image when None) at ``t_s`` with the drone at ``drone``."""
        st = self.static(t_s)
        box = clip_box(roi, self.cal.size) if roi is not None else (0, 0, *self.cal.size)
        x0, y0, x1, y1 = box
        color = st.color[y0:y1, x0:x1]
        if drone is not None:
            color = color.copy()  # the drone is composited into it; the noise step never writes to it
        labels = st.labels[y0:y1, x0:x1].copy() if with_labels else None
        info = dict(st.info)
        if drone is not None:
            drone_label = len(info) + 1
            info[drone_label] = LabelInfo(DRONE_LABEL_KIND, "drone", "drone")
            self._composite_drone(color, labels, st.inv_depth[y0:y1, x0:x1], box, drone, t_s, drone_label)
        rng = np.random.default_rng([self.seed, frame_index, x0, y0])
        image = self._noise(color, rng, self.params.sensor)
        return image, labels, info, box

    @staticmethod
    def _noise(color: NDArray[np.float32], rng: np.random.Generator, s: SensorParams) -> NDArray[np.uint8]:
        """Shot noise (Poisson, as Gaussian of variance gain x signal) plus read noise, then 8-bit quantisation."""
        sig = np.clip(color, 0.0, 255.0)
        sigma = sig * s.conversion_gain_dn_per_e  # in place from here: the same arithmetic, fewer temporaries
        sigma += s.read_noise_dn**2
        np.sqrt(sigma, out=sigma)
        noisy = _noise_draws(rng, sig.shape)
        noisy *= sigma
        noisy += sig
        noisy += 0.5
        np.clip(noisy, 0, 255, out=noisy)
        return noisy.astype(np.uint8)

    def _drone_points(self, p: DronePose) -> dict[str, NDArray[np.float64]]:
        look = self.params.drone
        c, s = math.cos(math.radians(p.yaw_deg)), math.sin(math.radians(p.yaw_deg))
        rot = np.array([[c, -s], [s, c]])
        centre = np.array([p.x_m, p.y_m])

        def lift(local_xy: NDArray[np.float64], z: float) -> NDArray[np.float64]:
            xy = local_xy @ rot.T + centre
            return np.column_stack([xy, np.full(len(xy), z)])

        half = self.plate_side_m / 2
        plate = lift(
            np.array([[-half, half], [half, half], [half, -half], [-half, -half]]),
            p.z_m + look.plate_above_center_m,
        )
        bw, bd, bh = look.body_m
        body = lift(
            np.array([[-bw / 2, -bd / 2], [bw / 2, -bd / 2], [bw / 2, bd / 2], [-bw / 2, bd / 2]]),
            p.z_m + bh / 2,
        )
        ang = np.linspace(0, 2 * math.pi, 16, endpoint=False)
        circle = np.column_stack([np.cos(ang), np.sin(ang)]) * look.prop_radius_m
        r = look.arm_reach_m / math.sqrt(2)
        props = [
            lift(circle + np.array([sx * r, sy * r]), p.z_m + 0.02)
            for sx, sy in ((1, 1), (-1, 1), (-1, -1), (1, -1))
        ]
        arms = [
            lift(np.array([[0.0, 0.0], [sx * r, sy * r]]), p.z_m)
            for sx, sy in ((1, 1), (-1, 1), (-1, -1), (1, -1))
        ]
        return {
            "plate": plate,
            "body": body,
            **{f"prop{i}": q for i, q in enumerate(props)},
            **{f"arm{i}": q for i, q in enumerate(arms)},
        }

    def _composite_drone(
        self,
        color: NDArray[np.float32],
        labels: NDArray[np.int32] | None,
        bg_inv: NDArray[np.float32],
        box: BoxPx,
        p: DronePose,
        t_s: float,
        label: int,
    ) -> None:
        look = self.params.drone
        sensor = self.params.sensor
        parts = self._drone_points(p)
        allpts = np.vstack(list(parts.values()))
        uv, front = self.cal.project(allpts)
        if not front.all():
            return
        half_t = sensor.exposure_s / 2
        vel = np.array([p.vx_mps, p.vy_mps, p.vz_mps])
        centre = np.array([p.x_m, p.y_m, p.z_m])
        ends, _ = self.cal.project(np.vstack([centre - vel * half_t, centre + vel * half_t]))
        blur = ends[1] - ends[0]
        pad = math.ceil(np.abs(blur).max()) + 3
        gx0 = int(np.floor(uv[:, 0].min())) - pad
        gy0 = int(np.floor(uv[:, 1].min())) - pad
        gx1 = int(np.ceil(uv[:, 0].max())) + pad + 1
        gy1 = int(np.ceil(uv[:, 1].max())) + pad + 1
        bx0, by0, bx1, by1 = box
        ix0, iy0, ix1, iy1 = max(gx0, bx0), max(gy0, by0), min(gx1, bx1), min(gy1, by1)
        if ix1 <= ix0 or iy1 <= iy0:
            return
        ss = look.supersample
        pw, ph = gx1 - gx0, gy1 - gy0

        def to_patch(q: NDArray[np.float64]) -> NDArray[np.float64]:
            return (q - [gx0, gy0] + 0.5) * ss - 0.5

        tint = np.zeros((ph * ss, pw * ss, 3), np.float32)
        alpha = np.zeros((ph * ss, pw * ss), np.float32)

        def fill(
            points_world: NDArray[np.float64],
            bgr: tuple[int, int, int],
            convex: bool = True,
            thickness: int = 0,
        ) -> None:
            q, _ = self.cal.project(points_world)
            pts = np.round(to_patch(q) * 16).astype(np.int32)
            if convex:
                cv2.fillConvexPoly(alpha, pts, 1.0, cv2.LINE_AA, 4)
                cv2.fillConvexPoly(tint, pts, tuple(float(c) for c in bgr), cv2.LINE_AA, 4)
            else:
                cv2.polylines(alpha, [pts], False, 1.0, thickness, cv2.LINE_AA, 4)
                cv2.polylines(tint, [pts], False, tuple(float(c) for c in bgr), thickness, cv2.LINE_AA, 4)

        depth_c = float(self.cal.to_camera(centre[None])[0, 2])
        arm_px = max(1, round(0.015 * self.cal.K[0, 0] / depth_c * ss))
        for i in range(4):
            fill(parts[f"arm{i}"], look.body_bgr, convex=False, thickness=arm_px)
        for i in range(4):
            fill(parts[f"prop{i}"], look.prop_bgr)
        fill(parts["body"], look.body_bgr)
        # marker plate: texture warped by the homography texture -> patch pixels, then over everything below it
        q, _ = self.cal.project(parts["plate"])
        dst = to_patch(q).astype(np.float32)
        plate_px = float(np.linalg.norm(dst[1] - dst[0]))
        level = self._plate_levels[0]
        for lv in self._plate_levels:
            if lv.shape[0] >= 1.5 * plate_px:
                level = lv
        n = level.shape[0]
        src = np.array([[-0.5, -0.5], [n - 0.5, -0.5], [n - 0.5, n - 0.5], [-0.5, n - 0.5]], np.float32)
        hmat = cv2.getPerspectiveTransform(src, dst)
        size = (pw * ss, ph * ss)
        tex = cv2.warpPerspective(
            level, hmat, size, flags=cv2.INTER_LINEAR, borderMode=cv2.BORDER_CONSTANT, borderValue=0
        )
        pm = np.zeros((ph * ss, pw * ss), np.float32)
        cv2.fillConvexPoly(pm, np.round(dst * 16).astype(np.int32), 1.0, cv2.LINE_AA, 4)
        plate_col = tex.astype(np.float32) / 255.0
        base = np.array(look.plate_bgr, np.float32)
        tint = tint * (1 - pm[..., None]) + (plate_col[..., None] * base) * pm[..., None]
        alpha = np.maximum(alpha, pm)
        # motion blur over the exposure: a line kernel along the image-space displacement
        length = float(np.hypot(*blur)) * ss
        if length > 1.0:
            klen = math.ceil(length) | 1
            kern = np.zeros((klen, klen), np.float32)
            c0 = klen // 2
            d = blur / max(np.hypot(*blur), 1e-9) * (length / 2)
            cv2.line(
                kern,
                (round(c0 - d[0]), round(c0 - d[1])),
                (round(c0 + d[0]), round(c0 + d[1])),
                1.0,
                1,
                cv2.LINE_AA,
            )
            kern /= max(float(kern.sum()), 1e-9)
            premul = tint * alpha[..., None]
            premul = cv2.filter2D(premul, -1, kern, borderType=cv2.BORDER_CONSTANT)
            alpha = cv2.filter2D(alpha, -1, kern, borderType=cv2.BORDER_CONSTANT)
        else:
            premul = tint * alpha[..., None]
        premul = cv2.resize(premul, (pw, ph), interpolation=cv2.INTER_AREA)
        alpha = cv2.resize(alpha, (pw, ph), interpolation=cv2.INTER_AREA)
        # lighting at the drone and occlusion by anything nearer the camera than the drone
        lux = float(self.world.fields.sample(Quantity.LIGHT, centre[None, :] + [0, 0, 0.05], t_s)[0])
        gain = float(tone(np.array([lux / sensor.exposure_lux]), sensor.highlight_knee)[0])
        sx0, sy0 = ix0 - gx0, iy0 - gy0
        sl = (slice(sy0, sy0 + iy1 - iy0), slice(sx0, sx0 + ix1 - ix0))
        a = alpha[sl]
        pre = premul[sl] * gain
        dst_sl = (slice(iy0 - by0, iy1 - by0), slice(ix0 - bx0, ix1 - bx0))
        occluded = bg_inv[dst_sl] > (1.0 / max(depth_c, 1e-3)) * 1.02
        a = np.where(occluded, 0.0, a)
        pre = np.where(occluded[..., None], 0.0, pre)
        region = color[dst_sl]
        color[dst_sl] = region * (1.0 - a[..., None]) + pre
        if labels is not None:
            lab = labels[dst_sl]
            lab[a > 0.5] = label
