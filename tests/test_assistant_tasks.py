"""The table of task handlers: it dispatches the legs, joins the sensing legs, picks the staged trial and describes
the tasks to the language-model planner; a new task class is one module and one row (docs/architecture.md)."""

from __future__ import annotations

import pytest

from flexifly.assistant.planning.llm_planner import system_prompt
from flexifly.assistant.planning.plan import PlanError, TaskClass
from flexifly.assistant.planning.rules import RulesPlanner
from flexifly.assistant.result import LegOutcome, Location
from flexifly.assistant.tasks import table
from flexifly.assistant.tasks.context import Job, LegContext, leg_outcome, location
from flexifly.assistant.tasks.systems import BySystem
from flexifly.assistant.tasks.words import count_of
from flexifly.sim.session import open_session
from flexifly.world import World

PLANNER = RulesPlanner()


# -- the worked example of docs/architecture.md: a "count the people" task class -------------------------------------
class CamerasCount:
    """The systems with ceiling cameras count the people they see."""

    def people(self, ctx: LegContext) -> list[Location]:
        return [location(p, p.score) for p in ctx.look(["person"], big=True)]


class NoCameras:
    """The static sensor network sees nobody."""

    def people(self, ctx: LegContext) -> list[Location]:
        return []


def run_count(ctx: LegContext, job: Job, how: CamerasCount | NoCameras) -> list[LegOutcome]:
    seen = how.people(ctx)
    summary = f"I count {count_of(len(seen), 'person', 'people')}."
    return [leg_outcome(job.index, "id", "camera", "done", summary=summary, locations=seen)]


COUNT = table.TaskHandler(
    "count",
    TaskClass.ID,
    "count the people the cameras see",
    lambda leg: leg.text.lower().startswith("how many") and leg.targets[0].label == "person",
    run_count,
    BySystem(flexifly=CamerasCount(), camera=CamerasCount(), arck=CamerasCount(), sensor=NoCameras()),
)


def test_a_row_added_to_the_table_runs_its_legs() -> None:
    command = "how many people are in the office?"
    counted = open_session("office", seed=0, stage=False, tasks=(COUNT, *table.TASKS)).ask(command)
    people = [h.at for h in World.load("office").scenario.people]
    assert counted.status == "answered"
    assert counted.answer == f"I count {count_of(len(people), 'person', 'people')}."
    assert len(counted.locations) == len(people) == 1  # alice, sitting at her desk
    assert (
        abs(counted.locations[0].x_m - people[0][0]) < 0.5
        and abs(counted.locations[0].y_m - people[0][1]) < 0.5
    )
    # the sensor baseline gets the row's other strategy; the default table runs the same leg as a find
    blind = open_session("office", seed=0, stage=False, tasks=(COUNT, *table.TASKS)).ask(
        command, system="sensor"
    )
    assert blind.answer == "I count 0 people."
    found = open_session("office", seed=0, stage=False).ask(command)
    assert found.answer.startswith("The cameras see 1 person")


def test_the_first_row_that_takes_a_leg_runs_it() -> None:
    names = {
        "where is my phone?": "find",
        "where is the warmest place to sit?": "sense",
        "which room is the brightest?": "rooms",
        "is my stove still on?": "state",
        "is there a cup on the table?": "state",
        "how warm is the kitchen?": "measure",
        "what's on my desk?": "describe",
        "let me know if any chemicals spill": "watch",
        "bring me my medicine": "deliver",
    }
    for command, name in names.items():
        leg = PLANNER.plan(command).legs[0]
        assert table.handler_for(leg).name == name, command
    with pytest.raises(PlanError, match="no task handler takes"):
        table.handler_for(PLANNER.plan("where is my phone?").legs[0], tasks=())


def test_rows_join_the_legs_read_in_one_flight() -> None:
    two = list(PLANNER.plan("where is the most humid and brightest spot?").legs)
    assert len(two) == 2 and table.group_end(two, 0) == 1  # one flight reads both criteria
    then = list(PLANNER.plan("put poison in the warmest area").legs)
    assert table.group_end(then, 0) == 0 and table.handler_for(then[1]).name == "deliver"


def test_the_planner_is_told_the_tasks_the_table_runs() -> None:
    prompt = system_prompt()
    for row in table.TASKS:
        assert row.description in prompt, row.name
    assert prompt.count('- "') == len({row.task_class for row in table.TASKS})  # one line per task class
