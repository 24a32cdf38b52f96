"""Clarification: questions with concrete options, and turning a person's answer into a complete plan.

Three kinds (seed, "Prompting users for more context"): a vague criterion ("the best place to sit") asks which
concrete criterion is meant; an actuation with several plausible delivery spots asks which spot; a command that
names nothing to find, check or watch ("keep an eye on the lab") asks what it is about. An answer is an option's
number ("2"), an ordinal ("the second"), or free text ("somewhere warm", "the sofa by the window", "my passport",
"if the food burns").
"""

from __future__ import annotations

import difflib
import re
from collections.abc import Callable, Sequence

from flexifly.assistant.planning import lexicon as lx
from flexifly.assistant.planning.criteria import extract_criteria
from flexifly.assistant.planning.plan import (
    ClarificationError,
    Criterion,
    Leg,
    Option,
    PlanError,
    Question,
    Spot,
    TaskClass,
    TaskPlan,
)
from flexifly.assistant.planning.questions import (
    ask_spot,
    check_modules,
    criterion,
    criterion_question,
    spot_question,
)
from flexifly.assistant.planning.rules import RulesPlanner
from flexifly.assistant.planning.text import tokenise
from flexifly.errors import BackendError

#: what re-plans a free-text answer: anything with ``plan(command) -> TaskPlan`` (the active planner)
Replanner = Callable[[str], TaskPlan]


def _option_by_number(question: Question, answer: str) -> Option | None:
    text = answer.strip().lower().rstrip(".")
    m = re.fullmatch(r"(?:option|number|no\.?|#)?\s*(\d+)", text)
    number: int | None = int(m.group(1)) if m else None
    if number is None:
        words = re.findall(r"[a-z]+", text)
        hits = [lx.ORDINALS[w] for w in words if w in lx.ORDINALS]
        if len(hits) == 1 and len(words) <= 3:
            number = hits[0] if hits[0] > 0 else len(question.options)
    if number is None:
        return None
    if not 1 <= number <= len(question.options):
        raise ClarificationError(f"there is no option {number}; {_listing(question)}")
    return question.options[number - 1]


def _listing(question: Question) -> str:
    return "choose one of: " + ", ".join(f"{o.number}) {o.text}" for o in question.options)


def criteria_from_text(text: str) -> list[Criterion]:
    """Concrete criteria named in free text, negations applied ("not too bright" -> darkest)."""
    return [criterion(m, d) for m, d in extract_criteria(tokenise(text)).pairs]


_XY = re.compile(
    r"^\s*(?:at\s+)?\(?\s*(?:x\s*=?\s*)?(-?\d+(?:\.\d+)?)\s*(?:m\b)?\s*[,;\s]\s*(?:y\s*=?\s*)?(-?\d+(?:\.\d+)?)\s*(?:m\b)?\s*\)?\s*$"
)


def _spot_from_coordinates(answer: str) -> Option | None:
    """An answer that is a place: "x 3.2, y 4.5", "3.2, 4.5 m", "(3.2 4.5)" (metres, world frame)."""
    m = _XY.match(answer.strip().lower())
    if m is None:
        return None
    x, y = float(m.group(1)), float(m.group(2))
    spot = Spot(label="the place you gave", x_m=x, y_m=y)
    return Option(number=1, text=f"{spot.label} (x {x:.2f} m, y {y:.2f} m)", spot=spot)


def _spot_from_text(question: Question, answer: str) -> Option | None:
    by_xy = _spot_from_coordinates(answer)
    if by_xy is not None:
        return by_xy
    labels = {o.spot.label.lower(): o for o in question.options if o.spot is not None}
    text = answer.strip().lower()
    contained = [o for label, o in labels.items() if label in text or text in label]
    if len(contained) == 1:
        return contained[0]
    match = difflib.get_close_matches(text, list(labels), n=1, cutoff=0.6)
    return labels[match[0]] if match else None


