"""Actuation: deliver a payload ("bring me my medicine", "put poison in the warmest area"). Where it goes: the
place an earlier leg found, the person who got the previous payload, a waving person or a named place (asking
which when several fit). FlexiFly flies the actuator module there and drops it; the systems without a drone can
only point at the spot."""

from __future__ import annotations

from collections.abc import Sequence
from typing import Protocol

from flexifly.assistant.perception import Place
from flexifly.assistant.planning import PlanError, TaskPlan, ask_spot, resolve
from flexifly.assistant.planning.plan import Leg, TaskClass
from flexifly.assistant.result import AskResult, LegOutcome, Location
from flexifly.assistant.tasks.context import Job, LegContext, leg_outcome, location
from flexifly.assistant.tasks.places import beside, clear_of_no_fly, fixtures, where_words
from flexifly.assistant.tasks.systems import BySystem
from flexifly.mission.result import Leg as MissionLeg
from flexifly.mission.result import LegKind, Target
from flexifly.world.points import FloorPoint


class Deliverer(Protocol):
    """How a system delivers a payload to a spot."""

    def deliver(self, ctx: LegContext, index: int, leg: Leg, spot: Place) -> LegOutcome: ...


class PointAt:
    """Without a drone: the spot is only pointed at."""

    def deliver(self, ctx: LegContext, index: int, leg: Leg, spot: Place) -> LegOutcome:
        return leg_outcome(
            index,
            "actuation",
            "actuator",
            "done",
            summary=f"Without a drone the {leg.payload} can only be pointed at: ({spot.x_m:.1f}, {spot.y_m:.1f}) m.",
            locations=[location(spot)],
        )


