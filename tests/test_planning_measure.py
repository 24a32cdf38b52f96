"""The rules planner tells readings ("how warm is the kitchen?") from comparisons, states and searches."""

from __future__ import annotations

import pytest
from pydantic import ValidationError

from flexifly.assistant.planning.plan import Decision, Leg, Modality, TaskClass
from flexifly.assistant.planning.rules import RulesPlanner

M = Decision.MEASURE


def _legs(command: str, modules: list[Modality] | None = None) -> list[tuple]:
    plan = RulesPlanner(modules).plan(command)
    return [
        (
            leg.task_class.value,
            leg.modality.value if leg.modality else None,
            leg.decision.value if leg.decision else None,
            [t.label for t in leg.targets],
        )
        for leg in plan.legs
    ]


@pytest.mark.parametrize(
    ("command", "expected"),
    [
        ("how warm is the kitchen?", [("state", "temperature", "measure", ["kitchen"])]),
        ("What's the temperature in the living room", [("state", "temperature", "measure", ["living room"])]),
        ("temperature in the kitchen?", [("state", "temperature", "measure", ["kitchen"])]),
        ("how much CO2 is in the bedroom", [("state", "co2", "measure", ["bedroom"])]),
        ("how stuffy is the meeting room", [("state", "co2", "measure", ["meeting room"])]),
        ("how bright is it in the hallway", [("state", "light", "measure", ["hall"])]),
        ("measure the light level on the bench", [("state", "light", "measure", ["bench"])]),
        ("what temperature is it?", [("state", "temperature", "measure", [])]),
        ("tell me the humidity", [("state", "humidity", "measure", [])]),
        ("how hot is the stove?", [("state", "temperature", "measure", ["stove"])]),
        ("is it warm in the kitchen?", [("state", "temperature", "measure", ["kitchen"])]),
        ("is it dark in the bedroom?", [("state", "light", "measure", ["bedroom"])]),
        ("how hot is the oven?", [("state", "temperature", "measure", ["stove"])]),
        (
            "how warm is it at the soldering station?",
            [("state", "temperature", "measure", ["soldering iron"])],
        ),
        ("what's the temperature of the kettle", [("state", "temperature", "measure", ["kettle"])]),
        ("how humid is it near the plant", [("state", "humidity", "measure", ["plant"])]),
        (
            "what is the temperature at the kitchen table",
            [("state", "temperature", "measure", ["kitchen table"])],
        ),
        (
            "check the air quality in the office",
            [("state", "pm25", "measure", ["office"]), ("state", "co2", "measure", ["office"])],
        ),
        (
            "what is the air quality at home?",
            [("state", "pm25", "measure", []), ("state", "co2", "measure", [])],
        ),
        (
            "how is the air in the kitchen?",
            [("state", "pm25", "measure", ["kitchen"]), ("state", "co2", "measure", ["kitchen"])],
        ),
        ("is the air clean?", [("state", "pm25", "measure", []), ("state", "co2", "measure", [])]),
        ("how is the temperature in the bedroom", [("state", "temperature", "measure", ["bedroom"])]),
        (
            "what's the humidity and temperature at my desk",
            [("state", "humidity", "measure", ["desk"]), ("state", "temperature", "measure", ["desk"])],
        ),
        (
            "what is the temperature in the kitchen and in the bedroom",
            [("state", "temperature", "measure", ["kitchen", "bedroom"])],
        ),
        (
            "what is the temperature in the kitchen and the humidity in the bedroom",
            [("state", "temperature", "measure", ["kitchen"]), ("state", "humidity", "measure", ["bedroom"])],
        ),
    ],
)
def test_readings_are_measure_legs(command: str, expected: list[tuple]) -> None:
    assert _legs(command) == expected


@pytest.mark.parametrize(
    ("command", "task", "decision"),
    [
        ("what is the warmest place?", "id", "maximum"),
        ("where is the highest temperature", "id", "maximum"),
        ("which spot is hotter", "id", "maximum"),
        ("is the oven still hot?", "state", "above_ambient"),
        ("is the stove on?", "state", "above_ambient"),
        ("monitor the temperature in the lab", "surveillance", "above_ambient"),
        ("how do I find my phone", "id", "present"),
        ("where is the air freshest", "id", "minimum"),
        ("find somewhere with fresh air", "id", "minimum"),
    ],
)
def test_comparisons_states_watches_and_searches_stay_what_they_are(
    command: str, task: str, decision: str
) -> None:
    task_class, _, made, _ = _legs(command)[0]
    assert (task_class, made) == (task, decision)


def test_air_quality_is_what_the_space_can_measure() -> None:
    modules = [Modality.PM25, Modality.TEMPERATURE, Modality.CAMERA]
    assert _legs("check the air quality", modules) == [("state", "pm25", "measure", [])]


def test_a_measure_leg_is_a_sensor_state_leg() -> None:
    Leg(task_class=TaskClass.STATE, modality=Modality.CO2, decision=M)
    with pytest.raises(ValidationError, match="state leg"):
        Leg(task_class=TaskClass.ID, modality=Modality.CO2, decision=M)
    with pytest.raises(ValidationError, match="camera leg"):
        Leg(task_class=TaskClass.STATE, modality=Modality.CAMERA, decision=M)


@pytest.mark.parametrize(
    "command", ["which room is the brightest?", "what is the coolest room?", "compare the rooms' light"]
)
def test_room_comparisons_target_the_rooms(command: str) -> None:
    (leg,) = _legs(command)
    assert leg[0] == "id" and leg[3] == ["room"]


def test_a_spot_in_a_room_is_not_a_room_comparison() -> None:
    assert _legs("where is the warmest spot in the kitchen")[0][3] == ["stove", "counter", "sink"]


@pytest.mark.parametrize(
    ("command", "targets"),
    [
        ("which is warmer, the kitchen or the bedroom?", ["kitchen", "bedroom"]),
        ("the warmest chair in the bedroom", ["chair", "bedroom"]),
        ("where should I sit in the living room?", ["chair", "sofa", "armchair", "stool", "living room"]),
    ],
)
def test_rooms_named_in_a_comparison(command: str, targets: list[str]) -> None:
    assert [t.label for t in RulesPlanner().plan(command).legs[0].targets] == targets
