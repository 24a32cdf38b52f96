"""What the simulator stages behind a command, and answers for places the question names."""

from __future__ import annotations

import math
from types import SimpleNamespace

from flexifly.assistant.analysis import Measured, pick_extreme
from flexifly.assistant.planning.rules import RulesPlanner
from flexifly.assistant.tasks import places
from flexifly.assistant.tasks.table import task_for
from flexifly.sim.session import open_session
from flexifly.world import World
from flexifly.world.generator import make_find_trial
from flexifly.world.plan import FloorPlan

PLANNER = RulesPlanner()


def test_only_seat_questions_stage_seat_trials_and_only_warmest_poison_the_kettle_trial() -> None:
    assert task_for(PLANNER.plan("where is the warmest place to sit?")) == "sit_temperature"
    assert task_for(PLANNER.plan("where is the brightest bench?")) is None  # not a seat: no seat truth
    assert task_for(PLANNER.plan("put poison in the warmest area")) == "poison_warmest"
    assert task_for(PLANNER.plan("put rat poison in the darkest corner")) is None
    assert task_for(PLANNER.plan("is my stove still on?")) == "stove"
    assert task_for(PLANNER.plan("is the oven on?")) == "stove"  # an oven is the floor plan's stove
    assert task_for(PLANNER.plan("is it hot in here?")) is None  # not about the stove: no stove truth
    assert (
        task_for(PLANNER.plan("bring the medicine to the sofa")) is None
    )  # the poison trial picks its own place
    assert task_for(PLANNER.plan("please bring me my medicine")) == "medicine"


def test_a_compound_place_delivers_to_its_kind() -> None:
    result = open_session("office", seed=2, stage=False).ask("deliver snacks to the kitchen table")
    assert result.status == "answered" and result.answer.startswith("Delivered the snack")
    table = next(f for f in World.load("office").scenario.furniture if f.kind == "table")
    loc = result.legs[0].locations[0]
    assert math.hypot(loc.x_m - table.center[0], loc.y_m - table.center[1]) < 1.5  # beside the table


def test_a_staged_sitting_trial_asks_the_way_the_command_does() -> None:
    for command, direction in (
        ("where is the coolest place to sit?", "min"),
        ("where is the warmest place to sit?", "max"),
    ):
        session = open_session("office", seed=1)
        session._stage(session.plan(command))
        assert session.stager.trial is not None and session.stager.trial.truth.direction == direction
    session = open_session("office", seed=1)
    session._stage(session.plan("where is the darkest place to sit?"))  # a lamp only adds light: none staged
    assert session.stager.trial is None


def test_a_space_that_cannot_stage_the_task_still_answers() -> None:
    result = open_session("lab", seed=1).ask(
        "is the stove on?"
    )  # the lab has no stove to stage a trial around
    assert result.status == "answered" and result.ground_truth is None


def test_a_find_trial_holds_the_only_one_of_its_kind() -> None:
    base = World.load("home").scenario
    assert any(o.cls == "remote" for o in base.objects)
    trial = make_find_trial("remote", 3, "home")
    remotes = [o for o in trial.world.scenario.objects if o.cls == "remote"]
    assert [o.id for o in remotes] == list(trial.truth.targets)


def test_corners_are_free_floor_in_each_room() -> None:
    world = World.load("office")
    ctx = SimpleNamespace(space=SimpleNamespace(plan=FloorPlan.from_scenario(world.scenario)))
    corners = places.room_corners(ctx)
    assert corners and all(p.label == "corner" and p.z_m == 0.0 for p in corners)
    for p in corners:
        assert not places.near_no_fly(ctx, p.x_m, p.y_m)
        assert not any(f.rect.contains(p.x_m, p.y_m) for f in world.scenario.furniture)
        room = world.scenario.room_of(p.x_m, p.y_m)
        assert room is not None
        x0, y0, x1, y1 = room.box
        dx, dy = min(abs(p.x_m - x0), abs(p.x_m - x1)), min(abs(p.y_m - y0), abs(p.y_m - y1))
        assert math.isclose(dx, places.CORNER_INSET_M) and math.isclose(dy, places.CORNER_INSET_M)


def test_a_runner_up_without_a_reading_gives_no_margin_to_print() -> None:
    ext = pick_extreme([Measured("a", 3.0, 0.1), Measured("b", -math.inf, math.inf)], maximum=True)
    assert ext.index == 0 and ext.margin_sigmas == math.inf
    ext = pick_extreme([Measured("a", 3.0, math.inf), Measured("b", 2.0, 0.1)], maximum=True)
    assert ext.margin_sigmas == 0.0  # an unsettled best is not ahead by any number of sigmas


def test_a_payload_the_station_does_not_hold_is_refused_before_any_flight() -> None:
    result = open_session("office", seed=3, stage=False).ask("put the plant in the brightest spot")
    assert result.status == "failed" and result.sim_time_s == 0.0
    assert "cannot deliver the plant" in result.answer and "medicine" in result.answer


def test_state_answers_use_the_state_asked_about() -> None:
    from flexifly.assistant.tasks.words import state_words

    assert state_words("stove", "on", True) == "The stove is ON"
    assert state_words("faucet", "running", False) == "The faucet is not running"
    assert state_words("stove", "food burning", False) == "No food burning at the stove"
    assert state_words("stove", "food burning", True) == "Food burning at the stove"


def test_a_slow_sensor_senses_the_likeliest_spots_one_battery_allows() -> None:
    session = open_session("office", seed=3, stage=False)
    result = session.ask("i need somewhere with fresh air")  # CO2: ~40 s to settle at each spot
    assert result.status == "answered" and "likeliest" in result.answer
    assert result.sim_time_s < 600.0  # was 3200 s: four packs and a 40-minute charge
    assert result.legs[0].candidates and all(c.value is not None for c in result.legs[0].candidates)
