"""Mechanisms of the fifteenth session's planner work (issue 26), each tested in words of its own (none of them a
benchmark phrasing): synonym groups as data, pain as an aversion, feelings said with words of degree, jobs asked as
imperatives, "make sure" watches and checks, needs said with "I've got", a comma between two requests, and the
benchmark's corpus files as splits of their own."""

from __future__ import annotations

import pytest

from flexifly.assistant.planning.bench import signature, split_of
from flexifly.assistant.planning.plan import PlanError
from flexifly.assistant.planning.rules import RulesPlanner

PLANNER = RulesPlanner()


def _sig(command: str) -> tuple[str, ...]:
    return signature(PLANNER.plan(command))


@pytest.mark.parametrize(
    ("command", "label"),
    [
        ("could you find my wellies", "shoes"),  # a synonym group of the vocabulary file
        ("where did I leave the doofer", "remote"),
        ("I've mislaid my cardigan", "jacket"),
        ("has anyone seen my briefcase", "bag"),
    ],
)
def test_colloquial_names_are_synonym_groups_of_the_vocabulary(command: str, label: str) -> None:
    (leg,) = PLANNER.plan(command).legs
    assert leg.targets[0].label == label


@pytest.mark.parametrize(
    ("command", "payload"),
    [
        ("fetch me a choccy biscuit", "snack"),
        ("bring my insulin", "medicine"),
        ("get me a lemonade", "water"),
    ],
)
def test_payload_words_are_synonym_groups_too(command: str, payload: str) -> None:
    (leg,) = PLANNER.plan(command).legs
    assert leg.payload == payload


def test_what_hurts_is_less_of_it() -> None:
    """A word of pain before a criterion makes it an aversion, whichever criterion is said after."""
    assert _sig("the sunlight hurts my eyes, where can I read") == ("id:light:minimum",)
    assert _sig("my eyes are sore from the brightness, find me a dim seat") == ("id:light:minimum",)
    assert _sig("where can I read in bright light") == ("id:light:maximum",)  # no pain: as said


def test_a_feeling_reaches_past_words_of_degree_only() -> None:
    assert _sig("I am getting rather cold, where should I sit") == ("id:temperature:maximum",)
    assert _sig("I am looking for a cold spot") == ("id:temperature:minimum",)  # "am" is no feeling here


@pytest.mark.parametrize(
    "command",
    ["book me a table at a restaurant", "cook us some dinner", "vacuum the hallway", "ring my sister"],
)
def test_jobs_asked_as_imperatives_are_refused_with_what_flexifly_does(command: str) -> None:
    with pytest.raises(PlanError, match=r"I cannot .*FlexiFly finds things"):
        PLANNER.plan(command)


def test_a_job_verb_that_is_no_imperative_is_planned() -> None:
    assert _sig("ring me if the sink starts leaking") == ("surveillance:humidity:above_ambient",)
    assert _sig("where is my book") == ("id:camera:present",)
    assert _sig("text me the humidity in the bathroom") == ("state:humidity:measure",)  # a reading, told
    with pytest.raises(PlanError, match="call or message people"):
        PLANNER.plan("message my landlord")


def test_make_sure_is_a_watch_for_an_event_or_a_check_of_a_state() -> None:
    assert _sig("make sure the rice does not burn") == ("surveillance:pm25:above_ambient",)
    assert _sig("don't let the milk boil over") == ("surveillance:humidity:above_ambient",)
    assert _sig("make sure the hob is off") == ("state:temperature:above_ambient",)


def test_a_need_said_with_have_got_is_met() -> None:
    (leg,) = PLANNER.plan("I've got a migraine").legs
    assert leg.payload == "medicine"
    assert _sig("I have a migraine, where is it darkest") == ("id:light:minimum",)  # a request follows


def test_a_comma_between_two_requests_ends_a_clause() -> None:
    assert _sig("which room is coolest, put the snack there") == (
        "id:temperature:minimum",
        "actuation:actuator:deliver_to",
    )
    assert _sig("a dark, dry spot please") == ("id:light:minimum", "id:humidity:minimum")  # one phrase


def test_the_whole_space_named_is_no_thing_to_watch() -> None:
    plan = PLANNER.plan("watch over the apartment")
    assert plan.question is not None and plan.question.kind == "target"


def test_every_corpus_file_is_a_split_named_by_its_file() -> None:
    assert split_of("data/bench_phrasings.yaml") is None
    assert split_of("data/bench_phrasings_heldout2.yaml") == "held-out2"
    assert split_of("data/bench_phrasings_heldout7.yaml") == "held-out7"
    assert split_of("data/bench_phrasings_dev3.yaml") == "dev3"


def test_a_watched_reading_that_falls_is_watched_below_ambient() -> None:
    assert _sig("warn me if the humidity falls under 30") == ("surveillance:humidity:below_ambient",)
    assert _sig("warn me if the humidity climbs") == ("surveillance:humidity:above_ambient",)


def test_what_no_module_senses_beside_what_one_does_is_said_and_the_rest_planned() -> None:
    plan = PLANNER.plan("find me a silent and bright corner")
    assert signature(plan) == ("id:light:maximum",)
    assert any("sound" in note for note in plan.notes)
    with pytest.raises(PlanError, match="sound"):
        PLANNER.plan("find me a silent corner")  # nothing else asked: said plainly


def test_hurried_function_words_are_whole_words_only() -> None:
    from flexifly.assistant.planning.text import normalise

    assert normalise("wat is teh temp under ur desk") == "what is the temp under your desk"
    assert normalise("water the plants") == "water the plants"  # "wat" inside a word stays


def test_an_animal_said_to_need_something_gets_it() -> None:
    (leg,) = PLANNER.plan("the hamster seems starving").legs
    assert (leg.payload, [t.label for t in leg.targets]) == ("food", ["hamster"])
    (leg,) = PLANNER.plan("I think the rabbit is thirsty").legs
    assert (leg.payload, [t.label for t in leg.targets]) == ("water", ["rabbit"])
    assert _sig("is the rabbit thirsty?") != ("actuation:actuator:deliver_to",)  # a question is no request


def test_what_is_on_it_after_a_look_at_furniture_describes_that_furniture() -> None:
    plan = PLANNER.plan("have a look at the shelf and tell me what's on it")
    assert signature(plan) == ("state:camera:describe",) and not plan.needs_clarification
    assert [t.label for t in plan.legs[0].targets] == ["shelf"]


def test_a_persons_thing_is_the_thing() -> None:
    """ "my nephew's scooter": the scooter (the cameras cannot tell whose); "someone" stays a person."""
    (leg,) = PLANNER.plan("have you seen my nephew's scooter").legs
    assert [t.label for t in leg.targets] == ["scooter"]
    (leg,) = PLANNER.plan("is my niece in the garden room").legs
    assert leg.targets[0].label == "person"


@pytest.mark.parametrize(
    "command", ["keep an ear out for the dog", "stand guard over the hallway for ten minutes"]
)
def test_looking_after_said_other_ways_is_a_watch(command: str) -> None:
    assert PLANNER.plan(command).legs[0].task_class.value == "surveillance"


def test_emoji_among_words_are_the_words_they_stand_for_and_alone_are_no_words() -> None:
    (leg,) = PLANNER.plan("have you seen my 🎧?").legs
    assert leg.targets[0].label == "headphones"
    (leg,) = PLANNER.plan("bring me a 🍫 please").legs
    assert leg.payload == "snack"
    with pytest.raises(PlanError, match="no words"):
        PLANNER.plan("🎧🍫")
