"""``flexifly bench drone``: flight time per module, landing tolerance per pad, swaps, drops and tours.

Everything is measured on the simulators (:mod:`flexifly.drone.sim`, :mod:`flexifly.drone.station.sim`,
:mod:`flexifly.mission`); nothing here sets an outcome.
"""

from __future__ import annotations

import itertools
import math
import time
from pathlib import Path
from typing import Any

import numpy as np

from flexifly.assistant.tasks.find import VLM_YES_LR
from flexifly.drone.base import PadPose
from flexifly.drone.modules import CATALOGUE, DRONE_ONLY, get_module
from flexifly.drone.params import DEFAULT_PARAMS
from flexifly.drone.sim import SimDrone
from flexifly.drone.station.base import PadKind
from flexifly.drone.station.sim import SimStation
from flexifly.mission.executor import MissionExecutor
from flexifly.mission.layouts import LayoutFamily
from flexifly.mission.plan import FlightModel, plan_mission
from flexifly.mission.result import Leg, LegKind, Target
from flexifly.mission.route import (
    FlightSpace,
    HopTimes,
    Objective,
    distance_matrix,
    expected_search_cost,
    nearest_first,
    nearest_sequence,
    plan_tour,
    search_order,
    solve_open_path,
    solve_tour,
    time_matrix,
    tour_cost,
)
from flexifly.progress import meter
from flexifly.sim.layouts import builtin_layouts
from flexifly.world.quantities import Quantity
from flexifly.world.world import World

PAD = PadPose(0.5, 0.5, 0.3)
DEFAULT_STEP_S = DEFAULT_PARAMS.dynamics.step_s
SEED_MODULES = ("drone_only", "pm25", "temp_moisture", "light", "co2", "alcohol", "actuator")


def flight_time_s(module: str, seed: int = 0) -> float:
    """Hover at 1 m with ``module`` from take-off until the battery cuts the motors (simulated seconds)."""
    drone = SimDrone(PAD, seed=seed)
    drone.connect()
    if module != DRONE_ONLY.name:
        drone.connector.attach(get_module(module), 0.0, 1.0, None)
    t0 = drone.clock.now_s()
    drone.take_off(1.0 - PAD.z_m)
    while drone.flying:
        drone.hover(10.0)
    return drone.clock.now_s() - t0


def _land_once(
    drone: SimDrone,
    station: SimStation,
    aim: PadPose,
    rng: np.random.Generator,
    landing_s: list[float] | None = None,
) -> bool:
    """Take off, fly ~1 m away, land aiming at ``aim``; True when the funnel seats the drone. The landing's
    duration (approach point to motors off, s) is appended to ``landing_s``."""
    if drone.battery_pack.soc < 0.35:
        station.dock(drone)
        station.service_battery(drone)
    drone.take_off()
    a = rng.uniform(0, 2 * math.pi)
    drone.go_to(PAD.x_m + math.cos(a), PAD.y_m + math.sin(a), 1.0, 0.0)
    report = drone.land_on_pad(aim)
    if landing_s is not None:
        landing_s.append(report.duration_s)
    return station.dock(drone).seated


def landing_sweep(kind: PadKind, trials: int, seed: int) -> dict[str, float]:
    """Largest commanded offset (m) / yaw error (deg) still seated in at least half of the landings (the funnel's
    tolerance as blurred by the landing scatter)."""
    rng = np.random.default_rng(seed)
    station = SimStation(PAD, kind, seed=seed)
    drone = SimDrone(PAD, seed=seed)
    drone.connect()

    def rate(dx: float, dyaw: float) -> float:
        ok = 0
        for _ in range(trials):
            a = rng.uniform(0, 2 * math.pi)
            aim = PadPose(
                PAD.x_m + dx * math.cos(a), PAD.y_m + dx * math.sin(a), PAD.z_m, dyaw * rng.choice([-1, 1])
            )
            ok += _land_once(drone, station, aim, rng)
        return ok / trials

    max_off = 0.0
    for dx in np.arange(0.0, 0.161, 0.01):
        if rate(float(dx), 0.0) < 0.5:
            break
        max_off = float(dx)
    max_yaw = 0.0
    for dyaw in np.arange(0.0, 60.1, 2.5):
        if rate(0.0, float(dyaw)) < 0.5:
            break
        max_yaw = float(dyaw)
    return {"max_offset_m": round(max_off, 3), "max_yaw_deg": max_yaw}


