"""Routes, planning (merging, ordering, sorties) and the executor with its faults."""

from __future__ import annotations

import itertools
import json
import math
import subprocess
import sys

import numpy as np
import pytest

from flexifly.drone.base import DroneEventKind, MoveResult, PadPose
from flexifly.drone.modules import get_module
from flexifly.drone.sensors import Series
from flexifly.drone.sim import SimDrone
from flexifly.drone.station.base import SlotContent
from flexifly.drone.station.sim import SimStation
from flexifly.errors import ConfigError, HardwareError
from flexifly.mission.executor import MissionExecutor
from flexifly.mission.plan import (
    FlightModel,
    InfeasibleMissionError,
    first_sortie_needs_service,
    plan_mission,
)
from flexifly.mission.result import (
    FaultKind,
    FinalState,
    Leg,
    LegKind,
    MissionResult,
    MissionStatus,
    Objective,
    PointResult,
    PointStatus,
    SettledReading,
    Target,
)
from flexifly.mission.route import (
    FlightSpace,
    distance_matrix,
    nearest_first,
    plan_tour,
    solve_open_path,
    solve_tour,
)
from flexifly.mission.settle import TAU_SPAN, Race, fit_settled, plausible_range, sense_until_settled
from flexifly.world.quantities import UNITS, Quantity

PAD = PadPose(0.5, 0.5, 0.3)


class HotSpot:
    def sample(self, quantity: Quantity, points_m: np.ndarray, t_s: float) -> np.ndarray:
        p = np.asarray(points_m, dtype=float)
        g = np.exp(-((p[:, 0] - 3.0) ** 2 + (p[:, 1] - 2.0) ** 2) / (2 * 0.5**2))
        base, peak = {
            Quantity.TEMPERATURE: (21.0, 6.0),
            Quantity.HUMIDITY: (40.0, 20.0),
            Quantity.LIGHT: (300.0, 700.0),
        }.get(quantity, (0.0, 10.0))
        return base + peak * g


def test_exact_tour_is_optimal_and_beats_nearest_first() -> None:
    rng = np.random.default_rng(1)
    start = (0.0, 0.0, 1.0)
    better = 0
    for _ in range(6):
        pts = [(float(rng.uniform(0, 8)), float(rng.uniform(0, 6)), 1.0) for _ in range(6)]
        tour = plan_tour(start, pts)
        d = distance_matrix([start, *pts])
        brute = min(
            sum(d[a, b] for a, b in itertools.pairwise([0, *perm, 0]))
            for perm in itertools.permutations(range(1, 7))
        )
        assert tour.length_m == pytest.approx(brute)
        nn = nearest_first(start, pts)
        assert tour.length_m <= nn.length_m + 1e-9
        better += tour.length_m < nn.length_m - 1e-6
    assert better >= 1
    big = [(float(rng.uniform(0, 8)), float(rng.uniform(0, 6)), 1.0) for _ in range(20)]
    assert plan_tour(start, big).length_m < 0.95 * nearest_first(start, big).length_m


def test_open_path_is_the_shortest_way_to_a_last_point() -> None:
    """The shortest path from the start through every point, ending anywhere (brute force agrees); never longer
    than the closed optimum's way to its last point."""
    rng = np.random.default_rng(7)
    start = (0.0, 0.0, 1.0)
    shorter = 0
    for _ in range(6):
        pts = [(float(rng.uniform(0, 8)), float(rng.uniform(0, 6)), 1.0) for _ in range(6)]
        d = distance_matrix([start, *pts])
        seq = solve_open_path(d)
        assert seq is not None and seq[0] == 0 and seq[-1] == 0 and sorted(seq[1:-1]) == list(range(1, 7))
        path = sum(d[a, b] for a, b in itertools.pairwise(seq[:-1]))
        brute = min(
            sum(d[a, b] for a, b in itertools.pairwise([0, *perm]))
            for perm in itertools.permutations(range(1, 7))
        )
        assert path == pytest.approx(brute)
        tour, _ = solve_tour(d)
        closed_path = sum(d[a, b] for a, b in itertools.pairwise(tour[:-1]))
        assert path <= closed_path + 1e-9
        shorter += path < closed_path - 1e-6
    assert shorter >= 1
    assert solve_open_path(np.zeros((20, 20)), exact_max=12) is None


def test_a_parked_plan_flies_the_shortest_round_trip_in_the_direction_that_answers_sooner() -> None:
    """With the answer at the last point (``open_end``) the sortie is still the shortest round trip (the battery
    a command draws is the whole flight's, the way back included), flown in whichever direction reaches its last
    point sooner: never a longer flight than the closed plan, never a later answer than the closed plan's."""
    rng = np.random.default_rng(11)
    pad = (PAD.x_m, PAD.y_m, 1.2)

    def to_last(plan) -> float:
        order = [pad, *((t.x_m, t.y_m, 1.2) for t in plan.stages[0].sorties[0].targets)]
        return sum(np.hypot(a[0] - b[0], a[1] - b[1]) for a, b in itertools.pairwise(order))

    turned = 0
    for k in range(6):
        pts = [(float(rng.uniform(0, 8)), float(rng.uniform(0, 6))) for _ in range(6)]
        ts = tuple(Target(f"p{k}_{i}", x, y) for i, (x, y) in enumerate(pts))
        legs = [Leg("light", LegKind.SENSE, ts, (Quantity.LIGHT,))]
        open_plan = plan_mission(legs, PAD, "light", open_end=True)
        closed_plan = plan_mission(legs, PAD, "light")
        (opened,) = open_plan.stages[0].sorties
        (closed,) = closed_plan.stages[0].sorties
        assert opened.length_m == pytest.approx(closed.length_m)
        assert to_last(open_plan) <= to_last(closed_plan) + 1e-9
        turned += to_last(open_plan) < to_last(closed_plan) - 1e-6
        assert {t.id for t in opened.targets} == {t.id for t in ts}
    assert turned >= 1  # the direction matters on some of them


