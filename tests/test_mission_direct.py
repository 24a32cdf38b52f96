"""Straight flights between points when they are safe, the cruise height when not, and budgets from the settling
rule (so a 9-seat temperature task is one sortie)."""

from __future__ import annotations

import numpy as np
import pytest

from flexifly.drone.base import PadPose
from flexifly.drone.modules import get_module
from flexifly.drone.sim import SimDrone
from flexifly.drone.station.sim import SimStation
from flexifly.errors import ConfigError
from flexifly.mission.executor import MissionExecutor
from flexifly.mission.obstacles import Obstacle, plan_obstacles, segment_clear
from flexifly.mission.plan import FlightModel, plan_mission
from flexifly.mission.result import FinalState, Leg, LegKind, MissionStatus, Target
from flexifly.mission.settle import SettleRule
from flexifly.world.plan import FloorPlan
from flexifly.world.quantities import Quantity
from flexifly.world.scenario import load_scenario

PAD = PadPose(0.5, 0.5, 0.3)


class Flat:
    def sample(self, quantity: Quantity, points_m: np.ndarray, t_s: float) -> np.ndarray:
        return np.full(len(np.atleast_2d(points_m)), 300.0 if quantity is Quantity.LIGHT else 21.0)


def _fly(targets, obstacles, seed=0):
    drone = SimDrone(PAD, Flat(), seed=seed)
    station = SimStation(PAD, "grooved", seed=seed)
    plan = plan_mission([Leg("light", LegKind.SENSE, targets, (Quantity.LIGHT,))], PAD, obstacles=obstacles)
    res = MissionExecutor(drone, station).run(plan)
    assert res.status is MissionStatus.COMPLETED and res.final_state is FinalState.DOCKED
    first = min(t for t, *_ in drone.path_true if t >= res.points[0].arrived.t_s)
    last = res.points[-1].arrived.t_s
    between = [z for t, _, _, z in drone.path_true if first <= t <= last]
    return res, max(between)


def test_segment_clear_uses_the_lower_end_and_the_margins() -> None:
    table = Obstacle(2.0, 1.0, 3.0, 2.0, 0.75, "table")
    assert segment_clear((1.0, 1.5, 1.1), (4.0, 1.5, 1.1), [table])  # 0.35 m above the top
    assert not segment_clear((1.0, 1.5, 1.0), (4.0, 1.5, 1.1), [table])  # the low end is only 0.25 m above
    assert not segment_clear((1.0, 0.8, 0.9), (4.0, 0.8, 0.9), [table])  # 0.2 m beside: inside the margin
    assert segment_clear((1.0, 0.5, 0.9), (4.0, 0.5, 0.9), [table])  # 0.5 m beside


def test_a_climbing_segment_counts_its_height_over_the_obstacle_less_the_tracking_lag() -> None:
    """From 0.6 m up to 2.0 m over 4 m: over the table's grown footprint it is >= 1.195 m high, 1.095 m with the
    0.1 m lag, above the 1.05 m bar; the lower end alone (the old rule) is below it."""
    table = Obstacle(2.0, 1.0, 3.0, 2.0, 0.75, "table")
    low, high = (0.0, 1.5, 0.6), (4.0, 1.5, 2.0)
    assert segment_clear(low, high, [table]) and segment_clear(high, low, [table])
    assert not segment_clear(low, high, [table], tracking_z_m=0.2)  # a worse tracker: 0.995 m
    assert not segment_clear(low, (4.0, 1.5, 1.6), [table])  # a shallower climb: 0.925 m with the lag
    assert not segment_clear((1.9, 1.5, 0.6), high, [table])  # starting over the margin, at 0.6 m


def test_two_points_over_one_sofa_are_flown_straight_but_not_through_a_cabinet() -> None:
    """Ends hovering over an obstacle, above its top, accept their own height over it; nothing lower."""
    sofa = Obstacle(1.0, 1.0, 3.0, 2.0, 0.85)  # backrest top
    seat_a, seat_b = (1.5, 1.5, 1.05), (2.5, 1.5, 1.05)  # 0.2 m above the top: under the 0.3 m clearance
    assert segment_clear(seat_a, seat_b, [sofa])
    assert not segment_clear(seat_a, (4.5, 1.5, 0.95), [sofa])  # off it, lower than the seat over it
    assert segment_clear(seat_a, (4.5, 1.5, 1.05), [sofa])  # off the sofa at the same height
    assert not segment_clear(
        (0.0, 1.5, 1.05), (4.5, 1.5, 1.05), [sofa]
    )  # neither end over it: full clearance
    cabinet = Obstacle(1.0, 1.0, 1.5, 1.5, 2.0)
    beside = (0.8, 1.2, 1.0)  # within the margin, below the top: accepts nothing
    assert not segment_clear(beside, (3.0, 1.2, 1.0), [cabinet])
    with pytest.raises(ConfigError, match="footprint"):
        Obstacle(1.0, 1.0, 0.5, 2.0, 1.0)


