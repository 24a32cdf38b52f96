"""Readings on request: "how warm is the kitchen?", "what's the CO2 at my desk?", "check the air quality".

A measure leg (decision ``measure``) names where to read: rooms (their air, read across the room at a seated
person's head height), furniture (every item of that kind, read just above it as for other sensing legs) or things
the cameras find (a kettle, a plant); none means every room. FlexiFly flies its sensor module there and reports
each place's mean and range; the static sensor baseline interpolates its grid; the cameras cannot measure.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from itertools import zip_longest
from typing import Protocol

from flexifly.assistant.analysis import combined_rank
from flexifly.assistant.perception import Place
from flexifly.assistant.planning import lexicon as lx
from flexifly.assistant.planning.lexicon import SEAT_LABELS
from flexifly.assistant.planning.plan import Decision, Leg, TaskClass
from flexifly.assistant.result import CandidateEvidence, LegOutcome, Location
from flexifly.assistant.tasks.context import (
    Job,
    LegContext,
    evidence_at,
    leg_outcome,
    one_sortie_prefix,
    quantity_of,
)
from flexifly.assistant.tasks.legs import decision_of, modality_of
from flexifly.assistant.tasks.places import (
    NO_FLY_MARGIN_M,
    fixtures,
    fixtures_area,
    near_no_fly,
    no_fly_zone_at,
    room_matches,
    sense_point,
)
from flexifly.assistant.tasks.sense import is_sense_id
from flexifly.assistant.tasks.systems import BySystem, SensorGrid
from flexifly.assistant.tasks.words import plural_of, spoken
from flexifly.drone.modules import module_for_quantity
from flexifly.mission.layouts import PAD_CLEARANCE_M
from flexifly.mission.result import Leg as MissionLeg
from flexifly.mission.result import LegKind, Target
from flexifly.world.model import Room
from flexifly.world.quantities import READING_DIGITS, UNITS, Quantity, quantity_name

ROOM_SENSE_HEIGHT_M = 1.1  # a room's air at a seated head (ISO 7726 / ASHRAE 55 measuring height)
ROOM_SPACING_M = 4.0  # one reading per about 4 x 4 m of room (a 10 x 8 m office: 3 x 2 readings)
WALL_MARGIN_M = 0.5  # room readings keep this far from walls (out of the air layer along them)
FURNITURE_CLEARANCE_M = 0.3  # a room reading may be this far above a desk or table top, not lower
PERSON_CLEARANCE_M = 0.8  # and no closer to a person the cameras see (the drone flies at head height)
CLOSED = frozenset({"fridge", "freezer", "oven", "cabinet", "cupboard"})  # read above them, not inside
NUDGE_M = (0.0, 0.25, 0.5, 0.75, 1.0)  # a blocked reading point moves up to 1 m to free air
#: Indoor air guide values: (what being within them is, ((limit, what exceeding it means), ...)). PM2.5: WHO global
#: air quality guidelines 2021, 24-hour mean 15 µg/m³. CO2: German Environment Agency (UBA 2008) indoor guide
#: values, <= 1000 ppm harmless, 1000-2000 elevated, > 2000 unacceptable.
AIR_GUIDES: dict[Quantity, tuple[str, tuple[tuple[float, str], ...]]] = {
    Quantity.PM25: (
        "within the WHO 24-hour guideline of 15 µg/m³",
        ((15.0, "above the WHO 24-hour guideline of 15 µg/m³"),),
    ),
    Quantity.CO2: (
        "below 1000 ppm, fresh enough (UBA guide value)",
        (
            (1000.0, "above 1000 ppm, stale air (UBA guide value): time to air"),
            (2000.0, "above 2000 ppm, unacceptable indoors (UBA guide value): air at once"),
        ),
    ),
}


#: Comfort bands (low, high, (within, below, above)): temperature 20-26 °C, the ISO 7730 / EN 16798-1 category II
#: operative temperature for sedentary people from winter (20-24 °C) to summer (23-26 °C) clothing; humidity 40-60 %
#: RH, the band usually recommended indoors (below it dry eyes and static, above it mould and mites); light 300 lux,
#: EN 12464-1's lower value for reading and desk work (no upper bound: daylight is welcome).
COMFORT: dict[Quantity, tuple[float | None, float | None, tuple[str, str, str]]] = {
    Quantity.TEMPERATURE: (
        20.0,
        26.0,
        (
            "within the 20-26 °C comfort band (ISO 7730, winter to summer)",
            "cool, below the 20-26 °C comfort band",
            "warm, above the 20-26 °C comfort band",
        ),
    ),
    Quantity.HUMIDITY: (
        40.0,
        60.0,
        (
            "within the 40-60 % RH recommended indoors",
            "dry, below the 40-60 % RH recommended indoors",
            "humid, above the 40-60 % RH recommended indoors",
        ),
    ),
    Quantity.LIGHT: (
        300.0,
        None,
        (
            "bright enough for reading (EN 12464-1: 300 lux and more)",
            "dim for reading or desk work (EN 12464-1 asks 300-500 lux)",
            "",
        ),
    ),
}


@dataclass(frozen=True)
class Group:
    """One place asked about and where to read it: ``name`` as the answer says it ("the kitchen")."""

    name: str
    targets: tuple[Target, ...]
    room: bool = False


def area_points(
    ctx: LegContext, box: tuple[float, float, float, float], people: Sequence[Place] = ()
) -> list[tuple[float, float]]:
    """Reading points spread over ``box`` (x0, y0, x1, y1 m: a room, or the kitchen corner of an open-plan
    office), one per ROOM_SPACING_M square, each moved to the nearest free air inside a room."""
    plan = ctx.space.plan
    pad = getattr(ctx.space, "pad", None)
    x0, y0, x1, y1 = box
    nx = max(1, int((x1 - x0) / ROOM_SPACING_M + 0.5))
    ny = max(1, int((y1 - y0) / ROOM_SPACING_M + 0.5))

    def free(x: float, y: float) -> bool:
        if not (
            x0 + WALL_MARGIN_M <= x <= x1 - WALL_MARGIN_M and y0 + WALL_MARGIN_M <= y <= y1 - WALL_MARGIN_M
        ):
            return False
        if near_no_fly(ctx, x, y, NO_FLY_MARGIN_M) or plan.room_of(x, y) is None:
            return False
        if any(math.hypot(x - p.x_m, y - p.y_m) < PERSON_CLEARANCE_M for p in people):
            return False
        if pad is not None and math.hypot(x - pad.x_m, y - pad.y_m) < PAD_CLEARANCE_M:
            return False  # not over the station: the air there is the drone's own take-off wash
        return all(
            not f.rect.contains(x, y) or f.top_m <= ROOM_SENSE_HEIGHT_M - FURNITURE_CLEARANCE_M
            for f in plan.furniture
        )

    out = []
    for i in range(nx):
        for j in range(ny):
            cx, cy = x0 + (i + 0.5) * (x1 - x0) / nx, y0 + (j + 0.5) * (y1 - y0) / ny
            spot = next(
                (
                    (cx + r * math.cos(a), cy + r * math.sin(a))
                    for r in NUDGE_M
                    for a in [k * math.pi / 8 for k in range(16 if r else 1)]
                    if free(cx + r * math.cos(a), cy + r * math.sin(a))
                ),
                None,
            )
            if spot is not None:
                out.append(spot)
    return out


def _target(name: str, x: float, y: float, z: float) -> Target:
    return Target(f"{name}@{x:.2f},{y:.2f}", x, y, z)


def measure_groups(ctx: LegContext, leg: Leg) -> tuple[list[Group], list[str]]:
    """Where ``leg`` reads, one group per place asked about, and what it could not find (sentences)."""
    plan = ctx.space.plan
    rooms = list(plan.rooms)
    named_rooms: list[Room] = [] if leg.targets else rooms  # nothing named: every room
    others = []
    for t in leg.targets:
        match = [r for r in rooms if room_matches(r, t.label)]
        named_rooms += [r for r in match if r not in named_rooms]
        if not match:
            others.append(t)
    people: list[Place] = []
    groups: list[Group] = []
    missing: list[str] = []
    areas = [(r.id, "the " + lx.ROOMS.get(r.id, r.id.replace("_", " ")), r.box) for r in named_rooms]
    for t in list(others):  # a room the plan lacks but whose fixtures it has: the area around them
        box = fixtures_area(ctx, t.label)
        if box is not None:
            areas.append((t.label.replace(" ", "_"), f"the {t.label}", box))
            others.remove(t)
    if areas:
        people = ctx.look(["person"], big=True)
    for key, name, box in areas:
        pts = area_points(ctx, box, people)
        if pts:
            groups.append(Group(name, tuple(_target(key, x, y, ROOM_SENSE_HEIGHT_M) for x, y in pts), True))
        else:
            missing.append(f"I found no free air to fly to in {name}.")
    for t in others:
        label = t.label
        places = fixtures(ctx, [label]) or ctx.look([label])  # the floor plan's, else what the cameras see
        if not places:
            if label in lx.ROOMS.values():
                ids = ", ".join(lx.ROOMS.get(r.id, r.id.replace("_", " ")) for r in rooms)
                missing.append(f"This space has no {label} (its rooms: {ids}).")
            else:
                missing.append(f"The cameras do not see {'an' if label[:1] in 'aeiou' else 'a'} {label}.")
            continue
        if label in CLOSED:
            missing.append(f"(Above the {label}: the drone cannot read inside it.)")
        fenced = [p for p in places if no_fly_zone_at(ctx, p.x_m, p.y_m) is not None]
        if fenced and len(fenced) == len(places):
            zone = no_fly_zone_at(ctx, fenced[0].x_m, fenced[0].y_m)
            missing.append(
                f"The {spoken(label)} is inside the no-fly zone {zone.id.replace('_', ' ') if zone else ''}: the drone "
                "may not fly close enough to read there."
            )
            continue
        places = [p for p in places if p not in fenced]
        targets = tuple(sense_point(ctx, p, modality_of(leg), p.label in SEAT_LABELS) for p in places)
        the = "" if label[-1:].isdigit() else "the "  # "bench 2", "the bench"
        groups.append(
            Group(f"{the}{label}" if len(places) == 1 else f"the {len(places)} {plural_of(label)}", targets)
        )
    return groups, missing


def _fmt(q: Quantity, v: float) -> str:
    return f"{v:.{READING_DIGITS[q]}f} {UNITS[q]}"


def _comfort(q: Quantity, means: Sequence[tuple[str, float]]) -> str:
    """ "All in the 20-26 °C comfort band (ISO 7730)." / "Below it: the hall." for a room's or an item's air."""
    low, high, band = COMFORT[q]
    below = [name for name, v in means if low is not None and v < low]
    above = [name for name, v in means if high is not None and v > high]
    if not below and not above:
        return f" {'All' if len(means) > 1 else 'That is'} {band[0]}."
    if len(means) == 1:
        return f" That is {band[1] if below else band[2]}."
    words = [(below, band[1]), (above, band[2])]
    return "".join(f" {text[0].upper()}{text[1:]}: {', '.join(names)}." for names, text in words if names)


def _guide(q: Quantity, means: Sequence[tuple[str, float]]) -> str:
    """ "All within the WHO 24-hour guideline ..." / "Above 1000 ppm, stale air ...: the office." for the places'
    mean readings; comfort bands for temperature, humidity and light; empty for alcohol vapour."""
    if q in COMFORT:
        return _comfort(q, means)
    if q not in AIR_GUIDES:
        return ""
    within, limits = AIR_GUIDES[q]
    worst: dict[str, list[str]] = {}
    for name, v in means:
        exceeded = [words for limit, words in limits if v > limit]
        if exceeded:
            worst.setdefault(exceeded[-1], []).append(name)
    if not worst:
        return f" {'All' if len(means) > 1 else 'That is'} {within}."
    return "".join(f" {words[0].upper()}{words[1:]}: {', '.join(names)}." for words, names in worst.items())


def _describe(q: Quantity, group: Group, values: Sequence[tuple[Target, float]]) -> str:
    """ "in the kitchen: 22.4 °C (3 readings, 22.1-22.8 °C)" for one group's readings."""
    where = f"in {group.name}" if group.room else f"at {group.name}"
    if not values:
        return f"{where}: no reading"
    vs = [v for _, v in values]
    mean = sum(vs) / len(vs)
    text = f"{where}: {_fmt(q, mean)}"
    if len(vs) > 1:
        lo, hi = min(values, key=lambda tv: tv[1]), max(values, key=lambda tv: tv[1])
        if group.room:
            text += f" ({len(vs)} readings, {lo[1]:.{READING_DIGITS[q]}f}-{_fmt(q, hi[1])})"
        else:
            text += (
                f" (from {_fmt(q, lo[1])} at ({lo[0].x_m:.1f}, {lo[0].y_m:.1f}) m"
                f" to {_fmt(q, hi[1])} at ({hi[0].x_m:.1f}, {hi[0].y_m:.1f}) m)"
            )
    return text


