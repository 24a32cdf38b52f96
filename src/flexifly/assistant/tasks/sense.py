"""Finding by sensing ("where is the warmest place to sit?", "the most humid and brightest spot"): measure every
candidate place and pick the extreme. FlexiFly flies its sensor module there; the static sensor network
interpolates its grid; the camera systems can only point at a visible cue (a heater, a lamp)."""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Protocol

import numpy as np

from flexifly.assistant.analysis import (
    Measured,
    Separation,
    best_on_others,
    combine,
    combined_rank,
    decided,
    needed_uncertainty,
    pick_extreme,
    separation,
)
from flexifly.assistant.perception import MERGE_RADIUS_M, Place, merge_places
from flexifly.assistant.planning.lexicon import ROOMS, SEAT_LABELS
from flexifly.assistant.planning.plan import Decision, Leg, Modality, TaskClass, TaskPlan
from flexifly.assistant.result import CandidateEvidence, LegOutcome, Location
from flexifly.assistant.tasks.context import (
    VISUAL_CUES,
    Job,
    LegContext,
    evidence_at,
    leg_outcome,
    location,
    one_sortie_prefix,
    quantity_of,
)
from flexifly.assistant.tasks.legs import modality_of
from flexifly.assistant.tasks.places import (
    PLAN_MERGE_RADIUS_M,
    HasSpace,
    along_surface,
    fixtures,
    furniture_under,
    place_id,
    room_corners,
    room_matches,
    sense_point,
    where_words,
)
from flexifly.assistant.tasks.systems import BySystem, SensorGrid
from flexifly.assistant.tasks.words import count_of
from flexifly.drone.modules import module_for_quantity
from flexifly.drone.params import SENSOR_PARTS
from flexifly.mission.result import Calibration, LegKind, Objective, Target
from flexifly.mission.result import Leg as MissionLeg
from flexifly.mission.settle import DEFAULT_TOLERANCES, Tolerance
from flexifly.store.narrate import value_text
from flexifly.world.plan import OCCUPIED_RADIUS_M
from flexifly.world.quantities import UNITS, Quantity

MAX_SENSE_POINTS = (
    10  # budget of sensing points for an "area" question (about one battery with settling dwells)
)
CUE_RADIUS_M = 1.5  # a seat this close to a visible cue is what a camera-only system reports
#: a person the cameras see this close to a seat's centre sits on it (m): the seat's own radius (0.5 m) plus the
#: cameras' error locating a seated person (places.AT_ITEM_RADIUS_M's 0.3 m; 0.58 m seen in a lab trial, a seated
#: person under an oblique camera, issue 23)
SEATED_RADIUS_M = 0.8


def is_sense_id(leg: Leg) -> bool:
    """An ID leg answered by a sensed quantity (not by sight)."""
    return leg.task_class is TaskClass.ID and leg.modality not in (Modality.CAMERA, None)


@dataclass(frozen=True)
class Spots:
    """The candidate places of one sensing question: where to read, whether they are seats (read at a seated
    head), the first leg's index and the sentence on a battery budget that trimmed them."""

    places: list[Place]
    seats: bool
    index: int
    budget: str


@dataclass(frozen=True)
class Ranked:
    """One criterion over the spots: a value per place (for ranking several criteria together), the answer's
    locations, the evidence per place and the summary."""

    values: list[float]
    locations: list[Location]
    evidence: list[CandidateEvidence]
    summary: str


class Ranker(Protocol):
    """How a system ranks candidate places by a sensed criterion."""

    #: several criteria are ranked together on the values (the camera systems' values are only "near a cue")
    combines: bool

    def trim(self, ctx: LegContext, places: list[Place], legs: Sequence[Leg], seats: bool) -> list[Place]:
        """The places it will read (a battery's worth for the drone)."""
        ...

    def rank(self, ctx: LegContext, i: int, leg: Leg, spots: Spots, race: bool) -> Ranked:
        """Leg ``i``'s criterion over ``spots``; ``race``: only the extreme matters (one criterion)."""
        ...


