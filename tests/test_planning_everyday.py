"""Everyday wording the word tables now read (issue 26): needs said as feelings, body parts that feel, a heating
appliance said to burn, the gas left on, imperative "mind", "something to eat", moving what the station did not
load, contractions and common misspellings. Rules only (no model): each is a mechanism, not a memorised line."""

from __future__ import annotations

import pytest

from flexifly.assistant.planning import create_planner
from flexifly.assistant.planning.bench import signature
from flexifly.assistant.planning.plan import PlanError, TaskClass


def planner():  # type: ignore[no-untyped-def]
    return create_planner("rules://?embeddings=off")


@pytest.mark.parametrize(
    ("command", "legs", "payload"),
    [
        ("I'm parched", ("actuation:actuator:deliver_to",), "water"),  # a need, not a dry place
        ("I am famished", ("actuation:actuator:deliver_to",), "snack"),
        ("I'm hungry, bring me a snack", ("actuation:actuator:deliver_to",), "snack"),
        ("bring me something to munch on", ("actuation:actuator:deliver_to",), "snack"),
        ("get me something to sip", ("actuation:actuator:deliver_to",), "water"),
        ("fetch me my capsules", ("actuation:actuator:deliver_to",), "medicine"),
        ("I'm dying of thirst", ("actuation:actuator:deliver_to",), "water"),
        ("grab me a drink", ("actuation:actuator:deliver_to",), "water"),
        ("I'd love a snack", ("actuation:actuator:deliver_to",), "snack"),
        ("feed the fish", ("actuation:actuator:deliver_to",), "food"),  # a pet of its own
        ("my mouth is dry, could you get me some water", ("actuation:actuator:deliver_to",), "water"),
        ("time for my meds", ("actuation:actuator:deliver_to",), "medicine"),
        ("I could murder a biscuit", ("actuation:actuator:deliver_to",), "snack"),  # only a payload named
        ("gimme summat to eat", ("actuation:actuator:deliver_to",), "snack"),
    ],
)
def test_needs_and_what_meets_them_are_deliveries(command: str, legs: tuple[str, ...], payload: str) -> None:
    plan = planner().plan(command)
    assert signature(plan) == legs and plan.legs[-1].payload == payload and plan.question is None


@pytest.mark.parametrize(
    ("command", "legs"),
    [
        ("my hands are cold, where can I sit", ("id:temperature:maximum",)),  # the person is cold: warmth
        ("my feet are too warm, find me a seat", ("id:temperature:minimum",)),
        ("where's the snuggest chair", ("id:temperature:maximum",)),
        ("did I leave the gas on", ("state:temperature:above_ambient",)),  # the cooker, not a gas leak
        ("is there a smell of gas in the lab", ("state:alcohol:above_ambient",)),  # a leak stays a leak
        ("is the gas ring on the cooker burning", ("state:temperature:above_ambient",)),  # lit, not smoke
        ("is something burning on the hob", ("state:pm25:above_ambient",)),  # food burning stays smoke
        ("watch the hob for smoke", ("surveillance:pm25:above_ambient",)),  # a watch keeps its event
        ("mind the oven", ("surveillance:temperature:above_ambient",)),
        ("mind the roast so it doesn't burn", ("surveillance:pm25:above_ambient",)),
        ("I don't mind where I sit, just somewhere warm", ("id:temperature:maximum",)),  # not a watch
        ("where'd the kitty go", ("id:camera:present",)),
        ("lemme knwo if the pasta burns", ("surveillance:pm25:above_ambient",)),
        ("is my wallet in the hall somewhere?", ("id:camera:present",)),  # a search, not a yes/no
        ("where's a good spot for the dog bed", ("id:?:?",)),  # a place for the dog's bed: which criterion?
        ("where's a nice place to chill", ("id:?:?",)),  # to rest, not a cold place
        ("fetch me the usual", ("actuation:?:?",)),  # what is that? ask
        ("where should I go", ("id:?:?",)),  # a place, by what criterion? (not: find what?)
        ("the light's too harsh here, where else can I sit", ("id:light:minimum",)),  # less of what hurts
        ("is the boiler on", ("state:temperature:above_ambient",)),  # the appliance, not "boil"
        ("watch my little one while I cook", ("surveillance:camera:present",)),
        ("have you spotted my earbuds", ("id:camera:present",)),
        ("somewhere not so bright to watch tv", ("id:light:minimum",)),
        (
            "is the bedroom or the office brighter",
            ("id:light:maximum",),
        ),  # which of the two, not a reading  # watching tv is why, not a watch
    ],
)
def test_everyday_wording(command: str, legs: tuple[str, ...]) -> None:
    assert signature(planner().plan(command)) == legs


def test_a_target_follows_from_the_name_a_person_uses() -> None:
    (leg,) = planner().plan("where'd the kitty go").legs
    assert leg.task_class is TaskClass.ID and [t.label for t in leg.targets] == ["cat"]
    (leg,) = planner().plan("where is my jumper").legs
    assert [t.label for t in leg.targets] == ["jacket"]


@pytest.mark.parametrize(
    "command",
    [
        "carry the washing upstairs",
        "move the sofa to the window",
        "turn up the heating",
        "what's the news",
        "put the kettle on",
    ],
)
def test_what_the_drone_cannot_do_is_refused_with_what_it_can(command: str) -> None:
    with pytest.raises(PlanError) as err:
        planner().plan(command)
    text = str(err.value)
    assert "\n" not in text and any(w in text for w in ("find", "check", "deliver"))


@pytest.mark.parametrize("command", ["wo ist mein Handy", "waar zijn mijn sleutels", "dov è il mio telefono"])
def test_another_language_without_accents_is_a_plain_answer(command: str) -> None:
    with pytest.raises(PlanError, match="English only") as err:
        planner().plan(command)
    assert "find" in str(err.value)  # and what FlexiFly can do


def test_carrying_what_the_station_loads_is_still_a_delivery() -> None:
    (leg,) = planner().plan("carry my pills to the bedroom").legs
    assert leg.task_class is TaskClass.ACTUATION and leg.payload == "medicine"