def _interleave(groups: Sequence[Group]) -> list[Target]:
    """Every group's targets, one of each group in turn (so a budget cut keeps every place asked about)."""
    return [t for row in zip_longest(*(g.targets for g in groups)) for t in row if t is not None]


@dataclass
class Readings:
    """What one sensing flight (or the static network) read over some groups: values by target id, the evidence
    per point, the groups as flown (a battery budget may drop points) and the budget sentence."""

    values: dict[str, float]
    evidence: list[CandidateEvidence]
    groups: list[Group]
    budget: str = ""

    def means(self) -> list[tuple[Group, float]]:
        """Each group with a reading and its mean."""
        out = []
        for g in self.groups:
            vs = [self.values[t.id] for t in g.targets if t.id in self.values]
            if vs:
                out.append((g, sum(vs) / len(vs)))
        return out


class Reader(Protocol):
    """How a system reads a quantity at the groups' points."""

    #: how the answer introduces the readings ("" for the drone's own)
    who: str

    def cannot(self, index: int, task: str, q: Quantity, modality: str) -> LegOutcome | None:
        """The outcome when this system cannot measure (None when it can)."""
        ...

    def people(self, ctx: LegContext) -> list[Place]:
        """The people the cameras see (room readings keep clear of them)."""
        ...

    def read(self, ctx: LegContext, index: int, q: Quantity, groups: Sequence[Group]) -> Readings:
        """Read ``q`` at every group's targets."""
        ...


