"""Surveillance: watch until the event or the end of the watch ("tell me if any chemical spills", "tell me if
someone comes in"). FlexiFly patrols the candidate places, guided by the cameras (a new puddle sends the drone
straight there); the static sensor network is polled; the camera systems look for what they can see appear."""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any, Protocol

import numpy as np

from flexifly.assistant.analysis import Measured, above_reference
from flexifly.assistant.perception import MERGE_RADIUS_M, Place
from flexifly.assistant.planning.plan import Decision, Leg, Modality, TaskPlan
from flexifly.assistant.result import LegOutcome
from flexifly.assistant.tasks.context import Job, LegContext, evidence_at, leg_outcome, location, quantity_of
from flexifly.assistant.tasks.legs import modality_of
from flexifly.assistant.tasks.places import PLAN_MERGE_RADIUS_M, reference_target, sense_point
from flexifly.assistant.tasks.sentinel import CHECK_S, SETTLE_S, PadSentinel, station_shares_air
from flexifly.assistant.tasks.systems import BySystem, SensorGrid
from flexifly.drone.modules import module_for_quantity
from flexifly.mission.layouts import MAX_PATROL_POINTS
from flexifly.mission.plan import FlightModel, first_sortie_needs_service
from flexifly.mission.result import Leg as MissionLeg
from flexifly.mission.result import LegKind, MissionResult, PointResult
from flexifly.world.catalog import OBJECT_CLASSES
from flexifly.world.quantities import Quantity

PATROL_PERIOD_S = 30.0  # surveillance: time between patrols (camera snapshots or drone sorties)
#: FlexiFly's promise for a sensed watch: an event at a watched place is alerted within this (the seed's watches
#: alert within about a minute of the event; the evaluation counts an alert up to 120 s after it, issue 21). The
#: drone rests on the pad between patrols as long as that allows (:func:`patrol_gap_s`) instead of flying them
#: back to back: the batteries a watch drew were its evaluation's main cost (0.9 executions per battery)
ALERT_BOUND_S = 120.0
#: a watch's ambient reference is read again after this long (s): background PM2.5, alcohol vapour and CO2 change
#: with the building's air exchange (about one air change an hour: an hour's time constant) and the alert margins
#: are tens of units (35 µg/m³, 20 ppm), so a reading five minutes old still is the ambient; a patrol without it
#: flies one point less
AMBIENT_REFRESH_S = 300.0
#: what the cameras see appear when a watched event happens (a watch sends the drone to confirm it)
EVENT_CUES: dict[Modality, tuple[str, ...]] = {Modality.ALCOHOL: ("puddle",), Modality.PM25: ("smoke",)}


@dataclass(frozen=True)
class Patrol:
    """A sensed watch: the leg, what is read, the places watched and when the watch ends (model time, s)."""

    index: int
    leg: Leg
    q: Quantity
    places: list[Place]
    end_s: float

    @property
    def threshold(self) -> float:
        return self.leg.threshold_above_ambient or 0.0

    def event(self, summary: str, **fields: Any) -> LegOutcome:
        """The outcome of the event seen."""
        modality = self.leg.modality.value if self.leg.modality is not None else ""
        return leg_outcome(self.index, "surveillance", modality, "done", summary=summary, **fields)


class Watcher(Protocol):
    """How a system watches: by sight for a thing to appear or go, and for a sensed event."""

    def by_sight(self, ctx: LegContext, index: int, leg: Leg) -> LegOutcome: ...

    def sensed(self, ctx: LegContext, patrol: Patrol) -> LegOutcome: ...


