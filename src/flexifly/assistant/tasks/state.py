"""State: is the stove on, is the faucet running (sensed against an ambient reference), is there a cup on the
table, is anyone in the office, how many desks are free (by sight). FlexiFly senses above the thing and confirms
small things with close-ups; the static sensor network interpolates its grid and sees nothing; the camera
systems judge from what they see."""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any, Protocol

import numpy as np

from flexifly.assistant.analysis import Measured, above_reference
from flexifly.assistant.perception import Place
from flexifly.assistant.planning.lexicon import ROOMS
from flexifly.assistant.planning.plan import Decision, Leg, Modality, TaskPlan
from flexifly.assistant.result import CandidateEvidence, LegOutcome, Location
from flexifly.assistant.tasks.context import (
    VISUAL_CUES,
    Job,
    LegContext,
    evidence_at,
    item_location,
    leg_outcome,
    location,
    quantity_of,
)
from flexifly.assistant.tasks.find import DroneFind, find
from flexifly.assistant.tasks.legs import modality_of
from flexifly.assistant.tasks.places import (
    at_any,
    fixtures_area,
    light_references,
    named_furniture,
    near_no_fly,
    no_fly_zone_at,
    on_item,
    people_radius,
    reference_target,
    room_matches,
    sense_point,
)
from flexifly.assistant.tasks.systems import BySystem, SensorGrid
from flexifly.assistant.tasks.words import at_words, count_of, item_name, plural_of, spoken, state_words
from flexifly.drone.modules import module_for_quantity
from flexifly.mission.result import Leg as MissionLeg
from flexifly.mission.result import LegKind
from flexifly.store.narrate import value_text
from flexifly.world.model import Furniture
from flexifly.world.quantities import UNITS, Quantity

SUNBEAM_RATIO = 3.0  # two references this far apart: one is in direct sun (the lower one is the ambient)
CUE_NEAR_M = 0.6  # a visible cue this close to the thing asked about makes a camera system say it is on


@dataclass(frozen=True)
class Sight:
    """What a system saw of the thing a sight question asks about: the answer's locations and evidence, how it
    knows (for the answer), and the places the question is about (those of them this space has)."""

    locations: list[Location]
    candidates: list[CandidateEvidence]
    how: str
    places: list[str]


@dataclass(frozen=True)
class Check:
    """A sensed state question about one place: the leg, what is read, where, and against what."""

    index: int
    leg: Leg
    q: Quantity
    place: Place
    places: list[Place]
    what: str  # the thing as the answer says it

    @property
    def threshold(self) -> float:
        return self.leg.threshold_above_ambient or 0.0

    @property
    def above(self) -> bool:
        """Whether "on" is above the ambient (a lamp, a stove), not below it."""
        return self.leg.decision is not Decision.BELOW_AMBIENT

    def outcome(self, status: str, summary: str, **fields: Any) -> LegOutcome:
        """This leg's outcome."""
        modality = self.leg.modality.value if self.leg.modality is not None else ""
        return leg_outcome(self.index, "state", modality, status, summary=summary, **fields)


def by_sight(index: int, status: str, summary: str, **fields: Any) -> LegOutcome:
    """The outcome of a state question answered by sight."""
    return leg_outcome(index, "state", "camera", status, summary=summary, **fields)


class StateCheck(Protocol):
    """How a system answers a state question, by sight and by a sensed quantity."""

    def see(self, ctx: LegContext, index: int, leg: Leg) -> Sight | LegOutcome:
        """What it sees of the leg's thing (an outcome when it can say no more)."""
        ...

    def sense(self, ctx: LegContext, check: Check) -> LegOutcome:
        """Whether the thing is on."""
        ...