class DroneRead:
    """FlexiFly flies one sortie: as many points as one battery allows, a point of each group first."""

    who = ""

    def cannot(self, index: int, task: str, q: Quantity, modality: str) -> LegOutcome | None:
        return None

    def people(self, ctx: LegContext) -> list[Place]:
        return ctx.look(["person"], big=True)

    def read(self, ctx: LegContext, index: int, q: Quantity, groups: Sequence[Group]) -> Readings:
        groups = list(groups)
        targets = _interleave(groups)
        budget = ""
        if targets:
            n = one_sortie_prefix(ctx, targets, q)
            if n < len(targets):
                budget = (
                    f" (The {q.value} sensor settles slowly: one battery charge read {n} of the {len(targets)} "
                    "points planned.)"
                )
                keep = {t.id for t in targets[:n]}
                groups = [Group(g.name, tuple(t for t in g.targets if t.id in keep), g.room) for g in groups]
                groups = [g for g in groups if g.targets]
                targets = targets[:n]
        values: dict[str, float] = {}
        evidence: list[CandidateEvidence] = []
        if targets:
            res = ctx.fly([MissionLeg(f"leg{index}", LegKind.SENSE, tuple(targets), (q,))])
            by_id = {pt.target.id: pt for pt in res.points}
            for t in targets:
                pt = by_id.get(t.id)
                rd = next((r for r in (pt.readings if pt else ()) if r.quantity is q), None)
                place = Place(
                    **t.point_fields(label=t.id.split("@")[0]),
                    z_m=t.z_m,
                    score=1.0,
                    box_px=(0, 0, 0, 0),
                    from_detector=False,
                )
                evidence.append(evidence_at(place, pt, q))
                if rd is not None and math.isfinite(rd.value):
                    values[t.id] = rd.value
        return Readings(values, evidence, groups, budget)