class CamerasWatch:
    """The camera systems: the ceiling cameras look every PATROL_PERIOD_S; of sensed events they see only those
    with a visible cue (a puddle, smoke once it is thick enough to show; fumes they do not see)."""

    def by_sight(self, ctx: LegContext, index: int, leg: Leg) -> LegOutcome:
        return camera_watch(ctx, index, leg)

    def sensed(self, ctx: LegContext, patrol: Patrol) -> LegOutcome:
        leg = patrol.leg
        while ctx.now_s < patrol.end_s and not ctx.cancelled():
            if leg.modality in EVENT_CUES:
                cues = ctx.look(EVENT_CUES[leg.modality], fresh=True)
                if cues:
                    c = cues[0]
                    return patrol.event(
                        f"The cameras see a {c.label} at ({c.x_m:.1f}, {c.y_m:.1f}) m.",
                        locations=[location(c)],
                        event_s=ctx.now_s,
                    )
            ctx.wait(PATROL_PERIOD_S)
        return quiet_watch(patrol.index, leg)


class DroneWatch(CamerasWatch):
    """FlexiFly: the cameras look, and the drone patrols and confirms with its sensor (see :func:`drone_watch`)."""

    def sensed(self, ctx: LegContext, patrol: Patrol) -> LegOutcome:
        places = plan_vouched(patrol.places)
        return drone_watch(ctx, patrol.index, patrol.leg, places, patrol.end_s)


def plan_vouched(places: Sequence[Place]) -> list[Place]:
    """The watched places the floor plan vouches for: where it lists items of the watch's kinds (a stove, benches),
    a camera find that names no movable thing (an "oven" where the plan has no stove: the plan calls a hob or an
    oven a stove) is left out, as fixed appliances and furniture neither appear nor move; what can be moved (a pan,
    a pot) the cameras find stays. Without such plan items every find stays."""
    if all(p.from_detector for p in places):
        return list(places)
    return [p for p in places if not p.from_detector or p.label.replace(" ", "_") in OBJECT_CLASSES]


class GridWatch:
    """The static sensor network: sees nothing; polled every PATROL_PERIOD_S, it alerts when its interpolated value
    at a watched place is above its median by the threshold."""

    def by_sight(self, ctx: LegContext, index: int, leg: Leg) -> LegOutcome:
        return quiet_watch(index, leg)

    def sensed(self, ctx: LegContext, patrol: Patrol) -> LegOutcome:
        places, q = patrol.places, patrol.q
        grid = SensorGrid(ctx, q, seed=patrol.index)
        while ctx.now_s < patrol.end_s and not ctx.cancelled():
            if places:
                values = grid.at([(p.x_m, p.y_m) for p in places], ctx.now_s)
                ambient = float(np.median(grid.read(ctx.now_s)))
                k = int(np.argmax(values))
                if values[k] - ambient > patrol.threshold:
                    p = places[k]
                    return patrol.event(
                        f"Static sensors: {patrol.leg.event or q.value} near {p.label}.",
                        locations=[location(p)],
                        event_s=ctx.now_s,
                        ambient=ambient,
                    )
            ctx.wait(PATROL_PERIOD_S)
        return quiet_watch(patrol.index, patrol.leg)


def surveillance(ctx: LegContext, index: int, leg: Leg, how: Watcher) -> LegOutcome:
    """Watch until the event or the end of the watch: by sight for a thing to appear or go (camera legs), else
    over the candidate places of a sensed event as ``how`` does it."""
    if leg.modality is Modality.CAMERA:
        return how.by_sight(ctx, index, leg)
    q = quantity_of(leg)
    labels = [t.label for t in leg.targets] or ["table"]
    places = ctx.look(labels, places_from_plan=True)[:MAX_PATROL_POINTS]
    end_s = ctx.now_s + (leg.watch_s or 600.0)
    return how.sensed(ctx, Patrol(index, leg, q, places, end_s))


def run(ctx: LegContext, job: Job, how: Watcher) -> list[LegOutcome]:
    """The watch row's handler: one leg."""
    return [surveillance(ctx, job.index, job.leg, how)]


def trial(plan: TaskPlan) -> str | None:
    """The food-burning and chemical-spill trials."""
    return {Modality.PM25: "food_burning", Modality.ALCOHOL: "chemical_spill"}.get(plan.legs[0].modality)  # type: ignore[arg-type]


