"""State questions and watches by sight ("is there a cup on the table?", "tell me if a box appears")."""

from __future__ import annotations

import math

from flexifly.assistant.tasks.words import item_name
from flexifly.sim.session import open_session
from flexifly.world import World
from flexifly.world.generator import Trial, Truth
from flexifly.world.model import WorldObject


def test_is_there_a_thing_on_a_named_surface() -> None:
    world = World.load("office")
    cup = next(o for o in world.scenario.objects if o.cls == "cup" and o.on and o.on.startswith("table"))
    result = open_session("office", seed=3, stage=False).ask("is there a cup on the table?")
    (leg,) = result.legs
    assert result.status == "answered" and leg.state is True, leg.summary
    assert leg.summary.startswith("Yes") and leg.locations
    assert math.hypot(leg.locations[0].x_m - cup.at[0], leg.locations[0].y_m - cup.at[1]) < 0.5
    # the ceiling cameras alone answer too (a cup is small for them: yes or no, never a crash)
    camera = open_session("office", seed=3, stage=False).ask("is there a cup on the table?", system="camera")
    assert camera.status == "answered" and isinstance(camera.legs[0].state, bool)
    sensor = open_session("office", seed=3, stage=False).ask("is there a cup on the table?", system="sensor")
    assert sensor.legs[0].state is None and "cannot see" in sensor.legs[0].summary


def test_people_are_answered_from_the_cameras() -> None:
    result = open_session("office", seed=3, stage=False).ask("is anyone in the office?")
    (leg,) = result.legs
    assert leg.state is True and leg.locations and result.sim_time_s == 0.0  # no flight for a person


def test_a_watch_by_sight_reports_what_appears_after_it_started() -> None:
    sc = World.load("office").scenario
    desk = next(f for f in sc.furniture if f.id == "desk4")
    box = WorldObject(id="late_box", cls="box", at=desk.center, on=desk.id, appear_s=95.0)
    world = World(sc.model_copy(update={"objects": [*sc.objects, box]}))
    truth = Truth("watch_box", "tell me if a box appears", ("late_box",), (desk.center,), event_s=95.0)
    session = open_session("office", seed=3, trial=Trial(world=world, truth=truth, seed=3))
    result = session.ask(truth.command)
    (leg,) = result.legs
    assert leg.event_s is not None and 95.0 <= leg.event_s <= 95.0 + 2 * 30.0, leg.summary
    assert "not there before" in leg.summary and result.ground_truth and result.ground_truth["correct"]


def test_a_person_named_is_a_person_the_cameras_look_for() -> None:
    result = open_session("home", seed=1, stage=False).ask("where is bob?")  # bob sits on the home's sofa
    (leg,) = result.legs
    assert leg.summary.startswith("The cameras see 1 person:") and "cannot tell who" in leg.summary
    assert result.sim_time_s == 0.0 and leg.locations  # no surface search for a "bob"
    bob = next(h for h in World.load("home").scenario.people if h.id == "bob")
    assert math.hypot(leg.locations[0].x_m - bob.at[0], leg.locations[0].y_m - bob.at[1]) < 0.8


def test_people_in_a_room_or_on_a_seat() -> None:
    sc = World.load("home").scenario
    bob = next(h for h in sc.people if h.id == "bob")  # sitting on the living room's sofa
    assert sc.room_of(*bob.at).id == "living"

    def ask(command: str) -> tuple[bool | None, str]:
        result = open_session("home", seed=1, stage=False).ask(command)
        assert result.sim_time_s == 0.0  # the ceiling cameras answer
        return result.legs[0].state, result.answer

    assert ask("is anyone in the kitchen?") == (
        False,
        "No: nobody in the kitchen (the ceiling cameras look for people).",
    )
    assert ask("is anyone in the living room?")[0] is True
    state, said = ask("is the sofa free?")
    assert state is False and said.startswith("No: 1 person on sofa 1")  # the plan names its only sofa
    assert ask("is the armchair taken?")[0] is False
    state, said = ask("is anyone in the office?")
    assert state is None and said == "This space has no office."


