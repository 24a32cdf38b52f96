"""Clarification questions and answers, and the plan's own validation."""

from __future__ import annotations

import json

import pytest
from pydantic import ValidationError

from flexifly.assistant.planning import (
    ClarificationError,
    Decision,
    Leg,
    Modality,
    Spot,
    TaskClass,
    TaskPlan,
    ask_spot,
    create_planner,
    plan_json_schema,
    resolve,
    spot_question,
)

PLANNER = create_planner()


def best_seat() -> TaskPlan:
    return PLANNER.plan("where is the best place to sit?")


def test_vague_word_asks_with_concrete_options() -> None:
    plan = best_seat()
    q = plan.question
    assert q is not None and q.kind == "criterion" and q.vague_word == "best" and q.leg == 0
    assert [o.text for o in q.options][:6] == [
        "warmest",
        "coolest",
        "most humid",
        "driest",
        "brightest",
        "darkest",
    ]
    assert "cleanest air" in [o.text for o in q.options]
    with pytest.raises(Exception, match="needs an answer"):
        plan.require_ready()
    report = plan.report()
    assert (
        report["clarify"] is True
        and report["question"] == q.text
        and len(report["options"]) == len(q.options)
    )


@pytest.mark.parametrize(
    ("answer", "expected"),
    [
        ("1", (Modality.TEMPERATURE, Decision.MAXIMUM)),
        ("option 2", (Modality.TEMPERATURE, Decision.MINIMUM)),
        ("the fifth", (Modality.LIGHT, Decision.MAXIMUM)),
        ("warmest", (Modality.TEMPERATURE, Decision.MAXIMUM)),
        ("somewhere chilly", (Modality.TEMPERATURE, Decision.MINIMUM)),
        ("not too bright please", (Modality.LIGHT, Decision.MINIMUM)),
        ("out of the sun", (Modality.LIGHT, Decision.MINIMUM)),
        ("damp", (Modality.HUMIDITY, Decision.MAXIMUM)),
        ("fresh air", (Modality.CO2, Decision.MINIMUM)),
    ],
)
def test_answers_resolve(answer: str, expected: tuple[Modality, Decision]) -> None:
    plan = resolve(best_seat(), [answer])
    assert not plan.needs_clarification
    leg = plan.require_ready().legs[0]
    assert (leg.modality, leg.decision) == expected
    assert leg.targets == best_seat().legs[0].targets


def test_answer_with_two_criteria_adds_a_leg_and_keeps_references() -> None:
    plan = PLANNER.plan("put the plant somewhere nice")
    assert plan.legs[1].deliver_to_leg == 0
    done = resolve(plan, ["warm and dry"])
    assert [(leg.modality, leg.decision) for leg in done.legs] == [
        (Modality.TEMPERATURE, Decision.MAXIMUM),
        (Modality.HUMIDITY, Decision.MINIMUM),
        (Modality.ACTUATOR, Decision.DELIVER_TO),
    ]
    assert done.legs[2].deliver_to_leg == 0


@pytest.mark.parametrize(
    ("answer", "needle"), [("9", "no option 9"), ("banana", "names no criterion"), ("", "empty")]
)
def test_bad_answers(answer: str, needle: str) -> None:
    with pytest.raises(ClarificationError, match=needle):
        resolve(best_seat(), [answer])


def test_no_answers_keeps_question_and_extra_answers_are_ignored() -> None:
    assert resolve(best_seat(), []).needs_clarification
    assert not resolve(best_seat(), ["1", "2"]).needs_clarification


def test_spot_question_and_answers() -> None:
    plan = PLANNER.plan("bring me my medicine")
    spots = [("sofa", 1.0, 2.0), ("desk by the window", 4.5, 0.5), Spot(label="armchair", x_m=3.0, y_m=3.0)]
    asked = ask_spot(plan, 0, spots)
    q = asked.question
    assert q is not None and q.kind == "spot" and len(q.options) == 3
    assert "x 4.50 m" in q.options[1].text
    by_number = resolve(asked, ["2"]).legs[0].destination
    assert by_number == Spot(label="desk by the window", x_m=4.5, y_m=0.5)
    by_label = resolve(asked, ["the armchair"]).legs[0].destination
    assert by_label is not None and by_label.label == "armchair"
    with pytest.raises(ClarificationError, match="matches none"):
        resolve(asked, ["the garage"])
    with pytest.raises(ClarificationError, match="at least two"):
        spot_question(0, spots[:1])
    with pytest.raises(ValidationError, match="actuation leg"):
        ask_spot(PLANNER.plan("where is my phone"), 0, spots)


def test_schema_is_json_and_validation_rejects_inconsistent_legs() -> None:
    schema = plan_json_schema()
    json.dumps(schema)
    assert "legs" in schema["properties"] and "Leg" in schema["$defs"]
    bad_legs = [
        dict(task_class="actuation", modality="actuator", decision="deliver_to"),  # no payload
        dict(task_class="id", modality="camera", decision="maximum"),
        dict(task_class="state", modality="temperature", decision="above_ambient"),  # no threshold
        dict(
            task_class="surveillance", modality="pm25", decision="above_ambient", threshold_above_ambient=35.0
        ),
        dict(task_class="id", modality="temperature", decision="present"),
        dict(task_class="id", modality="temperature", decision=None),
        dict(task_class="id", modality="light", decision="maximum", payload="x"),
    ]
    for leg in bad_legs:
        with pytest.raises(ValidationError):
            Leg.model_validate(leg)
    ok = Leg(task_class=TaskClass.ID, modality=Modality.LIGHT, decision=Decision.MAXIMUM)
    with pytest.raises(ValidationError, match="earlier leg"):
        TaskPlan(
            legs=[
                ok,
                Leg(
                    task_class=TaskClass.ACTUATION,
                    modality=Modality.ACTUATOR,
                    decision=Decision.DELIVER_TO,
                    payload="snack",
                    deliver_to_leg=1,
                ),
            ]
        )
    with pytest.raises(ValidationError, match="no question"):
        TaskPlan(legs=[Leg(task_class=TaskClass.ID, modality=None, decision=None)])
    with pytest.raises(ValidationError):
        TaskPlan(legs=[])


def test_plan_round_trips_through_json() -> None:
    for command in (
        "put poison in the warmest area",
        "where is the best place to sit",
        "bring me my medicine",
    ):
        plan = PLANNER.plan(command)
        assert TaskPlan.model_validate_json(plan.model_dump_json()) == plan
