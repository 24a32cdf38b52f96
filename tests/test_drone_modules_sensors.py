"""Module catalogue, battery and sensor models."""

from __future__ import annotations

import math

import numpy as np
import pytest

from flexifly.drone import battery
from flexifly.drone.battery import Battery, calibrated_capacity_ah
from flexifly.drone.modules import CATALOGUE, DRONE_ONLY, get_module, module_by_id, module_for_quantity
from flexifly.drone.params import DEFAULT_PARAMS, SENSOR_PARTS
from flexifly.drone.sensors import AirState, SimSensor
from flexifly.errors import ConfigError
from flexifly.world.quantities import Quantity

SEED_TABLE = {  # name: (module mass g, flight time s, drone power W, module power W, cost $)
    "drone_only": (0.0, 227, 195.4, 0.0, 344),
    "pm25": (67.2, 196, 226.0, 0.29, 40),
    "temp_moisture": (27.6, 223, 198.8, 3.3e-6, 12),
    "light": (28.1, 223, 199.3, 0.010, 10),
    "co2": (28.1, 222, 199.8, 0.086, 16),
    "alcohol": (31.5, 219, 201.7, 0.75, 8),
    "actuator": (50.1, 188, 235.1, 1.22, 7),
}


def test_catalogue_matches_seed_table() -> None:
    for name, row in SEED_TABLE.items():
        m = get_module(name)
        assert (
            m.module_mass_g,
            m.flight_time_s,
            m.drone_power_w,
            m.module_power_w,
            m.cost_usd,
        ) == pytest.approx(row)
    assert get_module("pm25").total_mass_g == pytest.approx(411.9)
    assert DRONE_ONLY.total_mass_g == pytest.approx(344.7)
    assert "camera" in CATALOGUE and "estimate" in CATALOGUE["camera"].source


def test_identities_unique_and_quantities() -> None:
    ids = [m.module_id for m in CATALOGUE.values()]
    assert len(set(ids)) == len(ids)
    for m in CATALOGUE.values():
        assert module_by_id(m.module_id) is m
    assert module_by_id(0xFFFF) is None
    tm = module_for_quantity(Quantity.HUMIDITY)
    assert tm is module_for_quantity(Quantity.TEMPERATURE) and tm.name == "temp_moisture"
    with pytest.raises(ConfigError, match="known"):
        get_module("laser")


def test_battery_derivation_gives_seed_flight_times() -> None:
    cap = calibrated_capacity_ah(DEFAULT_PARAMS.battery)
    assert 0.8 < cap < 0.95  # close to the seed's 850 mAh label
    for name, (_, t_seed, p, pm, _) in SEED_TABLE.items():
        t = Battery().endurance_s(p + pm)
        assert abs(t / t_seed - 1) < 0.05, name


def test_battery_sags_under_load() -> None:
    b = Battery()
    rest = b.state().voltage_v
    loaded = b.draw(235.0, 0.1).voltage_v
    assert rest - loaded > 0.5
    with pytest.raises(ConfigError):
        Battery(soc=1.5)


def _step_response(part_name: str, index: int, before: float, after: float, t_end: float) -> list:
    part = SENSOR_PARTS[part_name][index]
    mq3 = DEFAULT_PARAMS.mq3 if part_name == "MQ-3" else None
    s = SimSensor(part, np.random.default_rng(0), powered_at_s=-1000.0, mq3=mq3)
    s.expose(0.0, before)
    out = []
    for k in range(1, int(t_end / 0.02) + 1):
        r = s.expose(k * 0.02, after)
        if r is not None:
            out.append(r)
    return out