def swap_trials(
    kind: PadKind, trials: int, seed: int, landing_s: list[float] | None = None
) -> tuple[float, list[float], int]:
    """Land and swap ``trials`` times (alternating two modules); landing re-tried up to 3 times as in missions.

    Returns (first-landing seat rate, swap durations of successful swaps, successful swaps); every landing's
    duration (s) is appended to ``landing_s``.
    """
    rng = np.random.default_rng(seed + 100)
    station = SimStation(PAD, kind, seed=seed + 100)
    drone = SimDrone(PAD, seed=seed + 100)
    drone.connect()
    station.dock(drone)
    first_ok = 0
    durations: list[float] = []
    ok = 0
    modules = ("light", "temp_moisture")
    for i in range(trials):
        seated = False
        for attempt in range(3):
            seated = _land_once(drone, station, PAD, rng, landing_s)
            first_ok += seated and attempt == 0
            if seated:
                break
        if not seated:
            continue
        result = station.swap_module(drone, modules[i % 2])
        if result.ok:
            ok += 1
            durations.append(result.duration_s)
    return first_ok / trials, durations, ok


def drop_offsets(trials: int, seed: int, drop_height_m: float = 0.5, settle_s: float = 2.0) -> list[float]:
    """Fly to random targets, settle, open the hatch; the offset is where the payload landed vs the target (m)."""
    rng = np.random.default_rng(seed + 200)
    out = []
    for k in range(trials):
        drone = SimDrone(PAD, seed=seed + 200 + k)
        drone.connect()
        drone.connector.attach(get_module("actuator"), 0.0, 1.0, "snack")
        tx, ty = float(rng.uniform(1.0, 6.0)), float(rng.uniform(1.0, 5.0))
        drone.take_off(0.9)
        drone.go_to(tx, ty, drop_height_m, 0.0)
        drone.hover(settle_s)
        drone.carrier.drop_payload()
        x, y = drone.carrier.drops_true_xy[-1]
        out.append(math.hypot(x - tx, y - ty))
    return out


def _random_ratio(n: int, rng: np.random.Generator) -> float:
    """Planned / closest-point-first tour length through ``n`` uniform random points in an 8 x 6 m room."""
    start = (PAD.x_m, PAD.y_m, 1.2)
    pts = [(float(rng.uniform(0, 8)), float(rng.uniform(0, 6)), 1.2) for _ in range(n)]
    return plan_tour(start, pts).length_m / nearest_first(start, pts).length_m


def route_ratio(tasks: int, seed: int) -> tuple[float, dict[int, float]]:
    """Mean tour length / closest-point-first length over random tasks with 5-9 candidates in an 8 x 6 m room."""
    rng = np.random.default_rng(seed + 300)
    ratios: dict[int, list[float]] = {}
    for _ in range(tasks):
        n = int(rng.integers(5, 10))
        ratios.setdefault(n, []).append(_random_ratio(n, rng))
    all_r = [r for v in ratios.values() for r in v]
    return float(np.mean(all_r)), {n: round(float(np.mean(v)), 3) for n, v in sorted(ratios.items())}


#: larger random tasks: where closest-point-first falls 15 % behind the shortest tour
LARGE_NS = (12, 16, 20, 25, 30)


def route_ratio_large(tasks_per_n: int, seed: int) -> dict[int, float]:
    """Mean planned / closest-first length on random tasks of each size in :data:`LARGE_NS` (exact tours up to
    12 points, iterated local search above)."""
    rng = np.random.default_rng(seed + 500)
    return {
        n: round(float(np.mean([_random_ratio(n, rng) for _ in range(tasks_per_n)])), 3) for n in LARGE_NS
    }