def test_no_fly_zone_detour() -> None:
    space = FlightSpace([(2.0, 0.0, 3.0, 4.0)], margin_m=0.2)
    length, corners = space.path((1.0, 2.0), (4.0, 2.0))
    assert corners and length > 3.0
    for a, b in itertools.pairwise([(1.0, 2.0), *corners, (4.0, 2.0)]):
        assert space.clear(a, b)
    with pytest.raises(Exception, match="no-fly"):
        distance_matrix([(2.5, 1.0, 1.0), (0.0, 0.0, 1.0)], space)


def test_plan_merges_temperature_and_humidity_and_minimises_swaps() -> None:
    ts = tuple(Target(f"p{i}", 1.0 + i, 2.0) for i in range(3))
    legs = [
        Leg("temp", LegKind.SENSE, ts, (Quantity.TEMPERATURE,)),
        Leg("light", LegKind.SENSE, ts, (Quantity.LIGHT,)),
        Leg("hum", LegKind.SENSE, ts, (Quantity.HUMIDITY,)),
    ]
    plan = plan_mission(legs, PAD, attached="light")
    assert [s.module for s in plan.stages] == ["light", "temp_moisture"]
    assert plan.swaps == 1
    assert set(plan.stages[1].quantities()) == {Quantity.TEMPERATURE, Quantity.HUMIDITY}
    assert sum(len(s.targets) for s in plan.stages[1].sorties) == 3  # each point once for both quantities
    drop = Leg("drop", LegKind.DROP, (Target("d", 2.0, 2.0, 0.0),), payload="snack", after=("hum",))
    plan = plan_mission([drop, *legs], PAD, attached="light")
    assert plan.stages[-1].module == "actuator"