class GridRead:
    """The static sensor network interpolates its grid at every point (it has no cameras for people)."""

    who = "Static sensors, interpolated: "

    def cannot(self, index: int, task: str, q: Quantity, modality: str) -> LegOutcome | None:
        return None

    def people(self, ctx: LegContext) -> list[Place]:
        return []

    def read(self, ctx: LegContext, index: int, q: Quantity, groups: Sequence[Group]) -> Readings:
        groups = list(groups)
        targets = _interleave(groups)
        values: dict[str, float] = {}
        evidence: list[CandidateEvidence] = []
        if targets:
            grid = SensorGrid(ctx, q, seed=index).at([(t.x_m, t.y_m) for t in targets], ctx.now_s)
            for t, v in zip(targets, grid, strict=True):
                values[t.id] = float(v)
                evidence.append(
                    CandidateEvidence(
                        **t.point_fields(label=t.id.split("@")[0]),
                        z_m=t.z_m,
                        value=float(v),
                        unit=UNITS[q],
                    )
                )
        return Readings(values, evidence, groups)


class CamerasRead:
    """The camera systems cannot measure (they see the people in a room, and read nothing)."""

    who = ""

    def cannot(self, index: int, task: str, q: Quantity, modality: str) -> LegOutcome | None:
        module = module_for_quantity(q)  # the cameras see no temperature
        summary = f"The ceiling cameras cannot measure {q.value}; the drone's {module.name} module can."
        return leg_outcome(index, task, modality, "done", summary=summary)

    def people(self, ctx: LegContext) -> list[Place]:
        return ctx.look(["person"], big=True)

    def read(self, ctx: LegContext, index: int, q: Quantity, groups: Sequence[Group]) -> Readings:
        return Readings({}, [], list(groups))