class DroneDrop:
    """FlexiFly: the actuator module flies the payload to a free floor spot there and drops it."""

    def deliver(self, ctx: LegContext, index: int, leg: Leg, spot: Place) -> LegOutcome:
        spot = clear_of_no_fly(ctx, spot)
        target = Target(**spot.point_fields(label=f"drop:{leg.payload}"), z_m=spot.z_m)
        res = ctx.fly([MissionLeg(f"leg{index}", LegKind.DROP, (target,), payload=leg.payload)])
        drop = next((p.drop for p in res.points if p.drop is not None), None)
        if drop is None:
            faults = "; ".join(f.detail for f in res.faults) or (
                "no spot near it is clear of the no-fly zones"
                if target.id in ctx.unreachable
                else "the drop did not happen"
            )
            status, summary = "failed", f"Could not deliver the {leg.payload}: {faults}."
            return leg_outcome(
                index, "actuation", "actuator", status, summary=summary, locations=[location(spot)]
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


def delivery_spots(ctx: LegContext, leg: Leg) -> list[Place]:
    """Where a payload could go: waving people, or the named place."""
    labels = [t.label for t in leg.targets] or ["person waving"]
    if labels[0] == "person waving":
        seen = ctx.look(labels)
        return confirmed(ctx, seen, labels[0]) if ctx.uses_drone else seen
    # a named place: the floor plan's item of that kind (even one inside a no-fly zone: we drop beside it); a
    # compound no plan names ("kitchen table") is its last word's kind
    places = (
        fixtures(ctx, labels, avoid_no_fly=False)
        or fixtures(ctx, [label.split()[-1] for label in labels], avoid_no_fly=False)
        or ctx.look(labels)
    )
    return [beside(ctx, p) for p in places[:1]]


def confirmed(ctx: LegContext, places: Sequence[Place], target: str) -> list[Place]:
    """The ``places`` the VLM, asked again about each detector box's crop of the snapshot they came from, agrees
    show ``target``: a box the detector puts on a shelf, scored like a person, is seldom confirmed (FlexiFly flies
    a payload to a person only on two looks agreeing)."""
    snap = ctx.snapshot
    if snap is None:
        return list(places)
    if target.startswith("person") and snap.frames:  # people were read on the floor-plane mosaic
        snap = snap.standing(ctx.space.plan, ctx.space.sim)
    image = snap.rgb()
    return [
        p
        for p in places
        if not p.from_detector or ctx.perception.check_box(image, p.box_px, target, snap.labels)
    ]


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


def missing_payload(ctx: LegContext, plan: TaskPlan) -> str | None:
    """What to answer, before flying anything, when the drone would carry a payload the station does not hold
    (None when it holds every one, or when no drone flies)."""
    if not ctx.uses_drone:
        return None
    loaded = loaded_payloads(ctx)
    missing = [leg.payload for leg in plan.legs if leg.payload and leg.payload not in loaded]
    return cannot_deliver(missing[0], loaded) if missing else None


def _at(point: FloorPoint) -> Place:
    """A delivery spot on the floor at a given ``point`` (the plan's spot, an earlier leg's place)."""
    return Place(**point.point_fields(), z_m=0.0, score=1.0, box_px=(0, 0, 0, 0))


def spot_name(ctx: LegContext, spot: Place, n: int) -> str:
    """ "the person on the sofa", "the person in the kitchen" (else "person 2"), for a delivery question."""
    where = where_words(ctx, spot.x_m, spot.y_m)
    return f"the {spot.label} {where}" if where else f"{spot.label} {n + 1}"


def destination(ctx: LegContext, job: Job) -> Place | AskResult:
    """Where leg ``job.index`` delivers: the plan's spot, an earlier leg's place, the previous payload's person,
    else a waving person or the named place; a question (``needs_clarification``) when several fit."""
    plan, i, leg, outcomes, answers = job.plan, job.index, job.leg, job.done, job.answers
    if leg.destination is not None:
        return _at(leg.destination)
    if leg.deliver_to_leg is not None:
        src = next((o for o in outcomes if o.index == leg.deliver_to_leg), None)
        if src is None or not src.locations:
            raise PlanError("the earlier leg found no place to deliver to")
        loc = src.locations[0]
        return _at(loc)
    if i > 0 and plan.legs[i - 1].task_class is TaskClass.ACTUATION and outcomes and outcomes[-1].locations:
        prev = plan.legs[i - 1]
        if prev.targets == leg.targets or not leg.targets:  # "medicine and a snack": same person
            loc = outcomes[-1].locations[0]
            return _at(loc)
    spots = delivery_spots(ctx, leg)
    ask, text = len(spots) > 1, None
    waving = not leg.targets or leg.targets[0].label == "person waving"
    named = None if waving else leg.targets[0].label
    if not spots:  # nobody seen waving, or nothing of the name: ask which of the people the cameras see
        spots = [p for p in ctx.look(["person"]) if p.label.startswith("person")]
        ask = bool(spots)
        text = (
            f"I see nobody waving. Who should I bring the {leg.payload} to?"
            if named is None
            else f"I cannot find '{named}' in the floor plan or the camera view. Should I bring the "
            f"{leg.payload} to one of these people?"
        )
    if not spots:
        raise PlanError(
            f"I cannot see where to deliver the {leg.payload}: nobody is waving and no place was named"
            if named is None
            else f"I cannot find '{named}' to deliver the {leg.payload} to: no place of that name in the "
            "floor plan, and the cameras see nobody"
        )
    if ask:
        asked = ask_spot(
            plan,
            i,
            [(spot_name(ctx, s, n), round(s.x_m, 2), round(s.y_m, 2)) for n, s in enumerate(spots)],
            text,
        )
        if answers:  # the latest answer picks the spot (earlier ones resolved the plan's own questions)
            try:
                dest = resolve(asked, [answers[-1]]).legs[i].destination
            except PlanError:
                dest = None
            if dest is not None:
                return _at(dest)
        q = asked.clarifications[-1]  # the spot question just added (a running plan has no other)
        return AskResult(
            command="",
            status="needs_clarification",
            answer=q.text,
            question=q.model_dump(mode="json"),
            plan=asked.model_dump(mode="json"),
        )
    return spots[0]


def run(ctx: LegContext, job: Job, how: Deliverer) -> list[LegOutcome] | AskResult:
    """The deliver row's handler: where to (a question when several spots fit), then ``how`` delivers."""
    spot = destination(ctx, job)
    if isinstance(spot, AskResult):
        return spot
    return [how.deliver(ctx, job.index, job.leg, spot)]


def trial(plan: TaskPlan) -> str | None:
    """The medicine-and-snack trial, or the medicine trial for a delivery to a waving person (a named place: the
    poison trial picks its own, so the command runs unscored)."""
    legs = plan.legs
    if [leg.task_class for leg in legs] == [TaskClass.ACTUATION, TaskClass.ACTUATION]:
        return "medicine_snack"
    first = legs[0]
    if any(t.label == "person waving" for t in first.targets) or not first.targets:
        return "medicine"
    return None


STRATEGIES: BySystem[Deliverer] = BySystem(
    flexifly=DroneDrop(), camera=PointAt(), arck=PointAt(), sensor=PointAt()
)
