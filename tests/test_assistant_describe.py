"""What is there: "what's on my desk?", "is there anything on the table?", "what do you see?"."""

from __future__ import annotations

import pytest

from flexifly.assistant.planning.rules import RulesPlanner
from flexifly.assistant.tasks.describe import _listing
from flexifly.sim.session import open_session
from flexifly.world.catalog import OBJECT_CLASSES


@pytest.mark.parametrize(
    ("command", "targets"),
    [
        ("what's on the kitchen counter?", ["kitchen counter"]),
        ("what is on my desk", ["desk"]),
        ("describe the bench", ["bench"]),
        ("is there anything on the table?", ["table"]),
        ("what is lying on the sofa", ["sofa"]),
        ("what do you see?", []),
        ("what is in the living room?", ["living room"]),  # was a search for a "livingroom"
        ("look around the living room", ["living room"]),
        ("look around the kitchen and tell me what you see", ["stove", "counter", "sink"]),  # one description
        ("describe the living room", ["living room"]),
    ],
)
def test_describe_legs(command: str, targets: list[str]) -> None:
    (leg,) = RulesPlanner().plan(command).legs
    assert (leg.task_class.value, leg.modality.value, leg.decision.value) == ("state", "camera", "describe")
    assert [t.label for t in leg.targets] == targets


@pytest.mark.parametrize(
    "command", ["is there a cup on the table?", "where is my phone", "what is the temperature on the desk"]
)
def test_a_thing_or_a_reading_is_no_description(command: str) -> None:
    assert all(leg.decision.value != "describe" for leg in RulesPlanner().plan(command).legs)


def test_the_drone_names_what_is_on_each_desk() -> None:
    session = open_session("office", seed=0, stage=False)
    result = session.ask("what is on my desk?")
    (leg,) = result.legs
    world = session.stager.world
    truth: dict[str, set[str]] = {}
    for o in world.scenario.objects:
        if o.on:
            truth.setdefault(o.on, set()).add(o.cls.replace("_", " "))
    desks = [f for f in world.scenario.furniture if f.kind == "desk"]
    said: dict[str, set[str]] = {}
    for part in leg.summary.removeprefix("The drone's camera saw ").split("; "):
        if part.startswith("on desk"):
            desk, things = part.removeprefix("on ").split(" at ")[0], part.split(": ")[1].rstrip(".")
            desk = desk.replace(" ", "")  # "desk 1" is the item desk1
            said[desk] = {t.removeprefix("a ").strip() for t in things.replace(" and ", ", ").split(", ")}
    assert said, leg.summary
    named = sum(len(v) for v in said.values())
    for desk, things in said.items():
        assert things <= truth.get(desk, set()), (desk, things)  # nothing named that is not there
    on_desks = sum(len(truth.get(d.id, ())) for d in desks)
    assert named >= 0.75 * on_desks  # and most of what is there
    assert {loc.label.replace(" ", "") for loc in leg.locations} == set(said)
    assert result.sim_time_s > 0 and leg.candidates and all(c.source == "closeup" for c in leg.candidates)


def test_the_whole_view_and_the_sensor_baseline() -> None:
    result = open_session("home", seed=0, stage=False).ask("what do you see?")
    assert result.sim_time_s == 0.0 and result.answer.startswith("The ceiling cameras see ")
    names = result.answer.split(" see ")[1].split(" (in ")[0].replace(" and ", ", ").split(", ")
    known = {c.replace("_", " ") for c in OBJECT_CLASSES} | {"ground station"}
    assert names and all(n.removeprefix("a ") in known for n in names), names
    sensor = open_session("home", seed=0, stage=False).ask("what is on the table?", system="sensor")
    assert "cannot see" in sensor.answer
    missing = open_session("home", seed=0, stage=False).ask("what is on the workbench?")
    assert "no workbench" in missing.answer and missing.status == "answered"


def test_listing_reads_as_english() -> None:
    assert _listing(["ethanol bottle", "cup", "keys"]) == "an ethanol bottle, a cup and keys"
    assert _listing(["lamp"]) == "a lamp"


def test_a_numbered_item_is_that_item() -> None:
    (leg,) = RulesPlanner().plan("what is on bench 2?").legs
    assert [t.label for t in leg.targets] == ["bench 2"]
    assert [t.label for t in RulesPlanner().plan("is there a cup on desk two?").legs[0].targets] == [
        "cup",
        "desk 2",
    ]
    result = open_session("lab", seed=0, stage=False).ask("what is on bench 2?")
    (out,) = result.legs
    assert [loc.label for loc in out.locations] == ["bench 2"] and "bench 1" not in out.summary


def test_a_room_is_described_by_what_lies_on_its_furniture() -> None:
    """ "what do you see in the bedroom?" said "This space has no bedroom" in a flat with one."""
    result = open_session("home", seed=0, stage=False).ask("what do you see in the bedroom", system="camera")
    assert result.status == "answered" and "no bedroom" not in result.answer
    assert (
        "on the desk" in result.answer and "laptop" in result.answer
    )  # the bedroom desk holds laptop1, lamp1
    assert "remote" not in result.answer  # on the living room's coffee table
