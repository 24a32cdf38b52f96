"""What running a leg needs and what it gives back: the leg context (the space, its perception, the system under
test, drone control), the job a task handler is given, and the outcome and evidence it answers with.

The four systems differ only in what they may use: ``camera`` asks the VLM about the whole stitched view;
``arck`` asks about ARCK-Means crops; ``flexifly`` adds the drone (close-up camera, sensors, payload); ``sensor`` is
the preliminary study's static network of 9 sensors on a grid, interpolated at the candidates.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from flexifly.assistant.perception import PER_CAMERA, Perception, Place, Snapshot, Survey
from flexifly.assistant.planning.plan import Leg, Modality, TaskPlan
from flexifly.assistant.result import CandidateEvidence, LegOutcome, Location, SeriesPoint, System
from flexifly.assistant.space import Space
from flexifly.assistant.tasks.places import PLAN_MERGE_RADIUS_M, fixtures, furniture_under, reachable
from flexifly.assistant.tasks.words import item_name
from flexifly.drone.station.base import PendingSwap, serves
from flexifly.errors import HardwareError
from flexifly.mission.executor import ExecutorConfig, MissionExecutor
from flexifly.mission.obstacles import plan_obstacles
from flexifly.mission.plan import MissionPlan, plan_mission
from flexifly.mission.result import (
    Calibration,
    FaultKind,
    FinalState,
    LegKind,
    MissionResult,
    MissionStatus,
    PointResult,
    Target,
)
from flexifly.mission.result import Leg as MissionLeg
from flexifly.mission.settle import DEFAULT_TOLERANCES, Tolerance
from flexifly.store.base import EventKind
from flexifly.world.model import Furniture
from flexifly.world.quantities import Quantity

#: the systems under test, by name
SYSTEMS: tuple[System, ...] = ("flexifly", "camera", "arck", "sensor")
WHOLE_VIEW = "whole"
#: crops asked about by the camera baseline (the whole view) and by the others; a system that asks about the whole
#: view reads big things there too, the others in each camera's own view
METHOD_BY_SYSTEM = {
    "camera": WHOLE_VIEW,
    "arck": "arck-window",
    "flexifly": "arck-window",
    "sensor": "arck-window",
}
#: what a camera can see that hints at a sensed criterion (the camera-only systems look for these); the twin shows
#: a lit burner's glow, a running tap's stream and thick smoke as such things (docs/world.md, "Scenes")
VISUAL_CUES: dict[tuple[Modality, bool], tuple[str, ...]] = {
    (Modality.TEMPERATURE, True): ("heater", "kettle", "burner glow"),
    (Modality.TEMPERATURE, False): ("fan",),
    (Modality.HUMIDITY, True): ("humidifier", "kettle", "plant", "water stream"),
    (Modality.HUMIDITY, False): ("heater",),
    (Modality.LIGHT, True): ("floor lamp", "lamp"),
    (Modality.LIGHT, False): ("floor lamp", "lamp"),
    (Modality.PM25, True): ("smoke", "pan", "pot"),
    (Modality.ALCOHOL, True): ("puddle",),
}


@dataclass(frozen=True)
class _Prefit:
    """A swap asked for ahead of a flight: for which module, when (drone clock, s) and at what model time (s)."""

    module: str
    pending: PendingSwap
    clock_s: float
    model_s: float


@dataclass
class LegContext:
    """What running a leg needs: the space, its perception, the system, and how to report."""

    space: Space
    perception: Perception
    system: str
    emit: Callable[[EventKind, dict[str, Any]], None]
    cancelled: Callable[[], bool]
    image_sink: Callable[[str, np.ndarray], str]
    snapshot: Snapshot | None = None
    drone_time_s: float = 0.0
    missions: list[MissionResult] = field(default_factory=list)
    #: the last mission's executor while its drone hovers at its last point (the answer goes out before the
    #: return; :meth:`home` flies it back)
    parked: MissionExecutor | None = None
    #: the command's last leg runs now: its flights may end where the answer is ready (routes with an open end)
    last_leg: bool = True
    #: model time (s) that ran while the station fitted a module (:meth:`prefit`): the execution time counts it
    #: once, inside the drone time of the swap
    overlap_s: float = 0.0
    #: ids of the targets left out of a flight because no point near them can be reached (in a no-fly zone)
    unreachable: list[str] = field(default_factory=list)
    #: each module's calibration against the station's reference, kept while it stays attached (mission.calibrate)
    calibrations: dict[str, tuple[Calibration, ...]] = field(default_factory=dict)
    _prefit: _Prefit | None = None

    @property
    def now_s(self) -> float:
        return self.space.drone.clock.now_s()

    @property
    def uses_drone(self) -> bool:
        return self.system == "flexifly"

    def prefit(self, module: str, payload: str | None = None) -> None:
        """Have the station fit ``module`` now, while the models look at the cameras' frames, so that the flight
        which needs it does not wait for the swap (the plan names the module before perception names the places).
        Only a docked drone, and only when another module is on; the next flight, wait or :meth:`finish_prefit`
        collects it."""
        drone = self.space.drone
        if self._prefit is not None:
            if self._prefit.module == module:
                return
            self.drop_prefit()  # an earlier leg's, not flown: this leg's module instead
        if not self.uses_drone or self.parked is not None or drone.flying:
            return
        if (
            drone.module is not None
            and drone.module.name == module
            and payload is None
            and serves(module, None, drone.carrier.payload)
        ):
            return
        station = self.space.station
        if not station.dock(drone).seated:
            return
        pending = station.begin_swap(drone, module, payload)
        self._prefit = _Prefit(module, pending, self.now_s, self.perception.stats.total_s)

    def finish_prefit(self) -> None:
        """Collect the swap :meth:`prefit` asked for: its time is drone time; the model time that ran meanwhile,
        up to the swap's length, is :attr:`overlap_s`. A failed swap is reported; the flight's own swap retries."""
        if self._prefit is None:
            return
        p, self._prefit = self._prefit, None
        try:
            result = p.pending.result()
            swap_s = float(result.duration_s)
            done = {"ok": result.ok, "attached": result.attached, "duration_s": result.duration_s}
        except HardwareError as exc:  # the station's link failed mid-swap: the flight's own swap tries again
            swap_s = self.now_s - p.clock_s
            done = {"ok": False, "attached": None, "duration_s": swap_s, "error": str(exc)}
        # the swap's own seconds (on hardware the clock also ran while the models did, before or after them)
        took = min(swap_s, self.now_s - p.clock_s)
        self.drone_time_s += took
        self.overlap_s += min(max(self.perception.stats.total_s - p.model_s, 0.0), took)
        self.emit(EventKind.SWAP, {**done, "ahead": True})

    def drop_prefit(self) -> None:
        """The command ends with a swap asked for ahead that no flight collected: withdrawn if it has not started
        (the simulated station), else collected (a station swapping in the background finishes it)."""
        if self._prefit is not None and self._prefit.pending.cancel():
            self._prefit = None
        self.finish_prefit()

    def look(
        self,
        targets: Sequence[str],
        fresh: bool = False,
        places_from_plan: bool = False,
        big: bool = False,
    ) -> list[Place]:
        """Snapshot (once per leg unless ``fresh``) and locate ``targets`` with this system's crops; with
        ``places_from_plan`` add the floor plan's furniture of those kinds (seats, the stove, benches), which the
        crops may cut off, merged with what the cameras found. ``big`` targets (people, a spill) are read in each
        camera's own view, which shows them well enough without segmenting."""
        return self.survey(targets, fresh, places_from_plan, big).places

    def survey(
        self,
        targets: Sequence[str],
        fresh: bool = False,
        places_from_plan: bool = False,
        big: bool = False,
    ) -> Survey:
        """:meth:`look`, with the floor areas of the crops in which the VLM said a target is."""
        if self.snapshot is None or fresh:
            self.home()  # the cameras look at a docked drone, as before any flight
            self.snapshot = self.perception.snapshot()
        method = METHOD_BY_SYSTEM[self.system]
        people = bool(targets) and all(t.startswith("person") for t in targets)
        if method != WHOLE_VIEW and (big or people):
            method = PER_CAMERA
        found = self.perception.survey(self.snapshot, list(targets), method)
        places = found.places
        if places_from_plan:  # the floor plan's position wins where a camera detection matches a plan item
            plan = fixtures(self, targets)
            places = plan + [
                p
                for p in places
                if all(p.distance_m(q) >= PLAN_MERGE_RADIUS_M for q in plan)
                and furniture_under(self, p) is None  # on a plan item's footprint: that item (a 2 m sofa)
            ]
        fmap = self.snapshot.floor_map
        regions = self.perception.regions(self.snapshot, method)
        self.emit(
            EventKind.PERCEPTION,
            {
                "targets": list(targets),
                "method": method,
                "regions": [list(r.box) for r in regions],
                "regions_m": [
                    [*fmap.px_to_floor(r.box[0], r.box[3]), *fmap.px_to_floor(r.box[2], r.box[1])]
                    for r in regions
                ],
                "yes_areas_m": [list(a) for a in found.yes_areas_m],
                "candidates": [
                    {"label": p.label, "x_m": p.x_m, "y_m": p.y_m, "score": p.score} for p in places
                ],
            },
        )
        return Survey(places, found.yes_areas_m)

    def plan(self, legs: list[MissionLeg], park: bool = True) -> MissionPlan | None:
        """The plan :meth:`fly` flies for ``legs`` from the drone's present module (targets by a no-fly zone moved
        clear of it, those that cannot be dropped and named in :attr:`unreachable`; None when none is left)."""
        drone = self.space.drone
        attached = drone.module.name if drone.module is not None else None
        legs = reachable_legs(self, legs)
        if not legs:
            return None
        return plan_mission(
            legs,
            self.space.pad,
            attached,
            no_fly=self.space.no_fly,
            obstacles=plan_obstacles(self.space.plan),
            open_end=park and self.last_leg,
        )

    def fly(
        self,
        legs: list[MissionLeg],
        on_point: Callable[[PointResult], None] | None = None,
        until: Callable[[], bool] | None = None,
        park: bool = True,
        tolerances: Mapping[Quantity, Tolerance] | None = None,
    ) -> MissionResult:
        """Plan and fly ``legs`` from the station; every point is reported as it is done; ``until`` ends the
        mission early (the drone returns) once it is true, e.g. when the search found its target. With ``park``
        the drone waits at its last point for :meth:`home` (called by the next flight, look or wait, and by the
        session once the answer is out), so that the answer does not wait for the flight back. ``tolerances``
        tighten (or loosen) when a reading counts as settled, per quantity: a longer dwell for a closer look."""
        self.home()
        self.finish_prefit()
        plan = self.plan(legs, park)
        if plan is None:
            return MissionResult(MissionStatus.COMPLETED, FinalState.DOCKED, (), (), (), (), 0, 0.0, 0.0)
        self.emit(
            EventKind.MISSION_PLANNED,
            {
                "stages": [
                    {"module": s.module, "targets": [[t.x_m, t.y_m] for so in s.sorties for t in so.targets]}
                    for s in plan.stages
                ],
                "swaps": plan.swaps,
                "estimated_s": plan.estimated_duration_s,
            },
        )

        def point(p: PointResult) -> None:
            pose = p.arrived
            self.emit(
                EventKind.DRONE,
                {"target": p.target.id, "x_m": pose.x_m if pose else None, "y_m": pose.y_m if pose else None},
            )
            for r in p.readings:
                self.emit(
                    EventKind.READING,
                    {"target": p.target.id, "quantity": r.quantity.value, "value": r.value, "unit": r.unit},
                )
            if on_point is not None:
                on_point(p)

        t0 = self.now_s
        executor = MissionExecutor(
            self.space.drone,
            self.space.station,
            on_point=point,
            cancelled=self.cancelled,
            goal_reached=until,
            park=park,
            calibrations=self.calibrations,
            config=ExecutorConfig(tolerances={**DEFAULT_TOLERANCES, **(tolerances or {})}),
        )
        result = executor.run(plan)
        self.drone_time_s += self.now_s - t0
        if result.final_state is FinalState.HOVERING:
            self.parked = executor
        for sw in result.swaps:
            self.emit(EventKind.SWAP, {"ok": sw.ok, "attached": sw.attached, "duration_s": sw.duration_s})
        self.missions.append(result)
        for (
            fault
        ) in result.faults:  # the mission ended where the drone was; the command cannot go on without it
            if fault.kind is FaultKind.STATION_FAILED:
                raise HardwareError(f"the ground station failed while {fault.detail}")
            if fault.kind is FaultKind.HARDWARE_FAILED:
                raise HardwareError(fault.detail)
        return result

    def wait(self, duration_s: float) -> None:
        """Let simulated time pass with the drone docked."""
        self.home()
        self.finish_prefit()
        self.space.drone.wait(duration_s)

    def home(self) -> None:
        """Fly a parked drone back to the pad and land it (nothing when none is parked); its mission's result
        then includes the return."""
        if self.parked is None:
            return
        executor, self.parked = self.parked, None
        t0 = self.now_s
        result = executor.return_home()
        self.drone_time_s += self.now_s - t0
        self.missions[-1] = result


