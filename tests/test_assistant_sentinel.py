"""The docked drone's sentinel: which rooms' air reaches the station, and a rise of the air at the pad (real
simulated drone and station) alarms while the pad's own noise does not."""

from __future__ import annotations

from flexifly.assistant.perception import Place
from flexifly.assistant.tasks.sentinel import PadSentinel, shares_air, station_shares_air
from flexifly.assistant.tasks.watch import plan_vouched
from flexifly.drone.modules import module_for_quantity
from flexifly.sim.session import open_session
from flexifly.world.generator import make_trial
from flexifly.world.model import Opening, Room
from flexifly.world.quantities import Quantity


def test_rooms_share_air_through_a_door_in_the_wall_between_them() -> None:
    west = Room(id="west", box=(0.0, 0.0, 4.0, 4.0), doors=[Opening(wall="east", from_m=1.0, to_m=2.0)])
    east = Room(id="east", box=(4.0, 0.0, 8.0, 4.0))
    north = Room(id="north", box=(0.0, 4.0, 8.0, 6.0), doors=[Opening(wall="south", from_m=6.0, to_m=7.0)])
    assert shares_air(west, east) and shares_air(east, west)  # the door is on west's side
    assert shares_air(north, east)  # north's south door opens at x 6-7, over east's north wall
    assert not shares_air(north, west)  # they share a wall, but its door is east of west's stretch of it
    assert shares_air(west, west)
    corner = Room(id="corner", box=(8.0, 4.0, 10.0, 6.0), doors=[Opening(wall="south", from_m=8.5, to_m=9.5)])
    assert not shares_air(corner, east)  # they meet at a corner only


def test_the_station_shares_air_with_the_kitchen_but_not_the_living_room() -> None:
    session = open_session("home", seed=1)
    plan = session.space.plan
    stove = next(f for f in plan.furniture if f.kind == "stove")
    table = next(f for f in plan.furniture if f.id == "table1")
    assert plan.room_of(*stove.center).id == "kitchen"  # type: ignore[union-attr]
    assert station_shares_air(plan, *stove.center)
    assert plan.room_of(*table.center).id == "living"  # type: ignore[union-attr]
    assert not station_shares_air(plan, *table.center)


def test_the_pad_sentinel_alarms_when_smoke_reaches_the_pad_and_not_before() -> None:
    """A real PM2.5 module on the docked simulated drone: no alarm in the minute before the food burns, an alarm
    within 30 s after it (the office's station is in the stove's room)."""
    trial = make_trial("food_burning", 7, "office", "natural", True)
    t_event = trial.truth.event_s
    assert t_event is not None
    session = open_session("office", seed=1, trial=trial)
    drone, station = session.space.drone, session.space.station
    station.dock(drone)
    assert station.begin_swap(drone, module_for_quantity(Quantity.PM25).name, None).result().ok
    drone.wait(max(drone.carrier.ready_at_s(Quantity.PM25) - drone.clock.now_s(), 0.0))
    sentinel = PadSentinel(Quantity.PM25, 35.0)
    sentinel.arm(drone.clock.now_s(), 0.0)
    assert t_event > drone.clock.now_s() + 30.0  # the baseline window closes before the event
    alarms = []
    while drone.clock.now_s() < t_event + 30.0:
        drone.wait(5.0)
        if sentinel.rise(drone.carrier, drone.clock.now_s()) is not None:
            alarms.append(drone.clock.now_s())
    assert sentinel.ready and sentinel.alarm_margin() >= 3.5
    assert alarms and all(t >= t_event for t in alarms)


def test_a_watch_keeps_the_plans_fixtures_and_movable_finds_only() -> None:
    """The floor plan lists the stove: a camera 'oven' elsewhere is left out (the plan calls an oven a stove), a
    pan the cameras see stays; with no plan item among the places every find stays."""
    stove = Place("stove", 6.6, 0.3, 0.9, 0.5, (0, 0, 0, 0), from_detector=False)
    oven = Place("oven", 1.9, 3.9, 0.9, 0.4, (1, 1, 5, 5))
    pan = Place("pan", 3.0, 2.0, 0.75, 0.6, (1, 1, 5, 5))
    assert plan_vouched([stove, oven, pan]) == [stove, pan]
    assert plan_vouched([oven, pan]) == [oven, pan]
