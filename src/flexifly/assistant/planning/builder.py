"""Legs and questions put together in order (:class:`Builder`): sensing legs before the delivery to their result,
a pending leg with its question where the command left something open, repeats folded, and the floor plan's items
named in place of their kind (:func:`name_items`)."""

from __future__ import annotations

import re
from collections.abc import Callable, Collection, Sequence

from flexifly.assistant.planning import lexicon as lx
from flexifly.assistant.planning.legs import Act, Sense
from flexifly.assistant.planning.places import FloorItem, Mention
from flexifly.assistant.planning.plan import (
    ClarificationError,
    Decision,
    Leg,
    Modality,
    Option,
    PlanError,
    Question,
    Target,
    TargetKind,
    TaskClass,
    TaskPlan,
)
from flexifly.assistant.planning.questions import criterion_question, spot_question
from flexifly.assistant.planning.segments import Segment
from flexifly.assistant.planning.spans import dedupe, watch_s

PlanExample = Callable[[str], TaskPlan]
"""Plans an example command of a question's options (the rules planner for the same modules)."""


def target_question(
    leg: int, task: TaskClass, plan_example: PlanExample, modules: Collection[Modality] | None = None
) -> Question:
    """Ask what a find, state or surveillance leg is about, with the lexicon's examples as options (those the
    ``modules`` can do), each planned by ``plan_example``."""
    options: list[Option] = []
    for text, command in lx.TARGET_EXAMPLES[task.value]:
        try:
            made = plan_example(command).legs[0]
        except PlanError:  # a module this space does not have
            continue
        options.append(Option(number=len(options) + 1, text=text, leg=made))
    if not options:
        raise ClarificationError(f"this space has no module for a {task.value} task")
    return Question(kind="target", leg=leg, text=lx.TARGET_QUESTIONS[task.value], options=options)


def payload_question(
    leg: int, plan_example: PlanExample, modules: Collection[Modality] | None = None
) -> Question:
    """Ask what to deliver when a delivery named nothing ("bring me something"), with the lexicon's examples,
    each planned by ``plan_example``."""
    if modules is not None and Modality.ACTUATOR not in modules:
        raise PlanError(
            "this space's ground station has no actuator module, so the drone cannot deliver here"
        )
    options = [
        Option(number=i + 1, text=text, leg=plan_example(command).legs[0])
        for i, (text, command) in enumerate(lx.PAYLOAD_EXAMPLES)
    ]
    return Question(kind="payload", leg=leg, text=lx.PAYLOAD_QUESTION, options=options)


