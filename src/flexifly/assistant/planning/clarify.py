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
from collections.abc import Collection, Sequence

from flexifly.assistant.planning import lexicon as lx
from flexifly.assistant.planning.plan import (
    ClarificationError,
    Criterion,
    Leg,
    Modality,
    Option,
    PlanError,
    Question,
    Spot,
    TaskClass,
    TaskPlan,
)
from flexifly.assistant.planning.text import tokenise

ORDINALS = {
    "first": 1,
    "second": 2,
    "third": 3,
    "fourth": 4,
    "fifth": 5,
    "sixth": 6,
    "seventh": 7,
    "eighth": 8,
    "last": -1,
}


def criterion(modality: Modality, decision: lx.Decision) -> Criterion:
    """The :class:`Criterion` for a (modality, decision) pair with its plain word ("warmest")."""
    return Criterion(modality=modality, decision=decision, word=lx.CRITERION_WORDS[(modality, decision)])


def criterion_question(
    leg: int, vague_word: str | None, modules: Collection[Modality] | None = None
) -> Question:
    """Ask which concrete criterion a vague word means; options limited to the ``modules`` the space has."""
    pairs = [p for p in lx.CLARIFY_OPTIONS if modules is None or p[0] in modules]
    if not pairs:
        raise ClarificationError("no sensing module is available to tell places apart")
    options = [
        Option(number=i + 1, text=lx.CRITERION_WORDS[p], criterion=criterion(*p)) for i, p in enumerate(pairs)
    ]
    if vague_word:
        text = f'What do you mean by "{vague_word}"? Which should it be?'
    else:
        text = "What should the place be like?"
    return Question(kind="criterion", leg=leg, text=text, options=options, vague_word=vague_word)


def spot_question(
    leg: int, spots: Sequence[Spot | tuple[str, float, float]], text: str | None = None
) -> Question:
    """Ask where to deliver when perception found several plausible spots (label, x_m, y_m in the world frame);
    with ``text`` (e.g. "Nobody is waving. Who should I bring it to?") one spot is enough. Any spot question
    also takes a place as an answer: "x 3.2, y 4.5" (metres, world frame), e.g. where a person clicked the map."""
    if not spots:
        raise ClarificationError("a delivery-spot question needs at least one spot")
    if len(spots) < 2 and text is None:
        raise ClarificationError("a delivery-spot question needs at least two spots")
    items = [s if isinstance(s, Spot) else Spot(label=s[0], x_m=float(s[1]), y_m=float(s[2])) for s in spots]
    options = [
        Option(number=i + 1, text=f"{s.label} (x {s.x_m:.2f} m, y {s.y_m:.2f} m)", spot=s)
        for i, s in enumerate(items)
    ]
    return Question(
        kind="spot", leg=leg, text=text or "Several places fit. Where should I deliver it?", options=options
    )


def ask_spot(
    plan: TaskPlan, leg: int, spots: Sequence[Spot | tuple[str, float, float]], text: str | None = None
) -> TaskPlan:
    """``plan`` with a pending delivery-spot question for actuation leg ``leg``."""
    question = spot_question(leg, spots, text)
    return TaskPlan.model_validate(
        {**plan.model_dump(), "clarifications": [*plan.model_dump()["clarifications"], question.model_dump()]}
    )


def _option_by_number(question: Question, answer: str) -> Option | None:
    text = answer.strip().lower().rstrip(".")
    m = re.fullmatch(r"(?:option|number|no\.?|#)?\s*(\d+)", text)
    number: int | None = int(m.group(1)) if m else None
    if number is None:
        words = re.findall(r"[a-z]+", text)
        hits = [ORDINALS[w] for w in words if w in ORDINALS]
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
    from flexifly.assistant.planning.rules import extract_criteria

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


def resolve(plan: TaskPlan, answers: Sequence[str]) -> TaskPlan:
    """Apply ``answers`` to the pending questions in order; returns the plan with those questions answered.

    Answers beyond the pending questions are ignored; questions beyond the answers stay pending. A criterion
    answer naming several criteria ("warm and dry") adds one sensing leg per extra criterion after the leg asked
    about. Raises :class:`ClarificationError` when an answer matches nothing.
    """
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
        if q.kind == "target":
            pending_leg = Leg.model_validate(legs[q.leg])
            made = option.leg if option and option.leg else _target_from_text(q, answer, pending_leg)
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
}


def _verb(leg: Leg) -> str:
    return {TaskClass.ID: "look for", TaskClass.STATE: "check"}.get(leg.task_class, "watch for")


def _target_from_text(question: Question, answer: str, pending: Leg) -> Leg | None:
    """The leg a free-text answer makes: an option named in it ("the keys"), the answer itself as a command ("tell
    me if the food burns"), or the answer in the task's template ("my passport" -> "where is my passport?")."""
    from flexifly.assistant.planning.rules import RulesPlanner

    words = set(re.findall(r"[a-z]+", answer.lower()))
    named = [
        o
        for o in question.options
        if o.leg is not None and (set(re.findall(r"[a-z]+", o.text.lower())) - lx.DETERMINERS) <= words
    ]
    if len(named) == 1:
        return named[0].leg
    planner = RulesPlanner()
    bare = re.sub(r"^\s*(?:my|the|a|an|if|when)\s+", "", answer.strip().rstrip("?.!"), flags=re.I)
    for command in (answer, _TARGET_TEMPLATES[pending.task_class].format(bare)):
        try:
            plan = planner.plan(command)
        except PlanError:
            continue
        if (
            len(plan.legs) == 1
            and not plan.needs_clarification
            and plan.legs[0].task_class is pending.task_class
        ):
            return plan.legs[0]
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


def check_modules(plan: TaskPlan, modules: Collection[Modality]) -> TaskPlan:
    """Refuse a plan that needs a module the space does not have, naming it and what is available."""
    for leg in plan.legs:
        if leg.modality is not None and leg.modality not in modules:
            have = [m.words for m in Modality if m in modules]
            can = (
                (", ".join(have[:-1]) + " and " + have[-1])
                if len(have) > 1
                else (have[0] if have else "nothing")
            )
            raise PlanError(
                f"This space's ground station has no {leg.modality.words} module, so the drone cannot "
                f"{'use' if leg.modality in (Modality.CAMERA, Modality.ACTUATOR) else 'measure'} it here "
                f"(its modules cover {can})"
            )
    return plan


__all__ = [
    "ask_spot",
    "check_modules",
    "criteria_from_text",
    "criterion_question",
    "resolve",
    "spot_question",
]