#: the module each layout family flies (its dwell enters the whole-sortie time)
FAMILY_MODULE = {"seats": "temp_moisture", "surfaces": "camera", "patrol": "alcohol"}


def layout_routes(layout: Any, hops: Any, model: Any) -> dict[str, Any]:
    """Planned tour vs the seed's closest-point-first tour on one realistic candidate set.

    Lengths (m) and flight times between the points (s, stop-to-stop hops from the simulated dynamics, a stop at
    every no-fly corner) for both; ``sortie_time_ratio`` adds what both orders share (take-off, landing, the climb
    to and descent from each point's height, settling and sensing dwell)."""
    cruise = layout.start_m[2]
    pts = [(x, y, cruise) for x, y, _ in layout.points_m]
    space = FlightSpace(layout.no_fly)
    nn = nearest_first(layout.start_m, pts, space)
    by_length = plan_tour(layout.start_m, pts, space)
    t = time_matrix([layout.start_m, *pts], space, hops)
    by_time = plan_tour(layout.start_m, pts, space, objective=Objective.TIME, hops=hops)
    nn_time = tour_cost(t, nn.order)
    module = get_module(FAMILY_MODULE[layout.family.value])
    shared = (
        model.takeoff_s
        + model.landing_s
        + sum(
            2 * abs(z - cruise) / hops.vertical_speed_m_s + model.arrive_s + model.dwell_s(module)
            for _, _, z in layout.points_m
        )
    )
    d = distance_matrix([layout.start_m, *pts], space)
    opened = solve_open_path(d)
    nn_open = tour_cost(d, nn.order) - d[nn.order[-1] + 1, 0] if nn.order else 0.0
    open_m = None if opened is None else float(sum(d[a, b] for a, b in itertools.pairwise(opened[:-1])))
    return {
        "n": len(pts),
        # the last sortie ends where the answer is ready: shortest open path vs closest-first (no way back)
        "open_length_ratio": None if open_m is None or nn_open <= 0 else round(open_m / nn_open, 3),
        "nearest_m": round(nn.length_m, 2),
        "planned_m": round(by_length.length_m, 2),
        "length_ratio": round(by_length.length_m / nn.length_m, 3),
        "nearest_s": round(nn_time, 1),
        "planned_s": round(float(by_time.time_s or 0.0), 1),
        "time_ratio": round(float(by_time.time_s or 0.0) / nn_time, 3),
        "sortie_time_ratio": round((float(by_time.time_s or 0.0) + shared) / (nn_time + shared), 3),
        "method": by_length.method,
    }


def subset_ratios(layout: Any, draws: int, rng: np.random.Generator) -> list[float]:
    """Length ratios on random 5-12 point subsets of a layout (the candidates the cameras flag among its places)."""
    cruise = layout.start_m[2]
    pts = [(x, y, cruise) for x, y, _ in layout.points_m]
    if len(pts) <= 5:
        return []
    space = FlightSpace(layout.no_fly)
    out = []
    for _ in range(draws):
        k = int(rng.integers(5, min(len(pts), 12) + 1))
        sub = [pts[i] for i in sorted(rng.choice(len(pts), size=k, replace=False))]
        out.append(
            plan_tour(layout.start_m, sub, space).length_m
            / nearest_first(layout.start_m, sub, space).length_m
        )
    return out


