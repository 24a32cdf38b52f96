"""Pinhole rendering of the world from a ceiling camera: z-buffered faces, textures, light field, drone, noise, blur.

Pixel convention: OpenCV's (pixel (i, j) is centred at integer coordinates), so the camera's K maps world points to
exactly the coordinates ArUco and ``solvePnP`` use. The static scene (floor, walls, furniture, objects, people,
station) is rendered once per lighting interval into a lit colour image, an inverse-depth buffer and a label layer;
each frame then composites the drone (supersampled, motion-blurred, depth-tested) into the window asked for and adds
sensor noise there. Brightness follows the scenario's light field: pixel = albedo x tone(lux / exposure_lux).

Speed without changing a pixel: the room (floor, ceiling, walls, furniture), identical in every trial on a floor
plan, is rasterised and shaded once per camera calibration in a process and each trial draws only what it stages
on top; ray grids, the marker-plate pyramid and each static layer's noise sigma are computed once too.
"""

from __future__ import annotations

import dataclasses
import functools
import math
import threading
from collections import OrderedDict
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Generic, Protocol, TypeVar, cast

import cv2
import numpy as np
from numpy.typing import NDArray

from flexifly import diskcache
from flexifly.accel import HAVE_NUMBA, njit
from flexifly.cameras.base import Calibration, LabelInfo, PoseLike, clip_box
from flexifly.cameras.params import DEFAULT_SIM, CameraSimParams, DroneLook, SceneLook, SensorParams
from flexifly.cameras.scene import (
    AXIS_TOP,
    AXIS_X,
    Face,
    room_faces,
    room_key,
    scene_faces,
    staged_faces,
    static_key,
)
from flexifly.errors import ConfigError
from flexifly.pixels import BoxPx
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
#: values per band in the banded full-frame passes (float32: 512 KB; a few such bands stay in a 2 MB L2 cache)
_BAND_VALUES = 1 << 17
_K = TypeVar("_K")
_V = TypeVar("_V")


def _noise_window(rng: np.random.Generator, shape: tuple[int, ...]) -> tuple[NDArray[np.float32], bool]:
    """``shape`` standard normal values for one frame as a read-only window of the shared bank and whether to negate
    them (fresh draws, not negated, when larger than half the bank): the frame's noise without copying the bank."""
    global _noise_bank
    n = int(np.prod(shape))
    if n > _NOISE_BANK_SIZE // 2:
        return rng.standard_normal(shape, dtype=np.float32), False
    if _noise_bank is None:
        _noise_bank = _load_noise_bank()
    off = int(rng.integers(0, _NOISE_BANK_SIZE - n + 1))
    return _noise_bank[off : off + n].reshape(shape), bool(rng.random() < 0.5)


_NOISE_BANK_SEED = 20261212


def _load_noise_bank() -> NDArray[np.float32]:
    """The shared bank of standard normal draws (read-only): from the disk cache where it is (32 MB read in about
    0.02 s; drawing it takes 0.1 s, paid by every process that renders), else drawn and stored there. Keyed by
    numpy's version, whose generator draws it."""
    store = diskcache.store("noise")
    key = diskcache.key_of("noise-bank 1", np.__version__, str(_NOISE_BANK_SIZE), str(_NOISE_BANK_SEED))
    got = store.get(key) if store is not None else None
    bank = got[0].get("bank") if got is not None else None
    if bank is not None and bank.dtype == np.float32 and bank.shape == (_NOISE_BANK_SIZE,):
        return cast(NDArray[np.float32], bank)
    bank = np.random.default_rng(_NOISE_BANK_SEED).standard_normal(_NOISE_BANK_SIZE, dtype=np.float32)
    bank.setflags(write=False)
    if store is not None:
        store.put(key, {"bank": bank}, compress=False)
    return bank


def _noise_sigma(
    sig: NDArray[np.float32], s: SensorParams, out: NDArray[np.float32] | None = None
) -> NDArray[np.float32]:
    """Noise standard deviation (DN) at signal ``sig`` (DN): shot noise (Poisson, as a Gaussian of variance
    gain x signal) and read noise; written into ``out`` when given."""
    sigma = np.multiply(sig, s.conversion_gain_dn_per_e, out=out)
    sigma += s.read_noise_dn**2
    np.sqrt(sigma, out=sigma)
    return sigma


