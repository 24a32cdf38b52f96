"""The sensor kit's units (issue 21): the static grid's sensors carry per-unit accuracy errors like the drone's
modules, drawn from the world's ``unit_seed``, which a benchmark run draws once from its seed for all its trials."""

from __future__ import annotations

import numpy as np

from flexifly.bench.tasks import plan_units
from flexifly.bench.trials import kit_seed
from flexifly.drone.params import SENSOR_PARTS
from flexifly.sim.space import GridSensors, SimSpace
from flexifly.world.generator import make_trial
from flexifly.world.quantities import Quantity
from flexifly.world.world import World


def _grid(world: World, q: Quantity, seed: int = 0) -> GridSensors:
    """The sensor baseline's 3 x 3 grid at 1.2 m on ``world`` (the points the baseline puts its sensors at)."""
    b = world.scenario.bounds
    xs = np.linspace(b.x0, b.x1, 7)[1::2]
    ys = np.linspace(b.y0, b.y1, 7)[1::2]
    return GridSensors(world, q, np.array([[x, y, 1.2] for x in xs for y in ys]), seed)


def _errors(world: World, q: Quantity) -> np.ndarray:
    """Each grid sensor's error at its true value, noise averaged away (mean of many readings minus truth)."""
    g = _grid(world, q)
    truth = world.sample(q, g.points_m, 60.0)
    return np.mean([g.read(60.0) for _ in range(400)], axis=0) - truth


def test_grid_sensors_have_their_units_errors_within_the_datasheet_band() -> None:
    world = World.load("office", unit_seed=7)
    part = next(p for parts in SENSOR_PARTS.values() for p in parts if p.quantity is Quantity.TEMPERATURE)
    err = _errors(world, Quantity.TEMPERATURE)
    # the repeatability averages out over 400 readings (sigma / 20); what is left is each unit's own error
    assert np.all(np.abs(err) <= part.accuracy.offset_abs + 5 * part.noise_sigma / 20)
    assert np.ptp(err) > 10 * part.noise_sigma / 20  # units differ from each other, beyond the noise
    again = _errors(World.load("office", unit_seed=7), Quantity.TEMPERATURE)
    assert np.allclose(err, again, atol=5 * part.noise_sigma / 20)  # the same kit: the same units
    other = _errors(World.load("office", unit_seed=8), Quantity.TEMPERATURE)
    assert not np.allclose(err, other, atol=5 * part.noise_sigma / 20)  # another kit


def test_a_run_has_one_kit_for_all_its_trials_and_the_drone_gets_it() -> None:
    units = plan_units(2, ["find_phone", "sit_temperature"], ["flexifly", "sensor"], 3, ["office", "home"])
    assert {u.unit_seed for u in units} == {kit_seed(3)}
    assert kit_seed(3) != kit_seed(4)
    trial = make_trial("sit_temperature", units[0].seed, "office", "natural", unit_seed=kit_seed(3))
    assert trial.world.unit_seed == kit_seed(3)
    space = SimSpace.build(trial.world, seed=units[0].seed)
    assert space.drone._carrier.unit_seed == kit_seed(3)
