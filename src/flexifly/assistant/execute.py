"""Running one plan leg: candidates from the cameras, then (for FlexiFly) the drone zooms in, then a decision.

The four systems differ only in what they may use: ``camera`` asks the VLM about the whole stitched view;
``arck`` asks about ARCK-Means crops; ``flexifly`` adds the drone (close-up camera, sensors, payload); ``sensor`` is
the preliminary study's static network of 9 sensors on a grid, interpolated at the candidates.
"""

from __future__ import annotations

import dataclasses
import math
import re
import statistics
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from flexifly.assistant.analysis import Measured, above_reference, combined_rank, pick_extreme
from flexifly.assistant.perception import (
    MERGE_RADIUS_M,
    PER_CAMERA,
    Perception,
    Place,
    Snapshot,
    Survey,
    merge_places,
)
from flexifly.assistant.planning.lexicon import ROOM_PLACES, ROOMS
from flexifly.assistant.planning.plan import Decision, Leg, Modality, TargetKind, TaskClass
from flexifly.assistant.result import CandidateEvidence, LegOutcome, Location, SeriesPoint
from flexifly.assistant.space import Space
from flexifly.drone.modules import CAMERA, module_for_quantity
from flexifly.drone.station.base import PendingSwap, serves
from flexifly.errors import HardwareError
from flexifly.mission.executor import MissionExecutor
from flexifly.mission.layouts import SEARCH_HEIGHT_M, reference_point, surface_tile_views
from flexifly.mission.obstacles import scenario_obstacles
from flexifly.mission.plan import FlightModel, MissionPlan, first_sortie_needs_service, plan_mission
from flexifly.mission.result import (
    FaultKind,
    FinalState,
    LegKind,
    MissionResult,
    MissionStatus,
    Objective,
    PointResult,
    Target,
)
from flexifly.mission.result import Leg as MissionLeg
from flexifly.store.base import EventKind
from flexifly.world.model import Furniture, NoFlyZone, Room
from flexifly.world.quantities import UNITS, Quantity
from flexifly.world.world import OCCUPIED_RADIUS_M

