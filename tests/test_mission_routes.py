"""Route planning on the task layouts FlexiFly really flies: exact tours, local search, flight-time costs, and the
realistic candidate sets (checked against the assistant's own functions)."""

from __future__ import annotations

import itertools
import math
from types import SimpleNamespace

import numpy as np
import pytest

from flexifly.assistant.planning.lexicon import EVENTS
from flexifly.assistant.planning.plan import Modality
from flexifly.assistant.tasks import places as geo
from flexifly.bench.drone import route_layouts
from flexifly.drone.base import PadPose
from flexifly.errors import ConfigError
from flexifly.mission.layouts import (
    MAX_PATROL_POINTS,
    LayoutFamily,
    TaskLayout,
)
from flexifly.mission.plan import plan_mission
from flexifly.mission.result import Leg, LegKind, Target
from flexifly.mission.route import (
    FlightSpace,
    HopTimes,
    Objective,
    distance_matrix,
    nearest_first,
    plan_tour,
    solve_tour,
    time_matrix,
    tour_cost,
)
from flexifly.sim.layouts import builtin_layouts, scenario_layouts
from flexifly.world import World
from flexifly.world.plan import OCCUPIED_RADIUS_M, FloorPlan
from flexifly.world.quantities import Quantity


@pytest.fixture(scope="module")
def layouts() -> dict[str, TaskLayout]:
    return {lay.name: lay for lay in builtin_layouts()}


@pytest.fixture(scope="module")
def hops() -> HopTimes:
    return HopTimes.from_sim()


def _flat(lay: TaskLayout) -> list[tuple[float, float, float]]:
    return [(x, y, lay.start_m[2]) for x, y, _ in lay.points_m]


def test_exact_tour_matches_brute_force_around_an_obstacle() -> None:
    rng = np.random.default_rng(7)
    space = FlightSpace([(3.0, 1.0, 4.0, 4.0)], margin_m=0.2)
    start = (0.5, 0.5, 1.2)
    for _ in range(3):
        pts = []
        while len(pts) < 7:
            p = (float(rng.uniform(0, 8)), float(rng.uniform(0, 6)), 1.2)
            if not space.inside(p[0], p[1]):
                pts.append(p)
        d = distance_matrix([start, *pts], space)
        brute = min(tour_cost(d, perm) for perm in itertools.permutations(range(7)))
        tour = plan_tour(start, pts, space)
        assert tour.method == "exact"
        assert tour.length_m == pytest.approx(brute)
        assert sorted(tour.order) == list(range(7))


def test_exact_up_to_twelve_and_local_search_never_worse_than_closest_first() -> None:
    rng = np.random.default_rng(3)
    start = (0.0, 0.0, 1.0)
    pts = [(float(rng.uniform(0, 8)), float(rng.uniform(0, 6)), 1.0) for _ in range(12)]
    d = distance_matrix([start, *pts])
    exact, method = solve_tour(d)
    assert method == "exact" and sorted(exact[1:-1]) == list(range(1, 13))
    heuristic, method = solve_tour(d, exact_max=0, kicks=40)
    assert method.startswith("ils")
    assert tour_cost(d, [i - 1 for i in exact[1:-1]]) <= tour_cost(d, [i - 1 for i in heuristic[1:-1]]) + 1e-9
    big = [(float(rng.uniform(0, 8)), float(rng.uniform(0, 6)), 1.0) for _ in range(40)]
    tour, nn = plan_tour(start, big), nearest_first(start, big)
    assert sorted(tour.order) == list(range(40))
    assert tour.length_m < nn.length_m
    with pytest.raises(ConfigError, match="square"):
        solve_tour(np.zeros((3, 2)))


def test_ties_keep_the_closest_first_order_where_it_is_optimal(layouts: dict[str, TaskLayout]) -> None:
    lay = layouts["home/seats"]  # closest-first is already optimal here
    space = FlightSpace(lay.no_fly)
    nn = nearest_first(lay.start_m, _flat(lay), space)
    tour = plan_tour(lay.start_m, _flat(lay), space)
    assert tour.order == nn.order and tour.length_m == pytest.approx(nn.length_m)


def test_hop_times_come_from_the_dynamics(hops: HopTimes) -> None:
    v_max = 0.6  # DynamicsParams.max_speed_xy_m_s
    long_hops = [(x, t) for x, t in zip(hops.lengths_m, hops.times_s, strict=True) if x >= 0.1]
    assert all(b[1] > a[1] for a, b in itertools.pairwise(long_hops))  # longer hops take longer
    assert 0.3 < hops.hop_s(8.0) - 8.0 / v_max < 2.0  # accelerate, cruise, final approach
    assert hops.hop_s(0.5) > 1.5 * 0.5 / v_max  # short hops are dominated by starting and stopping
    assert hops.hop_s(20.0) == pytest.approx(hops.hop_s(10.0) + 10.0 / v_max, rel=0.05)
    with pytest.raises(ConfigError):
        HopTimes((1.0, 0.5), (1.0, 2.0), 0.4)


def test_time_matrix_pays_a_stop_at_every_corner(hops: HopTimes) -> None:
    space = FlightSpace([(2.0, 0.0, 3.0, 4.0)], margin_m=0.2)
    a, b = (1.0, 2.0, 1.2), (4.0, 2.0, 1.2)
    length, corners = space.path(a[:2], b[:2])
    t = time_matrix([a, b], space, hops)
    assert len(corners) == 2
    assert t[0, 1] > hops.hop_s(length) + 1.0  # three hops instead of one
    assert t[0, 1] == pytest.approx(t[1, 0])


