"""Deliveries when perception falls short: nobody seen waving -> ask (a place is a valid answer); a person by a
no-fly zone still gets the payload beside them."""

from __future__ import annotations

import math

import pytest

from flexifly.assistant.planning.clarify import ClarificationError, resolve, spot_question
from flexifly.assistant.planning.rules import RulesPlanner
from flexifly.sim.session import open_session
from flexifly.world.generator import Trial, make_trial
from flexifly.world.world import World


def test_a_place_answers_a_spot_question_and_one_spot_needs_a_reason() -> None:
    with pytest.raises(ClarificationError, match="two"):
        spot_question(0, [("person", 1.0, 2.0)])
    with pytest.raises(ClarificationError, match="one"):
        spot_question(0, [], text="Who?")
    q = spot_question(0, [("person 1", 1.0, 2.0)], text="I see nobody waving. Who should I bring it to?")
    assert len(q.options) == 1 and "nobody waving" in q.text
    plan = RulesPlanner().plan("bring me my medicine")
    asked = plan.model_copy(update={"clarifications": [q]})
    for answer in ("x 3.2, y 4.5", "3.2, 4.5 m", "(3.2 4.5)", "at 3.2 4.5"):
        dest = resolve(asked, [answer]).legs[0].destination
        assert dest is not None and (dest.x_m, dest.y_m) == (3.2, 4.5), answer
    assert resolve(asked, ["1"]).legs[0].destination.x_m == 1.0


def test_nobody_seen_waving_asks_and_the_answer_is_delivered_to() -> None:
    staged = make_trial("medicine", 1355398083, "office")
    # the person who asked forgot to wave: the cameras see people, nobody waving
    sc = staged.world.scenario
    people = [p.model_copy(update={"posture": "standing"}) for p in sc.people]
    trial = Trial(World(sc.model_copy(update={"people": people})), staged.truth, staged.seed)
    tx, ty = trial.truth.target_xy_m[0]
    first = open_session("office", seed=1355398083, trial=trial).ask(trial.truth.command)
    assert first.status == "needs_clarification" and "nobody waving" in first.answer
    assert first.question["options"], "the people the cameras see are offered"
    assert all(o["text"].startswith(("the person ", "person ")) for o in first.question["options"])
    again = open_session("office", seed=1355398083, trial=trial).ask(
        trial.truth.command, [f"x {tx:.2f}, y {ty:.2f}"]
    )
    assert again.status == "answered" and again.ground_truth["correct"], again.answer


def test_the_people_offered_are_named_by_where_they_are() -> None:
    result = open_session("home", seed=0, stage=False).ask(
        "bring me my medicine"
    )  # bob sits on the sofa, not waving
    assert result.status == "needs_clarification"
    # named by the sofa; the point is the best-scored box's (scores are drawn since issue 21: 1.94 m, was 2.00 m)
    assert result.question["options"][0]["text"].startswith("the person on the sofa (x ")


def test_a_person_beside_a_no_fly_zone_gets_the_payload_beside_them() -> None:
    trial = make_trial("medicine_snack", 2070745913, "office")  # the person stands 0.3 m from the shelf zone
    session = open_session("office", seed=2070745913, trial=trial)
    result = session.ask(trial.truth.command)
    assert result.ground_truth["correct"], result.answer
    (tx, ty) = trial.truth.legs[0].target_xy_m[0]
    for leg in result.legs:
        loc = leg.locations[0]
        assert math.hypot(loc.x_m - tx, loc.y_m - ty) <= 0.6


@pytest.mark.xfail(
    strict=False,
    reason="on the honest twin (issue 21: perception, scenes) this seed's crops and boxes give no candidate on the kitchen counter, so FlexiFly "
    "senses a bench and a shelf and never the counter (issue 23: sense the surfaces the hints miss)",
)
def test_two_kettles_on_one_counter_are_both_sensed_and_the_boiling_one_wins() -> None:
    """A cold kettle beside the boiling one on the kitchen counter: each visible hint on a surface is a sensing
    point, so the warmest area is the counter, not a sunlit bench elsewhere."""
    from flexifly.sim.session import open_session
    from flexifly.world.generator import make_trial

    trial = make_trial("poison_warmest", 260946871, "office")
    session = open_session("office", seed=1, trial=trial)
    result = session.ask(trial.truth.command)
    assert result.ground_truth is not None and result.ground_truth["correct"], [
        leg.summary for leg in result.legs
    ]
    sensed = [c for c in result.legs[0].candidates if c.label == "counter"]
    assert len(sensed) >= 2


def test_a_name_nobody_knows_asks_among_the_people_seen() -> None:
    # the office has no "bob" (its people have other names) and no place of that name
    assert all(h.id != "bob" for h in World.load("office").scenario.people)
    first = open_session("office", seed=0, stage=False).ask("bring snacks to bob")
    assert first.status == "needs_clarification" and "cannot find 'bob'" in first.answer
    person = first.question["options"][0]
    done = open_session("office", seed=0, stage=False).ask("bring snacks to bob", ["1"])
    assert done.status == "answered" and done.sim_time_s > 0
    drop = done.legs[0].locations[0]
    assert math.hypot(drop.x_m - person["spot"]["x_m"], drop.y_m - person["spot"]["y_m"]) < 0.5


def test_watering_is_a_water_delivery_the_station_may_not_hold() -> None:
    planner = RulesPlanner()
    (leg,) = planner.plan("water the plants").legs
    assert (leg.payload, [t.label for t in leg.targets]) == ("water", ["plant"])
    sense, act = planner.plan("find a bright spot for my plant and water it").legs
    assert act.payload == "water" and act.deliver_to_leg == 0 and sense.modality.value == "light"
    assert planner.plan("tell me if water leaks").legs[0].task_class.value == "surveillance"
    # the built-in home's actuator modules hold medicine and snacks: said before anything flies
    result = open_session("home", seed=0, stage=False).ask("water the plants")
    assert result.status == "failed" and "cannot deliver the water" in result.answer
    assert result.sim_time_s == 0.0


def test_a_rack_slot_can_say_what_its_actuator_holds(tmp_path) -> None:  # type: ignore[no-untyped-def]
    """``actuator:water`` in the floor plan's rack: the station holds water now, so watering flies (the built-in
    home's unnamed actuators hold medicine and snacks, and it was refused above); the hatch drops the water."""
    from flexifly.world.scenario import builtin_path

    text = builtin_path("home").read_text()
    assert "slots: [camera, temp_moisture, light, pm25, alcohol, actuator, actuator]" in text
    plan = tmp_path / "home_with_water.yaml"
    plan.write_text(text.replace("alcohol, actuator, actuator]", "alcohol, 'actuator:water', actuator]"))
    session = open_session(str(plan), seed=0, stage=False)
    assert [s.payload for s in session.space.station.rack() if s.module == "actuator"] == [
        "water",
        "medicine",
    ]
    result = session.ask("water the plants")
    assert "cannot deliver the water" not in result.answer
    assert result.status == "answered" and "water" in result.answer, result.answer
    assert len(session.space.drone.carrier.drops_true_xy) == 1 and session.space.drone.carrier.payload is None