class Builder:
    """Accumulates legs and questions in order; ``plan_example`` plans the example commands of its questions."""

    def __init__(self, modules: Collection[Modality] | None, plan_example: PlanExample) -> None:
        self.plan_example = plan_example
        self.legs: list[Leg] = []
        self.questions: list[Question] = []
        self.modules = modules
        self.last_sense: int | None = None
        self.notes: list[str] = []

    def sense(self, s: Sense) -> int:
        """Add one ID leg per criterion (or a pending leg and its question), or one measure leg per modality;
        returns the last leg's index."""
        if s.measure:
            self.legs.extend(
                Leg(task_class=TaskClass.STATE, modality=m, decision=d, targets=s.places, text=s.text)
                for m, d in s.pairs
            )
            return len(self.legs) - 1
        if s.places:
            places = s.places
        elif s.pairs:
            hints = [t for m, _ in s.pairs for t in lx.MODALITY_HINTS[m]]
            places = dedupe([Target(label=t) for t in (*hints, *lx.GENERIC_PLACES)])
        else:
            places = [Target(label=t) for t in lx.GENERIC_PLACES]
        if not s.pairs:
            self.legs.append(
                Leg(task_class=TaskClass.ID, modality=None, decision=None, targets=places, text=s.text)
            )
            self.questions.append(criterion_question(len(self.legs) - 1, s.vague, self.modules))
        for modality, decision in s.pairs:
            self.legs.append(
                Leg(
                    task_class=TaskClass.ID, modality=modality, decision=decision, targets=places, text=s.text
                )
            )
        self.last_sense = len(self.legs) - 1
        return self.last_sense

    def condition(self, task: TaskClass, seg: Segment, leg: Leg | None) -> None:
        """Add a find, state or surveillance leg; when the segment named nothing (``leg`` None), a pending leg and
        the question what it should be about."""
        if leg is not None:
            last = self.legs[-1] if self.legs else None
            if (
                task is TaskClass.SURVEILLANCE
                and last is not None
                and last.task_class is TaskClass.SURVEILLANCE
                and last.modality is None
                and self.questions
                and self.questions[-1].leg == len(self.legs) - 1
            ):  # "watch the hall and tell me if the cat comes in": the second clause says what to watch for
                self.legs.pop()
                self.questions.pop()
                leg = leg.model_copy(
                    update={
                        "watch_s": max(leg.watch_s or 0.0, last.watch_s or 0.0) or None,
                        "text": f"{last.text} and {leg.text}"[:200],
                    }
                )
            elif (
                task is TaskClass.SURVEILLANCE
                and last is not None
                and last.task_class is TaskClass.SURVEILLANCE
                and last.modality is Modality.CAMERA
                and last.decision is Decision.PRESENT
                and bool(set(seg.lemmas) & lx.FOUND_REFERENCES | {"she", "he", "it"} & set(seg.lemmas))
            ):  # "keep an eye on the cat and tell me if she leaves": one watch of the cat, for what the second says
                self.legs.pop()
                thing = [t for t in last.targets if t.kind is not TargetKind.PLACE]
                own = [
                    t
                    for t in leg.targets
                    if leg.modality is not Modality.CAMERA or t.kind is TargetKind.PLACE
                ]
                leg = leg.model_copy(
                    update={
                        "targets": dedupe(thing + own) if leg.modality is Modality.CAMERA else leg.targets,
                        "watch_s": max(leg.watch_s or 0.0, last.watch_s or 0.0) or None,
                        "text": f"{last.text} and {leg.text}"[:200],
                    }
                )
            self.legs.append(leg)
            return
        watch = watch_s(seg.words) if task is TaskClass.SURVEILLANCE else None
        self.legs.append(Leg(task_class=task, modality=None, decision=None, watch_s=watch, text=seg.text))
        self.questions.append(target_question(len(self.legs) - 1, task, self.plan_example, self.modules))

    def act(self, a: Act) -> None:
        if a.payload is None:  # "bring me something": what, with options
            self.legs.append(
                Leg(
                    task_class=TaskClass.ACTUATION,
                    modality=None,
                    decision=None,
                    targets=a.destination,
                    text=a.text,
                )
            )
            self.questions.append(payload_question(len(self.legs) - 1, self.plan_example, self.modules))
            return
        source = self.sense(a.sense) if a.sense is not None else None
        if a.refers_back:
            if self.last_sense is None:
                raise PlanError(
                    f'"there" refers to no place found before: say where to deliver the {a.payload}'
                )
            source = self.last_sense
        self.legs.append(
            Leg(
                task_class=TaskClass.ACTUATION,
                modality=Modality.ACTUATOR,
                decision=Decision.DELIVER_TO,
                targets=a.destination,
                payload=a.payload,
                deliver_to_leg=source,
                text=a.text,
            )
        )


def merge_repeats(legs: list[Leg], questions: list[Question]) -> None:
    """Fold a state/surveillance leg into the one before it when both check the same thing the same way
    ("watch the pan and tell me if there is smoke" is one PM2.5 watch); pending legs stay, and the questions'
    leg numbers follow the merges."""
    i = 1
    while i < len(legs):
        a, b = legs[i - 1], legs[i]
        same = (a.task_class, a.modality, a.decision) == (b.task_class, b.modality, b.decision)
        if (
            same
            and a.task_class in (TaskClass.STATE, TaskClass.SURVEILLANCE)
            and a.modality not in (Modality.CAMERA, None)
        ):
            legs[i - 1] = a.model_copy(
                update={
                    "targets": dedupe(a.targets + b.targets),
                    "text": f"{a.text} and {b.text}"[:200],
                    "watch_s": max(a.watch_s or 0, b.watch_s or 0) or None,
                }
            )
            del legs[i]
            questions[:] = [q.model_copy(update={"leg": q.leg - 1}) if q.leg >= i else q for q in questions]
        else:
            i += 1


