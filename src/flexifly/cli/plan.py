"""``flexifly plan "<command>"``: show the plan a command becomes, asking or taking answers for vague words."""

from __future__ import annotations

import sys
from collections.abc import Callable
from typing import Any

import typer

from flexifly.assistant.planning import DEFAULT_PLANNER, ClarificationError, TaskPlan, create_planner, resolve
from flexifly.assistant.status import topic_of
from flexifly.cli.output import emit, log
from flexifly.inputs import check_text
from flexifly.models.wire import waiting_reports
from flexifly.store.base import Event, EventKind
from flexifly.store.narrate import narrate


def render(plan: TaskPlan) -> str:
    """The plan as readable text: one line per leg, then the open question with its numbered options."""
    lines = [f'Plan for "{plan.command}":']
    for i, leg in enumerate(plan.legs, start=1):
        parts = [leg.task_class.value]
        parts.append(leg.modality.value if leg.modality else "?")
        parts.append(leg.decision.value if leg.decision else "(needs an answer)")
        if leg.threshold_above_ambient is not None:
            parts.append(f"margin {leg.threshold_above_ambient:g}")
        if leg.payload:
            parts.append(f"payload {leg.payload}")
        if leg.deliver_to_leg is not None:
            parts.append(f"to the result of leg {leg.deliver_to_leg + 1}")
        if leg.destination is not None:
            parts.append(
                f"to {leg.destination.label} ({leg.destination.x_m:.2f}, {leg.destination.y_m:.2f}) m"
            )
        if leg.watch_s is not None:
            parts.append(f"watch {leg.watch_s:g} s" + (f" for {leg.event}" if leg.event else ""))
        if leg.targets:
            parts.append("look at: " + ", ".join(t.label for t in leg.targets))
        lines.append(f"  {i}. " + " · ".join(parts))
    lines.extend(f"  note: {n}" for n in plan.notes)
    q = plan.question
    if q is not None:
        lines.append(q.text)
        lines.extend(f"  {o.number}) {o.text}" for o in q.options)
        examples = {
            "criterion": "warmest",
            "spot": '"the sofa"',
            "target": '"my passport"',
            "payload": '"a snack"',
        }
        example = examples[q.kind]
        lines.append(f'(answer with --answer "N" or words, e.g. --answer {example})')
    return "\n".join(lines)


def _interactive() -> bool:
    """True when a person is at the terminal to answer questions."""
    return sys.stdin is not None and sys.stdin.isatty()


def _prompt(plan: TaskPlan, replan: Callable[[str], TaskPlan]) -> TaskPlan:
    """Ask the pending questions on the terminal until the plan is complete (free text re-planned by ``replan``)."""
    while plan.question is not None:
        q = plan.question
        sys.stderr.write(q.text + "\n" + "".join(f"  {o.number}) {o.text}\n" for o in q.options))
        answer = typer.prompt("answer", err=True)
        try:
            plan = resolve(plan, [answer], planner=replan)
        except ClarificationError as exc:
            sys.stderr.write(f"{exc}\n")
    return plan


def plan(
    command: str = typer.Argument(..., help='the request, e.g. "where is the warmest place to sit?"'),
    llm: str = typer.Option(
        DEFAULT_PLANNER, "--llm", help="planner: rules://, ollama://host:port/model, openai://model"
    ),
    answer: list[str] = typer.Option(
        [], "--answer", "-a", help="answer to a clarification question (option number or words); repeatable"
    ),
    as_json: bool = typer.Option(False, "--json", help="print one JSON document"),
) -> None:
    """Turn COMMAND into a plan (task class, module, targets, decision per leg) without running anything."""
    check_text(command, "the command")
    for a in answer:
        check_text(a, "--answer")
    topic = topic_of(command)
    if topic is not None:  # "how much battery is left?": `flexifly ask` answers it from the live state
        doc: dict[str, Any] = {"command": command, "system_question": topic.value, "legs": []}
        text = f"\"{command}\" asks about the system ({topic.value}): `flexifly ask` answers it from the drone's and station's state, without a plan or a flight."
        emit(doc, as_json, text=lambda _: text)
        return
    planner = create_planner(llm)
    with waiting_reports(
        lambda w: log(narrate(Event("", EventKind.WAITING, w.data())))
    ):  # a slow model: say so
        result = resolve(planner.plan(command), answer, planner=planner.plan)
        if result.needs_clarification and not as_json and _interactive():
            result = _prompt(result, planner.plan)
    emit(result.report(), as_json, text=lambda _: render(result))