def route_layouts(seed: int, quick: bool) -> dict[str, Any]:
    """Tours on the built-in spaces' real candidate sets (seats, surface search tiles, spill patrols)."""
    hops = HopTimes.from_sim(seed)
    model = FlightModel()
    rng = np.random.default_rng(seed + 400)
    layouts = [lay for lay in builtin_layouts() if len(lay.points_m) >= 5]
    per_layout = {lay.name: layout_routes(lay, hops, model) for lay in layouts}
    families: dict[str, dict[str, float | None]] = {}
    for fam in LayoutFamily:
        rows = [per_layout[lay.name] for lay in layouts if lay.family is fam]
        subs = [
            r for lay in layouts if lay.family is fam for r in subset_ratios(lay, 8 if quick else 30, rng)
        ]
        if rows:
            families[fam.value] = {
                key: round(float(np.mean([r[key] for r in rows])), 3)
                for key in ("length_ratio", "time_ratio", "sortie_time_ratio")
            } | {"subsets_length_ratio": round(float(np.mean(subs)), 3) if subs else None}
    rows = list(per_layout.values())
    opened = [r["open_length_ratio"] for r in rows if r["open_length_ratio"] is not None]
    return {
        "length_ratio": round(float(np.mean([r["length_ratio"] for r in rows])), 3),
        "open_length_ratio": round(float(np.mean(opened)), 3) if opened else None,
        "time_ratio": round(float(np.mean([r["time_ratio"] for r in rows])), 3),
        "sortie_time_ratio": round(float(np.mean([r["sortie_time_ratio"] for r in rows])), 3),
        "by_family": families,
        "by_layout": per_layout,
        "hop_times_s": dict(zip((str(x) for x in hops.lengths_m), hops.times_s, strict=True)),
    }


def demo_mission(seed: int = 0) -> tuple[Any, SimStation, Any]:
    """A sense + sense + actuate mission over a small room with a warm, humid, bright corner: (result, station,
    plan)."""

    class _Room:
        def sample(self, quantity: Quantity, points_m: np.ndarray, t_s: float) -> np.ndarray:
            p = np.asarray(points_m, dtype=float)
            r2 = (p[:, 0] - 4.0) ** 2 + (p[:, 1] - 3.0) ** 2
            base, peak = {
                Quantity.TEMPERATURE: (21.0, 5.0),
                Quantity.HUMIDITY: (40.0, 25.0),
                Quantity.LIGHT: (250.0, 900.0),
                Quantity.PM25: (8.0, 40.0),
                Quantity.CO2: (450.0, 300.0),
                Quantity.ALCOHOL: (0.0, 40.0),
            }[quantity]
            return base + peak * np.exp(-r2 / (2 * 0.6**2))

    drone = SimDrone(PAD, _Room(), seed=seed)
    station = SimStation(PAD, PadKind.GROOVED, seed=seed)
    pts = [(4.0, 3.0), (1.5, 3.5), (6.0, 1.0), (5.0, 4.5), (2.5, 1.5), (6.5, 4.0)]
    targets = tuple(Target(f"p{i}", x, y, 1.0) for i, (x, y) in enumerate(pts))
    legs = [
        Leg("humidity", LegKind.SENSE, targets, (Quantity.HUMIDITY,)),
        Leg("light", LegKind.SENSE, targets, (Quantity.LIGHT,)),
        Leg("temperature", LegKind.SENSE, targets, (Quantity.TEMPERATURE,)),
        Leg("deliver", LegKind.DROP, (Target("plant", 4.0, 3.0, 0.0),), payload="snack", after=("humidity",)),
    ]
    plan = plan_mission(legs, PAD, None, no_fly=[(2.8, 2.2, 3.3, 2.7)])
    return MissionExecutor(drone, station).run(plan), station, plan


def _search_costs(
    t: np.ndarray, weights: np.ndarray, nearest: list[int], shortest: list[int], look_s: float
) -> dict[str, float]:
    """Expected time to find (s) under ``weights`` for closest-first, the shortest tour (its better direction) and
    the search order."""
    w = weights / weights.sum()
    seq, _ = search_order(t, w, look_s)
    return {
        "nearest": expected_search_cost(t, w, nearest, look_s),
        "shortest": min(expected_search_cost(t, w, s, look_s) for s in (shortest, shortest[::-1])),
        "search": expected_search_cost(t, w, seq, look_s),
    }