STRATEGIES: BySystem[Watcher] = BySystem(
    flexifly=DroneWatch(), camera=CamerasWatch(), arck=CamerasWatch(), sensor=GridWatch()
)


class Watch:
    """A drone watch across patrols: the latest ambient reference reading, and the first point above it (checked as
    each point is read, so the drone turns back and the alert goes out at once)."""

    def __init__(self, q: Quantity, threshold: float) -> None:
        self.q = q
        self.threshold = threshold
        self.ambient: Measured | None = None
        self.ambient_t_s = 0.0
        self.place_of: dict[str, Place] = {}
        self.found: tuple[Place, PointResult, Any, Measured, float] | None = None
        #: a sortie that reads every place before it decides (:func:`sortie` with ``whole``): the hits so far
        self.hits: dict[str, tuple[Place, PointResult, Any, Measured, float]] | None = None

    def _reading(self, pt: PointResult) -> Any:
        return next((r for r in pt.readings if r.quantity is self.q), None)

    def pad_reference(self, sentinel: PadSentinel) -> None:
        """Take the sentinel's baseline, the air at the station before any rise, as the ambient reference when it
        is newer than the last one (a patrol then flies no reference point: one point less)."""
        if sentinel.baseline is not None and sentinel.baseline_t_s > self.ambient_t_s:
            self.ambient = Measured("ambient at the station", sentinel.baseline, sentinel.baseline_error())
            self.ambient_t_s = sentinel.baseline_t_s

    def on_point(self, pt: PointResult) -> None:
        rd = self._reading(pt)
        if pt.target.id == "ambient" and rd is not None:
            self.ambient = Measured("ambient", rd.value, rd.uncertainty)
            self.ambient_t_s = float(rd.series.arrays()[0][-1])
        else:  # against the latest ambient reading (this patrol's or the last one's)
            self.check(pt)

    def check(self, pt: PointResult) -> None:
        rd, p = self._reading(pt), self.place_of.get(pt.target.id)
        if rd is None or p is None or self.ambient is None or self.found is not None:
            return
        hit, _ = above_reference(Measured(p.label, rd.value, rd.uncertainty), self.ambient, self.threshold)
        if hit:  # the alert goes out when both readings are in
            alert_s = max(float(rd.series.arrays()[0][-1]), self.ambient_t_s)
            if self.hits is not None:
                self.hits[pt.target.id] = (p, pt, rd, self.ambient, alert_s)
            else:
                self.found = (p, pt, rd, self.ambient, alert_s)


def alert(
    leg: Leg, index: int, q: Quantity, found: tuple[Place, PointResult, Any, Measured, float]
) -> LegOutcome:
    p, pt, rd, ref_m, alert_s = found
    return leg_outcome(
        index,
        "surveillance",
        modality_of(leg).value,
        "done",
        summary=f"Alert: {leg.event or q.value} at {p.label} ({p.x_m:.1f}, {p.y_m:.1f}) m, "
        f"{rd.value:.0f} {rd.unit} vs {ref_m.value:.0f} ambient, at t = {alert_s:.0f} s.",
        locations=[location(p)],
        candidates=[evidence_at(p, pt, q)],
        event_s=alert_s,
        ambient=ref_m.value,
    )


def patrol_legs(
    ctx: LegContext, index: int, leg: Leg, places: Sequence[Place], reference: bool = True
) -> list[MissionLeg]:
    """What a watch sortie flies: a reading at each of ``places`` and (``reference``) an ambient reference."""
    targets = [sense_point(ctx, p, modality_of(leg), False) for p in places]
    ref = (reference_target(ctx, places, targets[0].z_m),) if reference else ()
    return [MissionLeg(f"leg{index}", LegKind.SENSE, (*targets, *ref), (quantity_of(leg),))]


def reference_due(ctx: LegContext, watch: Watch) -> bool:
    """Whether a patrol reads the ambient reference again: the first time, and once the last reading is
    :data:`AMBIENT_REFRESH_S` old (between, the patrol reads the watched places only)."""
    return watch.ambient is None or ctx.now_s - watch.ambient_t_s >= AMBIENT_REFRESH_S