AREA_MARGIN_M = 1.0  # a room made of fixtures (an office's kitchen corner) is the floor this far around them
#: crops asked about by the camera baseline and by the others
METHOD_BY_SYSTEM = {
    "camera": "whole",
    "arck": "arck-window",
    "flexifly": "arck-window",
    "sensor": "arck-window",
}
#: what a camera can see that hints at a sensed criterion (the camera-only systems look for these)
VISUAL_CUES: dict[tuple[Modality, bool], tuple[str, ...]] = {
    (Modality.TEMPERATURE, True): ("heater", "kettle"),
    (Modality.TEMPERATURE, False): ("fan",),
    (Modality.HUMIDITY, True): ("humidifier", "kettle", "plant"),
    (Modality.HUMIDITY, False): ("heater",),
    (Modality.LIGHT, True): ("floor lamp", "lamp"),
    (Modality.LIGHT, False): ("floor lamp", "lamp"),
    (Modality.PM25, True): ("pan", "pot"),
    (Modality.ALCOHOL, True): ("puddle",),
}
#: what the cameras see appear when a watched event happens (a watch sends the drone to confirm it)
EVENT_CUES: dict[Modality, tuple[str, ...]] = {Modality.ALCOHOL: ("puddle",)}
NO_FLY_MARGIN_M = 0.35  # keep targets this far from no-fly zones (the route planner inflates them by 0.3 m)
PLAN_MERGE_RADIUS_M = 0.45
SURFACE_SPACING_M = 0.7  # sensing points along a long surface for "area" questions
CORNER_INSET_M = 0.4  # a room's corner as a place: this far from both walls (a poison bait box's reach)
MAX_SENSE_POINTS = 10  # budget of sensing points for an "area" question (about one battery with settling dwells)  # a camera detection this close to a floor-plan item is that item
CUE_RADIUS_M = 1.5  # a seat this close to a visible cue is what a camera-only system reports
SENSE_ABOVE_SURFACE_M = {Modality.LIGHT: 0.15}  # light is read just above the surface; air 0.3 m above it
LIGHT_REFERENCE_M = (
    1.5  # a lamp check's references: an 800 lm desk lamp adds ~10-60 lux there (margin 50 lux)
)
REFERENCE_CLEARANCE_M = 0.3  # above any furniture top
SUNBEAM_RATIO = 3.0  # two references this far apart: one is in direct sun (the lower one is the ambient)
SEAT_HEAD_M = 0.6  # seats are sensed where a seated person's head is
SEAT_LABELS = frozenset({"chair", "sofa", "stool", "armchair"})  # targets that make a "place to sit" question
#: someone is "at" a desk, bench or table when within this of its footprint (m): on the chair or stool in front of
#: it (~0.5 m) plus the cameras' error locating a seated person (~0.3 m)
AT_ITEM_RADIUS_M = 0.8
CLOSEUP_HEIGHT_M = 0.9  # camera module height above a candidate's surface
CONFIRM_SCORE = 0.35  # a close-up confirms at Grounding DINO's usual box threshold
#: search prior (see ``search_prior``): a yes from the VLM for a crop multiplies the odds that the target is in it
#: by its likelihood ratio, recall / false-yes rate; POPE (Li et al. 2023) measures LLaVA-class models asking "Is
#: there a <object> in the image?" on COCO at about 0.8 recall and 0.1 false yes, so 8. A no is not used: small
#: things are often missed from the ceiling (a no is weak evidence), and every spot is searched anyway.
VLM_YES_LR = 8.0
#: a camera detection's spot against one close-up footprint elsewhere on the surfaces (a box above the detector's
#: threshold is right most of the time: look there first unless it is far off)
DETECTION_LR = 20.0
PATROL_PERIOD_S = 30.0
MAX_PATROL_POINTS = 12  # surveillance: time between patrols (camera snapshots or drone sorties)
SENSOR_GRID = 3  # the sensor baseline's 3 x 3 static network (seed's preliminary study)
SENSOR_HEIGHT_M = 1.2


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
            done = {"ok": result.ok, "attached": result.attached, "duration_s": result.duration_s}
        except HardwareError as exc:  # the station's link failed mid-swap: the flight's own swap tries again
            done = {"ok": False, "attached": None, "duration_s": self.now_s - p.clock_s, "error": str(exc)}
        # the swap's own seconds (on hardware the clock also ran while the models did, before or after them)
        took = min(float(done["duration_s"]), self.now_s - p.clock_s)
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
        if self.system != "camera" and (big or people):
            method = PER_CAMERA
        found = self.perception.survey(self.snapshot, list(targets), method)
        places = found.places
        if places_from_plan:  # the floor plan's position wins where a camera detection matches a plan item
            plan = fixtures(self, targets)
            places = plan + [
                p
                for p in places
                if all(math.hypot(p.x_m - q.x_m, p.y_m - q.y_m) >= PLAN_MERGE_RADIUS_M for q in plan)
                and _furniture_under(self, p) is None  # on a plan item's footprint: that item (a 2 m sofa)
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
        """The plan :meth:`fly` flies for ``legs`` from the drone's present module (targets in no-fly zones
        dropped; None when none is left)."""
        drone = self.space.drone
        attached = drone.module.name if drone.module is not None else None
        legs = [
            dataclasses.replace(leg, targets=kept)
            for leg in legs
            if (kept := tuple(t for t in leg.targets if not near_no_fly(self, t.x_m, t.y_m)))
        ]
        if not legs:
            return None
        return plan_mission(
            legs,
            self.space.pad,
            attached,
            no_fly=self.space.no_fly,
            obstacles=scenario_obstacles(self.space.world.scenario),
            open_end=park and self.last_leg,
        )

    def fly(
        self,
        legs: list[MissionLeg],
        on_point: Callable[[PointResult], None] | None = None,
        until: Callable[[], bool] | None = None,
        park: bool = True,
    ) -> MissionResult:
        """Plan and fly ``legs`` from the station; every point is reported as it is done; ``until`` ends the
        mission early (the drone returns) once it is true, e.g. when the search found its target. With ``park``
        the drone waits at its last point for :meth:`home` (called by the next flight, look or wait, and by the
        session once the answer is out), so that the answer does not wait for the flight back."""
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


# -- helpers ------------------------------------------------------------------------------------------------------
def quantity_of(leg: Leg) -> Quantity:
    """The environmental quantity a sensing leg reads (ValueError for camera and actuator legs)."""
    q = leg.modality.quantity if leg.modality is not None else None
    if q is None:
        raise ValueError(f"leg {leg.task_class.value} has no sensed quantity")
    return q


def sense_point(ctx: LegContext, place: Place, modality: Modality, seat: bool) -> Target:
    """Where to read ``place``: a seated person's head over a seat, else just above the surface (m)."""
    if seat:
        return Target(_pid(place), place.x_m, place.y_m, place.z_m + SEAT_HEAD_M)
    return Target(_pid(place), place.x_m, place.y_m, place.z_m + SENSE_ABOVE_SURFACE_M.get(modality, 0.3))


def _pid(place: Place) -> str:
    return f"{place.label}@{place.x_m:.2f},{place.y_m:.2f}"


def _reference_point(ctx: LegContext, places: Sequence[Place], z_m: float) -> Target:
    """An ambient reference clear of every candidate and close to the drone's way (see ``reference_point``)."""
    pad = getattr(ctx.space, "pad", None)
    x, y, z = reference_point(
        ctx.space.world, [(p.x_m, p.y_m, p.z_m) for p in places], z_m, (pad.x_m, pad.y_m) if pad else None
    )
    return Target("ambient", x, y, z)


def _light_references(ctx: LegContext, place: Place, z_m: float) -> list[Target]:
    """Two ambient references for a lamp, LIGHT_REFERENCE_M either side of it at the same height and in its room
    (a free pair of opposite directions, else one free point): daylight changes over metres (a window, a sunbeam),
    a lamp's own light falls off as 1/d^2, so nearby points on both sides show the daylight at the lamp and not
    the lamp. Empty when no point around it is free (the far reference is used)."""
    world = ctx.space.world
    room = world.scenario.room_of(place.x_m, place.y_m)
    r = LIGHT_REFERENCE_M

    def free(a: float) -> Target | None:
        x, y = place.x_m + r * math.cos(a), place.y_m + r * math.sin(a)
        if room is None or world.scenario.room_of(x, y) is not room or near_no_fly(ctx, x, y):
            return None
        z = max(z_m, world.surface_height_m(x, y) + REFERENCE_CLEARANCE_M)  # over a desk: 0.3 m above its top
        return Target("ambient", x, y, z)

    angles = [k * math.pi / 4 for k in range(8)]
    for a in angles[:4]:
        pair = (free(a), free(a + math.pi))
        if pair[0] is not None and pair[1] is not None:
            return [dataclasses.replace(t, id=f"ambient{n}") for n, t in enumerate(pair)]
    one = next((t for a in angles if (t := free(a)) is not None), None)
    return [dataclasses.replace(one, id="ambient0")] if one else []


def _ambient_of(readings: Sequence[Any]) -> Measured | None:
    """The ambient reference from one or two reference readings: their mean, or the lower one where they differ by
    more than SUNBEAM_RATIO (one of them in a sunbeam: direct sun is tens of thousands of lux)."""
    if not readings:
        return None
    values = [r.value for r in readings]
    if len(values) == 2 and max(values) > SUNBEAM_RATIO * max(min(values), 1e-9):
        low = min(readings, key=lambda r: r.value)
        return Measured("ambient", low.value, low.uncertainty)
    u = math.sqrt(sum(r.uncertainty**2 for r in readings)) / len(readings)
    return Measured("ambient", sum(values) / len(values), u)


def evidence_at(place: Place, point: PointResult | None, q: Quantity | None) -> CandidateEvidence:
    """What was read at ``place`` (the settled value and its series for ``q``; every quantity when None)."""
    ev = CandidateEvidence(
        label=place.label, x_m=place.x_m, y_m=place.y_m, z_m=place.z_m, source="camera", score=place.score
    )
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


def _loc(place: Place, score: float | None = None) -> Location:
    return Location(x_m=place.x_m, y_m=place.y_m, z_m=place.z_m, label=place.label, score=score)


def _along_surface(ctx: LegContext, place: Place) -> list[Place]:
    """A floor-plan surface as points every :data:`SURFACE_SPACING_M` along its longer side (camera detections and
    small furniture stay one point)."""
    if place.from_detector:
        return [place]
    f = _furniture_under(ctx, place)
    if f is None:
        return [place]
    r = f.rect
    along_x = (r.x1 - r.x0) >= (r.y1 - r.y0)
    length = (r.x1 - r.x0) if along_x else (r.y1 - r.y0)
    n = max(1, math.ceil(length / SURFACE_SPACING_M))
    out = []
    for i in range(n):
        t = (i + 0.5) / n
        x = r.x0 + t * (r.x1 - r.x0) if along_x else f.center[0]
        y = f.center[1] if along_x else r.y0 + t * (r.y1 - r.y0)
        out.append(Place(place.label, x, y, place.z_m, place.score, place.box_px, False))
    return out


def fixtures(ctx: LegContext, labels: Sequence[str], avoid_no_fly: bool = True) -> list[Place]:
    """Fixed appliances and furniture of these kinds from the floor plan (a stove does not move), when the cameras
    miss them; a real deployment's floor plan lists them too."""
    return [
        Place(f.kind, f.center[0], f.center[1], f.top_m, 0.5, (0.0, 0.0, 0.0, 0.0), from_detector=False)
        for f in named_furniture(ctx, labels)
        if not (avoid_no_fly and near_no_fly(ctx, f.center[0], f.center[1]))
    ]


def named_furniture(ctx: LegContext, labels: Sequence[str]) -> list[Furniture]:
    """The floor plan's items ``labels`` name: every item of a kind ("desk"), or one by its id ("bench 2" is
    bench2)."""
    kinds = {label.replace(" ", "_") for label in labels}
    ids = {label.replace(" ", "") for label in labels}
    return [
        f
        for f in ctx.space.world.scenario.furniture
        if f.kind in kinds or f.id in ids or item_name(f) in labels  # "coffee table 1" is ctable1
    ]


def spoken(label: str) -> str:
    """A label as an answer writes it: "3D printer" (labels are lower-case for the models)."""
    return re.sub(r"\b3d\b", "3D", label)


def item_name(item: Furniture, among: Sequence[Furniture] = ()) -> str:
    """What a person calls a floor-plan item: its kind when it is the only one ``among`` the space's items ("coffee
    table"), else its kind and number ("bench 3" for bench3, "coffee table 1" for ctable1), else its id."""
    kind = item.kind.replace("_", " ")
    if among and sum(f.kind == item.kind for f in among) == 1:
        return kind
    m = re.fullmatch(r"[a-z_]*?_?(\d+)", item.id)  # "bench3", "ctable1" (a coffee table), "pstand_2"
    return f"{kind} {m.group(1)}" if m else item.id.replace("_", " ")


def where_words(ctx: LegContext, x_m: float, y_m: float) -> str:
    """ "on desk 2", "on the sofa", "in the kitchen": where floor point (x, y) is, as a person says it ("" when
    neither an item nor a named room holds it)."""
    furniture = ctx.space.world.scenario.furniture
    under = [f for f in furniture if _on_point(f, x_m, y_m)]
    if under:
        name = item_name(min(under, key=lambda f: f.rect.area), furniture)
        return f"on {name}" if name[-1:].isdigit() else f"on the {name}"
    room = ctx.space.world.scenario.room_of(x_m, y_m)
    if room is not None and len(ctx.space.world.scenario.rooms) > 1:
        return f"in the {ROOMS.get(room.id, room.id.replace('_', ' '))}"
    return ""


def _on_point(f: Furniture, x_m: float, y_m: float, margin_m: float = 0.15) -> bool:
    r = f.rect
    return r.x0 - margin_m <= x_m <= r.x1 + margin_m and r.y0 - margin_m <= y_m <= r.y1 + margin_m


def no_fly_zone_at(ctx: LegContext, x_m: float, y_m: float, margin_m: float = 0.0) -> NoFlyZone | None:
    """The no-fly zone whose footprint (grown by ``margin_m``) holds floor point (x, y), if any."""
    for z in ctx.space.world.scenario.no_fly:
        x0, y0, x1, y1 = z.box
        if x0 - margin_m <= x_m <= x1 + margin_m and y0 - margin_m <= y_m <= y1 + margin_m:
            return z
    return None


def near_no_fly(ctx: LegContext, x_m: float, y_m: float, margin_m: float = NO_FLY_MARGIN_M) -> bool:
    """Whether floor point (x, y) lies in (or within ``margin_m`` of) a no-fly zone's footprint."""
    return no_fly_zone_at(ctx, x_m, y_m, margin_m) is not None


def fixtures_area(ctx: LegContext, label: str) -> tuple[float, float, float, float] | None:
    """The floor around the fixtures that make ``label`` a room ("the kitchen" of an open-plan office: its stove,
    counter and sink), AREA_MARGIN_M beyond them; None unless the space has two kinds of them outside any room of
    another name."""
    sc = ctx.space.world.scenario
    kinds = {k.replace(" ", "_") for k in ROOM_PLACES.get(label, ())}

    def open_plan(f: Furniture) -> bool:
        """Not in a room of another name (a home's kitchen sink is no bathroom)."""
        room = sc.room_of(*f.center)
        return (
            len(sc.rooms) == 1 or room is None or not any(room_matches(room, n) for n in set(ROOMS.values()))
        )

    found = [f for f in sc.furniture if f.kind in kinds and open_plan(f)]
    if len({f.kind for f in found}) < 2:  # one sink is no bathroom: a room is several of its fixtures
        return None
    rects = [f.rect for f in found]
    b = ctx.space.world.scenario.bounds
    m = AREA_MARGIN_M
    return (
        max(b.x0, min(r.x0 for r in rects) - m),
        max(b.y0, min(r.y0 for r in rects) - m),
        min(b.x1, max(r.x1 for r in rects) + m),
        min(b.y1, max(r.y1 for r in rects) + m),
    )


def room_matches(room: Room, label: str) -> bool:
    """Whether the space's ``room`` is the one ``label`` names ("living room" is the room with id "living")."""

    def key(s: str) -> str:
        return "".join(c for c in s.lower() if c.isalnum())

    canonical = ROOMS.get(key(room.id)) or ROOMS.get(room.id.lower().replace("_", " "))
    a, b = key(room.id), key(label)
    return a == b or a + "room" == b or b + "room" == a or (canonical is not None and key(canonical) == b)


# -- static sensor network (baseline) -------------------------------------------------------------------------------
class SensorGrid:
    """The preliminary study's baseline: 9 static sensors on a 3 x 3 grid, values interpolated by inverse distance."""

    def __init__(self, ctx: LegContext, q: Quantity, seed: int) -> None:
        b = ctx.space.world.scenario.bounds
        xs = np.linspace(b.x0, b.x1, SENSOR_GRID * 2 + 1)[1::2]
        ys = np.linspace(b.y0, b.y1, SENSOR_GRID * 2 + 1)[1::2]
        self.points = np.array([[x, y, SENSOR_HEIGHT_M] for x in xs for y in ys])
        self.world = ctx.space.world
        self.q = q
        self.rng = np.random.default_rng(seed)
        from flexifly.drone.params import SENSOR_PARTS

        part = next(p for parts in SENSOR_PARTS.values() for p in parts if p.quantity is q)
        self.noise = float(part.noise_sigma)  # the same parts as the drone's modules

    def read(self, t_s: float) -> np.ndarray:
        v = self.world.sample(self.q, self.points, t_s)
        return v + self.rng.normal(0.0, self.noise, len(v))

    def at(self, xy: Sequence[tuple[float, float]], t_s: float) -> np.ndarray:
        values = self.read(t_s)
        out = []
        for x, y in xy:
            d = np.hypot(self.points[:, 0] - x, self.points[:, 1] - y) + 0.05
            w = 1.0 / d**2
            out.append(float((w * values).sum() / w.sum()))
        return np.array(out)


# -- task classes ---------------------------------------------------------------------------------------------------
def surface_views(ctx: LegContext, kinds: Sequence[str] = ()) -> list[tuple[Target, float]]:
    """Close-up viewpoints covering every surface small things are left on (desks, tables, benches, counters,
    sofas, ...; only those of ``kinds`` when given), each with the floor area it covers (m²)."""
    return [
        (Target(t.id, t.x_m, t.y_m, t.z_m), t.area_m2) for t in surface_tile_views(ctx.space.world, kinds)
    ]


def search_prior(
    candidates: Sequence[tuple[Target, float]],
    tiles: Sequence[tuple[Target, float]],
    yes_areas_m: Sequence[tuple[float, float, float, float]],
) -> list[Target]:
    """Camera candidates and surface tiles with the probability that the search ends at each (Bayesian search).

    The prior is uniform over the searched surface area; each crop the VLM said yes for multiplies the odds of the
    spots in it by VLM_YES_LR, and a detector's candidate weighs DETECTION_LR footprints. ``candidates`` and
    ``tiles`` pair each target with its area (m²)."""

    def weight(t: Target, area: float, lr: float) -> float:
        n_yes = sum(a[0] <= t.x_m <= a[2] and a[1] <= t.y_m <= a[3] for a in yes_areas_m)
        return area * lr * VLM_YES_LR**n_yes

    items = [(t, weight(t, a, DETECTION_LR)) for t, a in candidates] + [
        (t, weight(t, a, 1.0)) for t, a in tiles
    ]
    total = sum(w for _, w in items)
    if total <= 0:
        return [t for t, _ in items]
    return [dataclasses.replace(t, find_probability=min(1.0, w / total)) for t, w in items]


def is_plural(noun: str) -> bool:
    """Whether an object's name is plural ("keys", "glasses"), for the answer's grammar."""
    last = noun.split()[-1].lower() if noun.split() else ""
    return last.endswith("s") and last not in {
        "glass",
        "lens",
        "bus",
        "class",
        "mattress",
        "dress",
        "compass",
    }


def _closeup_floor_xy(
    view: Any, box: tuple[float, float, float, float], surface_z_m: float
) -> tuple[float, float]:
    """World (x, y) of a close-up detection box on a surface at ``surface_z_m`` (the view is the drone's estimate)."""
    from flexifly.world.geometry import pixel_to_plane
    from flexifly.world.model import CameraMount

    mount = CameraMount(
        id="closeup",
        at=(view.x_m, view.y_m, min(view.z_m, 9.0)),
        yaw_deg=view.yaw_deg,
        pitch_deg=-90.0,
        hfov_deg=view.hfov_deg,
        resolution=(view.width_px, view.height_px),
    )
    uv = np.array([[(box[0] + box[2]) / 2, (box[1] + box[3]) / 2]])
    x, y, _ = pixel_to_plane(mount, uv, surface_z_m)[0]
    return (float(x), float(y))


def _people_radius(f: Furniture) -> float:
    """How close to ``f`` a person counts as on (a seat) or at (a desk, bench, table) it (m)."""
    return OCCUPIED_RADIUS_M if f.kind in SEAT_LABELS else AT_ITEM_RADIUS_M


def _on_item(f: Furniture, p: Place, margin_m: float = 0.1) -> bool:
    """Whether ``p`` lies on ``f``'s top (its footprint, ``margin_m`` around it for a detection's error)."""
    r = f.rect
    return r.x0 - margin_m <= p.x_m <= r.x1 + margin_m and r.y0 - margin_m <= p.y_m <= r.y1 + margin_m


def run_find(ctx: LegContext, index: int, leg: Leg) -> LegOutcome:
    """ID with the camera: candidates from the ceiling cameras; FlexiFly flies one close-up search over them and
    the surfaces things are left on (the named ones only, when the command names some), most likely spots first
    (``search_prior``), until the detector confirms the target."""
    labels = [t.label for t in leg.targets] or ["object"]
    what = labels[0]
    task = leg.task_class.value
    if what.startswith(
        "person"
    ):  # people are big enough for the ceiling cameras; who is who they cannot tell
        seen = ctx.look([what])
        where = "; ".join(f"({p.x_m:.1f}, {p.y_m:.1f}) m" for p in seen)
        return leg_outcome(
            index,
            task,
            "camera",
            "done",
            summary=(
                f"The cameras see {count_of(len(seen), 'person', 'people')}: {where} (they cannot tell who is who)."
                if seen
                else "The cameras see nobody."
            ),
            locations=[_loc(p, p.score) for p in seen],
            candidates=[evidence_at(p, None, None) for p in seen],
        )
    # a search always flies close-ups: the station fits the camera while the models look
    ctx.prefit(CAMERA.name)
    survey = ctx.survey(labels)
    places = survey.places
    if not ctx.uses_drone:
        if not places:
            return leg_outcome(
                index,
                task,
                "camera",
                "done",
                summary=f"I could not see your {what} from the ceiling cameras.",
            )
        return leg_outcome(
            index,
            task,
            "camera",
            "done",
            summary=f"The cameras see {count_of(len(places), f'possible {what} location')}.",
            locations=[_loc(p, p.score) for p in places],
            candidates=[evidence_at(p, None, None) for p in places],
        )
    evidence: list[CandidateEvidence] = []
    found: list[Location] = []
    surface_z = {_pid(p): p.z_m for p in places}

    def check(pt: PointResult) -> None:
        if pt.image is None:
            return
        z = surface_z.get(pt.target.id, pt.target.z_m - SEARCH_HEIGHT_M)
        layer = ctx.space.closeup_labels(pt.image.labels_view)
        dets = ctx.perception.detect(pt.image.image, [what], layer)
        dets = dets[dets.scores >= CONFIRM_SCORE]
        ev = CandidateEvidence(
            label=pt.target.id.split("@")[0],
            x_m=pt.target.x_m,
            y_m=pt.target.y_m,
            z_m=z,
            source="camera" if pt.target.id in surface_z else "search",
            verdict=len(dets) > 0,
            image_ids=[ctx.image_sink(f"closeup {what}", pt.image.image)],
        )
        evidence.append(ev)
        if len(dets):
            k = int(np.argmax(dets.scores))
            x, y = _closeup_floor_xy(pt.image.view, tuple(float(v) for v in dets.boxes[k]), z)
            found.append(Location(x_m=x, y_m=y, z_m=z, label=what, score=float(dets.scores[k])))

    # one search: the candidates and every surface (the candidates' too, a second look from another framing; only
    # the named ones: "is my phone on the desk?"), in the order that finds the target soonest on average; it ends
    # as soon as a close-up confirms it
    named = {t.label.replace(" ", "_") for t in leg.targets[1:] if t.kind is TargetKind.PLACE}
    furniture = ctx.space.world.scenario.furniture
    ids = {t.label.replace(" ", "") for t in leg.targets[1:]} & {f.id for f in furniture}  # "desk 2"
    kinds = sorted(named & {f.kind for f in furniture} | {f.kind for f in furniture if f.id in ids})
    tiles = surface_views(ctx, kinds)
    if ids:
        tiles = [t for t in tiles if t[0].id.split(":")[1] in ids]
    if kinds:  # "is there a cup on desk 2?": a cup the cameras see on the table is not the answer
        on = [f for f in furniture if (f.id in ids if ids else f.kind in kinds)]
        places = [p for p in places if any(_on_item(f, p) for f in on)]
    footprint = statistics.fmean(a for _, a in tiles) if tiles else 1.0
    candidates = [(Target(_pid(p), p.x_m, p.y_m, p.z_m + CLOSEUP_HEIGHT_M), footprint) for p in places]
    targets = search_prior(candidates, tiles, survey.yes_areas_m)
    # "where are my laptops?" (the plural of a singular thing): every one, so the search does not end at the first
    every = (
        not is_plural(what) and re.search(rf"\b{re.escape(plural_of(what))}\b", leg.text.lower()) is not None
    )
    if targets:
        ctx.fly(
            [MissionLeg(f"leg{index}", LegKind.IMAGE, tuple(targets))],
            on_point=check,
            until=None if every else (lambda: bool(found)),
        )
    looked = sum(ev.source == "camera" for ev in evidence)
    searched = len(evidence) - looked
    if found:
        ranked = merge_places(found)  # one thing seen in two close-ups is one
        locs = ranked if every else ranked[:1]
        many = every and len(locs) > 1
        verb, it = ("are", "them") if is_plural(what) or many else ("is", "it")
        spots = []
        for loc in locs:
            on = where_words(ctx, loc.x_m, loc.y_m)
            spots.append(f"{on + ' ' if on else ''}at ({loc.x_m:.1f}, {loc.y_m:.1f}) m")
        name = plural_of(what) if many else what
        summary = f"Your {name} {verb} {'; '.join(spots)}; the drone's camera confirmed {it}."
    else:
        summary = (
            f"The drone checked {count_of(looked, 'camera candidate')} and {count_of(searched, 'surface view')} "
            f"and did not find your {plural_of(what) if every else what}."
        )
        locs = []
    return leg_outcome(index, task, "camera", "done", summary=summary, locations=locs, candidates=evidence)


def _area_candidates(ctx: LegContext, labels: Sequence[str], legs: Sequence[Leg]) -> list[Place]:
    """Sensing points for an "area" question, within MAX_SENSE_POINTS: every floor-plan surface of the asked kinds
    once - at a visible hint standing on it (a kettle, a lamp: what a VLM would point at), else where the cameras
    see it, else at its plan centre - then hints elsewhere (a plant on the floor), surfaces the floor plan lacks,
    then more points along long surfaces every SURFACE_SPACING_M."""
    hints = list(
        dict.fromkeys(
            c
            for lg in legs
            if lg.modality is not None
            for c in VISUAL_CUES.get((lg.modality, lg.decision is Decision.MAXIMUM), ())
        )
    )
    kinds = {f.kind for f in ctx.space.world.scenario.furniture}
    furniture = [label for label in labels if label.replace(" ", "_") in kinds]
    corners = _room_corners(ctx) if "corner" in labels else []
    cues = list(
        dict.fromkeys([*hints, *(label for label in labels if label not in furniture and label != "corner")])
    )
    # looked up apart, so a kettle is not merged into the counter it stands on; hints also in each camera's own
    # view, since the crops need not cover the whole mosaic (a kettle outside every crop is seen there)
    seen = sorted(
        merge_places(ctx.look(cues) + ctx.look(cues, big=True)) + ctx.look(furniture), key=lambda p: -p.score
    )
    surfaces = fixtures(ctx, labels) + corners
    rects = [f.rect if (f := _furniture_under(ctx, s)) is not None else None for s in surfaces]
    used: set[int] = set()
    first: list[Place] = []
    extra: list[Place] = []  # more hints on a surface (a cold kettle beside the boiling one): each is sensed
    for s, r in zip(surfaces, rects, strict=True):
        on = [p for p in seen if r is not None and r.contains(p.x_m, p.y_m)]
        used.update(id(p) for p in on)
        pick = next((p for p in on if p.label in cues), None) or next(
            (p for p in on if p.label == s.label), None
        )
        first.append(dataclasses.replace(pick, label=s.label, z_m=s.z_m) if pick else s)
        extra.extend(
            dataclasses.replace(p, label=s.label, z_m=s.z_m) for p in on if p.label in cues and p is not pick
        )
    # hints elsewhere (a plant on the floor) are places too, unless the question named corners: a lamp on a desk
    # is not a corner
    others = [p for p in seen if id(p) not in used] if not corners else []
    tiles = [q for s in surfaces for q in _along_surface(ctx, s)]
    out: list[Place] = []
    for p in first + extra + others + tiles:  # two hints apart on one counter are two points
        radius = MERGE_RADIUS_M if len(out) < len(first) + len(extra) else PLAN_MERGE_RADIUS_M
        if all(math.hypot(p.x_m - q.x_m, p.y_m - q.y_m) >= radius for q in out):
            out.append(p)
    return out[: max(MAX_SENSE_POINTS, len(first) + len(extra))]


def _room_corners(ctx: LegContext) -> list[Place]:
    """The floor in each room's corners, CORNER_INSET_M from both walls, where no furniture stands and the drone
    may fly ("put rat poison in the darkest corner")."""
    world = ctx.space.world
    out = []
    for room in world.scenario.rooms:
        x0, y0, x1, y1 = room.box
        d = CORNER_INSET_M
        for x, y in ((x0 + d, y0 + d), (x1 - d, y0 + d), (x0 + d, y1 - d), (x1 - d, y1 - d)):
            if near_no_fly(ctx, x, y) or any(f.rect.contains(x, y) for f in world.scenario.furniture):
                continue
            out.append(Place("corner", x, y, 0.0, 0.5, (0.0, 0.0, 0.0, 0.0), from_detector=False))
    return out


def _within_one_battery(
    ctx: LegContext, places: Sequence[Place], legs: Sequence[Leg], seats: bool
) -> list[Place]:
    """The first (most likely) of ``places`` whose sensing fits one sortie for every leg: a slow sensor (CO2 settles
    in about 40 s) over ten spots would need four packs and a 40-minute charge, and an answer now beats a complete
    one in an hour. The candidates come best first, so the trimmed ones are the least likely."""
    kept = list(places)
    for leg in legs:
        targets = [sense_point(ctx, p, leg.modality, seats) for p in kept]
        kept = kept[: one_sortie_prefix(ctx, targets, quantity_of(leg))]
    return kept


def one_sortie_prefix(ctx: LegContext, targets: Sequence[Target], q: Quantity) -> int:
    """How many of ``targets`` (best first) one sortie can sense ``q`` at (at least one)."""
    n = len(targets)
    while n > 1:
        plan = plan_mission(
            [MissionLeg("budget", LegKind.SENSE, tuple(targets[:n]), (q,))],
            ctx.space.pad,
            None,
            no_fly=ctx.space.no_fly,
            obstacles=scenario_obstacles(ctx.space.world.scenario),
        )
        if sum(len(st.sorties) for st in plan.stages) <= 1:
            break
        n -= 1
    return n


def _furniture_under(ctx: LegContext, place: Place) -> Furniture | None:
    """The floor-plan furniture of ``place``'s kind whose footprint holds it."""
    kind = place.label.replace(" ", "_")
    return next(
        (
            f
            for f in ctx.space.world.scenario.furniture
            if f.kind == kind and f.rect.contains(place.x_m, place.y_m)
        ),
        None,
    )


def _sense_places(
    ctx: LegContext,
    name: str,
    q: Quantity,
    places: Sequence[Place],
    modality: Modality | None,
    seats: bool,
    up: bool,
    race: bool,
) -> tuple[list[Measured], list[CandidateEvidence]]:
    """Fly one sensing leg over ``places``; a place without a reading ranks last. ``race``: the leg's answer is
    the extreme place alone, so a place that plainly cannot be it is left before its reading settles."""
    targets = [sense_point(ctx, p, modality, seats) for p in places]
    objective = (Objective.MAXIMUM if up else Objective.MINIMUM) if race else None
    res = ctx.fly([MissionLeg(name, LegKind.SENSE, tuple(targets), (q,), objective=objective)])
    by_id = {pt.target.id: pt for pt in res.points}
    measured, evidence = [], []
    for p in places:
        pt = by_id.get(_pid(p))
        rd = next((r for r in (pt.readings if pt else ()) if r.quantity is q), None)
        evidence.append(evidence_at(p, pt, q))
        measured.append(
            Measured(
                p.label,
                rd.value if rd else (-math.inf if up else math.inf),
                rd.uncertainty if rd else math.inf,
            )
        )
    return measured, evidence


def run_sense_id(ctx: LegContext, index: int, legs: Sequence[tuple[int, Leg]]) -> list[LegOutcome]:
    """ID by sensing (warmest seat; humid and bright spot): measure every candidate, pick the extreme."""
    first = legs[0][1]
    named_rooms = [t.label for t in first.targets if t.label in ROOMS.values()]  # "... in the living room"
    labels = [t.label for t in first.targets if t.label not in named_rooms] or ["chair"]
    seats = all(label in SEAT_LABELS for label in labels)
    rooms = [r for r in ctx.space.world.scenario.rooms if any(room_matches(r, n) for n in named_rooms)]
    if named_rooms and not rooms:  # the floor plan says so: nothing to look at or fly
        return [
            leg_outcome(
                i,
                lg.task_class.value,
                lg.modality.value if lg.modality else "",
                "failed",
                summary=f"This space has no {' or '.join(named_rooms)}.",
            )
            for i, lg in legs
        ]
    modules = {module_for_quantity(quantity_of(lg)).name for _, lg in legs}
    if len(modules) == 1:  # (two modules: the plan picks which flies first)
        ctx.prefit(modules.pop())
    if seats:  # free seats: one the cameras see somebody sitting on is not an answer (nor a place to fly to)
        people = ctx.look(["person"])
        places = [
            p
            for p in ctx.look(labels, places_from_plan=True)
            if all(math.hypot(p.x_m - h.x_m, p.y_m - h.y_m) >= OCCUPIED_RADIUS_M for h in people)
        ]
    else:
        places = _area_candidates(ctx, labels, [lg for _, lg in legs])
    if named_rooms:
        places = [p for p in places if ctx.space.world.scenario.room_of(p.x_m, p.y_m) in rooms]
    found = len(places)
    if ctx.uses_drone and not seats:
        places = _within_one_battery(ctx, places, [lg for _, lg in legs], seats)
    budget = (
        f" (the {len(places)} likeliest of {found} spots: one battery's worth)" if len(places) < found else ""
    )
    outcomes: list[LegOutcome] = []
    if not places:
        return [
            leg_outcome(
                i,
                lg.task_class.value,
                lg.modality.value,
                "done",
                summary=f"The cameras found no {'/'.join(labels)} to compare.",
            )
            for i, lg in legs
        ]
    per_leg_values: list[list[float]] = []
    directions: list[bool] = []
    for i, leg in legs:
        q = quantity_of(leg)
        up = leg.decision is Decision.MAXIMUM
        directions.append(up)
        if ctx.system == "flexifly":
            # one criterion: only its extreme matters; several are ranked together, so each needs every value
            race = len(legs) == 1
            measured, evidence = _sense_places(ctx, f"leg{i}", q, places, leg.modality, seats, up, race)
            values = [m.value for m in measured]
            ext = pick_extreme(measured, up)
            best = places[ext.index]
            locs = [_loc(best, None)]
            word = "highest" if up else "lowest"
            # the runner-up among the places sensed until they settled; the ruled-out ones were plainly behind
            out = [ev.ruled_out for ev in evidence]
            contenders = [m for j, m in enumerate(measured) if j == ext.index or not out[j]]
            margin = pick_extreme(contenders, up).margin_sigmas
            others = sorted(
                (m.value for j, m in enumerate(measured) if j != ext.index and not out[j]), reverse=up
            )
            early = f"{count_of(sum(out), 'other place')} ruled out early" if any(out) else ""
            if others and math.isfinite(margin):
                close = "; too close to call for certain" if margin < 2.0 else ""
                ahead = f"next best {others[0]:.1f} {UNITS[q]}, {margin:.1f} σ apart{close}"
                ahead += f"; {early}" if early else ""
            else:
                ahead = early or "the only place measured"
            on = where_words(ctx, best.x_m, best.y_m)
            name = on.split(" ", 1)[1] if on.startswith("on ") else f"the {best.label}"
            summary = (
                f"{name[0].upper()}{name[1:]} at ({best.x_m:.1f}, {best.y_m:.1f}) m has the {word} {q.value}: "
                f"{measured[ext.index].value:.1f} {UNITS[q]} ({ahead}){budget}."
            )
        elif ctx.system == "sensor":
            grid = SensorGrid(ctx, q, seed=index)
            values = list(grid.at([(p.x_m, p.y_m) for p in places], ctx.now_s))
            k = int(np.argmax(values) if up else np.argmin(values))
            best = places[k]
            locs = [_loc(best, None)]
            evidence = [
                evidence_at(p, None, None).model_copy(update={"value": v, "unit": UNITS[q]})
                for p, v in zip(places, values, strict=True)
            ]
            summary = f"The static sensors interpolate the {'highest' if up else 'lowest'} {q.value} at {best.label}."
        else:
            cues = ctx.look(VISUAL_CUES.get((leg.modality, up), ()))
            near = [
                p
                for p in places
                if any(math.hypot(p.x_m - c.x_m, p.y_m - c.y_m) < CUE_RADIUS_M for c in cues)
            ]
            chosen = near or places
            values = [1.0 if p in chosen else 0.0 for p in places]
            locs = [_loc(p, p.score) for p in chosen]
            evidence = [evidence_at(p, None, None) for p in places]
            summary = f"From the cameras alone: {count_of(len(chosen), 'candidate place')}" + (
                f" near a visible {cues[0].label}." if near else "; nothing visible tells them apart."
            )
        per_leg_values.append(values)
        outcomes.append(
            leg_outcome(
                i,
                leg.task_class.value,
                leg.modality.value,
                "done",
                summary=summary,
                locations=locs,
                candidates=evidence,
            )
        )
    if len(legs) > 1 and ctx.system in ("flexifly", "sensor"):
        finite = [[v if math.isfinite(v) else 0.0 for v in vals] for vals in per_leg_values]
        k = combined_rank(finite, directions)
        best = places[k]
        for o in outcomes:
            o.locations = [_loc(best, None)]
        outcomes[-1].summary += f" Best on all criteria: {best.label} at ({best.x_m:.1f}, {best.y_m:.1f}) m."
    return outcomes


def run_camera_state(ctx: LegContext, index: int, leg: Leg) -> LegOutcome:
    """State by sight: is there a cup on the table, is anyone in the office, is my laptop gone? The cameras look
    (people are big enough for them); FlexiFly confirms a small thing with close-ups, searching the named places
    (or every surface) as a find does. "Gone" / "not there" questions (decision ``absent``) invert the answer."""
    thing = leg.targets[0].label if leg.targets else "object"
    absent = leg.decision is Decision.ABSENT
    if ctx.system == "sensor":
        return leg_outcome(
            index, "state", "camera", "done", summary=f"The static sensors cannot see a {thing}.", state=None
        )
    person = thing.startswith("person")
    if ctx.uses_drone and not person:
        found = run_find(ctx, index, leg)
        locations, candidates = found.locations, found.candidates
        how = (
            "the drone's camera confirmed it"
            if locations
            else f"the drone looked at {count_of(len(candidates), 'spot')} with its camera"
        )
    places = [t.label for t in leg.targets[1:]]
    if not (ctx.uses_drone and not person):
        seen = ctx.look([thing], big=person)
        if person and places:  # "is anyone in the kitchen?", "is the sofa free?": there only
            sc = ctx.space.world.scenario
            unknown = [
                label
                for label in places
                if not named_furniture(ctx, [label])
                and not any(room_matches(r, label) for r in sc.rooms)
                and fixtures_area(ctx, label) is None
            ]
            if len(unknown) == len(places):  # "anyone in the office?" at home; seat lists keep what is here
                return leg_outcome(
                    index, "state", "camera", "failed", summary=f"This space has no {unknown[0]}.", state=None
                )
            places = [label for label in places if label not in unknown]
            # "is anyone sitting at desk 2?": that desk, not every seat "sitting" names
            places = [label for label in places if label[-1:].isdigit()] or places
            items = named_furniture(ctx, places)
            if len(items) > 1 and not any(label in ROOMS.values() for label in places):
                return _seat_census(index, leg, items, seen)
            seen = [p for p in seen if _at_any(ctx, p, places)]
        locations, candidates = [_loc(p, p.score) for p in seen], [evidence_at(p, None, None) for p in seen]
        how = "the ceiling cameras see it" if seen else "the ceiling cameras do not see one"
    present = bool(locations)
    where = f" at ({locations[0].x_m:.1f}, {locations[0].y_m:.1f}) m" if present else ""
    summary = f"{'Yes' if present != absent else 'No'}: {'a' if present else 'no'} {thing}{where} ({how})."
    if person:
        there = _where_words(places)
        who = f"{count_of(len(locations), 'person', 'people')}{there}{where}" if present else f"nobody{there}"
        summary = f"{'Yes' if present != absent else 'No'}: {who} (the ceiling cameras look for people)."
    return leg_outcome(
        index,
        "state",
        "camera",
        "done",
        summary=summary,
        state=present != absent,
        locations=locations,
        candidates=candidates,
    )


def _seat_census(index: int, leg: Leg, items: Sequence[Furniture], people: Sequence[Place]) -> LegOutcome:
    """ "how many desks are free?", "is there a free seat?": each item free or taken by the people the cameras see
    on it (within OCCUPIED_RADIUS_M of its footprint); the free ones (or, asked whether taken, the taken ones)."""

    def taken(f: Furniture) -> bool:
        return any(_on_item(f, p, _people_radius(f)) for p in people)

    want_free = leg.decision is Decision.ABSENT
    hits = [f for f in items if taken(f) != want_free]
    kinds = {f.kind for f in items}
    noun = plural_of(items[0].kind.replace("_", " ")) if len(kinds) == 1 else "seats"
    word = "free" if want_free else "taken"
    listed = ", ".join(f"{item_name(f, items)} ({f.center[0]:.1f}, {f.center[1]:.1f}) m" for f in hits[:6])
    more = f" and {len(hits) - 6} more" if len(hits) > 6 else ""
    counting = leg.text.lower().lstrip().startswith("how many")  # a count, not a yes/no question
    yes_no = "" if counting else f"{'Yes' if hits else 'No'}: "
    summary = (
        f"{yes_no}{len(hits)} of the {len(items)} {noun} {'is' if len(hits) == 1 else 'are'} "
        f"{word}{': ' + listed + more if hits else ''} (the ceiling cameras look for people)."
    )
    return leg_outcome(
        index,
        "state",
        "camera",
        "done",
        summary=summary,
        state=bool(hits),
        locations=[
            Location(x_m=f.center[0], y_m=f.center[1], z_m=f.top_m, label=item_name(f, items)) for f in hits
        ],
        candidates=[evidence_at(p, None, None) for p in people],
    )


def _at_any(ctx: LegContext, p: Place, labels: Sequence[str]) -> bool:
    """Whether ``p`` is in one of the rooms or on (or beside) one of the furniture items ``labels`` names (a kind
    or a numbered item)."""
    sc = ctx.space.world.scenario
    room = sc.room_of(p.x_m, p.y_m)
    for label in labels:
        if room is not None and room_matches(room, label):
            return True
        if any(_on_item(f, p, _people_radius(f)) for f in named_furniture(ctx, [label])):
            return True
        area = fixtures_area(ctx, label) if room is None or not room_matches(room, label) else None
        if area is not None and area[0] <= p.x_m <= area[2] and area[1] <= p.y_m <= area[3]:
            return True  # the kitchen corner of an open-plan office
    return False


def _where_words(labels: Sequence[str]) -> str:
    """ " in the kitchen" / " on the sofa" / " at bench 2" for an answer about people."""
    if not labels:
        return ""
    label = labels[0]
    if label in ROOMS.values():
        return f" in the {label}"
    return f" at {label}" if label[-1:].isdigit() else f" on the {label}"


def count_of(n: int, noun: str, plural: str | None = None) -> str:
    """ "1 person", "2 people", "0 surface views": a number with its noun in the right form."""
    return f"{n} {noun if n == 1 else (plural or plural_of(noun))}"


def plural_of(noun: str) -> str:
    """ "desks", "benches", "sofas" (the floor plan's kinds are regular nouns)."""
    return noun + "es" if noun.endswith(("ch", "sh", "s", "x")) else noun + "s"


def _state_words(what: str, event: str | None, on: bool) -> str:
    """ "The stove is ON" / "The faucet is not running" / "No food burning at the stove", from the leg's event."""
    if event is None or event in ("on", "off"):
        return f"The {what} is {'ON' if on else 'off'}"
    if " " not in event:  # a state word: open, running, boiling
        return f"The {what} is {event}" if on else f"The {what} is not {event}"
    return f"{event[0].upper()}{event[1:]} at the {what}" if on else f"No {event} at the {what}"


def run_state(ctx: LegContext, index: int, leg: Leg) -> LegOutcome:
    """State: is the stove on / the faucet running? FlexiFly senses above it against an ambient reference."""
    if leg.modality is Modality.CAMERA:
        return run_camera_state(ctx, index, leg)
    q = quantity_of(leg)
    labels = [t.label for t in leg.targets] or ["stove"]
    items = named_furniture(ctx, labels)
    if items and not any(near_no_fly(ctx, *f.center) for f in items):  # on the plan and none fenced: it flies
        ctx.prefit(module_for_quantity(q).name)
    places = ctx.look(labels, places_from_plan=True)[:1]
    what = spoken(labels[0])
    if not places:
        return leg_outcome(
            index,
            "state",
            leg.modality.value,
            "done",
            summary=f"I could not find the {what} in the camera view.",
            state=None,
        )
    place = places[0]
    threshold = leg.threshold_above_ambient or 0.0
    above = leg.decision is not Decision.BELOW_AMBIENT
    zone = no_fly_zone_at(ctx, place.x_m, place.y_m)
    if ctx.system == "flexifly" and zone is not None:  # "is the 3D printer on?" with the printer fenced off
        return leg_outcome(
            index,
            "state",
            leg.modality.value,
            "failed",
            summary=(
                f"The {what} is inside the no-fly zone {zone.id.replace('_', ' ')}: the drone may not fly close "
                "enough to check it."
            ),
            state=None,
        )
    if ctx.system == "flexifly":
        target = sense_point(ctx, place, leg.modality, False)
        refs = (_light_references(ctx, place, target.z_m) if q is Quantity.LIGHT else []) or [
            _reference_point(ctx, places, target.z_m)
        ]
        res = ctx.fly([MissionLeg(f"leg{index}", LegKind.SENSE, (target, *refs), (q,))])
        by_id = {pt.target.id: pt for pt in res.points}
        pt = by_id.get(target.id)
        rd = next((r for r in (pt.readings if pt else ()) if r.quantity is q), None)
        got = [
            r for ref in refs if (rp := by_id.get(ref.id)) is not None for r in rp.readings if r.quantity is q
        ]
        rr = _ambient_of(got)
        if rd is None or rr is None:
            return leg_outcome(
                index,
                "state",
                leg.modality.value,
                "failed",
                summary=f"The drone could not measure {q.value} at the {what}.",
            )
        on, excess = above_reference(Measured(what, rd.value, rd.uncertainty), rr, threshold, above)
        ev = evidence_at(place, pt, q)
        beside = "beside it" if refs[0].id != "ambient" else "ambient"
        summary = (
            f"{_state_words(what, leg.event, on)}: {rd.value:.1f} {rd.unit} above it vs {rr.value:.1f} "
            f"{rd.unit} {beside} ({'±0.0' if abs(excess) < 0.05 else f'{excess:+.1f}'})."
        )
        return leg_outcome(
            index,
            "state",
            leg.modality.value,
            "done",
            summary=summary,
            locations=[_loc(place)],
            candidates=[ev],
            state=on,
            ambient=rr.value,
        )
    if ctx.system == "sensor":
        grid = SensorGrid(ctx, q, seed=index)
        value = float(grid.at([(place.x_m, place.y_m)], ctx.now_s)[0])
        ambient = float(np.median(grid.read(ctx.now_s)))
        on = (value - ambient > threshold) if above else (ambient - value > threshold)
        return leg_outcome(
            index,
            "state",
            leg.modality.value,
            "done",
            summary=f"Static sensors: {value:.1f} {UNITS[q]} near the {what} vs {ambient:.1f} ambient.",
            locations=[_loc(place)],
            state=on,
            ambient=ambient,
        )
    cues = ctx.look(VISUAL_CUES.get((leg.modality, True), ()))
    on = any(math.hypot(c.x_m - place.x_m, c.y_m - place.y_m) < 0.6 for c in cues) if cues else False
    return leg_outcome(
        index,
        "state",
        leg.modality.value,
        "done",
        summary=f"From the cameras: the {what} looks {'on' if on else 'off'}.",
        locations=[_loc(place)],
        state=on,
    )


class _Watch:
    """A drone watch across patrols: the latest ambient reference reading, and the first point above it (checked as
    each point is read, so the drone turns back and the alert goes out at once)."""

    def __init__(self, q: Quantity, threshold: float) -> None:
        self.q = q
        self.threshold = threshold
        self.ambient: Measured | None = None
        self.ambient_t_s = 0.0
        self.place_of: dict[str, Place] = {}
        self.found: tuple[Place, PointResult, Any, Measured, float] | None = None

    def _reading(self, pt: PointResult) -> Any:
        return next((r for r in pt.readings if r.quantity is self.q), None)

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
            self.found = (p, pt, rd, self.ambient, alert_s)


def _alert(
    leg: Leg, index: int, q: Quantity, found: tuple[Place, PointResult, Any, Measured, float]
) -> LegOutcome:
    p, pt, rd, ref_m, alert_s = found
    return leg_outcome(
        index,
        "surveillance",
        leg.modality.value,
        "done",
        summary=f"Alert: {leg.event or q.value} at {p.label} ({p.x_m:.1f}, {p.y_m:.1f}) m, "
        f"{rd.value:.0f} {rd.unit} vs {ref_m.value:.0f} ambient, at t = {alert_s:.0f} s.",
        locations=[_loc(p)],
        candidates=[evidence_at(p, pt, q)],
        event_s=alert_s,
        ambient=ref_m.value,
    )


def _patrol_legs(ctx: LegContext, index: int, leg: Leg, places: Sequence[Place]) -> list[MissionLeg]:
    """What a watch sortie flies: a reading at each of ``places`` and an ambient reference."""
    targets = [sense_point(ctx, p, leg.modality, False) for p in places]
    ref = _reference_point(ctx, places, targets[0].z_m)
    return [MissionLeg(f"leg{index}", LegKind.SENSE, (*targets, ref), (quantity_of(leg),))]


def _sortie(
    ctx: LegContext,
    legs: list[MissionLeg],
    places: Sequence[Place],
    watch: _Watch,
) -> MissionResult:
    """One watch sortie flying ``legs`` (:func:`_patrol_legs` of ``places``: a reading at each, then the ambient
    reference); the drone turns back at the first hit."""
    targets = legs[0].targets[: len(places)]
    watch.place_of = {t.id: p for p, t in zip(places, targets, strict=True)}
    res = ctx.fly(
        legs,
        on_point=watch.on_point,
        until=lambda: watch.found is not None,
        park=False,  # a watch's alert already goes out at the reading; its patrols are timed whole
    )
    for pt in res.points:  # points read before this sortie's ambient reference
        watch.check(pt)
    return res


def _patrol_fits(ctx: LegContext, legs: list[MissionLeg], last: MissionResult | None, end_s: float) -> bool:
    """Whether another patrol flying ``legs`` (as long as ``last``) would end within the watch, a battery service
    first included when the executor would give it one (a spare's swap, or an hour of charging when no spare is
    charged): the plan's own energy estimate against what the battery gives now."""
    if last is None:
        return True
    flight_s = last.duration_s - sum(b.duration_s for b in last.battery_services)
    drone = ctx.space.drone
    plan = ctx.plan(legs, park=False)
    service_s = 0.0
    if plan is not None and first_sortie_needs_service(
        plan, drone.usable_energy_j, FlightModel().reserve_fraction
    ):
        service_s = ctx.space.station.battery_service_estimate_s(drone)
    return ctx.now_s + service_s + flight_s <= end_s


def _new_cues(ctx: LegContext, labels: Sequence[str], known: list[Place]) -> list[Place]:
    """Visual cues (a puddle) the cameras see now that were not there before (each is reported once)."""
    fresh = [
        c
        for c in ctx.look(labels, fresh=True, big=True)
        if all(math.hypot(c.x_m - k.x_m, c.y_m - k.y_m) >= PLAN_MERGE_RADIUS_M for k in known)
    ]
    known.extend(fresh)
    return fresh


def _prepare_module(ctx: LegContext, q: Quantity) -> None:
    """Fit the watch's sensor module at the station now, so it warms up on the pad while the cameras watch (a
    failed swap is left to the first sortie, which retries and reports it): the swap ahead, collected at once (it
    replaces an earlier leg's unflown one)."""
    ctx.home()
    ctx.prefit(module_for_quantity(q).name)
    ctx.finish_prefit()


def _quiet_watch(index: int, leg: Leg) -> LegOutcome:
    """The outcome of a watch in which nothing happened."""
    return leg_outcome(
        index,
        "surveillance",
        leg.modality.value,
        "done",
        summary=f"Nothing happened during the {leg.watch_s or 600:.0f} s watch.",
    )


def _drone_watch(ctx: LegContext, index: int, leg: Leg, places: Sequence[Place], end_s: float) -> LegOutcome:
    """Camera + FlexiFly watch. While the drone is docked the ceiling cameras look every PATROL_PERIOD_S on the
    watch's clock; a new visual cue (a puddle) sends the drone straight there to confirm with its sensor. The drone
    also patrols the candidate places whenever its sensor is warm and a patrol (with the battery service it needs)
    would end within the watch, for events no camera sees (fumes, smoke)."""
    q = quantity_of(leg)
    watch = _Watch(q, leg.threshold_above_ambient or 0.0)
    cue_labels = EVENT_CUES.get(leg.modality, ())
    t_start = ctx.now_s
    known = ctx.look(cue_labels, big=True) if cue_labels else []
    pending: list[Place] = []
    last: MissionResult | None = None
    _prepare_module(ctx, q)

    looked_s = t_start

    def next_tick() -> float:
        return t_start + (math.floor((ctx.now_s - t_start) / PATROL_PERIOD_S + 1e-9) + 1) * PATROL_PERIOD_S

    def on_tick() -> bool:
        """Docked on the watch's clock: these frames are the ones the camera-only systems see too (shared)."""
        k = (ctx.now_s - t_start) / PATROL_PERIOD_S
        return abs(k - round(k)) < 1e-6 and ctx.now_s - looked_s >= PATROL_PERIOD_S - 1e-6

    while ctx.now_s < end_s and not ctx.cancelled():
        if cue_labels and on_tick():
            looked_s = ctx.now_s
            pending.extend(_new_cues(ctx, cue_labels, known))
        while pending and ctx.now_s < end_s:
            cue = [pending.pop(0)]
            _sortie(ctx, _patrol_legs(ctx, index, leg, cue), cue, watch)
            if watch.found is not None:
                return _alert(leg, index, q, watch.found)
        module = ctx.space.drone.module
        warm = (
            module is None or q not in module.quantities or ctx.space.drone.carrier.ready_at_s(q) <= ctx.now_s
        )
        patrol = _patrol_legs(ctx, index, leg, places) if places and warm else None
        if patrol is not None and _patrol_fits(ctx, patrol, last, end_s):
            last = _sortie(ctx, patrol, places, watch)
            if watch.found is not None:
                return _alert(leg, index, q, watch.found)
        ctx.wait(max(next_tick() - ctx.now_s, 0.0))
    return _quiet_watch(index, leg)


def _camera_watch(ctx: LegContext, index: int, leg: Leg) -> LegOutcome:
    """Watch by sight for a thing to appear ("tell me if someone comes in": one the cameras did not see at the
    start) or to go (decision ``absent``: one they saw is no longer there): the ceiling cameras look every
    PATROL_PERIOD_S until it happens or the watch ends (the static sensors see nothing)."""
    thing = leg.targets[0].label if leg.targets else "object"
    absent = leg.decision is Decision.ABSENT
    big = thing.startswith("person")
    end_s = ctx.now_s + (leg.watch_s or 600.0)
    if ctx.system == "sensor":
        return _quiet_watch(index, leg)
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
                locations=[_loc(p, p.score)],
                event_s=ctx.now_s,
            )
    return _quiet_watch(index, leg)


