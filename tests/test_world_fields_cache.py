"""The light geometry cache: a camera's light grid sampled again gives exactly what the model computes afresh."""

from __future__ import annotations

import numpy as np
import pytest

from flexifly.world import Quantity, World, parse_scenario
from flexifly.world import fields as fields_module

SCENARIO = """
name: t
ceiling_m: 3.0
start_time: "07:30"
ambient: {temperature_c: 20.0, humidity_pct: 40.0, light_lux: 100.0, pm25_ugm3: 5.0, co2_ppm: 400.0, sun_lux: 60000}
rooms:
  - id: a
    box: [0, 0, 6, 8]
    windows: [{wall: east, from_m: 2, to_m: 5, sill_m: 0.8, head_m: 2.2}]
    doors: [{wall: west, from_m: 3, to_m: 4}]
  - id: b
    box: [6, 0, 12, 8]
    windows: [{wall: south, from_m: 7, to_m: 10, sill_m: 0.6, head_m: 2.4}]
sources:
  - {id: lamp, kind: lamp, at: [3, 4], z_m: 1.6, active: [{start_s: 100, stop_s: 700}]}
  - {id: lamp2, kind: lamp, at: [9, 3], z_m: 1.6}
"""


def grid(n: int = 40) -> np.ndarray:
    rng = np.random.default_rng(3)
    return np.column_stack([rng.uniform(0, 12, n * n), rng.uniform(0, 8, n * n), rng.uniform(0, 2.5, n * n)])


def test_cached_light_equals_the_uncached_model_bit_for_bit(monkeypatch: pytest.MonkeyPatch) -> None:
    pts = grid()
    times = (0.0, 150.0, 650.0, 900.0, 5400.0)  # a lamp off, on, on, off again; the sun moving
    cached = World(parse_scenario(SCENARIO)).fields
    got = [cached.sample(Quantity.LIGHT, pts, t) for t in times for _ in range(2)]  # second call: a cache hit
    assert len(cached._geometries) == 1
    monkeypatch.setattr(fields_module, "GEOMETRY_CACHE_MIN_POINTS", 10**9)  # every call computed afresh
    fresh = World(parse_scenario(SCENARIO)).fields
    want = [fresh.sample(Quantity.LIGHT, pts, t) for t in times for _ in range(2)]
    assert not fresh._geometries
    for a, b in zip(got, want, strict=True):
        assert a.tobytes() == b.tobytes()
    assert len({a.tobytes() for a in got}) == len(times)  # the light does change over time


def test_cache_is_keyed_by_the_points_and_not_aliased_to_caller_arrays() -> None:
    f = World(parse_scenario(SCENARIO)).fields
    pts = grid()
    original = pts.copy()
    first = f.sample(Quantity.LIGHT, pts, 300.0)
    reference = first.copy()
    first[:] = -1.0  # the caller owns the result
    pts[:, 2] += 0.5  # and the points: moved points are a new point set
    moved = f.sample(Quantity.LIGHT, pts, 300.0)
    assert not np.array_equal(moved, reference)
    again = f.sample(Quantity.LIGHT, original, 300.0)
    assert again.tobytes() == reference.tobytes()
    assert len(f._geometries) == 2


def test_small_point_sets_are_not_kept() -> None:
    f = World(parse_scenario(SCENARIO)).fields
    for i in range(30):
        f.sample(Quantity.LIGHT, np.array([[1.0 + 0.1 * i, 2.0, 1.0]] * 5), 10.0)
    assert not f._geometries