def search_layouts(seed: int, quick: bool) -> dict[str, Any]:
    """Expected flight time (s) until a search finds its target and the drone is back, on the built-in surface
    searches: the seed's closest-point-first order, the shortest tour (its better direction) and
    :func:`~flexifly.mission.route.search_order`, under a uniform prior and under priors where the VLM said yes
    for a crop holding a random quarter of the tiles (their odds times the assistant's VLM_YES_LR)."""
    hops = HopTimes.from_sim(seed)
    model = FlightModel()
    look_s = model.arrive_s + model.image_s
    rng = np.random.default_rng(seed + 500)
    rows: dict[str, dict[str, float]] = {}
    for lay in builtin_layouts():
        if lay.family is not LayoutFamily.SURFACES:
            continue
        cruise = lay.start_m[2]
        pts = [lay.start_m, *((x, y, cruise) for x, y, _ in lay.points_m)]
        t = time_matrix(pts, FlightSpace(lay.no_fly), hops)
        n = len(pts) - 1
        nearest = nearest_sequence(t)
        shortest, _ = solve_tour(t)

        uniform = _search_costs(t, np.ones(n), nearest, shortest, look_s)
        yes = []
        for _ in range(3 if quick else 10):
            w = np.ones(n)
            w[rng.choice(n, max(1, n // 4), replace=False)] *= VLM_YES_LR
            yes.append(_search_costs(t, w, nearest, shortest, look_s))
        rows[lay.name] = {"n": n} | {
            f"{prior}_{order}_s": round(float(np.mean([c[order] for c in draws])), 1)
            for prior, draws in (("uniform", [uniform]), ("yes", yes))
            for order in ("nearest", "shortest", "search")
        }

    def ratio(a: str, b: str) -> float:
        return round(float(np.mean([r[a] / r[b] for r in rows.values()])), 3)

    return {
        "uniform_vs_nearest": ratio("uniform_search_s", "uniform_nearest_s"),
        "uniform_vs_shortest": ratio("uniform_search_s", "uniform_shortest_s"),
        "yes_vs_nearest": ratio("yes_search_s", "yes_nearest_s"),
        "yes_vs_shortest": ratio("yes_search_s", "yes_shortest_s"),
        "by_layout": rows,
    }


def run(seed: int = 0, quick: bool = False, out: Path | None = None) -> dict[str, Any]:
    """The ``drone`` benchmark document (see the issue's "Measured")."""
    flight = {name: round(flight_time_s(name, seed), 1) for name in SEED_MODULES}
    landing_trials = 5 if quick else 12
    swaps_per_pad = 15 if quick else 75
    landing: dict[str, dict[str, float]] = {}
    all_durations: list[float] = []
    landing_s: list[float] = []
    swap_ok = 0
    with meter(7, "bench drone: parts") as part:  # two pads, drops, random routes, layouts, large, searches
        for kind in (PadKind.PLAIN, PadKind.GROOVED):
            sweep = landing_sweep(kind, landing_trials, seed)
            first, durations, ok = swap_trials(kind, swaps_per_pad, seed, landing_s)
            landing[kind.value] = {**sweep, "success_rate": round(first, 3)}
            all_durations += durations
            swap_ok += ok
            part.advance()
        drops = drop_offsets(10 if quick else 40, seed)
        part.advance()
        ratio, by_n = route_ratio(40 if quick else 200, seed)
        part.advance()
        routes = route_layouts(seed, quick)
        part.advance()
        large = route_ratio_large(4 if quick else 20, seed)
        part.advance()
        searches = search_layouts(seed, quick)
        part.advance()
    doc: dict[str, Any] = {
        "flight_time_s": flight,
        "flight_time_vs_seed": {
            name: round(
                flight[name] / (DRONE_ONLY if name == "drone_only" else CATALOGUE[name]).flight_time_s - 1, 4
            )
            for name in SEED_MODULES
        },
        "landing": landing,
        # approach point to motors off over the swap trials' landings (seed: about 7.8 s on average)
        "landing_time_mean_s": round(float(np.mean(landing_s)), 2),
        "swap_time_median_s": round(float(np.median(all_durations)), 2) if all_durations else None,
        "swap_success_rate": round(swap_ok / (2 * swaps_per_pad), 3),
        "drop_offset_median_m": round(float(np.median(drops)), 4),
        # tours on the built-in spaces' real candidate sets (those with >= 5 points); random points under *_random
        "route_length_vs_nearest": routes["length_ratio"],
        # the command's last sortie (open path to the answer), layouts of <= 12 points
        "route_open_length_vs_nearest": routes["open_length_ratio"],
        "route_time_vs_nearest": routes["time_ratio"],
        "route_sortie_time_vs_nearest": routes["sortie_time_ratio"],
        "route_by_family": routes["by_family"],
        "route_by_layout": routes["by_layout"],
        "route_hop_times_s": routes["hop_times_s"],
        "route_length_vs_nearest_random": round(ratio, 3),
        "route_length_vs_nearest_random_by_n": by_n,
        "route_length_vs_nearest_random_large_by_n": large,
        # searches that end when the target is found: expected time to find and be back, search order vs others
        "search_expected_time": searches,
    }
    if out is not None:
        from flexifly.mission.plot import plot_mission

        result, station, plan = demo_mission(seed)
        png = plot_mission(result, Path(out) / "drone_mission.png", station.pad, no_fly=plan.no_fly)
        doc["mission_plot"] = str(png)
        doc["mission_status"] = result.status.value
    return doc


def speed(seed: int = 0, quick: bool = False, out: Path | None = None) -> dict[str, Any]:
    """``flexifly bench drone-speed``: wall-clock steps per second of the simulated drone and its carrier board.

    Three measurements, each on a fresh drone: hovering with no module (the dynamics alone), flying hops with the
    temperature & moisture module over a built-in space's fields (dynamics, localisation, battery, sensors and
    the 10 Hz air sampling), and the carrier board's step alone over the same fields."""
    world = World.load("office")
    st = world.scenario.station
    pad = PadPose(st.at[0], st.at[1], st.pad_height_m) if st is not None else PAD
    seconds = 40.0 if quick else 200.0
    dt = DEFAULT_STEP_S

    def hops(drone: SimDrone) -> float:
        t0 = drone.clock.now_s()
        k = 0
        while drone.clock.now_s() - t0 < seconds:
            drone.go_to(pad.x_m + 1.0 + (k % 3), pad.y_m + 0.5 * (k % 2), 1.1)
            drone.hover(2.0)
            k += 1
        return drone.clock.now_s() - t0

    bare = SimDrone(pad, seed=seed)
    bare.connect()
    bare.take_off(0.8)
    w0 = time.perf_counter()
    bare.hover(seconds)
    bare_wall = time.perf_counter() - w0

    drone = SimDrone(pad, world.fields, seed=seed)
    drone.connector.attach(get_module("temp_moisture"), 0.0, 1.0, None)
    drone.connect()
    drone.take_off(0.8)
    w0 = time.perf_counter()
    sim_s = hops(drone)
    module_wall = time.perf_counter() - w0

    carrier = drone.carrier
    steps = int(seconds / dt)
    w0 = time.perf_counter()
    for _ in range(steps):
        drone.clock.advance(dt)
        carrier.step(True)
    carrier_wall = time.perf_counter() - w0
    return {
        "hover_no_module_steps_per_s": round(seconds / dt / bare_wall),
        "hops_temp_moisture_steps_per_s": round(sim_s / dt / module_wall),
        "carrier_steps_per_s": round(steps / carrier_wall),
        "step_us": {
            "hover_no_module": round(bare_wall / (seconds / dt) * 1e6, 2),
            "hops_temp_moisture": round(module_wall / (sim_s / dt) * 1e6, 2),
            "carrier": round(carrier_wall / steps * 1e6, 2),
        },
        "simulated_s": round(seconds + sim_s, 1),
        "realtime_factor_hops": round(sim_s / module_wall, 1),
    }