@dataclass(frozen=True)
class Job:
    """What a task handler is asked to run: ``legs`` (index in the plan, leg; several when the handler's row joins
    consecutive legs), the whole ``plan``, the outcomes of the legs before and the person's answers so far."""

    legs: tuple[tuple[int, Leg], ...]
    plan: TaskPlan
    done: Sequence[LegOutcome] = ()
    answers: Sequence[str] = ()

    @property
    def index(self) -> int:
        """The first leg's index in the plan."""
        return self.legs[0][0]

    @property
    def leg(self) -> Leg:
        """The first leg."""
        return self.legs[0][1]


def quantity_of(leg: Leg) -> Quantity:
    """The environmental quantity a sensing leg reads (ValueError for camera and actuator legs)."""
    q = leg.modality.quantity if leg.modality is not None else None
    if q is None:
        raise ValueError(f"leg {leg.task_class.value} has no sensed quantity")
    return q


def evidence_at(place: Place, point: PointResult | None, q: Quantity | None) -> CandidateEvidence:
    """What was read at ``place`` (the settled value and its series for ``q``; every quantity when None)."""
    ev = CandidateEvidence(**place.point_fields(), z_m=place.z_m, source="camera", score=place.score)
    if point is None:
        return ev
    for r in point.readings:
        if q is None or r.quantity is q:
            t, v = r.series.arrays()
            ev.value, ev.unit = r.value, r.unit
            ev.value_range = r.plausible if all(map(math.isfinite, r.plausible)) else None
            ev.ruled_out = r.ruled_out
            ev.series = [SeriesPoint(t_s=float(a), value=float(b)) for a, b in zip(t, v, strict=True)]
    return ev


