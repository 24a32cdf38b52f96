"""Tours through candidate points, starting and ending at the station, avoiding no-fly rectangles.

- :func:`nearest_first`: the seed's rule (fly a straight line to the closest remaining point), the baseline.
- :func:`plan_tour`: exact (Held-Karp dynamic programme) up to ``exact_max`` points, else nearest neighbour
  improved by 2-opt and Or-opt moves until no move shortens the tour.

Distances are horizontal path lengths in metres (straight, or around inflated no-fly rectangles through their
corners: a visibility-graph shortest path) plus the vertical change between points' heights.
"""

from __future__ import annotations

import heapq
import itertools
import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from flexifly.errors import ConfigError

Rect = tuple[float, float, float, float]
XYZ = tuple[float, float, float]


def _segment_hits_rect(a: tuple[float, float], b: tuple[float, float], r: Rect) -> bool:
    """Does segment a-b pass through the open interior of rectangle r (Liang-Barsky clipping)?"""
    x0, y0, x1, y1 = r
    dx, dy = b[0] - a[0], b[1] - a[1]
    t0, t1 = 0.0, 1.0
    for p, q in ((-dx, a[0] - x0), (dx, x1 - a[0]), (-dy, a[1] - y0), (dy, y1 - a[1])):
        if abs(p) < 1e-12:
            if q <= 1e-9:
                return False
            continue
        t = q / p
        if p < 0:
            t0 = max(t0, t)
        else:
            t1 = min(t1, t)
        if t0 >= t1 - 1e-9:
            return False
    return True


class FlightSpace:
    """Horizontal shortest paths around no-fly rectangles (inflated by ``margin_m``)."""

    def __init__(self, no_fly: Sequence[Rect] = (), margin_m: float = 0.3) -> None:
        for r in no_fly:
            if len(r) != 4 or r[0] >= r[2] or r[1] >= r[3]:
                raise ConfigError(f"no-fly rectangle must be (x0, y0, x1, y1) with x0 < x1, y0 < y1; got {r}")
        self.zones = tuple(
            (r[0] - margin_m, r[1] - margin_m, r[2] + margin_m, r[3] + margin_m) for r in no_fly
        )
        eps = 0.02
        self.corners = [
            (x, y)
            for z in self.zones
            for x, y in (
                (z[0] - eps, z[1] - eps),
                (z[2] + eps, z[1] - eps),
                (z[2] + eps, z[3] + eps),
                (z[0] - eps, z[3] + eps),
            )
            if not self.inside(x, y)
        ]

    def inside(self, x: float, y: float) -> bool:
        return any(z[0] < x < z[2] and z[1] < y < z[3] for z in self.zones)

    def clear(self, a: tuple[float, float], b: tuple[float, float]) -> bool:
        return not any(_segment_hits_rect(a, b, z) for z in self.zones)

    def path(self, a: tuple[float, float], b: tuple[float, float]) -> tuple[float, list[tuple[float, float]]]:
        """Length (m) and the corner waypoints (excluding a and b) of the shortest horizontal path a -> b."""
        if self.clear(a, b):
            return math.dist(a, b), []
        nodes = [a, b, *self.corners]
        dist = {0: 0.0}
        prev: dict[int, int] = {}
        heap = [(0.0, 0)]
        done: set[int] = set()
        while heap:
            d, i = heapq.heappop(heap)
            if i in done:
                continue
            done.add(i)
            if i == 1:
                break
            for j in range(1, len(nodes)):
                if j in done or not self.clear(nodes[i], nodes[j]):
                    continue
                nd = d + math.dist(nodes[i], nodes[j])
                if nd < dist.get(j, math.inf):
                    dist[j] = nd
                    prev[j] = i
                    heapq.heappush(heap, (nd, j))
        if 1 not in dist:
            raise ConfigError(f"no collision-free path from {a} to {b} around the no-fly zones")
        way: list[tuple[float, float]] = []
        k = prev[1]
        while k != 0:
            way.append(nodes[k])
            k = prev[k]
        return dist[1], way[::-1]