class DroneRank:
    """FlexiFly: one sensing flight over the places; the extreme with its margin over the runner-up. When the
    readings cannot tell the best two apart (:func:`~flexifly.assistant.analysis.decided`), one more flight reads
    those two again with a longer dwell instead of reading new places, and stops there: after it, the answer says
    how sure it is either way."""

    combines = True

    def trim(self, ctx: LegContext, places: list[Place], legs: Sequence[Leg], seats: bool) -> list[Place]:
        return places if seats else within_one_battery(ctx, places, legs, seats)

    def rank(self, ctx: LegContext, i: int, leg: Leg, spots: Spots, race: bool) -> Ranked:
        q, up, places, seats = quantity_of(leg), leg.decision is Decision.MAXIMUM, spots.places, spots.seats
        # one criterion: only its extreme matters; several are ranked together, so each needs every value
        probes = lamp_probes(ctx, leg, places, seats)
        sensed = fold_probes(
            sense_places(
                ctx, f"leg{i}", q, [*places, *(p for _, p in probes)], modality_of(leg), seats, up, race
            ),
            len(places),
            [j for j, _ in probes],
        )
        measured, evidence = sensed.measured, sensed.evidence
        again = ""
        if race:
            measured, evidence, again = read_tie_again(
                ctx, f"leg{i}", q, places, sensed, modality_of(leg), up
            )
        values = [m.value for m in measured]
        ext = pick_extreme(measured, up)
        best = places[ext.index]
        word = "highest" if up else "lowest"
        # the runner-up among the places sensed until they settled; the ruled-out ones were plainly behind
        out = [ev.ruled_out for ev in evidence]
        others = sorted(
            (j for j, m in enumerate(measured) if j != ext.index and not out[j] and math.isfinite(m.value)),
            key=lambda j: measured[j].value,
            reverse=up,
        )
        early = f"{count_of(sum(out), 'other place')} ruled out early" if any(out) else ""
        if others:
            runner = measured[others[0]]
            ahead = runner_up_words(
                ctx, q, up, measured[ext.index].value, places[others[0]], runner, measured[ext.index].accuracy
            )
            ahead += f"; {early}" if early else ""
            sure = how_sure(measured[ext.index], runner, sensed.calibration, again)
        else:
            ahead = early or "the only place measured"
            sure = how_sure(measured[ext.index], None, sensed.calibration, again)
        on = where_words(ctx, best.x_m, best.y_m)
        name = on.split(" ", 1)[1] if on.startswith("on ") else f"the {best.label}"
        left = sum(place_id(p) in ctx.unreachable for p in places)
        skipped = (
            f"; {count_of(left, 'place')} left out: no point near {'it' if left == 1 else 'them'} is clear of the "
            "no-fly zones"
            if left
            else ""
        )
        summary = (
            f"{name[0].upper()}{name[1:]} at ({best.x_m:.1f}, {best.y_m:.1f}) m has the {word} {q.value}: "
            f"{value_text(measured[ext.index].value, UNITS[q])} ({ahead}){spots.budget}{skipped}. {sure}"
        )
        return Ranked(values, [location(best, None)], evidence, summary)


#: a second look at two places the readings cannot tell apart settles each reading at least this far (in the
#: quantity's unit, or as a fraction of the value): a fifth of the first look's tolerance; the fit's standard error
#: falls as the square root of the dwell, so this is up to 25 times the readings, within the 90 s dwell limit
AGAIN_TOLERANCE_FLOOR = 0.2


#: a lamp's light is brightest just under its shade and falls off within a few decimetres (an 800 lm desk lamp is
#: a point source under a shade: 1/r² and the shade's cut-off), while the cameras place a small object on the
#: floor plan only to about 0.15 m (its box's centre under an oblique view, issue 23: a lamp seen 0.15 m off read
#: 1,760 lux where 6,700 lux lay under its shade); so a brightest-spot reading at a visible lamp also reads four
#: points this far around it, and the place keeps its brightest
LAMP_PROBE_M = 0.15


def lamp_probes(ctx: LegContext, leg: Leg, places: Sequence[Place], seats: bool) -> list[tuple[int, Place]]:
    """For a brightest-spot leg over surfaces: four points around each place at a visible lamp, as (index of the
    place, point). None for seats (read at a seated head, not at a lamp) or for another criterion."""
    if seats or modality_of(leg) is not Modality.LIGHT or leg.decision is not Decision.MAXIMUM:
        return []
    lamps = ctx.look(VISUAL_CUES.get((Modality.LIGHT, True), ()))
    out = []
    for j, p in enumerate(places):
        if any(math.hypot(p.x_m - c.x_m, p.y_m - c.y_m) < MERGE_RADIUS_M for c in lamps):
            for dx, dy in ((1, 0), (-1, 0), (0, 1), (0, -1)):
                x, y = p.x_m + dx * LAMP_PROBE_M, p.y_m + dy * LAMP_PROBE_M
                out.append((j, dataclasses.replace(p, x_m=x, y_m=y)))
    return out


