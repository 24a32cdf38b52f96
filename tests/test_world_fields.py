"""Field physics: fall-off from sources, decay after a source stops, superposition, humidity coupling, light."""

from __future__ import annotations

import numpy as np
import pytest

from flexifly.world import Quantity, World, parse_scenario

BASE = """
name: t
ceiling_m: 3.0
start_time: "{start}"
ambient: {{temperature_c: 20.0, humidity_pct: 40.0, light_lux: 100.0, pm25_ugm3: 5.0, co2_ppm: 400.0, sun_lux: {sun}}}
rooms:
  - id: r
    box: [0, 0, 10, 10]
    windows: [{{wall: south, from_m: 4, to_m: 6, sill_m: 0.8, head_m: 2.2}}]
sources:
{sources}
"""


def world(sources: str, start: str = "12:00", sun: float = 0.0) -> World:
    return World(parse_scenario(BASE.format(sources=sources, start=start, sun=sun)))


def line(x0: float, x1: float, n: int = 6, y: float = 5.0, z: float = 1.0) -> np.ndarray:
    return np.column_stack([np.linspace(x0, x1, n), np.full(n, y), np.full(n, z)])


@pytest.mark.parametrize(
    ("kind", "q"),
    [("heater", Quantity.TEMPERATURE), ("humidifier", Quantity.HUMIDITY), ("burning_food", Quantity.PM25)],
)
def test_values_fall_off_with_distance_from_a_source(kind: str, q: Quantity) -> None:
    w = world(f"  - {{id: s, kind: {kind}, at: [2, 5], z_m: 1.0}}")
    excess = w.fields.excess(q, line(2.3, 8.0), 0.0)
    assert np.all(np.diff(excess) < 0), excess
    assert excess[0] > 2 * excess[-1] > 0
    # the total reading stands out from ambient and its small drift near the source
    values = w.sample(q, line(2.3, 8.0), 0.0)
    assert values[0] > values[-1] + 0.5


def test_a_stopped_source_decays_back_towards_ambient() -> None:
    w = world("  - {id: s, kind: burning_food, at: [5, 5], z_m: 1.0, active: [{start_s: 0, stop_s: 60}]}")
    p = np.array([[5.5, 5.0, 1.0]])
    series = [float(w.sample(Quantity.PM25, p, t)[0]) for t in (0.0, 30.0, 60.0, 120.0, 600.0, 3000.0)]
    assert series[0] == pytest.approx(w.sample(Quantity.PM25, p, -1.0)[0], abs=1.0)
    assert series[1] < series[2]  # builds up while on
    assert series[3] < series[2] and series[4] < series[3] and series[5] < series[4]  # decays after it stops
    assert series[5] - 5.0 < 0.2 * (series[2] - 5.0)


def test_sources_superpose() -> None:
    a = world("  - {id: a, kind: heater, at: [3, 5]}")
    b = world("  - {id: b, kind: heater, at: [7, 5]}")
    ab = world("  - {id: a, kind: heater, at: [3, 5]}\n  - {id: b, kind: heater, at: [7, 5]}")
    none = world("  []")
    pts = line(1, 9, 9)
    q = Quantity.TEMPERATURE
    excess = a.sample(q, pts, 0) + b.sample(q, pts, 0) - 2 * none.sample(q, pts, 0)
    np.testing.assert_allclose(ab.sample(q, pts, 0) - none.sample(q, pts, 0), excess, rtol=1e-9, atol=1e-9)


def test_event_switches_a_source_on_at_its_time() -> None:
    w = World(
        parse_scenario(
            BASE.format(start="12:00", sun=0.0, sources="  - {id: spill, kind: spill, at: [5, 5]}")
            + "events: [{at_s: 40, source: spill, action: start}]\n"
        )
    )
    p = np.array([[5.3, 5.0, 0.3]])
    assert w.sample(Quantity.ALCOHOL, p, 39.0)[0] == pytest.approx(0.0, abs=1e-9)
    assert w.sample(Quantity.ALCOHOL, p, 60.0)[0] > 5.0
    assert w.sample(Quantity.ALCOHOL, p, 6000.0)[0] < w.sample(Quantity.ALCOHOL, p, 300.0)[0]


def test_heater_dries_the_air_around_it() -> None:
    w = world("  - {id: s, kind: heater, at: [5, 5], z_m: 1.0}")
    near, far = w.sample(Quantity.HUMIDITY, np.array([[5.4, 5, 1.0], [9.5, 9.5, 1.0]]), 0.0)
    assert near < far - 1.0


def test_lamp_light_follows_inverse_square_and_sun_enters_windows() -> None:
    w = world("  - {id: l, kind: floor_lamp, at: [5, 5]}")
    pts = np.array([[5.0, 5.0, 0.7], [5.0, 5.0, 0.7 - 0.5]])  # 1.0 m and 1.5 m below the lamp head (1.7 m)
    e = w.sample(Quantity.LIGHT, pts, 0.0) - world("  []").sample(Quantity.LIGHT, pts, 0.0)
    assert e[0] / e[1] == pytest.approx(1.5**2, rel=0.05)
    sunny = world("  []", start="12:00", sun=70000.0)
    direction, elevation = sunny.fields.sun(0.0)
    assert elevation > 40 and direction[1] < -0.6  # noon sun due south
    # the floor patch behind the south window is sunlit, a point beside it is not
    lit, shade = sunny.sample(Quantity.LIGHT, np.array([[5.0, 1.5, 0.0], [9.0, 1.5, 0.0]]), 0.0)
    assert lit > 10 * shade