def distance_matrix(points: Sequence[XYZ], space: FlightSpace | None = None) -> NDArray[np.float64]:
    """(N, N) travel distances (m): horizontal shortest path plus vertical change."""
    space = space or FlightSpace()
    for p in points:
        if space.inside(p[0], p[1]):
            raise ConfigError(f"point {p} lies inside a no-fly zone")
    n = len(points)
    d = np.zeros((n, n))
    for i, j in itertools.combinations(range(n), 2):
        h, _ = space.path(points[i][:2], points[j][:2])
        d[i, j] = d[j, i] = h + abs(points[i][2] - points[j][2])
    return d


@dataclass(frozen=True)
class Tour:
    """Visiting ``order`` (indices into the candidate list) from the start and back; ``length_m`` in metres."""

    order: tuple[int, ...]
    length_m: float
    method: str


def _length(d: NDArray[np.float64], seq: Sequence[int]) -> float:
    return float(sum(d[a, b] for a, b in itertools.pairwise(seq)))


def nearest_first(start: XYZ, points: Sequence[XYZ], space: FlightSpace | None = None) -> Tour:
    """The seed's route: always the closest remaining point next, then back to the start."""
    d = distance_matrix([start, *points], space)
    left = set(range(1, len(points) + 1))
    seq = [0]
    while left:
        nxt = min(left, key=lambda j: (d[seq[-1], j], j))
        seq.append(nxt)
        left.remove(nxt)
    seq.append(0)
    return Tour(tuple(i - 1 for i in seq[1:-1]), _length(d, seq), "nearest_first")


def _held_karp(d: NDArray[np.float64]) -> list[int]:
    n = d.shape[0] - 1
    full = (1 << n) - 1
    cost: dict[tuple[int, int], tuple[float, int]] = {}
    for k in range(n):
        cost[(1 << k, k)] = (float(d[0, k + 1]), -1)
    for size in range(2, n + 1):
        for subset in itertools.combinations(range(n), size):
            mask = sum(1 << k for k in subset)
            for k in subset:
                prev_mask = mask & ~(1 << k)
                cost[(mask, k)] = min(
                    (cost[(prev_mask, m)][0] + float(d[m + 1, k + 1]), m) for m in subset if m != k
                )
    _, last = min((cost[(full, k)][0] + float(d[k + 1, 0]), k) for k in range(n))
    order = []
    mask = full
    k = last
    while k != -1:
        order.append(k + 1)
        mask, k = mask & ~(1 << k), cost[(mask, k)][1]
    return [0, *order[::-1], 0]


def _improve(d: NDArray[np.float64], seq: list[int]) -> list[int]:
    """2-opt and Or-opt (move a run of 1-3 points) until no improving move is left."""
    best = _length(d, seq)
    improved = True
    while improved:
        improved = False
        n = len(seq)
        for i in range(1, n - 2):
            for j in range(i + 1, n - 1):
                cand = seq[:i] + seq[i : j + 1][::-1] + seq[j + 1 :]
                length = _length(d, cand)
                if length < best - 1e-9:
                    seq, best, improved = cand, length, True
        for run in (1, 2, 3):
            for i in range(1, len(seq) - run):
                seg = seq[i : i + run]
                rest = seq[:i] + seq[i + run :]
                for j in range(1, len(rest)):
                    for s in (seg, seg[::-1]):
                        cand = rest[:j] + s + rest[j:]
                        length = _length(d, cand)
                        if length < best - 1e-9:
                            seq, best, improved = cand, length, True
                            break
                    else:
                        continue
                    break
    return seq


def plan_tour(
    start: XYZ, points: Sequence[XYZ], space: FlightSpace | None = None, exact_max: int = 9
) -> Tour:
    """A shortest (n <= ``exact_max``: exact) or near-shortest tour from ``start`` through ``points`` and back."""
    if not points:
        return Tour((), 0.0, "empty")
    d = distance_matrix([start, *points], space)
    if len(points) <= exact_max:
        seq, method = _held_karp(d), "exact"
    else:
        nn = nearest_first(start, points, space)
        seq, method = _improve(d, [0, *(i + 1 for i in nn.order), 0]), "2opt+oropt"
    return Tour(tuple(i - 1 for i in seq[1:-1]), _length(d, seq), method)