def test_scd4x_is_slow_and_humidity_lags() -> None:
    co2 = _step_response("SCD4x", 0, 450.0, 1450.0, 60.0)
    assert co2[1].t_s - co2[0].t_s == pytest.approx(5.0, abs=0.05)
    at_tau = next(r for r in co2 if abs(r.t_s - 60.0) < 0.1)
    assert 1450 - at_tau.value == pytest.approx(1000 * np.exp(-1), abs=40)  # 63 % after tau = 60 s
    hum = _step_response("SHT3x", 1, 40.0, 60.0, 8.0)
    assert hum[-1].value == pytest.approx(60 - 20 * np.exp(-1), abs=0.5)
    temp = _step_response("SHT3x", 0, 20.0, 25.0, 12.0)
    # settled after 6 tau: the last readings average 25 °C (each has the part's 0.04 °C repeatability noise)
    assert np.mean([r.value for r in temp[-8:]]) == pytest.approx(25.0, abs=0.05)
    assert all(abs(r.value * 100 - round(r.value * 100)) < 1e-6 for r in temp)  # 0.01 °C resolution


def test_mq3_warms_up_and_reads_through_adc() -> None:
    part = SENSOR_PARTS["MQ-3"][0]
    s = SimSensor(part, np.random.default_rng(1), powered_at_s=0.0, mq3=DEFAULT_PARAMS.mq3)
    readings = [r for k in range(1, 6000) if (r := s.expose(k * 0.02, 50.0)) is not None]
    cold = readings[0]
    warm = readings[-1]
    assert not cold.valid and warm.valid
    assert cold.value > warm.value * 2  # a cold heater reads low resistance -> high apparent ppm
    assert warm.value == pytest.approx(50.0, rel=0.05)


def test_pms5003_readings_are_flagged_until_its_fan_has_run_30_s() -> None:
    """The PMS5003's datasheet: data are stable 30 s after wake-up (the fan must pull air through first); earlier
    readings are flagged invalid, later ones read the air (5 % noise, 1 µg/m³ steps, every second) - dry air here,
    so the particles do not grow by water uptake."""
    part = SENSOR_PARTS["PMS5003"][0]
    s = SimSensor(part, np.random.default_rng(2), powered_at_s=10.0)
    s.air = AirState(20.0, 0.0)
    readings = [r for k in range(1, 4000) if (r := s.expose(10.0 + k * 0.02, 35.0)) is not None]
    early = [r for r in readings if r.t_s < 10.0 + part.warmup_s]
    late = [r for r in readings if r.t_s >= 10.0 + part.warmup_s + 5 * part.tau_s]
    assert early and late and not any(r.valid for r in early) and all(r.valid for r in late)
    assert abs(float(np.median([r.value for r in late])) - 35.0) <= 2.0
    assert all(float(r.value).is_integer() for r in late)
    assert 0.8 <= float(np.median(np.diff([r.t_s for r in readings]))) <= 1.2


def test_light_range_and_resolution() -> None:
    rs = _step_response("BH1750", 0, 100.0, 80000.0, 2.0)
    assert rs[-1].value == 65535.0
    rs = _step_response("BH1750", 0, 100.0, 123.4, 2.0)
    assert all(float(r.value).is_integer() for r in rs)


@pytest.mark.parametrize(
    ("capacity_ah", "power_w", "dt_s", "until_s"),
    [
        (0.884, 195.4, 0.05, math.inf),
        (0.884, 50.0, 0.05, math.inf),
        (0.3, 195.4, 0.1, math.inf),
        (0.884, 195.4, 0.05, 100.0),
        (0.884, 900.0, 0.05, math.inf),
        (2.5, 120.0, 0.2, 500.0),
    ],
)
def test_constant_power_kernel_gives_the_python_loops_numbers(
    monkeypatch: pytest.MonkeyPatch, capacity_ah: float, power_w: float, dt_s: float, until_s: float
) -> None:
    """The compiled loop (numba) and the Python loop give bit-identical seconds, so results do not depend on
    whether numba is installed."""
    if not battery.HAVE_NUMBA:
        pytest.skip("numba kernels are turned off (FLEXIFLY_NUMBA=0)")
    p = DEFAULT_PARAMS.battery
    compiled = battery.simulate_constant_power(p, capacity_ah, power_w, dt_s, until_s)
    monkeypatch.setattr(battery, "HAVE_NUMBA", False)
    assert compiled == battery.simulate_constant_power(p, capacity_ah, power_w, dt_s, until_s)