def test_plan_obstacles_have_furniture_and_the_people_seen() -> None:
    plan = FloorPlan.from_scenario(load_scenario("office"))
    obs = plan_obstacles(plan)
    assert len(obs) == len(plan.furniture)  # the plan says where nobody is
    assert all(o.top_m > 0 and o.x0 < o.x1 for o in obs)
    seen = plan_obstacles(plan, [(2.0, 3.0, "sitting")])
    assert len(seen) == len(plan.furniture) + 1 and seen[-1].top_m == pytest.approx(1.4)


def test_points_below_cruise_fly_straight_only_when_known_clear() -> None:
    ts = (Target("a", 1.5, 1.5, 1.0), Target("b", 3.5, 1.5, 1.0))
    _, high_unknown = _fly(ts, None)
    assert high_unknown == pytest.approx(1.2, abs=0.06)  # obstacles unknown: via the cruise height
    res, high_clear = _fly(ts, ())
    assert high_clear < 1.1  # nothing in the way: straight at 1.0 m
    desk = Obstacle(2.2, 1.0, 2.8, 2.0, 0.9, "desk")  # top 0.9 m: 1.0 m is not 0.3 m above it
    _, high_blocked = _fly(ts, (desk,))
    assert high_blocked == pytest.approx(1.2, abs=0.06)
    readings = [r.value for p in res.points for r in p.readings]
    # the BH1750 unit reads within its ±20 % accuracy (plus noise and the settling fit), alike at both points
    assert readings == pytest.approx([300.0, 300.0], abs=0.2 * 300.0 + 15.0)
    assert readings[0] == pytest.approx(readings[1], rel=0.03)


def test_points_above_cruise_fly_straight_without_obstacle_knowledge() -> None:
    drone = SimDrone(PAD, Flat(), seed=2, renderer=lambda v: np.zeros((v.height_px, v.width_px, 3), np.uint8))
    drone.connector.attach(get_module("camera"), 0.0, 1.0, None)
    station = SimStation(PAD, "grooved", seed=2)
    station.dock(drone)
    ts = tuple(Target(f"t{i}", 1.5 + 0.8 * i, 2.0, 1.9) for i in range(4))
    plan = plan_mission([Leg("look", LegKind.IMAGE, ts)], PAD, attached="camera")
    res = MissionExecutor(drone, station).run(plan)
    assert res.status is MissionStatus.COMPLETED
    t0, t1 = res.points[0].arrived.t_s, res.points[-1].arrived.t_s
    assert min(z for t, _, _, z in drone.path_true if t0 <= t <= t1) > 1.8  # never back down to 1.2 m


def test_budget_uses_the_settling_rule_so_nine_seats_are_one_sortie() -> None:
    model = FlightModel()
    tm = get_module("temp_moisture")
    assert model.dwell_s(tm, (Quantity.TEMPERATURE,)) == pytest.approx(
        1.0 + model.settle_margin_s
    )  # tau/2 = 1 s (3 readings at 4 Hz take 0.75 s)
    assert model.dwell_s(tm, (Quantity.HUMIDITY,)) == pytest.approx(4.0 + model.settle_margin_s)
    assert model.dwell_s(tm) == model.dwell_s(tm, (Quantity.HUMIDITY,))
    assert SettleRule().earliest_s(0.12, 0.2) == pytest.approx(0.6)
    seats = tuple(Target(f"s{i}", 1.0 + 0.9 * (i % 3), 1.0 + 0.9 * (i // 3), 1.05) for i in range(9))
    plan = plan_mission([Leg("warm", LegKind.SENSE, seats, (Quantity.TEMPERATURE,))], PAD)
    assert len(plan.stages[0].sorties) == 1