def leg_outcome(
    index: int, task_class: str, modality: str, status: str, summary: str, **fields: Any
) -> LegOutcome:
    """A leg's outcome; ``fields`` are the rest of :class:`LegOutcome` (locations, candidates, state, ...)."""
    return LegOutcome(
        index=index, task_class=task_class, modality=modality, status=status, summary=summary, **fields
    )


def location(place: Place, score: float | None = None) -> Location:
    """``place`` as an answer's location."""
    return Location(**place.point_fields(), z_m=place.z_m, score=score)


def item_location(item: Furniture, among: Sequence[Furniture] = ()) -> Location:
    """A floor-plan item as an answer's location: its centre and top (m), named as a person calls it ``among``
    the space's items (:func:`~flexifly.assistant.tasks.words.item_name`)."""
    return Location(label=item_name(item, among), x_m=item.center[0], y_m=item.center[1], z_m=item.top_m)


def reachable_legs(ctx: LegContext, legs: Sequence[MissionLeg]) -> list[MissionLeg]:
    """``legs`` with every target where the route planner can fly it (:func:`reachable`); a target that cannot be
    reached is left out and its id added to ``ctx.unreachable``, a leg left without targets is dropped."""
    out = []
    for leg in legs:
        kept = []
        for t in leg.targets:
            moved = reachable(ctx, t)
            if moved is None:
                if t.id not in ctx.unreachable:
                    ctx.unreachable.append(t.id)
            else:
                kept.append(moved)
        if kept:
            out.append(dataclasses.replace(leg, targets=tuple(kept)))
    return out


def one_sortie_prefix(ctx: LegContext, targets: Sequence[Target], q: Quantity) -> int:
    """How many of ``targets`` (best first) one sortie can sense ``q`` at (at least one; the targets are moved
    or left out as the flight will, so the budget is the flight's)."""
    n = len(targets)
    while n > 1:
        legs = reachable_legs(ctx, [MissionLeg("budget", LegKind.SENSE, tuple(targets[:n]), (q,))])
        if not legs:
            break
        plan = plan_mission(
            legs,
            ctx.space.pad,
            None,
            no_fly=ctx.space.no_fly,
            obstacles=plan_obstacles(ctx.space.plan),
        )
        if sum(len(st.sorties) for st in plan.stages) <= 1:
            break
        n -= 1
    return n