def _centre(g: Group) -> Location:
    return Location(
        x_m=sum(t.x_m for t in g.targets) / len(g.targets),
        y_m=sum(t.y_m for t in g.targets) / len(g.targets),
        label=g.name.removeprefix("the "),
    )


def measure(ctx: LegContext, index: int, leg: Leg, how: Reader) -> LegOutcome:
    """Measure ``leg``'s quantity where it asks and report each place's mean (and range)."""
    q = quantity_of(leg)
    modality = leg.modality.value if leg.modality is not None else ""
    cannot = how.cannot(index, "state", q, modality)
    if cannot is not None:
        return cannot
    groups, missing = measure_groups(ctx, leg)
    got = how.read(ctx, index, q, groups)
    parts = [
        _describe(q, g, [(t, got.values[t.id]) for t in g.targets if t.id in got.values]) for g in got.groups
    ]
    values = list(got.values.values())
    who = how.who
    if values:
        means = [(g.name, v) for g, v in got.means()]
        summary = f"{who}{quantity_name(q)} " + "; ".join(parts) + "." + _guide(q, means) + got.budget
    elif got.groups:
        summary = f"The drone could not measure {q.value} at {'; '.join(g.name for g in got.groups)}."
    else:
        summary = ""
    summary = " ".join(s for s in (summary, *missing) if s) or f"Nothing to measure {q.value} at."
    return leg_outcome(
        index,
        "state",
        modality,
        "done" if values else "failed",
        summary=summary,
        locations=[_centre(g) for g in got.groups],
        candidates=got.evidence,
        value=sum(values) / len(values) if values else None,
        unit=UNITS[q],
    )


def compares_rooms(leg: Leg) -> bool:
    """An ID leg that compares rooms: all of them ("which room is the brightest?") or those named ("which is
    warmer, the kitchen or the bedroom?")."""
    labels = [t.label for t in leg.targets]
    named = len(labels) >= 2 and all(label in lx.ROOMS.values() for label in labels)
    return leg.task_class is TaskClass.ID and (labels == [lx.ROOMS_TARGET] or named)


