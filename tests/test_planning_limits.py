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


@pytest.mark.parametrize(
    ("command", "pronoun"),
    [("find my keys and bring them to me", "them"), ("look for my phone and bring it over to me", "it")],
)
def test_bringing_a_found_thing_is_refused_in_a_note_and_the_find_still_runs(
    command: str, pronoun: str
) -> None:
    """The drone drops only what the station loads; "bring them" after a find says so instead of failing."""
    plan = RulesPlanner().plan(command)
    assert [leg.task_class.value for leg in plan.legs] == ["id"]
    (note,) = plan.notes
    assert note.startswith(f"I cannot bring {pronoun} to you") and "payload hatch" in note
    asked = RulesPlanner().plan("bring them to me")  # nothing found before: still a question about the item
    assert asked.question is not None and asked.question.kind == "payload"
    assert asked.question.text == "What should I bring?" and asked.legs[0].pending
    assert not RulesPlanner().plan("find my keys").notes
    assert (
        RulesPlanner().plan("find the warmest spot and bring my medicine there").legs[-1].payload
        == "medicine"
    )


def test_the_note_is_said_with_the_answer() -> None:
    from flexifly.sim.session import open_session

    result = open_session("office", seed=2).ask("find my phone and bring it to me")
    assert result.status == "answered" and result.answer.startswith("Your phone is on ")
    # the planner does not know the rack, so the note names no payload (it had listed some the station lacked)
    assert (
        result.answer.endswith("payload hatch (ask what the station holds).")
        and "I cannot bring it to you" in result.answer
    )


def test_a_room_to_watch_is_where_not_what_and_the_next_clause_says_what() -> None:
    """ "watch the hall" asks what to watch for (a room never appears); "... and tell me if the cat comes in" is
    one watch for the cat, as "tell me if the cat comes into the hall" is."""
    alone = RulesPlanner().plan("watch the hall")
    assert alone.needs_clarification and alone.question is not None and alone.question.kind == "target"
    (leg,) = RulesPlanner().plan("watch the hall for an hour and tell me if the cat comes in").legs
    assert [t.label for t in leg.targets] == ["cat"] and leg.watch_s == 3600.0 and leg.event == "there"
    (one,) = RulesPlanner().plan("tell me if the cat comes into the hall").legs
    assert one.targets == leg.targets and one.decision == leg.decision


@pytest.mark.parametrize(
    ("command", "watch_s"),
    [("monitor the lab tonight", 8 * 3600.0), ("tell me if the food burns this afternoon", 4 * 3600.0)],
)
def test_a_time_of_day_sets_the_watch_and_is_never_the_thing_watched(command: str, watch_s: float) -> None:
    plan = RulesPlanner().plan(command)
    (leg,) = plan.legs
    assert leg.watch_s == watch_s
    assert all(t.label not in {"tonight", "afternoon"} for t in leg.targets)
    assert RulesPlanner().plan("tell me if the food burns in the next 10 minutes").legs[0].watch_s == 600.0


def test_a_question_mark_ends_a_sentence() -> None:
    """ "where are my keys? bring them here" is two sentences (the second was swallowed by the first)."""
    plan = RulesPlanner().plan("where are my keys? bring them here")
    assert [leg.task_class.value for leg in plan.legs] == ["id"] and plan.notes
    (leg,) = RulesPlanner().plan("where's my phone?? I can't find it").legs  # "it" is the phone, not a "not"
    assert [t.label for t in leg.targets] == ["phone"]
    two = RulesPlanner().plan("is the stove on? is the faucet running?").legs
    assert [t.label for leg in two for t in leg.targets][:1] == ["stove"] and len(two) == 2


@pytest.mark.parametrize(
    ("command", "payload", "to"),
    [
        ("give the cat some food", "food", ["cat"]),
        ("feed the dog", "food", ["dog"]),
        ("feed the cat with the pellets", "pellets", ["cat"]),
        ("bring the dog a treat", "snack", ["dog"]),
        ("bring the cat food to the kitchen", "cat food", None),  # cat food, to a place
    ],
)
def test_an_animal_after_a_give_verb_receives_the_delivery(
    command: str, payload: str, to: list | None
) -> None:
    (leg,) = RulesPlanner().plan(command).legs
    assert leg.task_class.value == "actuation" and leg.payload == payload
    labels = [t.label for t in leg.targets]
    assert labels == to if to is not None else "cat" not in labels
    with pytest.raises(PlanError, match="whom should I feed"):
        RulesPlanner().plan("feed me")


def test_food_the_station_does_not_hold_is_said_before_anything_flies() -> None:
    from flexifly.sim.session import open_session

    result = open_session("office", seed=0, stage=False).ask("give the cat some food")
    assert (
        result.status == "failed" and "cannot deliver the food" in result.answer and result.sim_time_s == 0.0
    )


@pytest.mark.parametrize("command", ["is the water running in the kitchen", "is the water on?"])
def test_running_water_is_the_tap(command: str) -> None:
    """ "is the water running?" asked what to check; it is the faucet check (humidity above ambient)."""
    (leg,) = RulesPlanner().plan(command).legs
    assert (leg.task_class.value, leg.modality.value, leg.decision.value) == (
        "state",
        "humidity",
        "above_ambient",
    )
    assert [t.label for t in leg.targets][:2] == ["faucet", "sink"]
    assert RulesPlanner().plan("water the plants").legs[0].payload == "water"
