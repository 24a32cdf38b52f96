"""Stored tracks: simplified to their corners, every dropped point within the tolerance of what is kept."""

from __future__ import annotations

import math

import numpy as np

from flexifly.mission.result import simplify_track


def _segment_distance(p: tuple[float, float], a: tuple[float, float], b: tuple[float, float]) -> float:
    ax, ay, bx, by = *a, *b
    dx, dy = bx - ax, by - ay
    ll = dx * dx + dy * dy
    t = 0.0 if ll == 0 else min(max(((p[0] - ax) * dx + (p[1] - ay) * dy) / ll, 0.0), 1.0)
    return math.hypot(p[0] - ax - t * dx, p[1] - ay - t * dy)


def test_track_keeps_corners_and_the_tolerance() -> None:
    rng = np.random.default_rng(0)
    # out along x, a hover with 3 mm jitter, up along y, and back over the same line (a return leg)
    legs = [np.linspace((0, 0), (3, 0), 60), np.full((40, 2), (3.0, 0.0)), np.linspace((3, 0), (3, 2), 40)]
    legs.append(np.linspace((3, 2), (3, 0.5), 30))
    track = np.vstack(legs) + rng.normal(0, 0.003, (170, 2))
    pts = [(float(x), float(y)) for x, y in track]
    kept = simplify_track(pts, 0.01)
    assert kept[0] == pts[0] and kept[-1] == pts[-1]
    assert 4 <= len(kept) < len(pts) / 3
    assert set(kept) <= set(pts)
    idx = [pts.index(k) for k in kept]
    assert idx == sorted(idx)
    for i, p in enumerate(pts):  # each dropped point is within 1 cm of the kept segment that spans it
        j = max(j for j in range(len(idx)) if idx[j] <= i)
        if idx[j] == i:
            continue
        assert _segment_distance(p, kept[j], kept[j + 1]) <= 0.01
    # the far corner (3, 2) and the turn back are kept
    assert min(math.hypot(x - 3, y - 2) for x, y in kept) < 0.02
    assert simplify_track(pts, 1e-9) == pts  # nothing is dropped at zero tolerance
    assert simplify_track(pts[:2]) == pts[:2] and simplify_track([]) == []