def fold_probes(sensed: Sensed, n: int, owners: Sequence[int]) -> Sensed:
    """The first ``n`` places' readings, each the brightest of itself and its probes (``owners[k]``: the place
    the k-th probe after them belongs to)."""
    measured, evidence = list(sensed.measured[:n]), list(sensed.evidence[:n])
    for k, j in enumerate(owners):
        m, ev = sensed.measured[n + k], sensed.evidence[n + k]
        if math.isfinite(m.value) and (not math.isfinite(measured[j].value) or m.value > measured[j].value):
            measured[j], evidence[j] = dataclasses.replace(m, label=measured[j].label), ev
    return Sensed(measured, evidence, sensed.calibration)


@dataclass(frozen=True)
class Sensed:
    """One sensing flight's readings of ``q`` at the places: the values, the evidence and the calibration the
    module had against the station's reference (None: not zeroed, the datasheet's accuracy holds)."""

    measured: list[Measured]
    evidence: list[CandidateEvidence]
    calibration: Calibration | None


def read_tie_again(
    ctx: LegContext,
    name: str,
    q: Quantity,
    places: Sequence[Place],
    sensed: Sensed,
    modality: Modality,
    up: bool,
) -> tuple[list[Measured], list[CandidateEvidence], str]:
    """When the readings cannot tell the best two places apart, read those two again rather than new places, each
    settled to the standard error the decision needs (a longer dwell where the first look's was not enough); the
    readings of each place are then combined. Returns the values, the evidence and a sentence on the
    second look ("" when none was needed or none could be flown)."""
    measured, evidence = list(sensed.measured), list(sensed.evidence)
    open_ = [j for j, m in enumerate(measured) if not evidence[j].ruled_out and math.isfinite(m.value)]
    if len(open_) < 2:
        return measured, evidence, ""
    a, b = sorted(open_, key=lambda j: measured[j].value, reverse=up)[:2]
    if decided(measured[a], measured[b]):
        return measured, evidence, ""
    base = DEFAULT_TOLERANCES[q]
    need = needed_uncertainty(measured[a], measured[b])
    tolerance = Tolerance(
        max(need, base.absolute * AGAIN_TOLERANCE_FLOOR), base.relative * AGAIN_TOLERANCE_FLOOR
    )
    seats = all(p.label in SEAT_LABELS for p in (places[a], places[b]))
    second = sense_places(
        ctx, f"{name}-again", q, [places[a], places[b]], modality, seats, up, False, {q: tolerance}
    )
    for j, m, ev in zip((a, b), second.measured, second.evidence, strict=True):
        if math.isfinite(m.value):
            measured[j] = combine(measured[j], m)
            evidence[j] = ev
    return measured, evidence, "I read the two closest places a second time to tell them apart."


def how_sure(best: Measured, runner: Measured | None, calibration: Calibration | None, again: str) -> str:
    """How sure the answer is, and why, in words a person reads (no statistics symbols)."""
    zeroed = (
        f" The sensor was zeroed against the station's reference {REFERENCE_WORDS.get(calibration.quantity, '')}"
        f" (±{value_text(calibration.accuracy(best.value), UNITS[calibration.quantity])}) before the flight."
        if calibration is not None
        else ""
    )
    if runner is None or not math.isfinite(runner.value):
        head = "I am fairly sure: it is the only place with a reading to compare."
    else:
        sep = separation(best, runner)
        if sep is Separation.APART:
            head = "I am sure: the readings put it clearly ahead, by more than the sensor's accuracy."
        elif sep is Separation.UNSURE:
            head = (
                "I am not sure: the two best places read so close that the sensor's noise could swap them, so "
                "treat them as about the same."
            )
        else:
            head = (
                "The readings put it ahead, but by less than the sensor's accuracy, so the two best places are "
                "about the same."
            )
    return " ".join(part for part in (again, head) if part) + zeroed