def name_items(plan: TaskPlan, mentions: Sequence[Mention]) -> TaskPlan:
    """Put the floor-plan items the command named in place of their kind; where two fit as well, ask which: a
    delivery-spot question for a delivery, a target question (each option the leg with one of them) otherwise."""
    legs = list(plan.legs)
    questions = list(plan.clarifications)
    for mention in mentions:
        kind = mention.kind.replace("_", " ")
        for i, leg in enumerate(legs):
            if not any(t.label == kind for t in leg.targets) or any(q.leg == i for q in questions):
                continue
            options = [
                leg.model_copy(
                    update={
                        "targets": [
                            t.model_copy(update={"label": item.label}) if t.label == kind else t
                            for t in leg.targets
                        ]
                    }
                )
                for item in mention.items
            ]
            if len(options) == 1:
                legs[i] = options[0]
            elif leg.task_class is TaskClass.ACTUATION:
                spots = [(item.label, item.x_m, item.y_m) for item in mention.items]
                questions.append(spot_question(i, spots, text=f"Which {kind} do you mean?"))
            elif not leg.pending:
                legs[i] = leg.model_copy(update={"modality": None, "decision": None})
                questions.append(_which(i, kind, mention.items, options))
    return TaskPlan(command=plan.command, legs=legs, clarifications=questions, notes=plan.notes)


def _which(leg: int, kind: str, items: Sequence[FloorItem], options: Sequence[Leg]) -> Question:
    """ "Which chair do you mean?": each option the leg with one of the ``items``, told by its position."""
    choices = [
        Option(number=k + 1, text=f"{item.label} (x {item.x_m:.1f} m, y {item.y_m:.1f} m)", leg=made)
        for k, (item, made) in enumerate(zip(items, options, strict=True))
    ]
    return Question(kind="target", leg=leg, text=f"Which {kind} do you mean?", options=choices)


_ONE = r"(?:the|my|our|your|that|this)\s+(?:[a-z]+\s+)?"
"""Before a kind said as one item ("the sofa", "my comfy chair"); "every chair", "the chairs" are all of them."""


def name_single_kinds(plan: TaskPlan, items: Sequence[FloorItem]) -> TaskPlan:
    """A kind said as one item ("bring a snack to the sofa", "is anyone in the armchair?") in a delivery, a camera
    check or a reading: the floor plan's one item of that kind is named; of several, a yes/no camera check asks
    which (a description or a reading of each answers too; a delivery's spot is asked by the executor among what
    it finds; a comparison or search takes every item)."""
    by_kind: dict[str, list[FloorItem]] = {}
    for item in items:
        by_kind.setdefault(item.kind.replace("_", " "), []).append(item)
    said = plan.command.lower()
    legs = list(plan.legs)
    questions = list(plan.clarifications)
    for i, leg in enumerate(legs):
        camera_check = leg.task_class is TaskClass.STATE and leg.modality is Modality.CAMERA
        who = camera_check and leg.decision in (Decision.PRESENT, Decision.ABSENT)  # "is anyone in ...?"
        reading = leg.task_class is TaskClass.STATE and leg.decision is Decision.MEASURE
        if leg.pending or any(q.leg == i for q in questions):
            continue
        if not (camera_check or reading or leg.task_class is TaskClass.ACTUATION):
            continue
        for target in leg.targets:
            fits = by_kind.get(target.label, [])
            one = re.search(rf"\b{_ONE}{re.escape(target.label)}\b(?!s)", said)
            if target.kind is not TargetKind.PLACE or not fits or one is None:
                continue
            options = [
                leg.model_copy(
                    update={
                        "targets": [
                            t.model_copy(update={"label": item.label}) if t is target else t
                            for t in leg.targets
                        ]
                    }
                )
                for item in fits
            ]
            if len(fits) == 1:
                legs[i] = options[0]
            elif who:  # a description or a reading of each is an answer too: only a yes/no needs the one
                legs[i] = leg.model_copy(update={"modality": None, "decision": None})
                questions.append(_which(i, target.label, fits, options))
            break
    return TaskPlan(command=plan.command, legs=legs, clarifications=questions, notes=plan.notes)