def run_surveillance(ctx: LegContext, index: int, leg: Leg) -> LegOutcome:
    """Watch until the event or the end of the watch: drone patrols guided by the cameras (FlexiFly), static
    sensors, or camera snapshots; by sight alone for a thing to appear or go (camera legs)."""
    if leg.modality is Modality.CAMERA:
        return _camera_watch(ctx, index, leg)
    q = quantity_of(leg)
    labels = [t.label for t in leg.targets] or ["table"]
    places = ctx.look(labels, places_from_plan=True)[:MAX_PATROL_POINTS]
    threshold = leg.threshold_above_ambient or 0.0
    end_s = ctx.now_s + (leg.watch_s or 600.0)
    if ctx.system == "flexifly":
        return _drone_watch(ctx, index, leg, places, end_s)
    grid = SensorGrid(ctx, q, seed=index) if ctx.system == "sensor" else None
    while ctx.now_s < end_s and not ctx.cancelled():
        if grid is not None and places:
            values = grid.at([(p.x_m, p.y_m) for p in places], ctx.now_s)
            ambient = float(np.median(grid.read(ctx.now_s)))
            k = int(np.argmax(values))
            if values[k] - ambient > threshold:
                p = places[k]
                return leg_outcome(
                    index,
                    "surveillance",
                    leg.modality.value,
                    "done",
                    summary=f"Static sensors: {leg.event or q.value} near {p.label}.",
                    locations=[_loc(p)],
                    event_s=ctx.now_s,
                    ambient=ambient,
                )
        elif ctx.system in ("camera", "arck") and leg.modality in EVENT_CUES:
            # the cameras can only report what they see appear (a puddle); smoke or fumes they do not see
            cues = ctx.look(EVENT_CUES[leg.modality], fresh=True)
            if cues:
                c = cues[0]
                return leg_outcome(
                    index,
                    "surveillance",
                    leg.modality.value,
                    "done",
                    summary=f"The cameras see a {c.label} at ({c.x_m:.1f}, {c.y_m:.1f}) m.",
                    locations=[_loc(c)],
                    event_s=ctx.now_s,
                )
        ctx.wait(PATROL_PERIOD_S)
    return _quiet_watch(index, leg)


