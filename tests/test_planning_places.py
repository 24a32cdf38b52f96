"""Names from the person's own space, read against the floor plan the planner is given."""

from __future__ import annotations

from flexifly.assistant.planning import FloorItem, create_planner, floor_items, resolve
from flexifly.assistant.planning.plan import TaskClass
from flexifly.world.world import World

ITEMS = [
    FloorItem("anna_desk", "desk", 1.0, 1.0),
    FloorItem("desk2", "desk", 3.0, 1.0),
    FloorItem("chair1", "chair", 1.0, 5.0),
    FloorItem("chair2", "chair", 5.0, 5.0),
    FloorItem("chair3", "chair", 5.2, 5.1),
    FloorItem("sofa1", "sofa", 5.1, 4.0),
    FloorItem("lounge_window_1", "window", 0.0, 5.0),
]


def planner():  # type: ignore[no-untyped-def]
    return create_planner("rules://?embeddings=off", floor=ITEMS)


def test_a_name_in_the_floor_plan_is_that_item() -> None:
    plan = planner().plan("is my phone on Anna's desk?")
    (leg,) = plan.legs
    assert [t.label for t in leg.targets] == ["phone", "anna desk"] and not plan.needs_clarification
    assert plan.command == "is my phone on Anna's desk?"
    # without the floor plan "Anna" is a person, and the desk every desk
    plain = create_planner("rules://?embeddings=off").plan("is my phone on Anna's desk?")
    assert "anna desk" not in {t.label for leg in plain.legs for t in leg.targets}


def test_a_kind_told_by_what_it_is_near_is_the_nearest_item() -> None:
    (leg,) = planner().plan("bring my pills to the comfy chair by the window").legs
    assert leg.task_class is TaskClass.ACTUATION and [t.label for t in leg.targets] == ["chair 1"]
    assert leg.payload == "medicine"


def test_two_items_that_fit_as_well_are_asked_about() -> None:
    plan = planner().plan("is the chair next to the sofa taken?")
    q = plan.question
    assert q is not None and q.kind == "target" and q.text == "Which chair do you mean?"
    assert [o.text.split(" (")[0] for o in q.options] == ["chair 2", "chair 3"]
    done = resolve(plan, ["2"])
    assert [t.label for t in done.legs[0].targets] == ["person", "chair 3"] and not done.needs_clarification
    delivery = planner().plan("bring a snack to the chair next to the sofa")
    assert delivery.question is not None and delivery.question.kind == "spot"
    done = resolve(delivery, ["chair 2"])
    assert done.legs[0].destination is not None and done.legs[0].destination.label == "chair 2"


def test_a_plain_kind_is_every_item_of_it() -> None:
    (leg,) = planner().plan("which chair is the warmest?").legs
    assert [t.label for t in leg.targets] == ["chair"]


def test_floor_items_come_from_a_floor_plan_with_its_windows() -> None:
    world = World.load("home")
    items = floor_items(world.scenario.furniture, world.scenario.rooms)
    assert {i.kind for i in items} >= {"window", "door"}
    assert len([i for i in items if i.kind not in ("window", "door")]) == len(world.scenario.furniture)
    windows = [i for i in items if i.kind == "window"]
    for w in windows:  # a window is on its room's wall
        room = next(r for r in world.scenario.rooms if w.id.startswith(r.id))
        x0, y0, x1, y1 = room.box
        assert min(abs(w.x_m - x0), abs(w.x_m - x1), abs(w.y_m - y0), abs(w.y_m - y1)) < 1e-9


def test_a_session_plans_with_its_own_floor_plan_and_replans_answers_with_its_planner() -> None:
    """Session hands the planner its space's items: "the chair next to the desk" is that chair (the home's desk
    has one chair beside it), and the planner that asked re-plans a free-text answer (it knows the floor too)."""
    from flexifly.sim.session import open_session

    session = open_session("home", seed=1)
    (leg,) = session.plan("is the chair next to the desk free?").legs
    assert [t.label for t in leg.targets] == ["person", "chair 3"]
    plain = create_planner("rules://?embeddings=off").plan("is the chair next to the desk free?")
    assert "chair 3" not in {t.label for t in plain.legs[0].targets}  # the rules alone: every chair
    answered = session.plan("help me find my bits", ["my book on the chair next to the desk"])
    assert {t.label for t in answered.legs[0].targets} >= {"book", "chair 3"}


def test_a_kind_the_lexicon_does_not_know_is_a_place_of_the_floor_plan() -> None:
    """A floor plan's own kinds ("ottoman", "recliner") are places like a chair is; without the floor plan the
    rules do not know them."""
    items = [
        FloorItem("ottoman1", "ottoman", 5.0, 5.0),
        FloorItem("recliner1", "recliner", 3.0, 1.0),
        FloorItem("recliner2", "recliner", 8.0, 8.0),
        FloorItem("west_window_1", "window", 0.0, 1.0),
    ]
    floored = create_planner("rules://?embeddings=off", floor=items)
    (leg,) = floored.plan("how warm is it next to the ottoman").legs
    assert leg.decision is not None and [t.label for t in leg.targets] == [
        "ottoman 1"
    ]  # the plan's one ottoman
    (leg,) = floored.plan("is the recliner by the window free?").legs
    assert [t.label for t in leg.targets] == ["person", "recliner 1"]
    assert "flooritem" not in floored.plan("what's on the ottoman?").model_dump_json()
    (plain,) = create_planner("rules://?embeddings=off").plan("how warm is it next to the ottoman").legs
    assert "ottoman" not in {t.label for t in plain.targets}


def test_an_owner_in_an_id_is_said_with_an_apostrophe() -> None:
    """``dads_armchair`` is "Dad's armchair" (an id has no apostrophe); "desks" of ``desks_row`` stays a word."""
    items = [FloorItem("dads_armchair", "armchair", 1.0, 1.0), FloorItem("armchair2", "armchair", 6.0, 6.0)]
    floored = create_planner("rules://?embeddings=off", floor=items)
    (leg,) = floored.plan("is Dad's armchair free?").legs
    assert [t.label for t in leg.targets] == ["person", "dads armchair"]
    (leg,) = floored.plan("bring my pills to dads armchair").legs
    assert [t.label for t in leg.targets] == ["dads armchair"]


def test_a_kind_said_as_one_item_is_the_plans_only_one_or_asked_about() -> None:
    """ "the sofa" with one sofa in the plan is that sofa; "the chair" of three, in a camera check, is asked about;
    a comparison ("which chair is the warmest?") and "the chairs" stay every chair."""
    (leg,) = planner().plan("put a biscuit on the sofa").legs
    assert [t.label for t in leg.targets] == ["sofa 1"]
    (leg,) = planner().plan("how bright is it by my sofa?").legs
    assert [t.label for t in leg.targets] == ["sofa 1"]
    plan = planner().plan("is anybody on the chair?")
    q = plan.question
    assert q is not None and q.kind == "target" and q.text == "Which chair do you mean?"
    assert [o.text.split(" (")[0] for o in q.options] == ["chair 1", "chair 2", "chair 3"]
    done = resolve(plan, ["3"])
    assert [t.label for t in done.legs[0].targets] == ["person", "chair 3"] and not done.needs_clarification
    assert not planner().plan("are the chairs free?").needs_clarification
    (leg,) = planner().plan("which desk is the brightest?").legs
    assert [t.label for t in leg.targets] == ["desk"]
    # without a floor plan a kind is a kind
    (leg,) = create_planner("rules://?embeddings=off").plan("put a biscuit on the sofa").legs
    assert [t.label for t in leg.targets] == ["sofa"]