#: what the station's reference is, in words, per quantity
REFERENCE_WORDS = {
    Quantity.TEMPERATURE: "thermometer",
    Quantity.HUMIDITY: "hygrometer",
    Quantity.LIGHT: "light meter",
}


def stated_accuracy(q: Quantity, value: float) -> float:
    """The datasheet accuracy (±, in ``q``'s unit) of the part FlexiFly's module reads ``q`` with, at ``value``:
    two places closer than this cannot be told apart by the readings (each unit has an offset and a gain error
    within it, and drifts and self-heats on top; issue 21)."""
    module = module_for_quantity(q)
    part = next((p for p in SENSOR_PARTS.get(module.part, ()) if p.quantity is q), None)
    if part is None:
        return 0.0
    acc, v = part.accuracy, abs(value)
    if acc.larger_of:
        return max(acc.offset_abs, acc.gain_rel * v)
    return acc.offset_abs + acc.gain_rel * v


def runner_up_words(
    ctx: LegContext,
    q: Quantity,
    up: bool,
    best: float,
    place: Place,
    runner: Measured,
    accuracy: float = math.nan,
) -> str:
    """How the runner-up compares, in words a person reads: "the armchair is 0.3 °C lower, within the sensor's
    accuracy (±0.2 °C), so they are about the same", or that it is further behind than the sensor's accuracy.
    ``accuracy``: the reading's (a calibrated module's); NaN: the datasheet's (:func:`stated_accuracy`)."""
    on = where_words(ctx, place.x_m, place.y_m)
    name = on.split(" ", 1)[1] if on.startswith("on ") else f"the {place.label}"
    name += f" at ({place.x_m:.1f}, {place.y_m:.1f}) m"  # two points along one counter have one name
    gap = abs(best - runner.value)
    acc = accuracy if math.isfinite(accuracy) else stated_accuracy(q, best)
    unit = UNITS[q]
    lower = "lower" if up else "higher"
    if gap <= acc:
        return (
            f"{name} is {value_text(gap, unit)} {lower}, within the sensor's accuracy (±{value_text(acc, unit)}), "
            "so they are about the same"
        )
    return (
        f"next best {name}, {value_text(gap, unit)} {lower}: more than the sensor's accuracy "
        f"(±{value_text(acc, unit)})"
    )


class GridRank:
    """The static sensor network: its interpolated values at the places."""

    combines = True

    def trim(self, ctx: LegContext, places: list[Place], legs: Sequence[Leg], seats: bool) -> list[Place]:
        return places

    def rank(self, ctx: LegContext, i: int, leg: Leg, spots: Spots, race: bool) -> Ranked:
        q, up, places = quantity_of(leg), leg.decision is Decision.MAXIMUM, spots.places
        grid = SensorGrid(ctx, q, seed=spots.index)
        values = list(grid.at([(p.x_m, p.y_m) for p in places], ctx.now_s))
        best = places[int(np.argmax(values) if up else np.argmin(values))]
        evidence = [
            evidence_at(p, None, None).model_copy(update={"value": v, "unit": UNITS[q]})
            for p, v in zip(places, values, strict=True)
        ]
        summary = (
            f"The static sensors interpolate the {'highest' if up else 'lowest'} {q.value} at {best.label}."
        )
        return Ranked(values, [location(best, None)], evidence, summary)


class CamerasRank:
    """The camera systems: the places near a visible cue of the criterion (a heater for warmth), else all."""

    combines = False

    def trim(self, ctx: LegContext, places: list[Place], legs: Sequence[Leg], seats: bool) -> list[Place]:
        return places

    def rank(self, ctx: LegContext, i: int, leg: Leg, spots: Spots, race: bool) -> Ranked:
        places = spots.places
        cues = ctx.look(VISUAL_CUES.get((modality_of(leg), leg.decision is Decision.MAXIMUM), ()))
        near = [
            p for p in places if any(math.hypot(p.x_m - c.x_m, p.y_m - c.y_m) < CUE_RADIUS_M for c in cues)
        ]
        chosen = near or places
        summary = f"From the cameras alone: {count_of(len(chosen), 'candidate place')}" + (
            f" near a visible {cues[0].label}." if near else "; nothing visible tells them apart."
        )
        return Ranked(
            [1.0 if p in chosen else 0.0 for p in places],
            [location(p, p.score) for p in chosen],
            [evidence_at(p, None, None) for p in places],
            summary,
        )