def sortie(
    ctx: LegContext,
    legs: list[MissionLeg],
    places: Sequence[Place],
    watch: Watch,
    whole: bool = False,
) -> MissionResult:
    """One watch sortie flying ``legs`` (:func:`patrol_legs` of ``places``: a reading at each, then the ambient
    reference); the drone turns back at the first hit. With ``whole`` (the air at the pad rose: a room's air is
    up, so every place in it may read above a reference outside it) it reads every place and alerts at the
    highest hit, once the last reading is in."""
    targets = legs[0].targets[: len(places)]
    watch.place_of = {t.id: p for p, t in zip(places, targets, strict=True)}
    watch.hits = {} if whole else None
    res = ctx.fly(
        legs,
        on_point=watch.on_point,
        until=lambda: watch.found is not None,
        park=False,  # a watch's alert already goes out at the reading; its patrols are timed whole
    )
    for pt in res.points:  # points read before this sortie's ambient reference
        watch.check(pt)
    if watch.hits:
        read_s = [
            float(r.series.arrays()[0][-1]) for pt in res.points for r in pt.readings if r.quantity is watch.q
        ]
        p, pt, rd, ref, _ = max(watch.hits.values(), key=lambda h: h[2].value)
        watch.found = (p, pt, rd, ref, max([*read_s, watch.ambient_t_s]))
    watch.hits = None
    return res


def flight_s(res: MissionResult) -> float:
    """The seconds a sortie flew (its battery services left out)."""
    return res.duration_s - sum(b.duration_s for b in res.battery_services)


def patrol_fits(ctx: LegContext, legs: list[MissionLeg], last: MissionResult | None, end_s: float) -> bool:
    """Whether another patrol flying ``legs`` (as long as ``last``) would end within the watch, a battery service
    first included when the executor would give it one (a spare's swap, or an hour of charging when no spare is
    charged): the plan's own energy estimate against what the battery gives now."""
    if last is None:
        return True
    flown_s = flight_s(last)
    drone = ctx.space.drone
    plan = ctx.plan(legs, park=False)
    service_s = 0.0
    if plan is not None and first_sortie_needs_service(
        plan, drone.usable_energy_j, FlightModel().reserve_fraction
    ):
        service_s = ctx.space.station.battery_service_estimate_s(drone)
    return ctx.now_s + service_s + flown_s <= end_s


def patrol_gap_s(patrol_s: float) -> float:
    """Start-to-start time (s) of patrols that each fly ``patrol_s``: an event that begins just after the drone
    read a place is read on the next patrol's visit, one gap later, and alerted by the end of that visit's
    reading, which takes less than a whole patrol: gap + flight <= :data:`ALERT_BOUND_S`; never less than the
    flight itself (back to back, when a patrol takes half the bound or more). Plumes from the watched sources
    pass the alert margin within seconds at the sensing point (world/fields.py's near field), so the bound is
    the patrols' to spend."""
    return max(patrol_s, ALERT_BOUND_S - patrol_s)


def new_cues(ctx: LegContext, labels: Sequence[str], known: list[Place]) -> list[Place]:
    """Visual cues (a puddle) the cameras see now that were not there before (each is reported once)."""
    fresh = [
        c
        for c in ctx.look(labels, fresh=True, big=True)
        if all(math.hypot(c.x_m - k.x_m, c.y_m - k.y_m) >= PLAN_MERGE_RADIUS_M for k in known)
    ]
    known.extend(fresh)
    return fresh


def prepare_module(ctx: LegContext, q: Quantity) -> None:
    """Fit the watch's sensor module at the station now, so it warms up on the pad while the cameras watch (a
    failed swap is left to the first sortie, which retries and reports it): the swap ahead, collected at once (it
    replaces an earlier leg's unflown one)."""
    ctx.home()
    ctx.prefit(module_for_quantity(q).name)
    ctx.finish_prefit()