def delivery_spots(ctx: LegContext, leg: Leg) -> list[Place]:
    """Where a payload could go: waving people, or the named place."""
    labels = [t.label for t in leg.targets] or ["person waving"]
    if labels[0] == "person waving":
        return ctx.look(labels)
    # a named place: the floor plan's item of that kind (even one inside a no-fly zone: we drop beside it); a
    # compound no plan names ("kitchen table") is its last word's kind
    places = (
        fixtures(ctx, labels, avoid_no_fly=False)
        or fixtures(ctx, [label.split()[-1] for label in labels], avoid_no_fly=False)
        or ctx.look(labels)
    )
    return [_beside(ctx, p) for p in places[:1]]
    return places


def _beside(ctx: LegContext, place: Place) -> Place:
    """A free floor spot just beside the furniture under ``place``: the nearest point 0.3-0.9 m off its footprint
    that is on the floor, in a room and clear of no-fly zones (preferring the side facing the room's centre)."""
    world = ctx.space.world
    kind = place.label.replace(" ", "_")
    furniture = [f for f in world.scenario.furniture if f.kind == kind] or list(world.scenario.furniture)
    f = min(furniture, key=lambda f: math.hypot(f.center[0] - place.x_m, f.center[1] - place.y_m))
    r = f.rect
    cx, cy = world.scenario.bounds.center
    for off in (0.3, 0.5, 0.7, 0.9):
        options = [
            (min(max(x, r.x0 - off), r.x1 + off), min(max(y, r.y0 - off), r.y1 + off))
            for x, y in [
                (r.x0 - off, f.center[1]),
                (r.x1 + off, f.center[1]),
                (f.center[0], r.y0 - off),
                (f.center[0], r.y1 + off),
            ]
        ]
        free = [
            o
            for o in options
            if world.scenario.room_of(*o) is not None
            and world.surface_height_m(*o) == 0.0
            and not near_no_fly(ctx, o[0], o[1], NO_FLY_MARGIN_M)
        ]
        if free:
            x, y = min(free, key=lambda o: math.hypot(o[0] - cx, o[1] - cy))
            return Place(place.label, x, y, 0.0, place.score, place.box_px, place.from_detector)
    return Place(
        place.label, f.center[0], f.center[1], f.top_m, place.score, place.box_px, place.from_detector
    )


