"""Commands that name nothing to find, check or watch ask what they are about; the answer completes the leg."""

from __future__ import annotations

import pytest
from pydantic import ValidationError

from flexifly.assistant.planning.clarify import resolve
from flexifly.assistant.planning.plan import (
    ClarificationError,
    Modality,
    Option,
    Question,
    TargetKind,
    TaskClass,
)
from flexifly.assistant.planning.rules import RulesPlanner
from flexifly.bench.tasks import answer_question, trial_seed
from flexifly.world.generator import VAGUE_WATCH_COMMANDS, make_trial

PLANNER = RulesPlanner()


@pytest.mark.parametrize(
    ("command", "task", "text"),
    [
        ("I lost something", TaskClass.ID, "What should I look for?"),
        ("help me find my stuff", TaskClass.ID, "What should I look for?"),  # was a search for "help"
        ("can you find it", TaskClass.ID, "What should I look for?"),
        ("where is the", TaskClass.ID, "What should I look for?"),  # was an error
        ("is it on?", TaskClass.STATE, "What should I check?"),
        (
            "keep an eye on the lab",
            TaskClass.SURVEILLANCE,
            "What should I watch for?",
        ),  # was a watch for "lab"
        ("tell me if anything happens", TaskClass.SURVEILLANCE, "What should I watch for?"),
        (
            "let me know if something goes wrong in the lab",
            TaskClass.SURVEILLANCE,
            "What should I watch for?",
        ),
    ],
)
def test_a_command_naming_nothing_asks_what_it_is_about(command: str, task: TaskClass, text: str) -> None:
    plan = PLANNER.plan(command)
    assert len(plan.legs) == 1 and plan.legs[0].pending and plan.legs[0].task_class is task
    q = plan.question
    assert q is not None and q.kind == "target" and q.leg == 0 and q.text == text
    assert len(q.options) >= 4
    for o in q.options:
        assert o.leg is not None and not o.leg.pending and o.leg.task_class is task


def test_concrete_commands_are_not_asked_about() -> None:
    for command in ("where is my passport?", "tell me if any chemicals spill", "is my stove still on?"):
        assert not PLANNER.plan(command).needs_clarification, command
    plan = PLANNER.plan("keep an eye on things for 20 minutes")  # not a watch for "minutes"
    assert plan.question is not None and plan.question.kind == "target"
    assert plan.legs[0].watch_s == 1200.0


@pytest.mark.parametrize(
    ("command", "answer", "modality", "label"),
    [
        ("I lost something", "2", Modality.CAMERA, "keys"),
        ("I lost something", "the second", Modality.CAMERA, "keys"),
        ("help me find my stuff", "my glasses", Modality.CAMERA, "glasses"),
        ("I lost something", "my passport", Modality.CAMERA, "passport"),
        ("is it on?", "the stove", Modality.TEMPERATURE, "stove"),
        ("tell me if anything happens", "smoke", Modality.PM25, "stove"),
        ("tell me if anything happens", "let me know when my food is burning", Modality.PM25, "stove"),
        ("keep an eye on the lab", "if any chemicals spill", Modality.ALCOHOL, "bench"),
    ],
)
def test_answers_make_the_leg(command: str, answer: str, modality: Modality, label: str) -> None:
    plan = resolve(PLANNER.plan(command), [answer])
    assert not plan.needs_clarification
    leg = plan.legs[0]
    assert leg.modality is modality and label in [t.label for t in leg.targets]


def test_the_watch_keeps_its_length_and_bad_answers_say_what_is_possible() -> None:
    plan = resolve(PLANNER.plan("keep an eye on things for 20 minutes"), ["a water leak"])
    assert plan.legs[0].event == "water leak" and plan.legs[0].watch_s == 1200.0
    for bad, needle in (("9", "no option 9"), ("   ", "empty answer")):
        with pytest.raises(ClarificationError, match=needle):
            resolve(PLANNER.plan("I lost something"), [bad])
    with pytest.raises(ClarificationError, match="choose one of: 1\\) food burning"):
        resolve(PLANNER.plan("tell me if anything happens"), ["anything really"])  # vague again