class CamerasState:
    """The camera systems: the ceiling cameras look; a sensed state from a visible cue near the thing."""

    def see(self, ctx: LegContext, index: int, leg: Leg) -> Sight | LegOutcome:
        thing = leg.targets[0].label if leg.targets else "object"
        person = thing.startswith("person")
        places = [t.label for t in leg.targets[1:]]
        seen = ctx.look([thing], big=person)
        if person and places:  # "is anyone in the kitchen?", "is the sofa free?": there only
            sc = ctx.space.plan
            unknown = [
                label
                for label in places
                if not named_furniture(ctx, [label])
                and not any(room_matches(r, label) for r in sc.rooms)
                and fixtures_area(ctx, label) is None
            ]
            if len(unknown) == len(places):  # "anyone in the office?" at home; seat lists keep what is here
                return by_sight(index, "failed", f"This space has no {unknown[0]}.", state=None)
            places = [label for label in places if label not in unknown]
            # "is anyone sitting at desk 2?": that desk, not every seat "sitting" names
            places = [label for label in places if label[-1:].isdigit()] or places
            items = named_furniture(ctx, places)
            if len(items) > 1 and not any(label in ROOMS.values() for label in places):
                return seat_census(index, leg, items, seen)
            seen = [p for p in seen if at_any(ctx, p, places)]
        how = "the ceiling cameras see it" if seen else "the ceiling cameras do not see one"
        return Sight(
            [location(p, p.score) for p in seen], [evidence_at(p, None, None) for p in seen], how, places
        )

    def sense(self, ctx: LegContext, check: Check) -> LegOutcome:
        place = check.place
        cues = ctx.look(VISUAL_CUES.get((modality_of(check.leg), True), ()))
        on = (
            any(math.hypot(c.x_m - place.x_m, c.y_m - place.y_m) < CUE_NEAR_M for c in cues)
            if cues
            else False
        )
        return check.outcome(
            "done",
            f"From the cameras: the {check.what} looks {'on' if on else 'off'}.",
            locations=[location(place)],
            state=on,
        )


class DroneState(CamerasState):
    """FlexiFly: close-ups confirm a small thing (people the ceiling cameras see); it senses above the thing
    against an ambient reference (two beside a lamp), unless the thing is inside a no-fly zone."""

    def see(self, ctx: LegContext, index: int, leg: Leg) -> Sight | LegOutcome:
        thing = leg.targets[0].label if leg.targets else "object"
        if thing.startswith("person"):
            return super().see(ctx, index, leg)
        found = find(ctx, index, leg, DroneFind())
        how = (
            "the drone's camera confirmed it"
            if found.locations
            else f"the drone looked at {count_of(len(found.candidates), 'spot')} with its camera"
        )
        return Sight(found.locations, found.candidates, how, [t.label for t in leg.targets[1:]])

    def sense(self, ctx: LegContext, check: Check) -> LegOutcome:
        place, q, what, index = check.place, check.q, check.what, check.index
        zone = no_fly_zone_at(ctx, place.x_m, place.y_m)
        if zone is not None:  # "is the 3D printer on?" with the printer fenced off
            return check.outcome(
                "failed",
                f"The {what} is inside the no-fly zone {zone.id.replace('_', ' ')}: the drone may not fly close "
                "enough to check it.",
                state=None,
            )
        target = sense_point(ctx, place, modality_of(check.leg), False)
        # a lamp's references beside it (daylight varies over metres); a transported quantity's in another room
        # (the thing warms or fills its own room's air too: a same-room reference hides a hob that is on)
        refs = (light_references(ctx, place, target.z_m) if q is Quantity.LIGHT else []) or [
            reference_target(ctx, check.places, target.z_m, other_room=q is not Quantity.LIGHT)
        ]
        res = ctx.fly([MissionLeg(f"leg{index}", LegKind.SENSE, (target, *refs), (q,))])
        by_id = {pt.target.id: pt for pt in res.points}
        pt = by_id.get(target.id)
        rd = next((r for r in (pt.readings if pt else ()) if r.quantity is q), None)
        got = [
            r for ref in refs if (rp := by_id.get(ref.id)) is not None for r in rp.readings if r.quantity is q
        ]
        rr = ambient_of(got)
        if rd is None or rr is None:
            return check.outcome("failed", f"The drone could not measure {q.value} at the {what}.")
        on, excess = above_reference(
            Measured(what, rd.value, rd.uncertainty), rr, check.threshold, check.above
        )
        room = ctx.space.plan.room_of(refs[0].x_m, refs[0].y_m)
        there = ctx.space.plan.room_of(place.x_m, place.y_m)
        beside = (
            "beside it"
            if refs[0].id != "ambient"
            else f"in the {room.id.replace('_', ' ')}"
            if room is not None and there is not None and room is not there
            else "ambient"
        )
        summary = (
            f"{state_words(what, check.leg.event, on)}: {value_text(rd.value, rd.unit)} above it vs "
            f"{value_text(rr.value, rd.unit)} {beside} ({_signed(excess, rd.unit)})."
        )
        return check.outcome(
            "done",
            summary,
            locations=[location(place)],
            candidates=[evidence_at(place, pt, q)],
            state=on,
            ambient=rr.value,
        )


