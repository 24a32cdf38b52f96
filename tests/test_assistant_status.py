"""Questions about the system itself: recognised before planning, answered from the live state, nothing flies."""

from __future__ import annotations

import pytest

from flexifly.assistant.planning.bench import corpus
from flexifly.assistant.result import DroneState, SystemState
from flexifly.assistant.status import Facts, Topic, answer, rack_modalities, topic_of
from flexifly.drone.station.base import SlotContent
from flexifly.sim.session import open_session


@pytest.mark.parametrize(
    ("command", "topic"),
    [
        ("how much battery is left?", Topic.BATTERY),
        ("what's the battery level", Topic.BATTERY),
        ("is the drone charged?", Topic.BATTERY),
        ("how long can you fly?", Topic.BATTERY),
        ("what's the battery at?", Topic.BATTERY),
        ("what modules do you have?", Topic.MODULES),
        ("which sensors are available", Topic.MODULES),
        ("what's in the rack?", Topic.MODULES),
        ("which module is attached to the drone?", Topic.MODULES),
        ("where is the drone?", Topic.DRONE),
        ("where are you?", Topic.DRONE),
        ("is the drone flying?", Topic.DRONE),
        ("are you busy?", Topic.DRONE),
        ("status", Topic.DRONE),
        ("what can you do?", Topic.CAPABILITIES),
        ("help", Topic.CAPABILITIES),
        ("what can I ask?", Topic.CAPABILITIES),
    ],
)
def test_questions_about_the_system_are_recognised(command: str, topic: Topic) -> None:
    assert topic_of(command) is topic


@pytest.mark.parametrize(
    "command",
    [
        "where is the AA battery?",  # a thing that shares a word stays a search
        "find my battery charger",
        "bring me the spare batteries",
        "what's the humidity sensor reading?",  # a measurement
        "is the sensor on?",
        "where is my phone?",
        "help me find my keys",
        "show me the least chilly bench",
        "what's on the table?",
        "",
    ],
)
def test_tasks_for_the_space_are_not_system_questions(command: str) -> None:
    assert topic_of(command) is None


def test_no_command_of_the_planning_benchmark_is_taken_for_a_system_question() -> None:
    assert [p.command for p in corpus() if topic_of(p.command) is not None] == []


def facts(
    rack: list[SlotContent], pct: float = 80.0, module: str | None = None, flying: bool = False
) -> Facts:
    drone = DroneState(
        x_m=2.0, y_m=3.0, z_m=1.2, yaw_deg=0.0, localized=True, flying=flying, battery_pct=pct,
        battery_v=15.9, module=module,
    )  # fmt: skip
    state = SystemState(
        scenario="office",
        sim_time_s=0.0,
        drone=drone,
        station_slots=[s.module for s in rack],
        station_pad="grooved",
    )
    return Facts(state, rack, 150.0, rack_modalities(s.module for s in rack))


def test_rack_answer_names_every_module_and_only_what_they_allow() -> None:
    rack = [
        SlotContent("light"),
        SlotContent("actuator", "medicine"),
        SlotContent(),
        SlotContent("actuator", "snack"),
    ]
    text = answer(Topic.MODULES, facts(rack, module="light"))
    assert "Fitted now: light." in text
    assert "light; 2 x actuator (payload hatch) loaded with medicine and snack; 1 empty slot." in text
    assert "measure light;" in text and "deliver medicine and snack" in text
    assert "camera" not in text and "temperature" not in text
    sensing_only = [SlotContent("temp_moisture"), SlotContent("co2")]
    text = answer(Topic.MODULES, facts(sensing_only))
    assert "No module is fitted now." in text
    assert "measure temperature, humidity and CO2." in text and "deliver" not in text
    capabilities = answer(Topic.CAPABILITIES, facts(sensing_only))
    assert "bring me my medicine" not in capabilities and "how warm is the kitchen" in capabilities


def test_battery_and_drone_answers_say_the_state() -> None:
    low = answer(Topic.BATTERY, facts([SlotContent("light")], pct=22.0, module="light"))
    assert "22 % (15.90 V)" in low and "2.5 min of flight with the light module" in low and "low" in low
    flying = answer(Topic.DRONE, facts([], flying=True, module="co2"))
    assert "flying at (2.0, 3.0) m, 1.2 m up" in flying and "CO2 module" in flying


def test_session_answers_from_the_live_state_without_flying() -> None:
    session = open_session("office", seed=0)
    drone = session.space.drone
    t0 = drone.clock.now_s()
    result = session.ask("how much battery is left?")
    assert result.status == "answered" and result.plan is None
    assert drone.clock.now_s() == t0 and result.drone_time_s == 0.0  # nothing flew, no time passed
    assert f"{100 * drone.battery().soc:.0f} %" in result.answer
    minutes = drone.usable_energy_j(drone.flight_power_w()) / drone.flight_power_w() / 60
    assert f"about {minutes:.1f} min of flight" in result.answer
    rack = session.space.station.rack()
    modules = session.ask("what modules do you have?").answer
    assert all(s.payload in modules for s in rack if s.payload)
    assert "ready for a task" in session.ask("where is the drone?").answer  # its own mission is not "busy"


@pytest.mark.parametrize(
    ("command", "topic"),
    [
        ("hello", Topic.GREETING),
        ("good morning", Topic.GREETING),
        ("thank you", Topic.THANKS),
        ("thanks a lot", Topic.THANKS),
    ],
)
def test_greetings_and_thanks_get_a_reply(command: str, topic: Topic) -> None:
    assert topic_of(command) is topic
    text = answer(topic, facts([SlotContent("light")]))
    assert (
        text.startswith("Hello! I can find things") if topic is Topic.GREETING else text == "You're welcome."
    )


def test_people_in_the_kitchen_corner_of_the_open_plan_office(tmp_path) -> None:
    """The office has no kitchen room, only a stove, counter and sink: "the kitchen" is the floor around them, for
    people as for readings (it said "This space has no kitchen")."""
    from flexifly.world.scenario import builtin_path

    text = builtin_path("office").read_text()
    assert "{id: alice, at: [3.6, 5.75]" in text
    for where, expect in (([3.6, 5.75], False), ([8.0, 6.9], True)):
        yaml = tmp_path / f"office_{expect}.yaml"
        yaml.write_text(
            text.replace("{id: alice, at: [3.6, 5.75], posture: sitting}", f"{{id: alice, at: {where}}}")
        )
        result = open_session(str(yaml), seed=0, stage=False).ask("who is in the kitchen?")
        assert result.legs[0].state is expect, result.answer
        assert ("nobody in the kitchen" in result.answer) is not expect