def on_other_furniture(ctx: HasSpace, place: Place) -> bool:
    """Whether a seat the cameras found lies on a floor-plan item of another kind (a 'stool' on the sink: a
    look-alike or a hallucination; nobody sits there)."""
    if not place.from_detector:
        return False
    kind = place.label.replace(" ", "_")
    return any(
        f.kind != kind and f.kind not in SEAT_LABELS and f.rect.contains(place.x_m, place.y_m)
        for f in ctx.space.plan.furniture
    )


def free_seats(seats: Sequence[Place], people: Sequence[Place]) -> list[Place]:
    """The ``seats`` nobody sits on: a person the cameras see takes every seat place within the seat radius
    (:data:`~flexifly.world.plan.OCCUPIED_RADIUS_M`: a seat the cameras found and the floor plan's, one seat
    twice), and the one nearest to them within :data:`SEATED_RADIUS_M` (a seated person's box, mapped to the floor,
    lands half a metre off under an oblique camera); only the nearest, so that the margin does not take the free
    seat beside theirs."""
    taken: set[int] = set()
    for h in people:
        near = [(math.hypot(p.x_m - h.x_m, p.y_m - h.y_m), j) for j, p in enumerate(seats)]
        taken.update(j for d, j in near if d < OCCUPIED_RADIUS_M)
        d, j = min(near, default=(math.inf, -1))
        if d < SEATED_RADIUS_M:
            taken.add(j)
    return [p for j, p in enumerate(seats) if j not in taken]


def area_candidates(ctx: LegContext, labels: Sequence[str], legs: Sequence[Leg]) -> list[Place]:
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
    kinds = {f.kind for f in ctx.space.plan.furniture}
    furniture = [label for label in labels if label.replace(" ", "_") in kinds]
    corners = room_corners(ctx) if "corner" in labels else []
    cues = list(
        dict.fromkeys([*hints, *(label for label in labels if label not in furniture and label != "corner")])
    )
    # looked up apart, so a kettle is not merged into the counter it stands on; hints also in each camera's own
    # view, since the crops need not cover the whole mosaic (a kettle outside every crop is seen there)
    seen = sorted(
        merge_places(ctx.look(cues) + ctx.look(cues, big=True)) + ctx.look(furniture), key=lambda p: -p.score
    )
    surfaces = fixtures(ctx, labels) + corners
    rects = [f.rect if (f := furniture_under(ctx, s)) is not None else None for s in surfaces]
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
    tiles = [q for s in surfaces for q in along_surface(ctx, s)]
    out: list[Place] = []
    for p in first + extra + others + tiles:  # two hints apart on one counter are two points
        radius = MERGE_RADIUS_M if len(out) < len(first) + len(extra) else PLAN_MERGE_RADIUS_M
        if all(math.hypot(p.x_m - q.x_m, p.y_m - q.y_m) >= radius for q in out):
            out.append(p)
    return out[: max(MAX_SENSE_POINTS, len(first) + len(extra))]


#: an area's spot is read this far above its surface for every criterion (m): where a potted plant's leaves or a
#: thing set there would be, and one point for all criteria, so that "humid and bright" compares one place at one
#: height (light was read at 0.15 m and humidity at 0.3 m: a lamp's cone under its shade is brightest higher up,
#: and a T3 table with a lamp read 2,000 lux at 0.15 m where 6,700 lux lay at 0.3 m, issue 23)
SPOT_ABOVE_SURFACE_M = 0.3


def spot_point(ctx: LegContext, place: Place, modality: Modality, seats: bool) -> Target:
    """Where a sensing question reads ``place``: a seated head over a seat (:func:`sense_point`), else
    :data:`SPOT_ABOVE_SURFACE_M` above the surface."""
    if seats:
        return sense_point(ctx, place, modality, seats)
    return Target(place_id(place), place.x_m, place.y_m, place.z_m + SPOT_ABOVE_SURFACE_M)