def quiet_watch(index: int, leg: Leg) -> LegOutcome:
    """The outcome of a watch in which nothing happened."""
    return leg_outcome(
        index,
        "surveillance",
        modality_of(leg).value,
        "done",
        summary=f"Nothing happened during the {leg.watch_s or 600:.0f} s watch.",
    )


def sentinel_split(
    ctx: LegContext, index: int, leg: Leg, places: Sequence[Place]
) -> tuple[list[Place], list[Place]]:
    """The watched places the docked drone's sentinel covers (their room shares air with the station's, and a
    sortie from the pad reads each within half the alert bound, leaving the other half for the room's air to rise
    at the pad) and those still patrolled."""
    covered: list[Place] = []
    patrolled: list[Place] = []
    for p in places:
        ok = station_shares_air(ctx.space.plan, p.x_m, p.y_m)
        if ok:
            plan = ctx.plan(patrol_legs(ctx, index, leg, [p], reference=False), park=False)
            ok = plan is not None and plan.estimated_duration_s <= ALERT_BOUND_S / 2
        (covered if ok else patrolled).append(p)
    return covered, patrolled


def drone_watch(ctx: LegContext, index: int, leg: Leg, places: Sequence[Place], end_s: float) -> LegOutcome:
    """Camera + FlexiFly watch. While the drone is docked the ceiling cameras look every PATROL_PERIOD_S on the
    watch's clock; a new visual cue (a puddle) sends the drone straight there to confirm with its sensor. The docked
    drone's own module reads the air at the pad (:class:`~flexifly.assistant.tasks.sentinel.PadSentinel`): when it
    rises, the drone flies to the places whose rooms share air with the station's. The places it cannot watch
    that way are patrolled, for events no camera sees (fumes, smoke), when the sensor is warm, the last patrol
    started :func:`patrol_gap_s` ago (it rests on the pad in between) and a patrol (with the battery service it
    needs) would end within the watch."""
    q = quantity_of(leg)
    watch = Watch(q, leg.threshold_above_ambient or 0.0)
    cue_labels = EVENT_CUES.get(modality_of(leg), ())
    t_start = ctx.now_s
    known = ctx.look(cue_labels, big=True) if cue_labels else []
    pending: list[Place] = []
    last: MissionResult | None = None
    last_start_s = -math.inf
    covered, patrolled = sentinel_split(ctx, index, leg, places) if places else ([], [])
    sentinel = PadSentinel(q, watch.threshold) if ctx.space.plan.station is not None else None
    alarm: MissionResult | None = None
    alarm_start_s = -math.inf
    held: list[
        Place
    ] = []  # cues in rooms the sentinel watches: read with the watched places when the pad's air rises
    prepare_module(ctx, q)

    looked_s = t_start

    def next_tick() -> float:
        return t_start + (math.floor((ctx.now_s - t_start) / PATROL_PERIOD_S + 1e-9) + 1) * PATROL_PERIOD_S

    def on_tick() -> bool:
        """Docked on the watch's clock: these frames are the ones the camera-only systems see too (shared)."""
        k = (ctx.now_s - t_start) / PATROL_PERIOD_S
        return abs(k - round(k)) < 1e-6 and ctx.now_s - looked_s >= PATROL_PERIOD_S - 1e-6

    flights: list[MissionResult] = []

    def fly(legs: list[MissionLeg], where: Sequence[Place], whole: bool = False) -> MissionResult:
        if sentinel is not None:
            sentinel.disarm()  # the drone leaves the pad: a fresh baseline once it is back
        flights.append(sortie(ctx, legs, where, watch, whole))
        return flights[-1]

    while ctx.now_s < end_s and not ctx.cancelled():
        if cue_labels and on_tick():
            looked_s = ctx.now_s
            pending.extend(new_cues(ctx, cue_labels, known))
        while pending and ctx.now_s < end_s:
            cue = [pending.pop(0)]
            if (
                sentinel is not None
                and sentinel.ready
                and station_shares_air(ctx.space.plan, cue[0].x_m, cue[0].y_m)
            ):
                held.extend(
                    cue
                )  # the air at the pad would show it: read with every watched place when it rises
                continue
            fly(patrol_legs(ctx, index, leg, cue), cue)
            if watch.found is not None:
                return alert(leg, index, q, watch.found)
        module = ctx.space.drone.module
        warm = (
            module is None or q not in module.quantities or ctx.space.drone.carrier.ready_at_s(q) <= ctx.now_s
        )
        if sentinel is not None and warm and module is not None and q in module.quantities:
            if not sentinel.armed:  # the module warmed up on the pad, or the drone is back from a sortie
                sentinel.arm(ctx.now_s, SETTLE_S if flights else 0.0)
            gap_ok = alarm is None or ctx.now_s >= alarm_start_s + patrol_gap_s(flight_s(alarm)) - 1e-6
            risen = sentinel.rise(ctx.space.drone.carrier, ctx.now_s)
            watch.pad_reference(sentinel)
            if covered and gap_ok and risen is not None:
                where = [*covered, *held]
                legs = patrol_legs(ctx, index, leg, where, reference_due(ctx, watch))
                if patrol_fits(ctx, legs, alarm, end_s):
                    held = []
                    alarm_start_s = ctx.now_s
                    alarm = fly(legs, where, whole=True)
                    if watch.found is not None:
                        return alert(leg, index, q, watch.found)
        patrol = (
            patrol_legs(ctx, index, leg, patrolled, reference_due(ctx, watch)) if patrolled and warm else None
        )
        due = last is None or ctx.now_s >= last_start_s + patrol_gap_s(flight_s(last)) - 1e-6
        if patrol is not None and due and patrol_fits(ctx, patrol, last, end_s):
            last_start_s = ctx.now_s
            last = fly(patrol, patrolled)
            if watch.found is not None:
                return alert(leg, index, q, watch.found)
        step = next_tick() - ctx.now_s
        if sentinel is not None and sentinel.armed:
            step = min(step, CHECK_S)
        ctx.wait(max(step, 0.0))
    return quiet_watch(index, leg)