def resolve(plan: TaskPlan, answers: Sequence[str], planner: Replanner | None = None) -> TaskPlan:
    """Apply ``answers`` to the pending questions in order; returns the plan with those questions answered.

    Answers beyond the pending questions are ignored; questions beyond the answers stay pending. A criterion
    answer naming several criteria ("warm and dry") adds one sensing leg per extra criterion after the leg asked
    about. A free-text answer to a target or payload question ("my passport") is planned by ``planner`` (the
    active planner's ``plan``; ``rules://`` when None). Raises :class:`ClarificationError` when an answer matches
    nothing.
    """
    replan = planner or RulesPlanner().plan
    legs = [leg.model_dump() for leg in plan.legs]
    pending = [q.model_dump() for q in plan.clarifications]
    remaining = list(answers)
    while pending and remaining:
        q = Question.model_validate(pending.pop(0))
        answer = remaining.pop(0)
        if not answer.strip():
            raise ClarificationError(f"empty answer to: {q.text} {_listing(q)}")
        option = _option_by_number(q, answer)
        if q.kind == "spot":
            option = option or _spot_from_text(q, answer)
            if option is None or option.spot is None:
                raise ClarificationError(f'"{answer}" matches none of the places; {_listing(q)}')
            legs[q.leg]["destination"] = option.spot.model_dump()
            continue
        if q.kind in ("target", "payload"):
            pending_leg = Leg.model_validate(legs[q.leg])
            made = option.leg if option and option.leg else _target_from_text(q, answer, pending_leg, replan)
            if made is None:
                raise ClarificationError(
                    f'"{answer}" names nothing I can {_verb(pending_leg)}; {_listing(q)}'
                )
            new = made.model_dump()
            if pending_leg.watch_s is not None:  # the watch lasts as long as the command said
                new["watch_s"] = pending_leg.watch_s
            legs[q.leg] = new
            continue
        chosen = [option.criterion] if option and option.criterion else criteria_from_text(answer)
        if not chosen:
            raise ClarificationError(f'"{answer}" names no criterion I can measure; {_listing(q)}')
        first, extra = chosen[0], chosen[1:]
        legs[q.leg].update(modality=first.modality.value, decision=first.decision.value)
        for k, c in enumerate(extra, start=1):
            legs.insert(
                q.leg + k, {**legs[q.leg], "modality": c.modality.value, "decision": c.decision.value}
            )
        if extra:
            _shift(legs, pending, after=q.leg, by=len(extra))
    return TaskPlan.model_validate(
        {"command": plan.command, "legs": legs, "clarifications": pending, "notes": plan.notes}
    )


#: how a free-text answer to a target question becomes a command, per task class
_TARGET_TEMPLATES = {
    TaskClass.ID: "where is my {}?",
    TaskClass.STATE: "is the {} on?",
    TaskClass.SURVEILLANCE: "tell me if {}",
    TaskClass.ACTUATION: "bring me {}",
}


def _verb(leg: Leg) -> str:
    return {TaskClass.ID: "look for", TaskClass.STATE: "check", TaskClass.ACTUATION: "deliver"}.get(
        leg.task_class, "watch for"
    )


def _target_from_text(question: Question, answer: str, pending: Leg, replan: Replanner) -> Leg | None:
    """The leg a free-text answer makes: an option named in it ("the keys"), the answer itself as a command ("tell
    me if the food burns"), or the answer in the task's template ("my passport" -> "where is my passport?"),
    planned by ``replan``."""
    words = set(re.findall(r"[a-z]+", answer.lower()))
    named = [
        o
        for o in question.options
        if o.leg is not None and (set(re.findall(r"[a-z]+", o.text.lower())) - lx.DETERMINERS) <= words
    ]
    if len(named) == 1:
        return named[0].leg
    bare = re.sub(r"^\s*(?:my|the|a|an|if|when)\s+", "", answer.strip().rstrip("?.!"), flags=re.I)
    failures: list[BackendError] = []
    for command in (answer, _TARGET_TEMPLATES[pending.task_class].format(bare)):
        try:
            plan = replan(command)
        except PlanError:
            continue
        except BackendError as exc:  # a model that made nothing of the bare answer may of the template
            failures.append(exc)
            continue
        if (
            len(plan.legs) == 1
            and not plan.needs_clarification
            and plan.legs[0].task_class is pending.task_class
        ):
            return plan.legs[0]
    if len(failures) == 2:
        raise failures[-1]  # the planner's backend failed both times: say so, not "names nothing"
    return None


def _shift(legs: list[dict], pending: list[dict], after: int, by: int) -> None:
    """Renumber leg references once ``by`` legs were inserted after index ``after``."""
    for leg in legs:
        ref = leg.get("deliver_to_leg")
        if ref is not None and ref > after:
            leg["deliver_to_leg"] = ref + by
    for q in pending:
        if q["leg"] > after:
            q["leg"] += by


__all__ = [
    "ask_spot",
    "check_modules",
    "criteria_from_text",
    "criterion_question",
    "resolve",
    "spot_question",
]