def within_one_battery(
    ctx: LegContext, places: Sequence[Place], legs: Sequence[Leg], seats: bool
) -> list[Place]:
    """The first (most likely) of ``places`` whose sensing fits one sortie for every leg: a slow sensor (CO2 settles
    in about 40 s) over ten spots would need four packs and a 40-minute charge, and an answer now beats a complete
    one in an hour. The candidates come best first, so the trimmed ones are the least likely."""
    kept = list(places)
    for leg in legs:
        targets = [spot_point(ctx, p, modality_of(leg), seats) for p in kept]
        kept = kept[: one_sortie_prefix(ctx, targets, quantity_of(leg))]
    return kept


def sense_places(
    ctx: LegContext,
    name: str,
    q: Quantity,
    places: Sequence[Place],
    modality: Modality,
    seats: bool,
    up: bool,
    race: bool,
    tolerances: Mapping[Quantity, Tolerance] | None = None,
) -> Sensed:
    """Fly one sensing leg over ``places``; a place without a reading ranks last. ``race``: the leg's answer is
    the extreme place alone, so a place that plainly cannot be it is left before its reading settles;
    ``tolerances``: when a reading counts as settled (a longer dwell for a second look)."""
    targets = [spot_point(ctx, p, modality, seats) for p in places]
    objective = (Objective.MAXIMUM if up else Objective.MINIMUM) if race else None
    res = ctx.fly(
        [MissionLeg(name, LegKind.SENSE, tuple(targets), (q,), objective=objective)], tolerances=tolerances
    )
    cal = next((c for c in res.calibrations if c.quantity is q), None)
    by_id = {pt.target.id: pt for pt in res.points}
    measured, evidence = [], []
    for p in places:
        pt = by_id.get(place_id(p))
        rd = next((r for r in (pt.readings if pt else ()) if r.quantity is q), None)
        evidence.append(evidence_at(p, pt, q))
        value = rd.value if rd else (-math.inf if up else math.inf)
        # two places are compared at the module's datasheet accuracy even once it is zeroed: the zeroing removes
        # the offset the two readings share, not what differs between them (self-heating over the sortie)
        acc = stated_accuracy(q, value) if rd else math.nan
        measured.append(Measured(p.label, value, rd.uncertainty if rd else math.inf, acc))
    return Sensed(measured, evidence, cal)


def sense(ctx: LegContext, legs: Sequence[tuple[int, Leg]], how: Ranker) -> list[LegOutcome]:
    """ID by sensing (warmest seat; humid and bright spot): the candidate places (free seats, or the surfaces and
    visible hints of an "area" question), each criterion ranked by ``how``, several criteria together."""
    index, first = legs[0]
    named_rooms = [t.label for t in first.targets if t.label in ROOMS.values()]  # "... in the living room"
    labels = [t.label for t in first.targets if t.label not in named_rooms] or ["chair"]
    seats = all(label in SEAT_LABELS for label in labels)
    rooms = [r for r in ctx.space.plan.rooms if any(room_matches(r, n) for n in named_rooms)]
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
        places = free_seats(
            [p for p in ctx.look(labels, places_from_plan=True) if not on_other_furniture(ctx, p)],
            ctx.look(["person"]),
        )
    else:
        places = area_candidates(ctx, labels, [lg for _, lg in legs])
    if named_rooms:
        places = [p for p in places if ctx.space.plan.room_of(p.x_m, p.y_m) in rooms]
    found = len(places)
    places = how.trim(ctx, places, [lg for _, lg in legs], seats)
    budget = (
        f" (the {len(places)} likeliest of {found} spots: one battery's worth)" if len(places) < found else ""
    )
    if not places:
        return [
            leg_outcome(
                i,
                lg.task_class.value,
                modality_of(lg).value,
                "done",
                summary=f"The cameras found no {'/'.join(labels)} to compare.",
            )
            for i, lg in legs
        ]
    spots = Spots(places, seats, index, budget)
    outcomes: list[LegOutcome] = []
    per_leg_values: list[list[float]] = []
    directions: list[bool] = []
    for i, leg in legs:
        directions.append(leg.decision is Decision.MAXIMUM)
        ranked = how.rank(ctx, i, leg, spots, race=len(legs) == 1)
        per_leg_values.append(ranked.values)
        outcomes.append(
            leg_outcome(
                i,
                leg.task_class.value,
                modality_of(leg).value,
                "done",
                summary=ranked.summary,
                locations=ranked.locations,
                candidates=ranked.evidence,
            )
        )
    if len(legs) > 1 and how.combines:
        finite = [[v if math.isfinite(v) else 0.0 for v in vals] for vals in per_leg_values]
        quantities = [quantity_of(lg) for _, lg in legs]
        both = near_best_on_all(finite, directions, quantities)
        if both:  # a place as good as the best on every criterion, within the sensor's accuracy
            best = places[both[combined_rank([[vals[j] for j in both] for vals in finite], directions)]]
            for o in outcomes:
                o.locations = [location(best, None)]
            outcomes[
                -1
            ].summary += f" Best on all criteria: {best.label} at ({best.x_m:.1f}, {best.y_m:.1f}) m."
        else:  # each criterion keeps its own place; the person hears that none is both, and the best balance
            balance = places[combined_rank(finite, directions)]
            outcomes[-1].summary += (
                " No one place is best on every criterion within the sensor's accuracy; the best balance: "
                f"{balance.label} at ({balance.x_m:.1f}, {balance.y_m:.1f}) m."
            )
            # where a criterion cannot tell its best from others (within the sensor's accuracy), the one of them
            # better on the other criteria is its answer: the person asked for both
            for k, (o, q) in enumerate(zip(outcomes, quantities, strict=True)):
                tied = near_best_on_all([finite[k]], [directions[k]], [q])
                if len(tied) < 2:
                    continue
                pick = places[best_on_others(finite, directions, k, tied)]
                if o.locations and (o.locations[0].x_m, o.locations[0].y_m) == (pick.x_m, pick.y_m):
                    continue
                o.locations = [location(pick, None)]
                o.summary += (
                    f" By {q.value} alone {count_of(len(tied), 'place')} are about the same; of them {pick.label} at "
                    f"({pick.x_m:.1f}, {pick.y_m:.1f}) m is best on the other criteria, so it is the answer."
                )
    return outcomes