def _add_noise(
    sig: NDArray[np.float32],
    sigma: NDArray[np.float32],
    draws: NDArray[np.float32],
    negate: bool,
    out: NDArray[np.uint8],
) -> None:
    """``out`` = 8-bit quantisation of ``sig`` + ``sigma`` x (+-)``draws`` (H, W, 3): in one compiled pass where
    numba is installed (:func:`_noise_kernel`; contiguous float32 inputs: whole frames), else in numpy, in bands of
    rows that stay in the CPU cache (the same arithmetic per pixel as on the whole frame at once, at a fraction of
    the memory traffic); the same numbers either way."""
    flat = _flat(sig, sigma, draws, out) if HAVE_NUMBA else None
    if flat is not None and sig.dtype == sigma.dtype == draws.dtype == np.float32:
        _noise_kernel(flat[0], flat[1], flat[2], negate, flat[3])
        return
    per_row = max(1, int(np.prod(sig.shape[1:])))
    rows = max(1, _BAND_VALUES // per_row)
    buf = np.empty((min(rows, sig.shape[0]), *sig.shape[1:]), np.float32)
    for r0 in range(0, sig.shape[0], rows):
        r1 = min(r0 + rows, sig.shape[0])
        noisy = buf[: r1 - r0]
        np.multiply(sigma[r0:r1], draws[r0:r1], out=noisy)
        if negate:
            np.negative(noisy, out=noisy)  # -(z x sigma) == (-z) x sigma exactly
        noisy += sig[r0:r1]
        noisy += 0.5
        np.clip(noisy, 0, 255, out=noisy)
        out[r0:r1] = noisy  # truncation, as astype(uint8)


@njit
def _noise_kernel(
    sig: NDArray[np.float32],
    sigma: NDArray[np.float32],
    draws: NDArray[np.float32],
    negate: bool,
    out: NDArray[np.uint8],
) -> None:  # pragma: no cover - compiled
    """:func:`_add_noise`'s numpy float32 operations in their order, per value of flat contiguous arrays (a flat
    loop is what the compiler vectorises)."""
    half, lo, hi = np.float32(0.5), np.float32(0.0), np.float32(255.0)
    for i in range(sig.shape[0]):
        v = sigma[i] * draws[i]
        if negate:
            v = -v
        v = v + sig[i]
        v = v + half
        out[i] = np.uint8(min(max(v, lo), hi))


@njit
def _light_kernel(
    e: NDArray[np.float32],
    emissive: NDArray[np.bool_],
    gain: NDArray[np.float32],
    albedo: NDArray[np.float32],
    conversion_gain: np.float32,
    read_var: np.float32,
    color: NDArray[np.float32],
    sig: NDArray[np.float32],
    sigma: NDArray[np.float32],
) -> None:  # pragma: no cover - compiled
    """The per-pixel part of a relight in one pass over flat contiguous arrays (:meth:`CameraRenderer._light_bands`'
    float32 operations in their order): colour = albedo x gain x exposure (1 where emissive), the colour clipped
    to 0..255 DN (the noise's signal) and its noise sigma."""
    one, lo, hi = np.float32(1.0), np.float32(0.0), np.float32(255.0)
    for i in range(e.shape[0]):
        ei = e[i]
        if emissive[i]:
            ei = one
        g = gain[i] * ei
        for c in range(3):
            v = albedo[3 * i + c] * g
            color[3 * i + c] = v
            s = min(max(v, lo), hi)
            sig[3 * i + c] = s
            sigma[3 * i + c] = np.sqrt(s * conversion_gain + read_var)


@njit
def _room_surfaces_kernel(
    fid: NDArray[np.int32],
    tex_idx: NDArray[np.int32],
    floor_gain: NDArray[np.float64],
    t_albedo: NDArray[np.float32],
    t_shade: NDArray[np.float32],
    t_amp: NDArray[np.float32],
    t_label: NDArray[np.int32],
    t_emissive: NDArray[np.bool_],
    tex: NDArray[np.float32],
    albedo: NDArray[np.float32],
    gain: NDArray[np.float32],
    on_floor: NDArray[np.bool_],
    emissive: NDArray[np.bool_],
    labels: NDArray[np.int32],
) -> None:  # pragma: no cover - compiled
    """A room layer's per-pixel surfaces in one pass (flat arrays; ``albedo`` n x 3): the face table looked up at
    each pixel's face id (:attr:`_RoomLayer.shading`) and the gain of :func:`_gain`, its float32 operations in
    their order and the tile gain's product in float64 rounded to float32, as numpy's same_kind multiply does."""
    one = np.float32(1.0)
    for i in range(fid.shape[0]):
        f = fid[i]
        for c in range(3):
            albedo[i, c] = t_albedo[f, c]
        on_floor[i] = f == 0
        emissive[i] = t_emissive[f]
        labels[i] = t_label[f]
        g = tex[tex_idx[i]] * t_amp[f]
        g = g + one
        g = g * t_shade[f]
        gain[i] = np.float32(np.float64(g) * floor_gain[i])


def warm() -> None:
    """Compile (or load from numba's cache) the per-pixel kernels now, before worker processes fork (nothing
    without numba)."""
    if HAVE_NUMBA:
        one = np.ones(3, np.float32)
        bank = one.copy()
        bank.setflags(write=False)  # frames read their draws from the read-only noise bank
        _noise_kernel(one, one, bank, False, np.zeros(3, np.uint8))
        _light_kernel(one[:1], np.zeros(1, bool), one[:1], one, np.float32(1), np.float32(1), one, one, one)
        fixed: list[NDArray[np.generic]] = [
            np.zeros(1, np.int32),
            np.zeros(1, np.int32),
            np.ones(1),
            np.ones(1, np.float32),
        ]
        for a in fixed:
            a.setflags(write=False)  # the room layer's arrays and the texture are read-only
        fid, tex_idx, floor_gain, tex = fixed
        _room_surfaces_kernel(
            fid, tex_idx, floor_gain, np.ones((1, 3), np.float32), one[:1], one[:1], np.zeros(1, np.int32),
            np.zeros(1, bool), tex, np.empty((1, 3), np.float32), np.empty(1, np.float32), np.empty(1, bool),
            np.empty(1, bool), np.empty(1, np.int32),
        )  # fmt: skip


def _flat(*arrays: NDArray[np.generic]) -> list[NDArray[np.generic]] | None:
    """Flat views of C-contiguous ``arrays`` (no copy), or None when one is not contiguous."""
    if not all(a.flags.c_contiguous for a in arrays):
        return None
    return [a.reshape(-1) for a in arrays]


class FloorMarkerLike(Protocol):
    """An ArUco marker (DICT_4X4_50) printed on paper and laid on the floor: centre (m), side (m), yaw (deg).
    Read-only members, so that frozen dataclasses match."""

    @property
    def id(self) -> int: ...
    @property
    def x_m(self) -> float: ...
    @property
    def y_m(self) -> float: ...
    @property
    def size_m(self) -> float: ...
    @property
    def yaw_deg(self) -> float: ...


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
    def of(cls, pose: PoseLike) -> DronePose:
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
    return _tone_in_place(np.array(e, dtype=np.float32), knee)


def _tone_in_place(e: NDArray[np.float32], knee: float) -> NDArray[np.float32]:
    """:func:`tone` overwriting ``e``; the shoulder is computed only where it applies (most of a room is below the
    exposure point)."""
    over = e > 1.0
    if over.any():
        k = knee - 1.0
        x = e[over]
        e[over] = 1.0 + k * (1.0 - np.exp(-(x - 1.0) / k))
    return e


@functools.lru_cache(maxsize=16)
def _value_noise(seed: int) -> NDArray[np.float32]:
    """A tileable 512 x 512 texture in about [-1, 1]: value noise at two scales (2 cm and 8 cm at 100 px/m).

    Each random grid is wrapped by a margin of 4 cells (bicubic reads 2) and upsampled by an integer factor, which
    gives the same pixels as upsampling a 3 x 3 tiling of it, at a ninth of the work. Kept per seed (read-only):
    every system run on a trial builds the same cameras.
    """
    rng = np.random.default_rng(seed)
    out = np.zeros((_TEX, _TEX), np.float32)
    pad = 4
    for cells, weight in ((64, 0.4), (256, 0.6)):
        g = rng.uniform(-1, 1, (cells, cells)).astype(np.float32)
        f = _TEX // cells
        big = cv2.resize(
            np.pad(g, pad, mode="wrap"), ((cells + 2 * pad) * f,) * 2, interpolation=cv2.INTER_CUBIC
        )
        out += weight * big[pad * f : pad * f + _TEX, pad * f : pad * f + _TEX]
    np.clip(out, -1.0, 1.0, out=out)
    out.setflags(write=False)
    return out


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


class _Lru(Generic[_K, _V]):
    """A small thread-safe LRU cache that admits a key on its second request, so that one-off views (the drone
    camera's close-ups, each from a new pose) never evict the ceiling cameras that every trial renders again."""

    def __init__(self, size: int) -> None:
        self.size = size
        self._items: OrderedDict[_K, _V] = OrderedDict()
        self._seen: OrderedDict[_K, None] = OrderedDict()
        self._lock = threading.Lock()

    def get(self, key: _K) -> _V | None:
        with self._lock:
            value = self._items.get(key)
            if value is not None:
                self._items.move_to_end(key)
            return value

    def admit(self, key: _K) -> bool:
        """Record a miss for ``key``; True when it missed before (then worth keeping: call :meth:`put`)."""
        with self._lock:
            if key in self._seen:
                return True
            self._seen[key] = None
            while len(self._seen) > 8 * self.size:
                self._seen.popitem(last=False)
            return False

    def put(self, key: _K, value: _V) -> None:
        with self._lock:
            self._items[key] = value
            self._items.move_to_end(key)
            while len(self._items) > self.size:
                self._items.popitem(last=False)

    def clear(self) -> None:
        with self._lock:
            self._items.clear()
            self._seen.clear()


#: per-pixel ray directions per calibration (11 MB each at 1280 x 720) and the shaded room as each camera sees it
#: (about 40 MB each); 12 entries hold two scenarios' six ceiling cameras
_RAYS: _Lru[tuple, NDArray[np.float32]] = _Lru(12)
#: room layers per process: every camera of the three built-in spaces (6 + 9 + 6), as a benchmark run's trials
#: alternate between the spaces (~18 MB each at 1280x720)
_ROOMS: _Lru[tuple, _RoomLayer] = _Lru(24)


def clear_caches() -> None:
    """Forget every cached ray grid and room layer (benchmarks use it to time renders from scratch)."""
    _RAYS.clear()
    _ROOMS.clear()


def _calibration_key(cal: Calibration) -> tuple:
    return (cal.K.tobytes(), cal.R.tobytes(), cal.t.tobytes(), tuple(cal.size))


#: the face-table columns of a stored room layer, in :class:`_FaceTable` order
_TABLE_FIELDS = ("albedo", "shade", "axis", "amp", "label", "emissive")


def _room_store_key(
    cal: Calibration, look: SceneLook, faces: Sequence[Face], info: dict[int, LabelInfo]
) -> str:
    """The disk-cache key of a room layer: every input (calibration, look, faces, labels), this module's source and
    OpenCV's version (it fills the polygons); "" when the source cannot be read (then nothing is stored)."""
    code = diskcache.code_fingerprint(__file__)
    if not code:
        return ""
    parts: list[bytes | str] = ["room-layer 2", code, cv2.__version__, *_calibration_key(cal)[:3]]
    parts += [repr(tuple(cal.size)), repr(look), repr(sorted(info.items()))]
    for f in faces:
        parts += [np.asarray(f.poly, np.float64).tobytes(), np.asarray(f.normal, np.float64).tobytes()]
        parts.append(repr((tuple(f.bgr), f.label, f.shade, f.axis, f.tex_amp, f.emissive)))
    return diskcache.key_of(*parts)


def _room_arrays(room: _RoomLayer) -> dict[str, NDArray[np.generic]]:
    """A room layer as named arrays for the disk cache (its label table, ``info``, comes from the key's faces)."""
    arrays: dict[str, NDArray[np.generic]] = {
        "inv": room.inv,
        "fid": room.fid,
        # as steps from the pixel before (mostly 0 and 1: zlib packs them 30 times tighter, 6 times faster)
        "tex_step": np.diff(room.tex_idx, prepend=np.int32(0)),
        "floor_gain": room.floor_gain,
    }
    arrays.update({f"table.{n}": getattr(room.table, n) for n in _TABLE_FIELDS})
    return arrays


def _room_of_arrays(a: dict[str, NDArray[np.generic]], info: dict[int, LabelInfo]) -> _RoomLayer | None:
    """The room layer of a disk-cache entry, or None when it does not have the arrays and types one has."""
    want = {"inv": "float32", "fid": "int32", "tex_step": "int32", "floor_gain": "float64"}
    want.update({"table.albedo": "float32", "table.shade": "float32", "table.axis": "int8"})
    want.update({"table.amp": "float32", "table.label": "int32", "table.emissive": "bool"})
    if set(a) != set(want) or any(a[k].dtype != np.dtype(t) for k, t in want.items()):
        return None
    n, nf = a["inv"].size, len(a["table.shade"])
    if a["inv"].ndim != 2 or any(a[k].shape != (n,) for k in ("fid", "tex_step", "floor_gain")):
        return None
    tex = np.cumsum(a["tex_step"], dtype=np.int32)  # the steps summed back: the same indices
    if a["table.albedo"].shape != (nf, 3) or any(a[f"table.{f}"].shape != (nf,) for f in _TABLE_FIELDS[1:]):
        return None
    if n and (int(a["fid"].min()) < 0 or int(a["fid"].max()) >= nf):
        return None  # a face id outside the table (or a texture index outside the texture) would not index
    if n and (int(tex.min()) < 0 or int(tex.max()) >= _TEX * _TEX):
        return None
    tex.setflags(write=False)
    table = _FaceTable(*(a[f"table.{f}"] for f in _TABLE_FIELDS))  # type: ignore[arg-type]
    inv, fid = cast(NDArray[np.float32], a["inv"]), cast(NDArray[np.int32], a["fid"])
    return _RoomLayer(inv, fid, table, tex, cast(NDArray[np.float64], a["floor_gain"]), info)


def _pixel_rays(cal: Calibration, cache: bool = True) -> NDArray[np.float32]:
    """Per-pixel world direction (H, W, 3) scaled so that its camera-frame z is 1 (world point = t + D * depth);
    read-only, shared by every renderer of the same calibration (``cache``: look it up and keep it)."""
    key = (cal.K.tobytes(), cal.R.tobytes(), tuple(cal.size))
    d = _RAYS.get(key) if cache else None
    if d is not None:
        return d
    w, h = cal.size
    k = cal.K
    u, v = np.meshgrid(np.arange(w, dtype=np.float32), np.arange(h, dtype=np.float32))
    rays = np.stack([(u - k[0, 2]) / k[0, 0], (v - k[1, 2]) / k[1, 1], np.ones_like(u)], axis=-1)
    d = (rays @ cal.R.T.astype(np.float32)).astype(np.float32)
    d.setflags(write=False)
    if cache and _RAYS.admit(key):
        _RAYS.put(key, d)
    return d


@functools.lru_cache(maxsize=4)
def _plate_pyramid(look: DroneLook) -> tuple[tuple[NDArray[np.uint8], ...], float]:
    """The marker plate texture and its pyrDown levels down to 64 px (read-only), and the plate side (m)."""
    plate, side_m = marker_plate(look)
    levels = [plate]
    while levels[-1].shape[0] > 64:
        levels.append(cv2.pyrDown(levels[-1]))
    for lv in levels:
        lv.setflags(write=False)
    return tuple(levels), side_m


def _rasterize(
    faces: Sequence[Face],
    cal: Calibration,
    d: NDArray[np.float32],
    inv: NDArray[np.float32],
    fid: NDArray[np.int32],
    first_id: int,
) -> list[Face]:
    """Z-buffer ``faces`` in order into ``inv`` (1/m) and ``fid`` in place; the k-th face that wins any pixel writes
    id ``first_id + k``. Returns those faces. Each face is filled in its bounding box with the exact plane depth of
    each pixel's ray; back faces and faces behind the near plane are skipped, ties keep the earlier face."""
    w, h = cal.size
    cam = cal.t.astype(np.float64)
    r, k = cal.R, cal.K
    drawn: list[Face] = []
    for face in faces:
        if float(face.normal @ (cam - face.poly[0])) <= 1e-9:
            continue  # back face
        pc = _clip_near((face.poly - cam) @ r)
        if len(pc) < 3:
            continue
        uv = np.column_stack(
            [k[0, 0] * pc[:, 0] / pc[:, 2] + k[0, 2], k[1, 1] * pc[:, 1] / pc[:, 2] + k[1, 2]]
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
        finv = (d[y0:y1, x0:x1] @ n) / denom
        sub = inv[y0:y1, x0:x1]
        sel = (mask > 0) & (finv > sub)
        if not sel.any():
            continue
        sub[sel] = finv[sel]
        fid[y0:y1, x0:x1][sel] = first_id + len(drawn)
        drawn.append(face)
    return drawn


@dataclass(frozen=True)
class _FaceTable:
    """Per-face surface attributes indexed by face id: 0 the floor, 1 the ceiling, 2.. the drawn faces."""

    albedo: NDArray[np.float32]  # (n, 3) BGR
    shade: NDArray[np.float32]
    axis: NDArray[np.int8]
    amp: NDArray[np.float32]
    label: NDArray[np.int32]
    emissive: NDArray[np.bool_]

    @classmethod
    def of(cls, faces: Sequence[Face], look: SceneLook) -> _FaceTable:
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
        return cls(albedo, shade, axis, amp, label, emissive)


@dataclass(frozen=True)
class _Shading:
    """Light- and texture-independent surface data of a set of pixels (flat arrays, one entry per pixel)."""

    albedo: NDArray[np.float32]  # (n, 3)
    shade: NDArray[np.float32]  # Lambert-like face factor
    amp: NDArray[np.float32]  # texture amplitude
    tex_idx: NDArray[np.int32]  # flat index into the 512 x 512 value-noise texture
    floor_gain: NDArray[np.float64]  # carpet tile tone x seam darkening (1 off the floor)
    on_floor: NDArray[np.bool_]
    emissive: NDArray[np.bool_]
    labels: NDArray[np.int32]


def _tile_gain(pts: NDArray[np.float32], look: SceneLook) -> NDArray[np.float64]:
    """Carpet-tile gain at floor points (n, 3) m: a per-tile tone from a hash of the tile index, darker seams."""
    tx, ty = pts[:, 0] / look.tile_m, pts[:, 1] / look.tile_m
    ix, iy = np.floor(tx), np.floor(ty)
    tile_hash = np.sin(ix * 12.9898 + iy * 78.233) * 43758.5453
    tile_tone = 1.0 + look.tile_variation * (2.0 * (tile_hash - np.floor(tile_hash)) - 1.0)
    seam = look.seam_m / look.tile_m / 2
    fx, fy = tx - ix, ty - iy
    on_seam = (fx < seam) | (fx > 1 - seam) | (fy < seam) | (fy > 1 - seam)
    return tile_tone * np.where(on_seam, look.seam_factor, 1.0)


def _gain(s: _Shading, tex: NDArray[np.float32]) -> NDArray[np.float32]:
    """Per-pixel gain = shade x (1 + amp x texture) (x tile gain on the floor), for the renderer's texture; in
    cache-sized bands (the same arithmetic per pixel)."""
    out = np.empty(len(s.tex_idx), np.float32)
    for a in range(0, len(out), _BAND_VALUES):
        b = a + _BAND_VALUES
        g = out[a:b]
        np.take(tex, s.tex_idx[a:b], out=g)
        g *= s.amp[a:b]
        g += 1.0
        g *= s.shade[a:b]
        np.multiply(g, s.floor_gain[a:b], out=g, casting="same_kind")  # in float64, as the tile gain is
    return out


@dataclass(frozen=True)
class _RoomLayer:
    """The floor, ceiling, walls and furniture as one camera sees them: inverse depth (H, W) 1/m, the face each pixel
    sees (flat ids into ``table``), its texture index and carpet-tile gain, and the label table. Neither lit nor
    textured (the light field and the texture seed change per trial), so it is shared by every trial on the same
    floor plan and calibration. The per-face attributes are looked up from ``fid`` when asked for (:attr:`shading`:
    the same values the shading pass stored, at 20 instead of 42 bytes a pixel kept)."""

    inv: NDArray[np.float32]
    fid: NDArray[np.int32]
    table: _FaceTable
    tex_idx: NDArray[np.int32]
    floor_gain: NDArray[np.float64]
    info: dict[int, LabelInfo]

    @property
    def shading(self) -> _Shading:
        """Every pixel's shading (new, writable arrays but ``tex_idx`` and ``floor_gain``, which are read-only)."""
        t, f = self.table, self.fid
        return _Shading(
            albedo=t.albedo[f],
            shade=t.shade[f],
            amp=t.amp[f],
            tex_idx=self.tex_idx,
            floor_gain=self.floor_gain,
            on_floor=f == 0,
            emissive=t.emissive[f],
            labels=t.label[f],
        )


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
    """Renders what one calibrated camera sees of ``world``; deterministic for a given ``seed`` and frame index.

    ``seed`` draws the sensor noise of this camera's frames; ``texture_seed`` (default ``seed``) the surfaces' fine
    texture, which belongs to the scene: the cameras and close-ups of one scene pass the same one.

    The floor, ceiling, walls and furniture of a view are rasterised and shaded once per (calibration, floor plan)
    in a process and kept (:class:`_RoomLayer`); each trial's objects, people and station are z-buffered on top and
    shaded where they show. The result is identical to rasterising everything at once (the faces are drawn in the
    same order with the same depth test), which is what a view seen only once still does, and what every view does
    with ``cache=False`` (the reference the benchmark and the tests compare with).
    """

    def __init__(
        self,
        world: World,
        calibration: Calibration,
        params: CameraSimParams = DEFAULT_SIM,
        seed: int = 0,
        floor_markers: Sequence[FloorMarkerLike] = (),
        cache: bool = True,
        texture_seed: int | None = None,
        store: diskcache.ArrayStore | None = None,
    ) -> None:
        self.world = world
        self.cache = cache
        #: where this view's room layer is kept between processes (a ceiling camera's; None: this process only)
        self.store = store if cache else None
        self.floor_markers = list(floor_markers)
        self.cal = calibration
        self.params = params
        self.seed = seed
        #: per-pixel world direction scaled so that its camera-frame z is 1 (world point = t + D * depth)
        self.D = _pixel_rays(calibration, cache)
        #: the surfaces' texture: one per scene (``texture_seed``), so that a desk looks the same to every camera
        self._tex = _value_noise((seed if texture_seed is None else texture_seed) + 7)
        levels, self.plate_side_m = _plate_pyramid(params.drone)
        self._plate_levels = list(levels)
        self._static: StaticLayer | None = None
        self._static_key: tuple[tuple[str, ...], int] | None = None
        self._surfaces: _Surfaces | None = None
        self._room_key: tuple | None = None
        self._basis: tuple[StaticLayer, NDArray[np.float32], NDArray[np.float32]] | None = None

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
        """The static layer at ``t_s``: surfaces (on the cached room layer when there is one), then the light."""
        objects = tuple(o.id for o in self.world.objects_at(t_s))
        look = self.params.look
        room = self._cached_room() if self.cache else None
        if room is None:
            faces, info = scene_faces(self.world, t_s, look)
            self._surfaces = self._surfaces_fresh(objects, faces, info)
        else:
            staged, more = staged_faces(self.world, t_s, look, len(room.info) + 1)
            self._surfaces = self._surfaces_on_room(room, objects, staged, {**room.info, **more})
        return self._light(self._surfaces, light_t_s)

    def _cached_room(self) -> _RoomLayer | None:
        """This view's room layer from the process cache, built on its second request (None before)."""
        if self._room_key is None:
            self._room_key = (_calibration_key(self.cal), room_key(self.world), self.params.look)
        room = _ROOMS.get(self._room_key)
        if room is None and self.store is not None:
            room = self._stored_room(self.store)
            _ROOMS.put(self._room_key, room)
        elif room is None and _ROOMS.admit(self._room_key):
            room = self._room_layer()
            _ROOMS.put(self._room_key, room)
        return room

    def _stored_room(self, store: diskcache.ArrayStore) -> _RoomLayer:
        """This view's room layer read from ``store``, or built now and written there (on its first request: a
        ceiling camera is drawn again by the next trial or the next process). The entry's key hashes every input of
        the layer (the calibration, the look, each room face with its label table) and this module's source, so an
        entry is only ever read by the code and the room that wrote it."""
        faces, info = room_faces(self.world, self.params.look)
        key = _room_store_key(self.cal, self.params.look, faces, info)
        got = store.get(key) if key else None
        if got is not None:
            room = _room_of_arrays(got[0], info)
            if room is not None:
                return room
        room = self._room_layer(faces, info)
        if key:
            store.put(key, _room_arrays(room))
        return room

    def _floor_and_ceiling(self) -> tuple[NDArray[np.float32], NDArray[np.int32]]:
        """Inverse depth (1/m) and face ids (0 floor, 1 ceiling) of the empty room's floor and ceiling planes."""
        cam = self.cal.t.astype(np.float64)
        ceiling = self.world.scenario.ceiling_m
        dz = self.D[..., 2]
        with np.errstate(divide="ignore", invalid="ignore"):
            floor_inv = np.where(dz < 0, -dz / cam[2], 0.0)
            ceil_inv = np.where(dz > 0, dz / max(ceiling - cam[2], 1e-3), 0.0)
        inv = np.maximum(floor_inv, ceil_inv).astype(np.float32)
        fid = np.where(floor_inv >= ceil_inv, 0, 1).astype(np.int32)
        return inv, fid

    def _shade_pixels(
        self,
        idx: NDArray[np.intp] | None,
        fid: NDArray[np.int32],
        inv: NDArray[np.float32],
        table: _FaceTable,
    ) -> _Shading:
        """Shading of the pixels ``idx`` (flat; None: all, in cache-sized bands) that see faces ``fid`` at inverse
        depths ``inv`` (1/m)."""
        d = self.D.reshape(-1, 3)
        if idx is not None:
            return self._shade_rays(d[idx], fid, inv, table)
        n = len(fid)
        out = _Shading(
            albedo=np.empty((n, 3), np.float32),
            shade=np.empty(n, np.float32),
            amp=np.empty(n, np.float32),
            tex_idx=np.empty(n, np.int32),
            floor_gain=np.empty(n, np.float64),
            on_floor=np.empty(n, bool),
            emissive=np.empty(n, bool),
            labels=np.empty(n, np.int32),
        )
        step = _BAND_VALUES // 4
        for a in range(0, n, step):
            band = slice(a, a + step)
            part = self._shade_rays(d[band], fid[band], inv[band], table)
            for f in dataclasses.fields(_Shading):
                getattr(out, f.name)[band] = getattr(part, f.name)
        return out

    def _shade_rays(
        self, d: NDArray[np.float32], fid: NDArray[np.int32], inv: NDArray[np.float32], table: _FaceTable
    ) -> _Shading:
        """Shading of the pixels with world ray directions ``d`` (n, 3) seeing faces ``fid`` at ``inv`` (1/m)."""
        look = self.params.look
        depth = 1.0 / np.maximum(inv, 1e-6)
        pts = self.cal.t.astype(np.float32) + d * depth[:, None]
        ax = table.axis[fid]
        a = np.where(ax == AXIS_X, pts[:, 1], pts[:, 0])
        b = np.where(ax == AXIS_TOP, pts[:, 1], pts[:, 2])
        ppm = look.texture_px_per_m
        ia = np.floor(a * ppm).astype(np.int64) & (_TEX - 1)
        ib = np.floor(b * ppm).astype(np.int64) & (_TEX - 1)
        on_floor = fid == 0
        floor_gain = np.ones(len(fid), np.float64)
        floor_gain[on_floor] = _tile_gain(pts[on_floor], look)
        return _Shading(
            albedo=table.albedo[fid],
            shade=table.shade[fid],
            amp=table.amp[fid],
            tex_idx=(ib * _TEX + ia).astype(np.int32),
            floor_gain=floor_gain,
            on_floor=on_floor,
            emissive=table.emissive[fid],
            labels=table.label[fid],
        )

    def _coarse_points(self, inv: NDArray[np.float32]) -> NDArray[np.float32]:
        """Visible surface points (m) on the light-sampling grid (every ``light_grid_px``, offset half a cell)."""
        g = self.params.light_grid_px
        depth = 1.0 / np.maximum(inv[g // 2 :: g, g // 2 :: g], 1e-6)
        return cast(
            NDArray[np.float32],
            self.cal.t.astype(np.float32) + self.D[g // 2 :: g, g // 2 :: g] * depth[..., None],
        )

    def _surfaces_fresh(
        self, objects: tuple[str, ...], faces: list[Face], info: dict[int, LabelInfo]
    ) -> _Surfaces:
        """Surfaces from scratch: every face rasterised and every pixel shaded."""
        inv, fid = self._floor_and_ceiling()
        drawn = _rasterize(faces, self.cal, self.D, inv, fid, 2)
        s = self._shade_pixels(None, fid.ravel(), inv.ravel(), _FaceTable.of(drawn, self.params.look))
        h, w = inv.shape
        return _Surfaces(
            objects,
            inv,
            s.on_floor.reshape(h, w),
            s.albedo.reshape(h, w, 3),
            _gain(s, self._tex.ravel()).reshape(h, w),
            s.emissive.reshape(h, w),
            s.labels.reshape(h, w),
            self._coarse_points(inv),
            info,
        )

    def _room_layer(
        self, faces: list[Face] | None = None, info: dict[int, LabelInfo] | None = None
    ) -> _RoomLayer:
        """The room (floor, ceiling, walls, furniture) rasterised and shaded for this calibration (``faces`` and
        ``info``: :func:`room_faces` when already computed)."""
        if faces is None or info is None:
            faces, info = room_faces(self.world, self.params.look)
        inv, fid = self._floor_and_ceiling()
        drawn = _rasterize(faces, self.cal, self.D, inv, fid, 2)
        table = _FaceTable.of(drawn, self.params.look)
        s = self._shade_pixels(None, fid.ravel(), inv.ravel(), table)
        flat = fid.ravel()
        for a in (inv, flat, s.tex_idx, s.floor_gain):
            a.setflags(write=False)
        return _RoomLayer(inv, flat, table, s.tex_idx, s.floor_gain, info)

    def _surfaces_on_room(
        self, room: _RoomLayer, objects: tuple[str, ...], staged: list[Face], info: dict[int, LabelInfo]
    ) -> _Surfaces:
        """Surfaces from the cached room layer: the staged faces z-buffered on top, shaded only where they show."""
        inv = room.inv.copy()
        h, w = inv.shape
        own = np.zeros((h, w), np.int32)  # 0: the room layer shows; >= 2: a staged face
        drawn = _rasterize(staged, self.cal, self.D, inv, own, 2)
        idx = np.flatnonzero(own)
        s = self._shade_pixels(
            idx, own.ravel()[idx], inv.ravel()[idx], _FaceTable.of(drawn, self.params.look)
        )
        tex = self._tex.ravel()
        if HAVE_NUMBA:  # the room's surfaces in one compiled pass (the same numbers as the numpy lines below)
            n, t = h * w, room.table
            albedo, gain = np.empty((n, 3), np.float32), np.empty(n, np.float32)
            on_floor, emissive, labels = np.empty(n, bool), np.empty(n, bool), np.empty(n, np.int32)
            _room_surfaces_kernel(
                room.fid, room.tex_idx, room.floor_gain, t.albedo, t.shade, t.amp, t.label, t.emissive,
                tex, albedo, gain, on_floor, emissive, labels,
            )  # fmt: skip
        else:
            r = room.shading  # new arrays, looked up from the room's face ids
            gain = _gain(r, tex)
            albedo = r.albedo
            on_floor, emissive, labels = r.on_floor, r.emissive, r.labels
        gain[idx] = _gain(s, tex)
        albedo[idx] = s.albedo
        on_floor[idx], emissive[idx], labels[idx] = s.on_floor, s.emissive, s.labels
        return _Surfaces(
            objects,
            inv,
            on_floor.reshape(h, w),
            albedo.reshape(h, w, 3),
            gain.reshape(h, w),
            emissive.reshape(h, w),
            labels.reshape(h, w),
            self._coarse_points(inv),
            info,
        )

    def _light(self, s: _Surfaces, light_t_s: float) -> StaticLayer:
        """Light the surfaces: the light field sampled on a coarse grid at the visible surfaces, interpolated.

        Per pixel (exposure and tone curve, colour, and the noise basis of the frames that follow) in one compiled
        pass where numba is installed and no floor markers are painted (:func:`_light_kernel`), else in cache-sized
        bands of numpy passes (:meth:`_light_bands`); the same arithmetic per pixel either way.
        """
        h, w = s.on_floor.shape
        coarse = s.coarse_pts
        lux = self.world.fields.sample(Quantity.LIGHT, coarse.reshape(-1, 3).astype(np.float64), light_t_s)
        response = cv2.resize(
            lux.reshape(coarse.shape[:2]).astype(np.float32), (w, h), interpolation=cv2.INTER_LINEAR
        )
        sensor = self.params.sensor
        color = np.empty((h, w, 3), np.float32)
        with_basis = not self.floor_markers  # markers are painted over the colour afterwards
        sig, sigma = (np.empty_like(color), np.empty_like(color)) if with_basis else (color, color)
        flat = _flat(response, s.emissive, s.gain, s.albedo) if HAVE_NUMBA and with_basis else None
        if flat is not None:
            response /= sensor.exposure_lux
            _tone_in_place(response, sensor.highlight_knee)
            cg, read_var = np.float32(sensor.conversion_gain_dn_per_e), np.float32(sensor.read_noise_dn**2)
            _light_kernel(*flat, cg, read_var, color.reshape(-1), sig.reshape(-1), sigma.reshape(-1))
        else:
            self._light_bands(s, response, color, sig, sigma, with_basis)
        if self.floor_markers:
            self._paint_floor_markers(color, s.on_floor, response)
        layer = StaticLayer(color=color, inv_depth=s.inv_depth, labels=s.labels, info=s.info)
        if with_basis:
            self._basis = (layer, sig, sigma)
        return layer

    def _light_bands(
        self,
        s: _Surfaces,
        response: NDArray[np.float32],
        color: NDArray[np.float32],
        sig: NDArray[np.float32],
        sigma: NDArray[np.float32],
        with_basis: bool,
    ) -> None:
        """The per-pixel part of :meth:`_light` in numpy, in cache-sized bands of rows (``response`` in lux is
        overwritten by the exposure)."""
        h, w = s.on_floor.shape
        sensor = self.params.sensor
        rows = max(1, _BAND_VALUES // (3 * w))
        for r0 in range(0, h, rows):
            band = slice(r0, r0 + rows)
            e = response[band]
            e /= sensor.exposure_lux
            _tone_in_place(e, sensor.highlight_knee)
            # windows and lamps that are on show their colour
            np.copyto(e, np.float32(1.0), where=s.emissive[band])
            g = s.gain[band] * e
            # albedo x gain per channel; cv2 with the gain merged to 3 channels: the same products, no slow
            # broadcast over a last axis of length 3
            cv2.multiply(s.albedo[band], cv2.merge([g, g, g]), dst=color[band])
            if with_basis:
                np.clip(color[band], 0.0, 255.0, out=sig[band])
                _noise_sigma(sig[band], sensor, out=sigma[band])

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
        """The image (and labels) inside ``roi`` (whole image when None) at ``t_s`` with the drone at ``drone``.

        The drone is composited into a copy of the patch it covers only; the noise step reads the static layer
        elsewhere and the patch inside it, with the same per-pixel draws either way.
        """
        st = self.static(t_s)
        box = clip_box(roi, self.cal.size) if roi is not None else (0, 0, *self.cal.size)
        x0, y0, x1, y1 = box
        sig_full, sigma_full = self._noise_basis(st)
        labels = st.labels[y0:y1, x0:x1].copy() if with_labels else None
        info = dict(st.info)
        patch = None
        if drone is not None:
            drone_label = len(info) + 1
            info[drone_label] = LabelInfo(DRONE_LABEL_KIND, "drone", "drone")
            patch = self._composite_drone(
                st.color[y0:y1, x0:x1], labels, st.inv_depth[y0:y1, x0:x1], box, drone, t_s, drone_label
            )
        rng = np.random.default_rng([self.seed, frame_index, x0, y0])
        sig, sigma = sig_full[y0:y1, x0:x1], sigma_full[y0:y1, x0:x1]
        draws, negate = _noise_window(rng, sig.shape)
        image = np.empty(sig.shape, np.uint8)
        _add_noise(sig, sigma, draws, negate, image)
        if patch is not None:
            sl, values = patch
            psig = np.clip(values, 0.0, 255.0)
            _add_noise(psig, _noise_sigma(psig, self.params.sensor), draws[sl], negate, image[sl])
        return image, labels, info, box

    def _noise_basis(self, st: StaticLayer) -> tuple[NDArray[np.float32], NDArray[np.float32]]:
        """The static layer's signal (clipped to 0..255 DN) and noise sigma (DN), computed once per static layer
        (while lighting it, or here when floor markers were painted on it): frames only draw noise."""
        if self._basis is None or self._basis[0] is not st:
            sig = np.empty_like(st.color)
            sigma = np.empty_like(st.color)
            rows = max(1, _BAND_VALUES // int(np.prod(st.color.shape[1:])))
            for r0 in range(0, len(sig), rows):  # in cache-sized bands of rows
                band = slice(r0, r0 + rows)
                np.clip(st.color[band], 0.0, 255.0, out=sig[band])
                _noise_sigma(sig[band], self.params.sensor, out=sigma[band])
            self._basis = (st, sig, sigma)
        return self._basis[1], self._basis[2]

    def _drone_points(self, p: DronePose) -> dict[str, NDArray[np.float64]]:
        look = self.params.drone
        c, s = math.cos(math.radians(p.yaw_deg)), math.sin(math.radians(p.yaw_deg))
        rot = np.array([[c, -s], [s, c]])
        centre = np.array([p.x_m, p.y_m])

        def lift(local_xy: NDArray[np.float64], z: float) -> NDArray[np.float64]:
            xy = local_xy @ rot.T + centre
            return np.column_stack([xy, np.full(len(xy), z)])

        half = self.plate_side_m / 2 * look.print_scale
        ox, oy = look.plate_offset_m
        plate = lift(
            np.array([[-half, half], [half, half], [half, -half], [-half, -half]]) + np.array([ox, oy]),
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
    ) -> tuple[tuple[slice, slice], NDArray[np.float32]] | None:
        """The drone over ``color`` (read only): the window of ``color`` it changes and that window's new colour;
        labels it covers are set to ``label`` in place. None when it is out of view."""
        look = self.params.drone
        sensor = self.params.sensor
        parts = self._drone_points(p)
        allpts = np.vstack(list(parts.values()))
        uv, front = self.cal.project(allpts)
        if not front.all():
            return None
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
            return None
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
        tint *= 1 - pm[..., None]  # the plate over what is below it (in place: the same arithmetic)
        plate = plate_col[..., None] * base
        plate *= pm[..., None]
        tint += plate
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
        if labels is not None:
            lab = labels[dst_sl]
            lab[a > 0.5] = label
        return dst_sl, (color[dst_sl] * (1.0 - a[..., None]) + pre).astype(np.float32, copy=False)