def test_a_thing_on_a_named_item_is_looked_for_there_only() -> None:
    objects = {o.id: o for o in World.load("office").scenario.objects}
    assert objects["cup1"].on == "desk2" and objects["cup2"].on == "table1"
    yes = open_session("office", seed=3, stage=False).ask("is there a cup on desk 2?")
    (leg,) = yes.legs
    assert leg.state is True
    assert (
        math.hypot(leg.locations[0].x_m - objects["cup1"].at[0], leg.locations[0].y_m - objects["cup1"].at[1])
        < 0.5
    )
    no = open_session("office", seed=3, stage=False).ask(
        "is there a cup on desk 4?"
    )  # the table's cup is not on it
    assert no.legs[0].state is False and all(
        c.label.startswith("search:desk4") for c in no.legs[0].candidates
    )


def test_free_and_taken_seats_are_counted_from_the_cameras() -> None:
    sc = World.load("office").scenario
    alice = next(h for h in sc.people if h.id == "alice")
    chairs = [f for f in sc.furniture if f.kind == "chair"]
    sat_on = [f for f in chairs if f.rect.contains(*alice.at) or math.dist(f.center, alice.at) < 0.5]
    assert len(sat_on) == 1

    def ask(command: str) -> tuple[bool | None, str, list[str]]:
        result = open_session("office", seed=3, stage=False).ask(command)
        assert result.sim_time_s == 0.0
        leg = result.legs[0]
        return leg.state, leg.summary, [loc.label for loc in leg.locations]

    state, said, free = ask("how many desks are free?")
    assert state is True and said.startswith("5 of the 6 desks are free")  # a count: no "Yes:" before it
    state, said, taken = ask("are any chairs taken?")
    assert (
        state is True
        and taken == [item_name(sat_on[0])]
        and said.startswith("Yes: 1 of the 8 chairs is taken")
    )
    state, said, free = ask(
        "is there a free seat?"
    )  # chairs and the sofa; the office has no armchair or stool
    assert state is True and item_name(sat_on[0]) not in free and "seats are free" in said


def test_numbered_items_and_fenced_off_things_in_the_lab() -> None:
    session = open_session("lab", seed=0, stage=False)
    at_bench = session.ask("is anyone at bench 2?")  # an item by its number, not a kind: was "no bench 2"
    assert at_bench.legs[0].state is False and "nobody at bench 2" in at_bench.answer
    census = session.ask("how many benches are free?").answer  # carol sits on the stool at bench 3
    assert census.startswith("2 of the 3 benches are free: bench 1 (2.5, 2.0) m, bench 2 (2.5, 5.0) m")
    carol = session.ask(
        "is anyone at bench 3?"
    )  # on the stool in front of it (was "nobody": 0.5 m off the top)
    assert carol.legs[0].state is True and carol.answer.startswith("Yes: 1 person at bench 3")
    printer = session.ask("is the 3D printer on?")  # its class is what one calls it; it sits in a no-fly zone
    assert printer.legs[0].status == "failed" and printer.sim_time_s == 0.0
    assert "inside the no-fly zone printer zone" in printer.answer


def test_the_plural_of_a_thing_finds_every_one() -> None:
    """ "where are my laptops?": the search goes on past the first (the office has laptops on desk 1 and desk 5)."""
    sc = World.load("office").scenario
    laptops = {o.on for o in sc.objects if o.cls == "laptop"}
    assert laptops == {"desk1", "desk5"}
    result = open_session("office", seed=0, stage=False).ask("where are my laptops?")
    leg = result.legs[0]
    # both laptops, so the search went on past the first; on the honest twin (issue 21) the close-up detector
    # also confirms hallucinated boxes as confidently as true ones (two more here): FlexiFly's precision is its own issue
    assert len(leg.locations) >= 2, result.answer
    assert (
        result.answer.startswith("Your laptops are on desk ")
        and "desk 1" in result.answer
        and "desk 5" in result.answer
    )