def _flown(ctx: SimpleNamespace, ts: list[Target]) -> np.ndarray:
    """The assistant's targets as the planner gets them (those within 0.2 m of a no-fly zone dropped), sorted."""
    kept = [(t.x_m, t.y_m, t.z_m) for t in ts if not geo.near_no_fly(ctx, t.x_m, t.y_m, 0.2)]
    return np.array(sorted(kept))


def test_layouts_match_what_the_assistant_flies() -> None:
    for name in ("office", "home", "lab"):
        world = World.load(name)
        ctx = SimpleNamespace(space=SimpleNamespace(plan=FloorPlan.from_scenario(world.scenario)))
        mine = {lay.family: np.array(sorted(lay.points_m)) for lay in scenario_layouts(name)}
        tiles = [t for t, _ in geo.surface_views(ctx)]
        np.testing.assert_allclose(mine[LayoutFamily.SURFACES], _flown(ctx, tiles))
        seat_kinds = sorted({f.kind for f in world.seats()})
        sitting = [h.at for h in world.scenario.people if h.posture == "sitting"]
        places = [  # the assistant drops the seats it sees somebody sitting on
            p
            for p in geo.fixtures(ctx, seat_kinds)
            if all(math.dist((p.x_m, p.y_m), h) >= OCCUPIED_RADIUS_M for h in sitting)
        ]
        seats = [geo.sense_point(ctx, p, Modality.TEMPERATURE, True) for p in places]
        np.testing.assert_allclose(mine[LayoutFamily.SEATS], _flown(ctx, seats))
        places = geo.fixtures(ctx, list(EVENTS["spill"].targets))[:MAX_PATROL_POINTS]
        patrol = [geo.sense_point(ctx, p, Modality.ALCOHOL, False) for p in places]
        patrol.append(geo.reference_target(ctx, places, patrol[0].z_m))
        np.testing.assert_allclose(mine[LayoutFamily.PATROL], _flown(ctx, patrol))
        # the route goal counts candidate sets of 5 or more (the lab has 4 free seats: one is taken)
        assert all(len(points) >= (5 if name != "lab" else 4) for points in mine.values())


def test_planned_tours_beat_closest_first_on_real_layouts(
    layouts: dict[str, TaskLayout], hops: HopTimes
) -> None:
    for lay in layouts.values():
        space = FlightSpace(lay.no_fly)
        pts = _flat(lay)
        nn = nearest_first(lay.start_m, pts, space)
        tour = plan_tour(lay.start_m, pts, space)
        assert tour.length_m <= nn.length_m + 1e-9, lay.name
        t = time_matrix([lay.start_m, *pts], space, hops)
        fast = plan_tour(lay.start_m, pts, space, objective=Objective.TIME, hops=hops)
        assert fast.time_s is not None and fast.time_s <= tour_cost(t, nn.order) + 1e-9, lay.name
    # where the surfaces sit in rows away from the station, closest-first leaves tiles behind
    office = layouts["office/surfaces"]
    space = FlightSpace(office.no_fly)
    ratio = (
        plan_tour(office.start_m, _flat(office), space).length_m
        / nearest_first(office.start_m, _flat(office), space).length_m
    )
    assert ratio < 0.82


def test_plan_mission_tours_the_office_search_in_sorties() -> None:
    lay = next(x for x in scenario_layouts("office") if x.family is LayoutFamily.SURFACES)
    pad = PadPose(lay.start_m[0], lay.start_m[1], 0.3)
    ts = tuple(Target(f"t{i}", x, y, z) for i, (x, y, z) in enumerate(lay.points_m))
    plan = plan_mission([Leg("search", LegKind.IMAGE, ts)], pad, "camera", no_fly=lay.no_fly)
    sorties = plan.stages[0].sorties
    flown = [t.id for s in sorties for t in s.targets]
    assert sorted(flown) == sorted(t.id for t in ts) and len(sorties) >= 2
    space = FlightSpace(lay.no_fly)
    for s in sorties:
        pts = [(t.x_m, t.y_m, 1.2) for t in s.targets]
        assert s.length_m <= nearest_first(lay.start_m, pts, space).length_m + 1e-9
    sense = plan_mission(
        [Leg("warm", LegKind.SENSE, ts[:6], (Quantity.TEMPERATURE,))], pad, None, no_fly=lay.no_fly
    )
    assert math.isfinite(sense.estimated_duration_s)


def test_bench_reports_realistic_and_random_ratios() -> None:
    doc = route_layouts(seed=0, quick=True)
    assert set(doc["by_family"]) == {"seats", "surfaces", "patrol"}
    assert len(doc["by_layout"]) == 8  # 3 spaces x 3 families, less the lab seats (4 free: under 5)
    for row in doc["by_layout"].values():
        assert row["n"] >= 5
        assert 0.0 < row["length_ratio"] <= 1.0 and 0.0 < row["time_ratio"] <= 1.0
        assert row["time_ratio"] <= row["sortie_time_ratio"] <= 1.0  # shared dwell dilutes the gain
    assert doc["length_ratio"] < 1.0


def test_reference_point_is_clear_of_the_sources_and_near_the_way() -> None:
    from flexifly.mission.layouts import REFERENCE_CLEARANCE_M, reference_point

    world = FloorPlan.from_scenario(World.load("office").scenario)
    pad = world.station.at[:2]
    sink = next(f for f in world.furniture if f.kind == "sink")
    place = (sink.center[0], sink.center[1], sink.top_m + 0.3)
    ref = reference_point(world, [place], place[2])
    assert math.dist(ref[:2], place[:2]) >= REFERENCE_CLEARANCE_M
    assert world.surface_height_m(ref[0], ref[1]) == 0 and not world.in_no_fly(*ref)
    detour = math.dist(pad, ref[:2]) + math.dist(ref[:2], place[:2]) - math.dist(pad, place[:2])
    assert detour < 1.0  # the grid point farthest from the sink (the old rule) was a detour of 9 m
