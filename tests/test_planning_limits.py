"""What the drone cannot do is said plainly: switching things, states no module senses."""

from __future__ import annotations

import pytest

from flexifly.assistant.planning.plan import PlanError
from flexifly.assistant.planning.rules import RulesPlanner


@pytest.mark.parametrize(
    ("command", "said"),
    [
        (
            "turn off the stove",
            'I cannot turn things on or off: the drone senses, looks and drops payloads. I can check it for you: ask "is the stove on?".',
        ),
        ("please switch the lights off", 'ask "are the lights on?"'),
        ("turn the tap off", 'ask "is the tap running?"'),
        ("open the fridge", "I cannot open, close or lock things"),
        ("close the window", "Nor can I tell whether the window is open."),
        ("is the window open?", "I cannot tell whether the window is open: no module senses that"),
        ("is the door locked?", "I cannot tell whether the door is locked"),
        (
            "did I lock the front door?",
            "I cannot tell whether the door is locked",
        ),  # was a look for a "lock front"
        ("is the garage door shut", "I cannot tell whether the door is open"),
        (
            "is the microwave door closed",
            "I cannot tell whether the door is open",
        ),  # was a look for a microwave
        ("tell me if the door opens", "I cannot tell whether the door is open"),
    ],
)
def test_limits_are_said(command: str, said: str) -> None:
    with pytest.raises(PlanError) as err:
        RulesPlanner().plan(command)
    assert said in str(err.value)


@pytest.mark.parametrize(
    "command",
    [
        "is the stove on?",
        "is the fridge open?",
        "what is the temperature by the window?",
        "turn around and find my keys",
    ],
)
def test_what_it_can_do_still_plans(command: str) -> None:
    assert RulesPlanner().plan(command).legs


@pytest.mark.parametrize(
    ("command", "event"),
    [
        ("water is leaking in the bathroom", "water leak"),
        ("smoke in the kitchen!", "food burning"),
        ("something is burning", "food burning"),
    ],
)
def test_a_statement_of_an_event_is_checked_now(command: str, event: str) -> None:
    (leg,) = RulesPlanner().plan(command).legs
    assert leg.task_class.value == "state" and leg.event == event and not leg.pending