def _clear_of_no_fly(ctx: LegContext, place: Place, max_shift_m: float = 0.5) -> Place:
    """``place``, or the nearest floor point at most ``max_shift_m`` away that keeps NO_FLY_MARGIN_M from every
    no-fly zone (a person standing by a shelf zone still gets the payload at their feet, not nothing)."""
    if not near_no_fly(ctx, place.x_m, place.y_m):
        return place
    world = ctx.space.world
    for r in np.arange(0.05, max_shift_m + 1e-9, 0.05):
        for a in np.linspace(0.0, 2 * math.pi, 24, endpoint=False):
            x, y = place.x_m + r * math.cos(a), place.y_m + r * math.sin(a)
            if not near_no_fly(ctx, x, y) and world.scenario.room_of(x, y) is not None:
                return dataclasses.replace(place, x_m=float(x), y_m=float(y))
    return place


def loaded_payloads(ctx: LegContext) -> list[str]:
    """What the actuator modules can deliver now: the payloads loaded in the station's rack and in the hatch of the
    module on the drone."""
    on_board = ctx.space.drone.carrier.payload
    return sorted(
        {s.payload for s in ctx.space.station.rack() if s.payload} | ({on_board} if on_board else set())
    )


def cannot_deliver(payload: str, loaded: Sequence[str]) -> str:
    """What to answer when ``payload`` is not among the ``loaded`` ones."""
    return f"I cannot deliver the {payload}: the station's actuator modules hold {', '.join(loaded) or 'nothing'}."