def test_question_ids_follow_merged_legs() -> None:
    plan = PLANNER.plan("watch the pan and tell me if there is smoke and keep an eye on things")
    assert [leg.pending for leg in plan.legs] == [False, True]  # the two PM2.5 watches are one
    assert plan.question is not None and plan.question.leg == 1


def test_target_questions_carry_complete_legs_only() -> None:
    good = PLANNER.plan("I lost something").question
    assert good is not None
    pending = PLANNER.plan("I lost something").legs[0]
    with pytest.raises(ValidationError, match="complete"):
        Option(number=1, text="x", leg=pending)
    crit = PLANNER.plan("where is a good place to sit?").question
    assert crit is not None
    with pytest.raises(ValidationError, match="only target options"):
        Question(kind="target", leg=0, text="?", options=crit.options)


def test_vague_watch_commands_in_the_bench_are_answered_with_what_was_meant() -> None:
    vague = 0
    for task in ("food_burning", "chemical_spill"):
        for i in range(10):
            truth = make_trial(task, trial_seed(0, task, i), "office").truth
            plan = PLANNER.plan(truth.command)
            if truth.command not in VAGUE_WATCH_COMMANDS:
                assert not plan.needs_clarification and truth.meant == ""
                continue
            vague += 1
            q = plan.question
            assert q is not None and q.kind == "target"
            leg = resolve(plan, [answer_question(q.model_dump(mode="json"), truth)]).legs[0]
            meant = PLANNER.plan(truth.meant).legs[0]
            assert (leg.modality, leg.event, leg.targets) == (meant.modality, meant.event, meant.targets)
    assert 4 <= vague <= 16  # about half of 20


@pytest.mark.parametrize(
    ("command", "label", "decision"),
    [
        ("tell me if a box appears", "box", "present"),  # was a watch for "box appears"
        ("let me know when my cat shows up", "cat", "present"),
        ("tell me if my laptop disappears", "laptop", "absent"),
        ("is my phone gone?", "phone", "absent"),
    ],
)
def test_coming_and_going_are_not_part_of_the_name(command: str, label: str, decision: str) -> None:
    (leg,) = PLANNER.plan(command).legs
    assert (
        leg.modality is Modality.CAMERA and leg.targets[0].label == label and leg.decision.value == decision
    )


def test_a_room_named_as_a_place_is_its_fixtures() -> None:
    (leg,) = PLANNER.plan("is there smoke in the kitchen?").legs
    assert leg.modality is Modality.PM25 and [t.label for t in leg.targets] == ["stove", "counter", "sink"]
    (leg,) = PLANNER.plan("deliver snacks to the kitchen table").legs
    assert [t.label for t in leg.targets] == ["kitchen table"]  # a compound stays one place


def test_names_of_the_spaces_people_are_people() -> None:
    planner = RulesPlanner(people=["alice", "person_0"])
    (leg,) = planner.plan("where is Alice?").legs
    assert leg.targets[0].label == "person"
    (leg,) = PLANNER.plan("where is alice?").legs  # a planner that knows no names: a thing called alice
    assert leg.targets[0].label == "alice"


@pytest.mark.parametrize(
    "command",
    ["where is Bob?", "have you seen Carol?", "where is my wife?", "find mum", "is my boss in the kitchen?"],
)
def test_capitalised_names_and_relations_are_people(command: str) -> None:
    leg = PLANNER.plan(command).legs[0]
    assert leg.targets[0].kind is TargetKind.PERSON and leg.targets[0].label == "person"


@pytest.mark.parametrize(
    ("command", "label"),
    [
        ("where is the Dyson fan?", "dyson fan"),  # a determiner: a brand, not a name
        ("where did I leave my Kindle?", "kindle"),
        ("find Bob's keys", "keys"),  # a name's thing is the thing
        ("Stapler, where is it?", "stapler"),  # a sentence's first word is capitalised anyway
    ],
)
def test_capitalised_things_stay_things(command: str, label: str) -> None:
    leg = PLANNER.plan(command).legs[0]
    assert leg.targets[0].kind is TargetKind.OBJECT and leg.targets[0].label == label