def near_best_on_all(
    per_leg: Sequence[Sequence[float]], maximum: Sequence[bool], quantities: Sequence[Quantity]
) -> list[int]:
    """The places whose reading is within the module's stated accuracy of the best on every criterion (each
    criterion's values in its quantity's unit): those the readings cannot tell from the best on any of them."""
    keep = set(range(len(per_leg[0])))
    for values, up, q in zip(per_leg, maximum, quantities, strict=True):
        top = max(values) if up else min(values)
        acc = stated_accuracy(q, top)
        keep &= {j for j, v in enumerate(values) if abs(top - v) <= acc}
    return sorted(keep)


def run(ctx: LegContext, job: Job, how: Ranker) -> list[LegOutcome]:
    """The sense row's handler: its legs (sensing legs over the same targets) in one go."""
    return sense(ctx, job.legs, how)


def joins(first: Leg, nxt: Leg) -> bool:
    """Sensing legs over the same targets are read in one flight."""
    return nxt.targets == first.targets


def combined_trial(plan: TaskPlan) -> str | None:
    """The trials of two-leg commands that start by sensing: poison in the warmest area, a spot for a plant."""
    legs = plan.legs
    kinds = [leg.task_class for leg in legs]
    if (
        len(legs) == 2
        and kinds[0] is TaskClass.ID
        and kinds[1] is TaskClass.ACTUATION
        and (legs[0].modality, legs[0].decision) == (Modality.TEMPERATURE, Decision.MAXIMUM)
        and not all(
            t.label in SEAT_LABELS for t in legs[0].targets
        )  # "a snack to the warmest seat": unscored
    ):
        return "poison_warmest"
    if (
        len(legs) == 2
        and all(k is TaskClass.ID for k in kinds)
        and {leg.modality for leg in legs} == {Modality.HUMIDITY, Modality.LIGHT}
    ):
        return "plant_spot"
    return None


def trial(plan: TaskPlan) -> str | None:
    """The two-leg trials, else the warmest (most humid, brightest) seat."""
    combined = combined_trial(plan)
    if combined is not None:
        return combined
    first = plan.legs[0]
    labels = [t.label for t in first.targets]
    if (
        first.modality in (Modality.TEMPERATURE, Modality.HUMIDITY, Modality.LIGHT)
        and labels
        and all(label in SEAT_LABELS for label in labels)
    ):
        return f"sit_{first.modality.value}"
    return None


STRATEGIES: BySystem[Ranker] = BySystem(
    flexifly=DroneRank(), camera=CamerasRank(), arck=CamerasRank(), sensor=GridRank()
)