def test_long_mission_splits_into_sorties_and_far_point_is_refused() -> None:
    ts = tuple(Target(f"p{i}", 1.0 + (i % 6), 1.0 + i // 6) for i in range(18))
    plan = plan_mission([Leg("co2", LegKind.SENSE, ts, (Quantity.CO2,))], PAD)
    assert len(plan.stages[0].sorties) > 1
    far = (Target("far", 200.0, 0.0),)
    with pytest.raises(InfeasibleMissionError, match="far"):
        plan_mission([Leg("t", LegKind.SENSE, far, (Quantity.TEMPERATURE,))], PAD)
    with pytest.raises(Exception, match="targets"):
        Leg("empty", LegKind.SENSE, (), (Quantity.LIGHT,))


def test_fit_extrapolates_first_order_response() -> None:
    t = np.arange(0.5, 6.0, 0.5)
    y = 60 - 20 * np.exp(-t / 8.0)
    fit = fit_settled(Series(Quantity.HUMIDITY, "% RH", "SHT3x", tuple(t), tuple(y)), 0.0, 8.0, 0.05)
    assert fit is not None and fit.value == pytest.approx(60.0, abs=0.2)


def _run(legs, seed=0, **drone_kw):
    drone = SimDrone(PAD, HotSpot(), seed=seed, **drone_kw)
    station = SimStation(PAD, "grooved", seed=seed)
    plan = plan_mission(legs, PAD, None)
    return MissionExecutor(drone, station).run(plan), drone


def test_sense_sense_drop_mission_completes() -> None:
    ts = (Target("hot", 3.0, 2.0), Target("cool", 1.5, 3.0))
    legs = [
        Leg("temp", LegKind.SENSE, ts, (Quantity.TEMPERATURE,)),
        Leg("hum", LegKind.SENSE, ts, (Quantity.HUMIDITY,)),
        Leg("drop", LegKind.DROP, (Target("d", 3.0, 2.0, 0.0),), payload="snack", after=("temp",)),
    ]
    res, drone = _run(legs)
    assert res.status is MissionStatus.COMPLETED and res.final_state is FinalState.DOCKED
    hot = next(p for p in res.points if p.target.id == "hot" and p.kind is LegKind.SENSE)
    values = {r.quantity: r for r in hot.readings}
    assert values[Quantity.TEMPERATURE].value > 26.0 and values[Quantity.HUMIDITY].value > 55.0
    assert all(r.settled and r.dwell_s < 30.0 for r in hot.readings)
    (x, y) = drone.carrier.drops_true_xy[0]
    assert np.hypot(x - 3.0, y - 2.0) < 0.15
    assert [s.requested for s in res.swaps] == ["temp_moisture", "actuator"]


def test_lost_localisation_holds_then_lands_and_keeps_data() -> None:
    ts = (Target("a", 1.5, 1.5), Target("b", 5.0, 1.5))
    res, drone = _run([Leg("light", LegKind.SENSE, ts, (Quantity.LIGHT,))], coverage=[(0.0, 0.0, 3.0, 3.0)])
    assert res.final_state is FinalState.LANDED_AWAY and res.status is MissionStatus.ABORTED
    assert any(f.kind is FaultKind.LOST_LOCALISATION for f in res.faults)
    done = res.done()
    assert [p.target.id for p in done] == ["a"] and done[0].readings
    assert not drone.flying
    assert any(p.target.id == "b" and p.status is PointStatus.SKIPPED for p in res.points)


def _occluded(t_lost_s: float, t_back_s: float = math.inf):
    """A localiser factory whose camera fixes stop from ``t_lost_s`` to ``t_back_s`` (simulated s)."""
    from flexifly.drone.localization import SimCameraLocalizer
    from flexifly.drone.params import DEFAULT_PARAMS

    def build(truth):
        inner = SimCameraLocalizer(truth, None, DEFAULT_PARAMS.localization, 9)

        class Occluded:
            def estimate(self, t: float):
                return None if t_lost_s <= t < t_back_s else inner.estimate(t)

        return Occluded()

    return build


def test_localisation_lost_briefly_holds_then_carries_on() -> None:
    """Fixes gone for 2 s mid-hop (somebody walks under a camera): the drone holds, the fixes return, the mission
    completes docked with the hold on record."""
    ts = (Target("a", 3.0, 2.0), Target("b", 5.0, 3.0))
    drone = SimDrone(PAD, HotSpot(), localizer=_occluded(12.0, 14.0), seed=1)
    legs = [Leg("light", LegKind.SENSE, ts, (Quantity.LIGHT,))]
    res = MissionExecutor(drone, SimStation(PAD, "grooved", seed=1)).run(plan_mission(legs, PAD))
    assert [f.kind for f in res.faults] == [FaultKind.LOST_LOCALISATION] and 12.0 <= res.faults[0].t_s <= 14.0
    assert res.status is MissionStatus.COMPLETED and res.final_state is FinalState.DOCKED
    assert [p.target.id for p in res.done()] == ["a", "b"] and not drone.flying


class _WarnsAsFixesReturn(SimDrone):
    """Reports its (one) low-battery warning on the hover in which the camera fixes are back (from 14 s)."""

    warned = False

    def hover(self, duration_s: float) -> MoveResult:
        res = super().hover(duration_s)
        if not self.warned and self.clock.now_s() >= 14.0 and self.pose().localised:
            self.warned = True
            return MoveResult(res.arrived, res.pose, res.duration_s, DroneEventKind.LOW_BATTERY)
        return res


def test_a_low_battery_warning_as_localisation_comes_back_still_sends_the_drone_home() -> None:
    """The warning fires once: the hold that sees it together with the returning fix goes home with it (it
    would otherwise be lost and the sortie carry on to the cut-out)."""
    ts = (Target("a", 3.0, 2.0), Target("b", 5.0, 3.0))
    drone = _WarnsAsFixesReturn(PAD, HotSpot(), localizer=_occluded(12.0, 14.0), seed=1)
    legs = [Leg("light", LegKind.SENSE, ts, (Quantity.LIGHT,))]
    res = MissionExecutor(drone, SimStation(PAD, "grooved", seed=1)).run(plan_mission(legs, PAD))
    assert [f.kind for f in res.faults] == [FaultKind.LOST_LOCALISATION, FaultKind.LOW_BATTERY]
    assert res.sorties == 2 and res.battery_services and res.status is MissionStatus.COMPLETED


@pytest.mark.parametrize("warned_before", [False, True])
def test_a_battery_running_out_during_a_hold_lands_or_is_reported_down(warned_before: bool) -> None:
    """Holding for localisation on a weak battery: the low-battery warning lands it where it is (it cannot find
    its way home); if the warning was already given, the cut-out is reported as one (final state down, a
    battery fault), not as a safe landing with a point failed for 'not flying' (both happened before)."""
    from flexifly.mission.executor import ExecutorConfig

    drone = SimDrone(PAD, HotSpot(), localizer=_occluded(12.0), seed=1, battery_soc=0.4)
    if warned_before:
        drone._low_sent = True  # the sim's latch: this pack has warned already (a return cut short, say)
    legs = [Leg("light", LegKind.SENSE, (Target("a", 3.0, 2.0),), (Quantity.LIGHT,))]
    config = ExecutorConfig(hold_on_lost_s=600.0)
    res = MissionExecutor(drone, SimStation(PAD, "grooved", seed=1), config=config).run(
        plan_mission(legs, PAD)
    )
    kinds = [f.kind for f in res.faults]
    assert kinds[0] is FaultKind.LOST_LOCALISATION and not drone.flying
    assert res.status is MissionStatus.ABORTED
    assert all(p.note != "drone is not flying (call take_off())" for p in res.points)
    if warned_before:
        assert res.final_state is FinalState.DOWN and FaultKind.BATTERY_DEPLETED in kinds
    else:
        assert res.final_state is FinalState.LANDED_AWAY and kinds[-1] is FaultKind.LOW_BATTERY
        assert not drone.battery().depleted


@pytest.mark.parametrize(
    ("fails", "state"), [("swap_module", FinalState.DOCKED), ("dock", FinalState.ON_PAD_UNSEATED)]
)
def test_a_station_that_raises_on_a_swap_or_a_dock_ends_the_mission_on_the_pad(
    fails: str, state: FinalState
) -> None:
    """The station's own error is named (what it was doing) and the mission ends where the drone is: seated
    for a swap; on the pad but not known to be seated when checking the funnel failed."""

    class Failing(SimStation):
        pass

    def broken(*args, **kwargs):  # type: ignore[no-untyped-def]
        raise HardwareError("Marlin did not answer 'G1' within 30 s")

    setattr(Failing, fails, broken)
    legs = [Leg("co2", LegKind.SENSE, (Target("a", 2.0, 2.0),), (Quantity.CO2,))]
    drone = SimDrone(PAD, HotSpot(), seed=2)
    res = MissionExecutor(drone, Failing(PAD, "grooved", seed=2)).run(plan_mission(legs, PAD))
    assert res.status is MissionStatus.ABORTED and res.final_state is state and not drone.flying
    assert [f.kind for f in res.faults] == [FaultKind.STATION_FAILED] and "'G1'" in res.faults[0].detail


def test_a_station_failure_with_the_drone_in_the_air_lands_it_rather_than_report_it_docked() -> None:
    """A mission may start in the air; when its first sortie needs a battery service the station refuses (the
    drone is not on the pad): the drone lands where it is (it was left hovering and reported docked)."""
    drone = SimDrone(PAD, seed=2, battery_soc=0.5)
    station = SimStation(PAD, "grooved", seed=2)
    drone.connect()
    assert station.dock(drone).seated and station.swap_module(drone, "light").ok
    drone.take_off(1.0)
    ts = tuple(Target(f"p{i}", 1.0 + (i % 5), 1.5 + i // 5) for i in range(10))
    plan = plan_mission([Leg("l", LegKind.SENSE, ts, (Quantity.LIGHT,))], PAD, "light")
    res = MissionExecutor(drone, station).run(plan)
    assert res.final_state is FinalState.LANDED_AWAY and not drone.flying
    assert res.faults[-1].kind is FaultKind.STATION_FAILED and "on the pad" in res.faults[-1].detail


def test_a_carrier_error_on_the_pad_is_a_fault_not_an_exception() -> None:
    """The carrier board raising (its link, a sensor) while the drone waits on the pad ends the mission there with
    the error named; run() returns (the assistant then fails the command with it)."""

    class BrokenCarrierDrone(SimDrone):
        @property
        def module(self):  # type: ignore[no-untyped-def]  # the identity read goes through the carrier board
            raise HardwareError("carrier board at tcp://pi.local:7070 unreachable")

    legs = [Leg("co2", LegKind.SENSE, (Target("a", 2.0, 2.0),), (Quantity.CO2,))]
    drone = BrokenCarrierDrone(PAD, HotSpot(), seed=2)
    res = MissionExecutor(drone, SimStation(PAD, "grooved", seed=2)).run(plan_mission(legs, PAD))
    assert res.status is MissionStatus.ABORTED and res.final_state is FinalState.DOCKED and not drone.flying
    assert res.faults[-1].kind is FaultKind.HARDWARE_FAILED and "unreachable" in res.faults[-1].detail


def test_a_station_that_fails_mid_mission_ends_it_with_what_was_measured() -> None:
    """The battery service between sorties raises (a Marlin link timing out): run() returns (it raised before, and
    the nine points measured in the first sortie were lost), the fault is named, the drone is on the pad."""
    from flexifly.mission.plan import FlightModel

    class FailingService(SimStation):
        def service_battery(self, drone, min_soc=0.95):  # type: ignore[no-untyped-def]
            raise HardwareError("Marlin did not answer 'M42 P4 S255' within 30 s")

    ts = tuple(Target(f"p{i}", 1.0 + (i % 5), 1.5 + i // 5) for i in range(10))
    plan = plan_mission([Leg("light", LegKind.SENSE, ts, (Quantity.LIGHT,))], PAD)
    drone = SimDrone(PAD, HotSpot(), seed=3, battery_soc=0.43)
    station = FailingService(PAD, "grooved", seed=3)
    res = MissionExecutor(drone, station, model=FlightModel(reserve_fraction=0.0)).run(plan)
    assert res.status is MissionStatus.ABORTED and res.final_state is FinalState.DOCKED and not drone.flying
    assert res.faults[-1].kind is FaultKind.STATION_FAILED and "M42" in res.faults[-1].detail
    assert len(res.done()) == 9 and all(p.readings for p in res.done())


def test_a_second_drop_without_a_named_payload_reloads_the_hatch() -> None:
    """Two drops asking for no payload in particular: the first empties the hatch, so the second fetches a loaded
    actuator from the rack (it flew with the empty hatch and failed in the air)."""
    legs = [
        Leg("d1", LegKind.DROP, (Target("a", 2.0, 2.0, 0.0),)),
        Leg("d2", LegKind.DROP, (Target("b", 3.0, 1.0, 0.0),)),
    ]
    slots = [SlotContent("actuator", "snack"), SlotContent("actuator", "pills"), SlotContent()]
    station = SimStation(PAD, "grooved", slots=slots, seed=1)
    res = MissionExecutor(SimDrone(PAD, HotSpot(), seed=1), station).run(plan_mission(legs, PAD))
    assert res.status is MissionStatus.COMPLETED
    assert [p.drop.payload for p in res.points if p.drop is not None] == ["snack", "pills"]
    assert [s.ok for s in res.swaps] == [True, True]
    # nothing loaded is left: a third drop is refused at the station, not flown empty
    res3 = MissionExecutor(
        SimDrone(PAD, HotSpot(), seed=1), SimStation(PAD, "grooved", slots=[SlotContent("actuator")], seed=1)
    ).run(plan_mission(legs[:1], PAD))
    assert res3.points[0].status is PointStatus.SKIPPED and res3.faults[0].kind is FaultKind.SWAP_FAILED


def test_failed_swap_is_reported_and_other_legs_fly() -> None:
    drone = SimDrone(PAD, HotSpot(), seed=2)
    station = SimStation(PAD, "grooved", slots=[SlotContent("light"), SlotContent()], seed=2)
    legs = [
        Leg("co2", LegKind.SENSE, (Target("a", 2.0, 2.0),), (Quantity.CO2,)),
        Leg("light", LegKind.SENSE, (Target("a", 2.0, 2.0),), (Quantity.LIGHT,)),
    ]
    res = MissionExecutor(drone, station).run(plan_mission(legs, PAD))
    assert res.status is MissionStatus.PARTIAL and res.final_state is FinalState.DOCKED
    assert any(f.kind is FaultKind.SWAP_FAILED and "co2" in f.detail for f in res.faults)
    assert [p.leg for p in res.done()] == ["light"]


def test_a_module_that_never_seats_is_retried_then_reported_and_nothing_is_flown() -> None:
    """A connector that captures nothing: each leg's swap is tried 1 + swap_attempts times (each with the
    station's own re-seating), then reported; no point is done, so the mission failed (it said 'partial'), and the
    drone is still docked with the modules back in the rack."""
    import dataclasses

    from flexifly.drone.params import DEFAULT_PARAMS
    from flexifly.mission.executor import ExecutorConfig

    params = dataclasses.replace(
        DEFAULT_PARAMS, station=dataclasses.replace(DEFAULT_PARAMS.station, connector_capture_mm=0.0)
    )
    legs = [
        Leg("light", LegKind.SENSE, (Target("a", 2.0, 2.0),), (Quantity.LIGHT,)),
        Leg("co2", LegKind.SENSE, (Target("a", 2.0, 2.0),), (Quantity.CO2,)),
    ]
    drone = SimDrone(PAD, HotSpot(), seed=1)
    station = SimStation(PAD, "grooved", params=params, seed=1)
    res = MissionExecutor(drone, station).run(plan_mission(legs, PAD))
    tries = ExecutorConfig().swap_attempts + 1
    assert [s.requested for s in res.swaps] == ["light"] * tries + ["co2"] * tries
    assert all(s.failure is not None and s.failure.value == "not_seated" for s in res.swaps)
    assert [f.kind for f in res.faults] == [FaultKind.SWAP_FAILED] * 2
    assert res.status is MissionStatus.FAILED and res.final_state is FinalState.DOCKED and not drone.flying
    assert res.sorties == 0 and {p.status for p in res.points} == {PointStatus.SKIPPED}
    assert {"light", "co2"} <= {s.module for s in station.rack()}


def test_battery_budget_swaps_before_a_sortie_it_cannot_fly() -> None:
    ts = tuple(Target(f"p{i}", 1.0 + i, 2.0) for i in range(3))
    res, _ = _run([Leg("light", LegKind.SENSE, ts, (Quantity.LIGHT,))], battery_soc=0.12)
    assert res.status is MissionStatus.COMPLETED and res.battery_services
    assert res.battery_services[0].method.value == "swap"


def _low_battery_mid_sortie(park: bool) -> tuple[MissionExecutor, MissionResult]:
    """A 10-point light mission with no reserve, flown at the first charge (40-49 %) that the planner thinks enough
    for one sortie but that warns low before the last point (not on the way home): where that falls depends on
    the dynamics, so it is looked for over a range."""
    ts = tuple(Target(f"p{i}", 1.0 + (i % 5), 1.5 + i // 5) for i in range(10))
    plan = plan_mission([Leg("light", LegKind.SENSE, ts, (Quantity.LIGHT,))], PAD)
    for percent in range(40, 50):
        drone = SimDrone(PAD, HotSpot(), seed=3, battery_soc=percent / 100)
        station = SimStation(PAD, "grooved", seed=3)
        ex = MissionExecutor(drone, station, model=FlightModel(reserve_fraction=0.0), park=park)
        res = ex.run(plan)
        if res.sorties >= 2 and any(f.kind is FaultKind.LOW_BATTERY for f in res.faults):
            return ex, res
    raise AssertionError("no charge in 40-49 % gave a low-battery warning mid-sortie")


class _LeakyDrone(SimDrone):
    """Every move costs 1 % of the pack more than the model says (an unmodelled load: a draught, a worn motor)."""

    def go_to(self, x_m: float, y_m: float, z_m: float, yaw_deg: float = 0.0) -> MoveResult:
        res = super().go_to(x_m, y_m, z_m, yaw_deg)
        self.battery_pack._charge_ah -= 0.01 * self.battery_pack.capacity_ah
        return res


def test_a_sortie_draining_faster_than_planned_goes_home_before_a_leg_it_cannot_return_from() -> None:
    """The plan fits one sortie, but the battery drains faster than planned: before each point the executor
    checks that going there, reading it and flying home keeps the sortie's reserve, and goes home first when it
    would not (before, only the low-battery warning brought it back, below that reserve); the rest is flown
    after a battery swap."""
    ts = tuple(Target(f"p{i}", 1.0 + (i % 5), 1.5 + i // 5) for i in range(10))
    plan = plan_mission([Leg("light", LegKind.SENSE, ts, (Quantity.LIGHT,))], PAD)
    assert [len(s.targets) for s in plan.stages[0].sorties] == [10]
    drone = _LeakyDrone(PAD, HotSpot(), seed=3, battery_soc=0.65)
    res = MissionExecutor(drone, SimStation(PAD, "grooved", seed=3)).run(plan)
    assert res.faults[0].kind is FaultKind.BATTERY_BUDGET and "kept in reserve" in res.faults[0].detail
    assert res.faults[0].detail.startswith("returning first: 'p")
    assert res.status is MissionStatus.COMPLETED and res.final_state is FinalState.DOCKED
    assert res.sorties == 2 and len(res.done()) == 10 and res.battery_services[0].method.value == "swap"


def test_low_battery_in_flight_returns_then_finishes() -> None:
    """The low-battery sortie goes back, the battery is serviced, a second sortie finishes."""
    _, res = _low_battery_mid_sortie(park=False)
    assert res.battery_services
    assert res.status is MissionStatus.COMPLETED and res.final_state is FinalState.DOCKED
    assert len(res.done()) == 10


def test_goal_reached_ends_the_mission_early_docked() -> None:
    """A search that found its object flies no further: the rest is skipped as not needed, the drone docks."""
    ts = tuple(Target(f"p{i}", 1.0 + i, 2.0) for i in range(4))
    drone = SimDrone(PAD, HotSpot(), seed=4)
    station = SimStation(PAD, "grooved", seed=4)
    plan = plan_mission([Leg("light", LegKind.SENSE, ts, (Quantity.LIGHT,))], PAD)
    seen: list[str] = []
    ex = MissionExecutor(
        drone, station, on_point=lambda p: seen.append(p.target.id), goal_reached=lambda: len(seen) >= 2
    )
    res = ex.run(plan)
    assert res.status is MissionStatus.GOAL_REACHED and res.final_state is FinalState.DOCKED
    assert len(res.done()) == 2 and seen == [p.target.id for p in res.done()]
    skipped = [p for p in res.points if p.status is PointStatus.SKIPPED]
    assert len(skipped) == 2 and all("goal reached" in p.note for p in skipped)
    assert not drone.flying
    full, _ = _run([Leg("light", LegKind.SENSE, ts, (Quantity.LIGHT,))], seed=4)
    assert full.status is MissionStatus.COMPLETED and res.duration_s < full.duration_s - 5.0


def test_parked_mission_hovers_at_its_last_point_then_return_home_docks_it() -> None:
    """``park``: the result comes back with the drone hovering where it read the last point (so the answer can go
    out first); return_home then flies it back, and the whole mission matches one flown without parking."""
    ts = (Target("a", 2.0, 2.0), Target("b", 4.0, 2.5))
    legs = [Leg("light", LegKind.SENSE, ts, (Quantity.LIGHT,))]
    drone = SimDrone(PAD, HotSpot(), seed=5)
    ex = MissionExecutor(drone, SimStation(PAD, "grooved", seed=5), park=True)
    parked = ex.run(plan_mission(legs, PAD))
    assert parked.final_state is FinalState.HOVERING and parked.status is MissionStatus.COMPLETED
    assert drone.flying and len(parked.done()) == 2
    last = parked.done()[-1].target
    pose = drone.pose()
    assert np.hypot(pose.x_m - last.x_m, pose.y_m - last.y_m) < 0.1
    home = ex.return_home()
    assert home.final_state is FinalState.DOCKED and not drone.flying
    assert home.duration_s > parked.duration_s + 5.0 and len(home.path) > len(parked.path)
    assert ex.return_home().final_state is FinalState.DOCKED  # nothing left to fly: the same result again
    whole, _ = _run(legs, seed=5)
    assert whole.final_state is FinalState.DOCKED
    assert home.duration_s == pytest.approx(whole.duration_s, abs=1e-6)


def test_parked_mission_still_returns_at_once_on_low_battery_or_cancel() -> None:
    ts = tuple(Target(f"p{i}", 1.0 + (i % 5), 1.5 + i // 5) for i in range(10))
    ex, res = _low_battery_mid_sortie(park=True)
    assert res.final_state is FinalState.HOVERING  # the low-battery sortie returned; only the last one parks
    assert ex.return_home().final_state is FinalState.DOCKED
    drone = SimDrone(PAD, HotSpot(), seed=6)
    seen: list[str] = []
    ex = MissionExecutor(
        drone, SimStation(PAD, "grooved", seed=6), on_point=lambda p: seen.append(p.target.id),
        cancelled=lambda: len(seen) >= 1, park=True,
    )  # fmt: skip
    res = ex.run(plan_mission([Leg("light", LegKind.SENSE, ts[:3], (Quantity.LIGHT,))], PAD))
    assert res.final_state is FinalState.DOCKED and not drone.flying


class _StuckDrone(SimDrone):
    """A simulated drone whose hops stop arriving once ``stuck`` is set (a motor or a localisation fault that
    the flight controller cannot overcome): the way back cannot be flown."""

    stuck = False

    def go_to(self, x_m: float, y_m: float, z_m: float, yaw_deg: float = 0.0):
        if self.stuck:
            return MoveResult(False, self.pose(), 1.0, None)
        return super().go_to(x_m, y_m, z_m, yaw_deg)


@pytest.mark.parametrize("park", [False, True])
def test_a_way_back_that_cannot_be_flown_lands_the_drone_where_it_is(park: bool) -> None:
    ts = (Target("a", 2.0, 2.0), Target("b", 3.5, 2.5))
    drone = _StuckDrone(PAD, HotSpot(), seed=7)
    seen: list[str] = []

    def on_point(p) -> None:
        seen.append(p.target.id)
        drone.stuck = len(seen) == len(ts)

    ex = MissionExecutor(drone, SimStation(PAD, "grooved", seed=7), on_point=on_point, park=park)
    res = ex.run(plan_mission([Leg("light", LegKind.SENSE, ts, (Quantity.LIGHT,))], PAD))
    if park:
        assert res.final_state is FinalState.HOVERING and drone.flying
        res = ex.return_home()
    assert res.final_state is FinalState.LANDED_AWAY and not drone.flying
    assert any(f.kind is FaultKind.LANDING_FAILED and "fly back" in f.detail for f in res.faults)
    assert len(res.done()) == 2 and res.status is MissionStatus.ABORTED  # what was measured is kept


def test_bench_cli_json(tmp_path) -> None:
    out = subprocess.run(
        [
            sys.executable,
            "-m",
            "flexifly.cli.main",
            "bench",
            "drone",
            "--quick",
            "--json",
            "--out",
            str(tmp_path),
        ],
        capture_output=True,
        text=True,
        timeout=120,
        check=True,
    )
    doc = json.loads(out.stdout)
    assert set(doc["flight_time_s"]) == {
        "drone_only",
        "pm25",
        "temp_moisture",
        "light",
        "co2",
        "alcohol",
        "actuator",
    }
    assert all(abs(v) < 0.05 for v in doc["flight_time_vs_seed"].values())
    assert doc["landing"]["grooved"]["max_offset_m"] >= doc["landing"]["plain"]["max_offset_m"]
    assert doc["swap_time_median_s"] <= 15 and doc["swap_success_rate"] >= 0.95
    assert 6.3 <= doc["landing_time_mean_s"] <= 9.3  # the seed's "about 7.8 s", within 1.5 s
    assert (tmp_path / "drone_mission.png").stat().st_size > 10_000
    # planned tours and open paths never lose to closest-first (exact up to 12 points)
    assert 0.5 < doc["route_length_vs_nearest"] <= 1.0 and 0.5 < doc["route_open_length_vs_nearest"] <= 1.0
    opened = [r["open_length_ratio"] for r in doc["route_by_layout"].values() if r["open_length_ratio"]]
    assert opened and all(r <= 1.0 for r in opened)


def test_a_point_that_brings_the_drone_down_on_the_pad_ends_docked_not_in_a_crash() -> None:
    """A sensing point below the pad's top (a low ambient reference placed over the station) lands the drone on
    the funnel; the mission records the failed point and carries on from the pad."""
    ts = (Target("on-pad", PAD.x_m, PAD.y_m, PAD.z_m - 0.1), Target("b", 2.0, 2.0))
    res, drone = _run([Leg("light", LegKind.SENSE, ts, (Quantity.LIGHT,))], seed=5)
    assert res.final_state is FinalState.DOCKED and not drone.flying
    status = {p.target.id: p.status for p in res.points}
    assert status == {"on-pad": PointStatus.FAILED, "b": PointStatus.DONE}
    assert not any(f.kind is FaultKind.BATTERY_DEPLETED for f in res.faults)


def test_first_sortie_needs_service_uses_the_plans_energy_at_the_stages_power() -> None:
    """The watch asks this before a patrol: the same rule the executor applies before the first sortie."""
    ts = tuple(Target(f"p{i}", 1.0 + i, 2.0) for i in range(3))
    plan = plan_mission([Leg("light", LegKind.SENSE, ts, (Quantity.LIGHT,))], PAD)
    need = plan.stages[0].sorties[0].energy_j
    powers: list[float] = []

    def usable(power_w: float) -> float:
        powers.append(power_w)
        return need / 0.8 + 1.0

    assert not first_sortie_needs_service(plan, usable, 0.2)
    assert first_sortie_needs_service(plan, lambda _: need / 0.8 - 1.0, 0.2)
    spec = get_module("light")
    assert powers == [spec.drone_power_w + spec.module_power_w]


@pytest.mark.parametrize("quantity", [Quantity.TEMPERATURE, Quantity.HUMIDITY])
def test_settle_checks_at_the_readings_not_on_a_grid(quantity: Quantity) -> None:
    """The hover stops at the reading (or the tau/2 instant) that settles the channel, not up to a period later
    on a grid from arrival; the fixed grid (``step_s``) never stops earlier."""
    dwells = {}
    for step in (None, 0.5):
        drone = SimDrone(PAD, HotSpot(), seed=4)
        drone.connector.attach(get_module("temp_moisture"), 0.0, 1.0, None)
        drone.connect()
        drone.take_off()
        drone.go_to(2.0, 2.0, 1.0)
        drone.hover(0.13)  # arrive off the sensor's reading phase
        (reading,), interrupt = sense_until_settled(drone, (quantity,), step_s=step)
        assert interrupt is None and reading.settled
        dwells[step] = reading.dwell_s
        if step is None:
            t0 = drone.clock.now_s() - reading.dwell_s
            at = t0 + reading.dwell_s
            tau_half = 0.5 * drone.carrier.response_time_s(quantity)
            last = max(t for t in reading.series.arrays()[0] if t <= at + 1e-9)
            assert at - last <= 0.021 or abs(reading.dwell_s - tau_half) <= 0.021
    assert dwells[None] <= dwells[0.5] + 1e-9


@pytest.mark.parametrize("tau_factor", [1.0 / TAU_SPAN, 1.0, TAU_SPAN])
def test_plausible_range_holds_the_settled_value_when_tau_is_off_by_the_span(tau_factor: float) -> None:
    """Readings of a first-order response whose real tau is anything within the span of the datasheet's: the
    range holds the asymptote in nearly every noisy draw, and it narrows as readings come in."""
    rng = np.random.default_rng(3)
    held, widths = 0, {1.5: [], 4.0: []}
    for _ in range(40):
        t = np.arange(0.25, 4.01, 0.25)
        y = 45.0 - 4.0 * np.exp(-t / (8.0 * tau_factor)) + rng.normal(0.0, 0.08, t.size)
        for until in widths:
            n = int(np.searchsorted(t, until + 1e-9))
            lo, hi = plausible_range(
                Series(Quantity.HUMIDITY, "% RH", "SHT3x", tuple(t[:n]), tuple(y[:n])), 0.0, 8.0
            )
            held += lo <= 45.0 <= hi
            widths[until].append(hi - lo)
    assert held >= 76
    assert np.median(widths[4.0]) < 0.6 * np.median(widths[1.5])


class Ridge:
    """Humid at x = 3 m, drier away from it (a strip across the room)."""

    def sample(self, quantity: Quantity, points_m: np.ndarray, t_s: float) -> np.ndarray:
        p = np.asarray(points_m, dtype=float)
        return 40.0 + 20.0 * np.exp(-((p[:, 0] - 3.0) ** 2) / (2 * 0.5**2))


def _humidity_mission(objective: Objective | None) -> MissionResult:
    # the tour flies pad -> a -> peak -> c (or back): the peak is always second, so one point comes after it
    ts = (Target("a", 1.5, 2.0), Target("peak", 3.0, 2.0), Target("c", 4.5, 2.0))
    drone = SimDrone(PAD, Ridge(), seed=2)
    station = SimStation(PAD, "grooved", seed=2)
    leg = Leg("hum", LegKind.SENSE, ts, (Quantity.HUMIDITY,), objective=objective)
    return MissionExecutor(drone, station).run(plan_mission([leg], PAD, None))


def test_a_race_leaves_a_point_that_cannot_be_the_maximum_before_it_settles() -> None:
    raced, full = _humidity_mission(Objective.MAXIMUM), _humidity_mission(None)
    assert raced.status is full.status is MissionStatus.COMPLETED
    readings = {
        name: {p.target.id: p.readings[0] for p in res.points}
        for name, res in (("raced", raced), ("full", full))
    }
    assert not any(r.ruled_out for r in readings["full"].values())
    peak = readings["raced"]["peak"]
    assert peak.settled and not peak.ruled_out
    order = [p.target.id for p in raced.points]
    after, before = order[order.index("peak") + 1], order[0]
    out = readings["raced"][after]
    assert out.ruled_out and not out.settled and out.plausible[1] < peak.plausible[0]
    assert out.dwell_s < readings["full"][after].dwell_s - 1.0  # humidity settles in >= tau / 2 = 4 s
    assert readings["raced"][before].settled  # nothing to race against yet
    best = max(readings["raced"], key=lambda k: readings["raced"][k].value)
    assert best == "peak" and raced.duration_s < full.duration_s - 1.0


def test_race_against_settled_readings_and_objective_needs_one_quantity() -> None:
    assert Race.against(Quantity.HUMIDITY, Objective.MAXIMUM, []) is None
    race = Race(Quantity.HUMIDITY, Objective.MINIMUM, 40.0)
    assert race.rules_out((40.5, 41.0)) and not race.rules_out((39.9, 41.0))
    with pytest.raises(ConfigError, match="exactly one quantity"):
        Leg(
            "x",
            LegKind.SENSE,
            (Target("a", 1.0, 1.0),),
            (Quantity.HUMIDITY, Quantity.TEMPERATURE),
            objective=Objective.MAXIMUM,
        )


def test_mission_plot_labels_each_place_once_with_what_was_done_there() -> None:
    """Legs flown over the same pin share one marker: its label lists what was measured (a temperature & moisture
    leg reads two quantities), a drop by its leg's name, and a failed leg marks the place red (worst status)."""
    from flexifly.mission.plot import place_labels

    def reading(q: Quantity, v: float) -> SettledReading:
        return SettledReading(q, v, UNITS[q], 0.1, True, 5.0, Series(q, UNITS[q], "part", (0.0, 1.0), (v, v)))

    a, b = Target("p0", 4.0, 3.0, 1.0), Target("p1", 1.0, 1.0, 1.0)
    plant = Target("plant", 4.02, 3.01, 0.0)
    points = (
        PointResult(
            a,
            "humidity",
            LegKind.SENSE,
            "temp_moisture",
            PointStatus.DONE,
            readings=(reading(Quantity.HUMIDITY, 50.0), reading(Quantity.TEMPERATURE, 22.0)),
        ),
        PointResult(
            b,
            "humidity",
            LegKind.SENSE,
            "temp_moisture",
            PointStatus.DONE,
            readings=(reading(Quantity.HUMIDITY, 41.0),),
        ),
        PointResult(
            a, "light", LegKind.SENSE, "light", PointStatus.DONE, readings=(reading(Quantity.LIGHT, 900.0),)
        ),
        PointResult(plant, "deliver", LegKind.DROP, "actuator", PointStatus.FAILED),
    )
    labels = place_labels(points)
    assert [(lab.x_m, lab.y_m) for lab in labels] == [(4.0, 3.0), (1.0, 1.0)]
    assert labels[0].text == "p0: humidity, temperature, light\nplant: deliver failed"
    assert labels[0].status is PointStatus.FAILED and labels[1].status is PointStatus.DONE
    assert labels[1].text == "p1: humidity"


@pytest.mark.parametrize(
    ("make", "match"),
    [
        (lambda: Target("a", 3.0, 2.0, -0.5), "below the floor"),
        (lambda: Target("a", float("nan"), 2.0), "finite"),
        (
            lambda: plan_mission(
                [Leg("l", LegKind.SENSE, (Target("a", 3.0, 2.0),), (Quantity.LIGHT,))], PAD, cruise_z_m=-1.0
            ),
            "cruise height",
        ),
        (
            lambda: plan_mission(
                [Leg("l", LegKind.SENSE, (Target("a", 3.0, 2.0),), (Quantity.LIGHT,))],
                PAD,
                cruise_z_m=float("inf"),
            ),
            "cruise height",
        ),
    ],
)
def test_targets_below_the_floor_and_impossible_cruise_heights_are_refused(make, match: str) -> None:
    """They were flown: the drone went into the floor and ended 'landed_away' in the middle of the room."""
    with pytest.raises(ConfigError, match=match):
        make()