class GridState:
    """The static sensor network: sees nothing; its interpolated value at the thing against its median."""

    def see(self, ctx: LegContext, index: int, leg: Leg) -> Sight | LegOutcome:
        thing = leg.targets[0].label if leg.targets else "object"
        return by_sight(index, "done", f"The static sensors cannot see a {thing}.", state=None)

    def sense(self, ctx: LegContext, check: Check) -> LegOutcome:
        place, q = check.place, check.q
        grid = SensorGrid(ctx, q, seed=check.index)
        value = float(grid.at([(place.x_m, place.y_m)], ctx.now_s)[0])
        ambient = float(np.median(grid.read(ctx.now_s)))
        on = (value - ambient > check.threshold) if check.above else (ambient - value > check.threshold)
        return check.outcome(
            "done",
            f"Static sensors: {value_text(value, UNITS[q])} near the {check.what} vs "
            f"{value_text(ambient, UNITS[q])} ambient.",
            locations=[location(place)],
            state=on,
            ambient=ambient,
        )


def camera_state(ctx: LegContext, index: int, leg: Leg, how: StateCheck) -> LegOutcome:
    """State by sight: is there a cup on the table, is anyone in the office, is my laptop gone? The cameras look
    (people are big enough for them); FlexiFly confirms a small thing with close-ups, searching the named places
    (or every surface) as a find does. "Gone" / "not there" questions (decision ``absent``) invert the answer."""
    thing = leg.targets[0].label if leg.targets else "object"
    absent = leg.decision is Decision.ABSENT
    seen = how.see(ctx, index, leg)
    if isinstance(seen, LegOutcome):
        return seen
    locations = seen.locations
    present = bool(locations)
    where = f" at ({locations[0].x_m:.1f}, {locations[0].y_m:.1f}) m" if present else ""
    summary = (
        f"{'Yes' if present != absent else 'No'}: {'a' if present else 'no'} {thing}{where} ({seen.how})."
    )
    if thing.startswith("person"):
        there = at_words(seen.places)
        who = f"{count_of(len(locations), 'person', 'people')}{there}{where}" if present else f"nobody{there}"
        summary = f"{'Yes' if present != absent else 'No'}: {who} (the ceiling cameras look for people)."
    return by_sight(
        index,
        "done",
        summary,
        state=present != absent,
        locations=locations,
        candidates=seen.candidates,
    )


def state(ctx: LegContext, index: int, leg: Leg, how: StateCheck) -> LegOutcome:
    """State: is the stove on / the faucet running? Found on the floor plan or by the cameras, then ``how``
    checks it (FlexiFly senses above it against an ambient reference)."""
    if leg.modality is Modality.CAMERA:
        return camera_state(ctx, index, leg, how)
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
            leg.modality.value if leg.modality is not None else "",
            "done",
            summary=f"I could not find the {what} in the camera view.",
            state=None,
        )
    return how.sense(ctx, Check(index, leg, q, places[0], places, what))


def run(ctx: LegContext, job: Job, how: StateCheck) -> list[LegOutcome]:
    """The state row's handler: one leg."""
    return [state(ctx, job.index, job.leg, how)]


def trial(plan: TaskPlan) -> str | None:
    """The stove and faucet trials, when the question is about them."""
    first = plan.legs[0]
    labels = [t.label for t in first.targets]
    if first.modality is Modality.TEMPERATURE and "stove" in labels:
        return "stove"
    if first.modality is Modality.HUMIDITY and {"faucet", "sink"} & set(labels):
        return "faucet"
    return None


STRATEGIES: BySystem[StateCheck] = BySystem(
    flexifly=DroneState(), camera=CamerasState(), arck=CamerasState(), sensor=GridState()
)


def seat_census(index: int, leg: Leg, items: Sequence[Furniture], people: Sequence[Place]) -> LegOutcome:
    """ "how many desks are free?", "is there a free seat?": each item free or taken by the people the cameras see
    on it (within OCCUPIED_RADIUS_M of its footprint); the free ones (or, asked whether taken, the taken ones)."""

    def taken(f: Furniture) -> bool:
        return any(on_item(f, p, people_radius(f)) for p in people)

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
    return by_sight(
        index,
        "done",
        summary,
        state=bool(hits),
        locations=[item_location(f, items) for f in hits],
        candidates=[evidence_at(p, None, None) for p in people],
    )


def ambient_of(readings: Sequence[Any]) -> Measured | None:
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


def _signed(excess: float, unit: str) -> str:
    """The difference above the reference with its sign and unit, rounded as the readings are (``+5.1 °C``)."""
    text = value_text(abs(excess), unit)
    return ("±" if text.startswith(("0 ", "0.0 ")) else "+" if excess > 0 else "-") + text