def run_delivery(ctx: LegContext, index: int, leg: Leg, spot: Place) -> LegOutcome:
    """Actuation: fly the payload to ``spot`` and drop it (FlexiFly), or say where it would go."""
    if not ctx.uses_drone:
        return leg_outcome(
            index,
            "actuation",
            "actuator",
            "done",
            summary=f"Without a drone the {leg.payload} can only be pointed at: ({spot.x_m:.1f}, {spot.y_m:.1f}) m.",
            locations=[_loc(spot)],
        )
    spot = _clear_of_no_fly(ctx, spot)
    target = Target(f"drop:{leg.payload}", spot.x_m, spot.y_m, spot.z_m)
    res = ctx.fly([MissionLeg(f"leg{index}", LegKind.DROP, (target,), payload=leg.payload)])
    drop = next((p.drop for p in res.points if p.drop is not None), None)
    if drop is None:
        faults = "; ".join(f.detail for f in res.faults) or "the drop did not happen"
        return leg_outcome(
            index,
            "actuation",
            "actuator",
            "failed",
            summary=f"Could not deliver the {leg.payload}: {faults}.",
            locations=[_loc(spot)],
        )
    rel = drop.release
    return leg_outcome(
        index,
        "actuation",
        "actuator",
        "done",
        summary=f"Delivered the {leg.payload} at ({rel.x_m:.2f}, {rel.y_m:.2f}) m.",
        locations=[Location(x_m=rel.x_m, y_m=rel.y_m, label=f"{leg.payload} dropped")],
    )


def is_sense_id(leg: Leg) -> bool:
    return leg.task_class is TaskClass.ID and leg.modality not in (Modality.CAMERA, None)