def camera_watch(ctx: LegContext, index: int, leg: Leg) -> LegOutcome:
    """Watch by sight for a thing to appear ("tell me if someone comes in": one the cameras did not see at the
    start) or to go (decision ``absent``: one they saw is no longer there): the ceiling cameras look every
    PATROL_PERIOD_S until it happens or the watch ends (the static sensors see nothing)."""
    thing = leg.targets[0].label if leg.targets else "object"
    absent = leg.decision is Decision.ABSENT
    big = thing.startswith("person")
    end_s = ctx.now_s + (leg.watch_s or 600.0)
    start = ctx.look([thing], big=big)
    if absent and not start:
        return leg_outcome(
            index,
            "surveillance",
            "camera",
            "done",
            summary=f"The cameras do not see a {thing} now.",
            event_s=ctx.now_s,
        )

    def near(p: Place, others: Sequence[Place]) -> bool:
        return any(math.hypot(p.x_m - o.x_m, p.y_m - o.y_m) < MERGE_RADIUS_M * 2 for o in others)

    while ctx.now_s < end_s and not ctx.cancelled():
        ctx.wait(PATROL_PERIOD_S)
        seen = ctx.look([thing], fresh=True, big=big)
        changed = (
            [p for p in start if not near(p, seen)] if absent else [p for p in seen if not near(p, start)]
        )
        if changed:
            p = changed[0]
            summary = (
                f"The {thing} at ({p.x_m:.1f}, {p.y_m:.1f}) m is gone."
                if absent
                else f"The cameras see a {thing} at ({p.x_m:.1f}, {p.y_m:.1f}) m that was not there before."
            )
            return leg_outcome(
                index,
                "surveillance",
                "camera",
                "done",
                summary=summary,
                locations=[location(p, p.score)],
                event_s=ctx.now_s,
            )
    return quiet_watch(index, leg)
