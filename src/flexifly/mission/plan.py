"""Mission planning: which module flies which legs, in what order, in how many sorties.

1. Legs that the same module serves are merged into one *stage* (the temperature & moisture module does a
   temperature leg and a humidity leg in one flight: each point is visited once and both quantities are read).
   Drops are their own stages (the hatch holds one payload).
2. Stages are ordered to minimise module swaps first and then estimated time, respecting ``after`` constraints;
   starting with the module already attached saves a swap.
3. Each stage's points are toured (:func:`~flexifly.mission.route.solve_tour`: exact up to 12 points) and split into sorties so that no
   sortie needs more than the usable battery energy minus a reserve; a point that cannot be reached and returned
   from on a full battery makes the plan raise :class:`InfeasibleMissionError`. A search (targets with a
   ``find_probability``) is ordered by least expected time to find (:func:`~flexifly.mission.route.search_order`).
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np

from flexifly.drone.base import PadPose
from flexifly.drone.battery import Battery
from flexifly.drone.modules import CAMERA, ModuleSpec, get_module, module_for_quantity
from flexifly.drone.params import DEFAULT_PARAMS, SENSOR_PARTS, SimParams
from flexifly.errors import ConfigError
from flexifly.mission.obstacles import Obstacle
from flexifly.mission.result import Leg, LegKind, Target
from flexifly.mission.route import (
    FlightSpace,
    Rect,
    distance_matrix,
    search_order,
    solve_tour,
    tour_cost,
)
from flexifly.mission.settle import DEFAULT_RULE, SettleRule
from flexifly.world.quantities import Quantity

#: the lowest cruise height (m above the floor): lower, the drone would cruise in ground effect among chair legs
MIN_CRUISE_Z_M = 0.5


class InfeasibleMissionError(ConfigError):
    """The mission cannot be flown safely (a point is out of battery range, or constraints conflict)."""


@dataclass(frozen=True)
class FlightModel:
    """Time model for budgets: cruise speed, fixed overheads and per-point dwell (seconds, metres)."""

    cruise_speed_m_s: float = 0.45  # effective average below the 0.6 m/s limit (acceleration, settling)
    takeoff_s: float = 4.0
    landing_s: float = 10.0  # approach and the ~7.8 s landing
    arrive_s: float = 2.0  # settle at each point
    image_s: float = 2.0
    drop_s: float = 3.0
    reserve_fraction: float = 0.2  # keep 20 % of the usable energy
    settle: SettleRule = DEFAULT_RULE
    settle_margin_s: float = 1.0  # noisy series settle a reading or two later than the earliest stop

    def dwell_s(self, module: ModuleSpec, quantities: Sequence[Quantity] | None = None) -> float:
        """Expected sensing dwell at a point (s): the settling rule's earliest stop for the slowest channel that is
        read (``quantities``; None = all the part's channels) plus ``settle_margin_s`` for noisy series.

        Measured on the built-in spaces the fit stops there (temperature 1.7 s, humidity 4.0 s, light 0.6 s on
        average); the old estimate of 3 tau (25 s for the temperature & moisture module) split 9-seat tasks into
        three sorties with a battery swap."""
        if module.name == CAMERA.name:
            return self.image_s
        if not module.part:
            return self.drop_s
        parts = [
            p for p in SENSOR_PARTS.get(module.part, ()) if quantities is None or p.quantity in quantities
        ]
        earliest = max((self.settle.earliest_s(p.tau_s, p.period_s) for p in parts), default=1.0)
        return earliest + self.settle_margin_s

    def travel_s(
        self, path_m: float, points: int, module: ModuleSpec, quantities: Sequence[Quantity] | None = None
    ) -> float:
        """Flying ``path_m`` (m, horizontal and vertical) at the cruise speed and acting at ``points`` points
        (arrival and dwell), in s: a sortie's duration without its take-off and landing."""
        return path_m / self.cruise_speed_m_s + points * (self.arrive_s + self.dwell_s(module, quantities))


@dataclass(frozen=True)
class Sortie:
    """One flight from the pad and back: ``targets`` in flying order, estimated duration and energy."""

    targets: tuple[Target, ...]
    length_m: float
    duration_s: float
    energy_j: float


@dataclass(frozen=True)
class Stage:
    """Everything flown with one module (and payload): the legs it serves and its sorties.

    ``full_energy_j``: what a full pack delivers at this stage's power (J), the planner's battery; each sortie was
    cut to fit ``1 - reserve_fraction`` of it."""

    module: str
    payload: str | None
    legs: tuple[Leg, ...]
    sorties: tuple[Sortie, ...]
    full_energy_j: float = math.inf

    def quantities(self) -> tuple[Quantity, ...]:
        out: list[Quantity] = []
        for leg in self.legs:
            out.extend(q for q in leg.quantities if q not in out)
        return tuple(out)

    @property
    def kind(self) -> LegKind:
        return self.legs[0].kind


@dataclass(frozen=True)
class MissionPlan:
    stages: tuple[Stage, ...]
    swaps: int
    estimated_duration_s: float
    cruise_z_m: float
    no_fly: tuple[Rect, ...] = ()
    #: furniture and people below the cruise height; None = not known (then the executor flies every segment
    #: that dips below the cruise height at the cruise height)
    obstacles: tuple[Obstacle, ...] | None = None


def module_for_leg(leg: Leg) -> ModuleSpec:
    if leg.kind is LegKind.IMAGE:
        return CAMERA
    if leg.kind is LegKind.DROP:
        return get_module("actuator")
    modules = {module_for_quantity(q).name for q in leg.quantities}
    if len(modules) != 1:
        raise ConfigError(f"leg '{leg.name}' needs several modules ({sorted(modules)}); split it into legs")
    return get_module(modules.pop())


def _group(legs: Sequence[Leg]) -> list[tuple[ModuleSpec, str | None, list[Leg]]]:
    groups: list[tuple[ModuleSpec, str | None, list[Leg]]] = []
    for leg in legs:
        module = module_for_leg(leg)
        if leg.kind is LegKind.DROP:
            groups.append((module, leg.payload, [leg]))
            continue
        for m, _, members in groups:
            if m.name == module.name and members[0].kind is not LegKind.DROP:
                members.append(leg)
                break
        else:
            groups.append((module, None, [leg]))
    return groups


def _merge_targets(legs: Sequence[Leg]) -> list[Target]:
    seen: dict[str, Target] = {}
    for leg in legs:
        for t in leg.targets:
            seen.setdefault(t.id, t)
    return list(seen.values())


def _order_ok(order: Sequence[int], groups: Sequence[tuple[ModuleSpec, str | None, list[Leg]]]) -> bool:
    position: dict[str, int] = {}
    for pos, gi in enumerate(order):
        for leg in groups[gi][2]:
            position[leg.name] = pos
    for pos, gi in enumerate(order):
        for leg in groups[gi][2]:
            for before in leg.after:
                if before not in position:
                    raise ConfigError(f"leg '{leg.name}' must come after unknown leg '{before}'")
                if position[before] > pos:
                    return False
    return True


def _vertical_m(ordered: Sequence[Target], cruise_z_m: float) -> float:
    """Vertical metres flown through ``ordered`` from and back to the cruise height: between two points at or
    above the cruise height the executor flies straight (only their difference), otherwise via the cruise
    height (the executor may fly lower hops straight too, when obstacles are known: this is the upper bound)."""
    total = 0.0
    prev = cruise_z_m
    for t in (*ordered, None):
        z = cruise_z_m if t is None else t.z_m
        if min(prev, z) >= cruise_z_m - 0.02:
            total += abs(z - prev)
        else:
            total += abs(prev - cruise_z_m) + abs(z - cruise_z_m)
        prev = z
    return total


def split_sorties(
    start: tuple[float, float, float],
    targets: Sequence[Target],
    module: ModuleSpec,
    budget_j: float,
    model: FlightModel,
    space: FlightSpace,
    cruise_z_m: float,
    quantities: Sequence[Quantity] | None = None,
    open_end: bool = False,
) -> list[Sortie]:
    """Tour ``targets`` and cut the tour into sorties that each fit ``budget_j`` (J).

    ``open_end``: the last sortie ends where the answer is ready (the executor parks there and the answer does
    not wait for the flight back), so its shortest round trip is flown in the direction that reaches the last point
    sooner.

    The travel distances are computed once (station first); the whole tour and every sortie's tour are exact up to
    12 points (:func:`~flexifly.mission.route.solve_tour`); larger trial cuts use local search without kicks (a tour
    no shorter than the final one, so a cut judged to fit does fit). A search (targets with a ``find_probability``)
    is ordered by least expected time to find and cut along that order; each sortie then orders its share again."""
    power = module.drone_power_w + module.module_power_w
    d = distance_matrix([start, *((t.x_m, t.y_m, cruise_z_m) for t in targets)], space)
    index = {id(t): k + 1 for k, t in enumerate(targets)}

    look_m = (model.arrive_s + model.dwell_s(module, quantities)) * model.cruise_speed_m_s

    search = is_search(targets)

    def build(ts: Sequence[Target], sub: np.ndarray, seq: Sequence[int]) -> Sortie:
        order = [i - 1 for i in seq[1:-1]]
        length = tour_cost(sub, order)
        ordered = tuple(ts[i] for i in order)
        vertical = _vertical_m(ordered, cruise_z_m)
        duration = (
            model.takeoff_s + model.landing_s + model.travel_s(length + vertical, len(ts), module, quantities)
        )
        return Sortie(ordered, length, duration, duration * power)

    def tour(
        ts: Sequence[Target], trial: bool = False, keep_order: bool = False
    ) -> tuple[np.ndarray, list[int]]:
        """The distances among the station and ``ts`` and the closed node sequence to fly them in."""
        nodes = [0, *(index[id(t)] for t in ts)]
        sub = d[np.ix_(nodes, nodes)]
        if keep_order:  # a search's trial cut: its share of the whole search order, most likely spots first
            return sub, [*range(len(nodes)), 0]
        if search:  # the order that finds soonest on average (a look costs its time in metres)
            return sub, search_order(sub, [t.find_probability for t in ts], look_m)[0]
        return sub, solve_tour(sub, exact_max=12, kicks=0 if trial else None)[0]

    def index_of(ts: Sequence[Target], t: Target) -> int:
        """``t``'s node in the distance matrix of ``ts`` (the station is node 0)."""
        return next(k for k, u in enumerate(ts) if u is t) + 1

    def estimate(ts: Sequence[Target], trial: bool = False, keep_order: bool = False) -> Sortie:
        return build(ts, *tour(ts, trial, keep_order))

    def last(ts: Sequence[Target], sub: np.ndarray, seq: list[int]) -> Sortie:
        """The last sortie (``seq`` its closed tour): with ``open_end`` the shortest round trip still, flown in
        the direction that reaches its last point sooner (the answer goes out there, the flight back after it).
        The shortest way to the last point alone (:func:`~flexifly.mission.route.solve_open_path`) answered a
        few seconds sooner but flew the longest way back, from the far end of the room: the battery a command
        draws is the whole flight's. A search keeps its order: leaving the way back out of its expected cost found
        objects later on the built-in office (30 + 30 find trials: 43.2 s vs 42.1 s to the answer)."""
        closed = build(ts, sub, seq)
        if not open_end or search or len(seq) < 4:
            return closed
        back = build(ts, sub, [seq[0], *seq[-2:0:-1], seq[-1]])
        return min((closed, back), key=lambda so: so.length_m - sub[index_of(ts, so.targets[-1]), 0])

    everything = list(targets)
    whole_tour = tour(everything)
    whole = build(everything, *whole_tour)
    if whole.energy_j <= budget_j:
        return [last(everything, *whole_tour)]
    for t in targets:
        if estimate([t]).energy_j > budget_j:
            raise InfeasibleMissionError(
                f"target '{t.id}' at ({t.x_m:.2f}, {t.y_m:.2f}) m cannot be reached and returned from with the "
                f"{module.name} module on one battery (needs {estimate([t]).energy_j / 1000:.1f} kJ, "
                f"budget {budget_j / 1000:.1f} kJ)"
            )
    sorties: list[Sortie] = []
    current: list[Target] = []
    for t in whole.targets:
        trial = [*current, t]
        if current and estimate(trial, trial=True, keep_order=search).energy_j > budget_j:
            sorties.append(estimate(current))
            current = [t]
        else:
            current = trial
    if current:
        sorties.append(last(current, *tour(current)))
    return sorties


def is_search(targets: Sequence[Target]) -> bool:
    """Whether ``targets`` are a search (they carry the probability of finding the object there)."""
    return any(t.find_probability > 0 for t in targets)


def plan_mission(
    legs: Sequence[Leg],
    pad: PadPose,
    attached: str | None = None,
    *,
    cruise_z_m: float = 1.2,
    no_fly: Sequence[Rect] = (),
    obstacles: Sequence[Obstacle] | None = None,
    model: FlightModel | None = None,
    params: SimParams = DEFAULT_PARAMS,
    open_end: bool = False,
) -> MissionPlan:
    """Group, order and split ``legs`` into a :class:`MissionPlan` starting from the pad with ``attached`` on.

    ``open_end``: the mission's last sortie takes the shortest way to its last point rather than the shortest
    round trip (for an executor that parks there and answers before flying back; see :func:`split_sorties`).

    ``obstacles`` (e.g. :func:`~flexifly.mission.obstacles.plan_obstacles`) lets the executor fly straight
    between points below the cruise height when the segment clears them; None keeps the cruise-height rule."""
    if not legs:
        raise ConfigError("a mission needs at least one leg")
    if not (math.isfinite(cruise_z_m) and cruise_z_m >= MIN_CRUISE_Z_M):
        raise ConfigError(
            f"cruise height {cruise_z_m} m: it must be at least {MIN_CRUISE_Z_M} m above the floor"
        )
    names = [leg.name for leg in legs]
    if len(set(names)) != len(names):
        raise ConfigError(f"leg names must be unique: {names}")
    model = model or FlightModel()
    space = FlightSpace(no_fly)
    groups = _group(legs)
    start = (pad.x_m, pad.y_m, cruise_z_m)
    full = Battery(params.battery)

    def full_j(module: ModuleSpec) -> float:
        return full.usable_energy_j(module.drone_power_w + module.module_power_w)

    def budget(module: ModuleSpec) -> float:
        return full_j(module) * (1.0 - model.reserve_fraction)

    def make_stage(gi: int, last: bool = False) -> Stage:
        module, payload, members = groups[gi]
        quantities = tuple(dict.fromkeys(q for leg in members for q in leg.quantities))
        sorties = split_sorties(
            start, _merge_targets(members), module, budget(module), model, space, cruise_z_m,
            quantities or None, open_end=last,
        )  # fmt: skip
        return Stage(module.name, payload, tuple(members), tuple(sorties), full_j(module))

    def open_last(gi: int) -> bool:
        return open_end and not is_search(_merge_targets(groups[gi][2]))

    # one stage is also the last: plan it open at once (more stages: closed, to choose the order by)
    single = len(groups) == 1
    stage_cache = {gi: make_stage(gi, last=single and open_last(gi)) for gi in range(len(groups))}

    best: tuple[tuple[int, float], tuple[int, ...]] | None = None
    orders = itertools.permutations(range(len(groups))) if len(groups) <= 7 else [tuple(range(len(groups)))]
    for order in orders:
        if not _order_ok(order, groups):
            continue
        swaps = 0
        have = attached
        for gi in order:
            stage = stage_cache[gi]
            need_swap = have != stage.module or stage.payload is not None
            swaps += int(need_swap)
            have = stage.module
        time_s = sum(s.duration_s for gi in order for s in stage_cache[gi].sorties)
        key = (swaps, time_s)
        if best is None or key < best[0]:
            best = (key, tuple(order))
    if best is None:
        raise InfeasibleMissionError("the legs' 'after' constraints form a cycle")
    (swaps, time_s), order = best
    stages = [stage_cache[gi] for gi in order]
    if not single and open_last(order[-1]):
        stages[-1] = make_stage(order[-1], last=True)  # a search keeps its order (split_sorties)
        time_s = sum(so.duration_s for st in stages for so in st.sorties)
    return MissionPlan(
        tuple(stages),
        swaps,
        time_s,
        cruise_z_m,
        tuple(no_fly),
        None if obstacles is None else tuple(obstacles),
    )


def sortie_energy_ok(energy_needed_j: float, usable_j: float, reserve_fraction: float) -> bool:
    """Whether a sortie needing ``energy_needed_j`` fits what the battery can still give, keeping the reserve."""
    return energy_needed_j <= usable_j * (1.0 - reserve_fraction) and math.isfinite(energy_needed_j)


def first_sortie_needs_service(
    plan: MissionPlan, usable_j: Callable[[float], float], reserve_fraction: float
) -> bool:
    """Whether the executor will service the battery before ``plan``'s first sortie: its planned energy does not
    fit what the battery gives at that stage's power (``usable_j(power_w)``, J), keeping the reserve."""
    for stage in plan.stages:
        if stage.sorties:
            spec = get_module(stage.module)
            usable = usable_j(spec.drone_power_w + spec.module_power_w)
            return not sortie_energy_ok(stage.sorties[0].energy_j, usable, reserve_fraction)
    return False
