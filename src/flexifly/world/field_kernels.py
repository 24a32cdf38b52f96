"""Compiled kernels for the field model's small point sets (a drone's sensor module asks for its five points ten times
a simulated second): rooms, the transported quantities' near and far field, the sun's warming and relative humidity,
with the float operations of :class:`flexifly.world.fields.FieldModel`'s numpy path in their order, so the numbers
are the same (``tests/test_world_field_kernels.py`` compares them).

Only what is elementwise is compiled. The ambient term (a BLAS matrix product) and the complementary error
functions (scipy's, ``erfc`` and ``erfcx``) stay in numpy between the two transport kernels. Dot products with the
windows' unit vectors (inward normals and wall directions, always along an axis) pick one component exactly, as
numpy's do, whatever the order of the sum.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

from flexifly.accel import njit


@njit
def ambient_kernel(
    phases: NDArray[np.float64], base_drift: float, amplitude: float, relative: bool, out: NDArray[np.float64]
) -> None:  # pragma: no cover - compiled
    """The ambient level (:meth:`~flexifly.world.fields.FieldModel._ambient`): base + drift plus ``amplitude`` x
    the mean of the cosines of each point's (N, 3) Fourier-mode ``phases``, or times (1 + that) when ``relative``
    (light)."""
    for i in range(phases.shape[0]):
        spatial = ((math.cos(phases[i, 0]) + math.cos(phases[i, 1])) + math.cos(phases[i, 2])) / 3
        if relative:
            out[i] = base_drift * (1 + amplitude * spatial)
        else:
            out[i] = base_drift + amplitude * spatial


@njit
def light_kernel(
    pts: NDArray[np.float64],
    rooms: NDArray[np.int64],
    lamp_pos: NDArray[np.float64],
    lamp_cd: NDArray[np.float64],
    lamp_room: NDArray[np.int64],
    lamp_on: NDArray[np.bool_],
    grid: NDArray[np.float64],
    inward: NDArray[np.float64],
    cell_area: NDArray[np.float64],
    shading: NDArray[np.float64],
    win_room: NDArray[np.int64],
    luminance: float,
    out: NDArray[np.float64],
) -> None:  # pragma: no cover - compiled
    """Lamps and window daylight of :meth:`~flexifly.world.fields.FieldModel._light` added to ``out`` (the ambient
    level on entry): E = I cos(theta) / d² per lamp that is on, and per window the Lambertian sum over its 12
    aperture cells (numpy's pairwise order for 12 values: eight partial sums paired, then the last four)."""
    term = np.empty(grid.shape[1])
    for i in range(pts.shape[0]):
        px, py, pz = pts[i, 0], pts[i, 1], pts[i, 2]
        total = out[i]
        for k in range(lamp_pos.shape[0]):
            if not lamp_on[k]:
                continue
            dx, dy, dz = lamp_pos[k, 0] - px, lamp_pos[k, 1] - py, lamp_pos[k, 2] - pz
            dist2 = (dx * dx + dz * dz) + dy * dy + 0.01
            cos_t = min(max(dz / math.sqrt(dist2), 0.0), 1.0)
            total = total + (lamp_cd[k] * cos_t / dist2 if rooms[i] == lamp_room[k] else 0.0)
        for w in range(grid.shape[0]):
            lum_area = luminance * cell_area[w]
            for c in range(grid.shape[1]):
                dx, dy, dz = grid[w, c, 0] - px, grid[w, c, 1] - py, grid[w, c, 2] - pz
                dist2 = (dx * dx + dz * dz) + dy * dy + 0.01
                dist = math.sqrt(dist2)
                dot = dx * inward[w, 0] + dy * inward[w, 1] + dz * inward[w, 2]
                cos_w = min(max(-dot / dist, 0.0), 1.0)
                cos_p = min(max(dz / dist, 0.0), 1.0)
                term[c] = lum_area * cos_w * cos_p / dist2
            e = ((term[0] + term[1]) + (term[2] + term[3])) + ((term[4] + term[5]) + (term[6] + term[7]))
            for c in range(8, grid.shape[1]):
                e = e + term[c]
            if shading[w] != 1.0:
                e = e * shading[w]
            total = total + (e if rooms[i] == win_room[w] else 0.0)
        out[i] = total


@njit
def rooms_kernel(pts: NDArray[np.float64], boxes: NDArray[np.float64], out: NDArray[np.int64]) -> None:
    """``out[i]``: the first room whose box (x0, y0, x1, y1) holds point ``i`` (edges included), else -1."""
    for i in range(pts.shape[0]):
        x, y = pts[i, 0], pts[i, 1]
        out[i] = -1
        for r in range(boxes.shape[0]):
            if boxes[r, 0] <= x and x <= boxes[r, 2] and boxes[r, 1] <= y and y <= boxes[r, 3]:
                out[i] = r
                break


@njit
def transport_args_kernel(
    pts: NDArray[np.float64],
    pos: NDArray[np.float64],
    rad2: NDArray[np.float64],
    first: NDArray[np.int64],
    start: NDArray[np.float64],
    t_s: float,
    diffusivity: float,
    loss: float,
    x_minus: NDArray[np.float64],
    x_plus: NDArray[np.float64],
) -> None:  # pragma: no cover - compiled
    """The arguments of :func:`~flexifly.world.fields.near_field`'s error functions, a - b and a + b, per step (rows)
    and point (columns), for the steps that have started (others are left as they are: not used)."""
    for e in range(pos.shape[0]):
        for s in range(first[e], first[e + 1]):
            tau = t_s - start[s]
            if math.isnan(start[s]) or tau <= 0.0:
                continue
            den = 2 * math.sqrt(diffusivity * tau)
            b = math.sqrt(loss * tau)
            for i in range(pts.shape[0]):
                dx, dy, dz = pts[i, 0] - pos[e, 0], pts[i, 1] - pos[e, 1], pts[i, 2] - pos[e, 2]
                r = math.sqrt((dx * dx + dz * dz) + dy * dy + rad2[e])
                a = r / den
                x_minus[s, i] = a - b
                x_plus[s, i] = a + b


@njit
def transported_kernel(
    pts: NDArray[np.float64],
    rooms: NDArray[np.int64],
    pos: NDArray[np.float64],
    rad2: NDArray[np.float64],
    room: NDArray[np.int64],
    volume: NDArray[np.float64],
    neighbours: NDArray[np.bool_],
    lut: NDArray[np.bool_],
    first: NDArray[np.int64],
    start: NDArray[np.float64],
    rate: NDArray[np.float64],
    t_s: float,
    diffusivity: float,
    loss: float,
    coupling: float,
    erfc_minus: NDArray[np.float64],
    erfcx_plus: NDArray[np.float64],
    out: NDArray[np.float64],
) -> None:  # pragma: no cover - compiled
    """:meth:`~flexifly.world.fields.FieldModel._transported` into ``out`` (zeros on entry): per emitter, its
    near field plus its room's far field in its own room, a share of the far field in the rooms next door.
    ``start`` is NaN for a step that started before t = 0 (steady state)."""
    inv_len = math.sqrt(loss / diffusivity)
    c4 = 4 * math.pi * diffusivity
    c8 = 8 * math.pi * diffusivity
    n = pts.shape[0]
    near = np.empty(n)
    r = np.empty(n)
    decay = np.empty(n)
    for e in range(pos.shape[0]):
        for i in range(n):
            dx, dy, dz = pts[i, 0] - pos[e, 0], pts[i, 1] - pos[e, 1], pts[i, 2] - pos[e, 2]
            r[i] = math.sqrt((dx * dx + dz * dz) + dy * dy + rad2[e])
            decay[i] = math.exp(-r[i] * inv_len)
            near[i] = 0.0
        far = 0.0
        for s in range(first[e], first[e + 1]):
            steady = math.isnan(start[s])
            tau = 0.0 if steady else t_s - start[s]
            if not steady and tau <= 0.0:
                continue
            q = rate[s]
            if steady:
                for i in range(n):
                    near[i] += q * decay[i] / (c4 * r[i])
                far += q / (volume[e] * loss)
            else:
                den = 2 * math.sqrt(diffusivity * tau)
                lt = loss * tau
                for i in range(n):
                    a = r[i] / den
                    first_term = decay[i] * erfc_minus[s, i]
                    second = math.exp(-(a * a) - lt) * erfcx_plus[s, i]
                    near[i] += q / (c8 * r[i]) * (first_term + second)
                far += q / (volume[e] * loss) * (1 - math.exp(-loss * tau))
        for i in range(n):
            if rooms[i] == room[e]:
                out[i] = out[i] + (near[i] + far)
            else:
                out[i] = out[i] + 0.0
        if far != 0.0 and neighbours[e]:
            share = coupling * far
            for i in range(n):
                out[i] = out[i] + (share if lut[room[e], rooms[i]] else 0.0)


@njit
def sunlit_kernel(
    pts: NDArray[np.float64],
    rooms: NDArray[np.int64],
    direction: NDArray[np.float64],
    win_room: NDArray[np.int64],
    origin: NDArray[np.float64],
    along: NDArray[np.float64],
    inward: NDArray[np.float64],
    width: NDArray[np.float64],
    sill: NDArray[np.float64],
    head: NDArray[np.float64],
    shading: NDArray[np.float64],
    shaded: bool,
    beam: float,
    out: NDArray[np.float64],
) -> None:  # pragma: no cover - compiled
    """:meth:`~flexifly.world.fields.FieldModel._sunlit_lux` (sun up, windows present) into ``out`` (zeros on
    entry): the beam through every window aperture the sun shines in by, each window's blind passing ``shading``
    of it when ``shaded``."""
    nw = win_room.shape[0]
    for i in range(pts.shape[0]):
        px, py, pz = pts[i, 0], pts[i, 1], pts[i, 2]
        lit_sum = 0.0
        count = 0
        for w in range(nw):
            toward = inward[w, 0] * direction[0] + inward[w, 1] * direction[1] + inward[w, 2] * direction[2]
            facing = -toward > 0
            offset = (
                (origin[w, 0] - px) * inward[w, 0]
                + (origin[w, 1] - py) * inward[w, 1]
                + (origin[w, 2] - pz) * inward[w, 2]
            )
            s = offset / (toward if facing else 1.0)
            hx, hy, hz = px + s * direction[0], py + s * direction[1], pz + s * direction[2]
            u = (
                (hx - origin[w, 0]) * along[w, 0]
                + (hy - origin[w, 1]) * along[w, 1]
                + (hz - origin[w, 2]) * along[w, 2]
            )
            lit = (
                facing
                and rooms[i] == win_room[w]
                and s > 0
                and u >= 0
                and u <= width[w]
                and hz >= sill[w]
                and hz <= head[w]
            )
            if shaded:
                lit_sum = lit_sum + (shading[w] if lit else 0.0)
            elif lit:
                count += 1
        if shaded:
            out[i] = 0.0 + lit_sum * beam
        else:
            out[i] = 0.0 + count * beam


@njit
def humidity_kernel(
    rh_ambient: NDArray[np.float64],
    saturation_ambient: float,
    vapour_excess: NDArray[np.float64],
    temp_c: NDArray[np.float64],
    out: NDArray[np.float64],
) -> None:  # pragma: no cover - compiled
    """:meth:`~flexifly.world.fields.FieldModel._humidity`'s arithmetic: ambient vapour plus the sources', as
    relative humidity (%) at the local temperature (Magnus formula), clipped to 0..100."""
    for i in range(rh_ambient.shape[0]):
        vapour = rh_ambient[i] / 100.0 * saturation_ambient
        vapour = vapour + vapour_excess[i]
        t = temp_c[i]
        e_s = 610.94 * math.exp(17.625 * t / (t + 243.04))
        sat = e_s / (461.5 * (t + 273.15)) * 1000.0
        v = 100.0 * vapour / sat
        out[i] = min(max(v, 0.0), 100.0)


def warm() -> None:
    """Compile (or load from numba's cache) the kernels now, before benchmark workers fork (nothing without numba)."""
    from flexifly.accel import HAVE_NUMBA

    if not HAVE_NUMBA:
        return
    pts, boxes = np.zeros((1, 3)), np.array([[0.0, 0.0, 1.0, 1.0]])
    rooms = np.zeros(1, np.int64)
    rooms_kernel(pts, boxes, rooms)
    for relative in (False, True):
        ambient_kernel(np.zeros((1, 3)), 1.0, 1.0, relative, np.zeros(1))
    one, first, start = np.ones(1), np.array([0, 1], np.int64), np.array([np.nan])
    grid = np.zeros((1, 1))
    transport_args_kernel(pts, pts, one, first, start, 1.0, 1.0, 1.0, grid, grid.copy())
    lut = np.zeros((1, 2), bool)
    transported_kernel(
        pts, rooms, pts, one, rooms, one, np.zeros(1, bool), lut, first, start, one, 1.0, 1.0, 1.0, 0.1, grid,
        grid.copy(), np.zeros(1),
    )  # fmt: skip
    unit = np.array([[1.0, 0.0, 0.0]])
    sunlit_kernel(
        pts, rooms, unit[0].copy(), rooms, pts, unit, unit.copy(), one, one, one, one, True, 1.0, np.zeros(1)
    )
    humidity_kernel(one, 1.0, one.copy(), one.copy(), np.zeros(1))
    cells = np.zeros((1, 12, 3))
    cells[0, :, 0] = 1.0
    light_kernel(
        pts, rooms, pts.copy(), one, rooms, np.ones(1, bool), cells, unit, one, one, rooms, 1.0, np.ones(1)
    )  # fmt: skip