def rooms(ctx: LegContext, legs: Sequence[tuple[int, Leg]], how: Reader) -> list[LegOutcome]:
    """Which room is warmest / brightest / ...: every room's air is read as for a measurement and the rooms are
    ranked by their mean (several criteria: by the summed z-scores, as for spots)."""
    rooms = list(ctx.space.plan.rooms)
    labels = [t.label for t in legs[0][1].targets]
    if labels != [lx.ROOMS_TARGET]:  # the rooms named, those this space has
        rooms = [r for r in rooms if any(room_matches(r, n) for n in labels)]
    people = how.people(ctx)
    groups = [
        Group(
            "the " + lx.ROOMS.get(r.id, r.id.replace("_", " ")),
            tuple(_target(r.id, x, y, ROOM_SENSE_HEIGHT_M) for x, y in area_points(ctx, r.box, people)),
            True,
        )
        for r in rooms
    ]
    groups = [g for g in groups if g.targets]
    if len(groups) < 2:  # nothing to compare: say so rather than fly
        only = groups[0].name if groups else "no room with free air"
        return [
            leg_outcome(
                i,
                "id",
                leg.modality.value if leg.modality else "",
                "done",
                summary=f'This space has one room ({only}): ask where in it, e.g. "the '
                f'{lx.CRITERION_WORDS.get((modality_of(leg), decision_of(leg)), "best") if leg.modality else "best"} spot".',
            )
            for i, leg in legs
        ]
    outcomes: list[LegOutcome] = []
    ranked: list[list[float]] = []
    ups: list[bool] = []
    for i, leg in legs:
        q = quantity_of(leg)
        modality = leg.modality.value if leg.modality is not None else ""
        cannot = how.cannot(i, "id", q, modality)
        if cannot is not None:
            outcomes.append(cannot)
            continue
        up = leg.decision is Decision.MAXIMUM
        got = how.read(ctx, i, q, groups)
        means = got.means()
        if not means:
            outcomes.append(
                leg_outcome(
                    i, "id", modality, "failed", summary=f"The drone could not measure {q.value} in any room."
                )
            )
            continue
        order = sorted(means, key=lambda gv: -gv[1] if up else gv[1])
        best, value = order[0]
        others = ", ".join(f"{g.name.removeprefix('the ')} {_fmt(q, v)}" for g, v in order[1:])
        word = (
            lx.CRITERION_WORDS.get((modality_of(leg), decision_of(leg)), "best") if leg.modality else "best"
        )
        summary = (
            f"{best.name[0].upper()}{best.name[1:]} is the {word} room: {_fmt(q, value)} on average"
            + (f" (then {others})." if others else " (the only room).")
            + got.budget
        )
        outcomes.append(
            leg_outcome(
                i,
                "id",
                modality,
                "done",
                summary=summary,
                locations=[_centre(best)],
                candidates=got.evidence,
                value=value,
                unit=UNITS[q],
            )
        )
        by_name = dict((g.name, v) for g, v in means)
        ranked.append([by_name.get(g.name, math.nan) for g in groups])
        ups.append(up)
    if len(ranked) > 1 and all(math.isfinite(v) for vals in ranked for v in vals):
        best = groups[combined_rank(ranked, ups)]
        for o in outcomes:
            o.locations = [_centre(best)]
        outcomes[-1].summary += f" Best on all criteria: {best.name}."
    return outcomes


def run(ctx: LegContext, job: Job, how: Reader) -> list[LegOutcome]:
    """The measure row's handler: one leg."""
    return [measure(ctx, job.index, job.leg, how)]


def run_rooms(ctx: LegContext, job: Job, how: Reader) -> list[LegOutcome]:
    """The rooms row's handler: its legs (criteria over the same rooms) ranked together."""
    return rooms(ctx, job.legs, how)


def compares(leg: Leg) -> bool:
    """A sensing ID leg that compares rooms (the rooms row's legs)."""
    return is_sense_id(leg) and compares_rooms(leg)


STRATEGIES: BySystem[Reader] = BySystem(
    flexifly=DroneRead(), camera=CamerasRead(), arck=CamerasRead(), sensor=GridRead()
)
