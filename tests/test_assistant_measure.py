"""Readings on request: "how warm is the kitchen?", "check the air quality", "what's the humidity at my desk?"."""

from __future__ import annotations

import numpy as np
import pytest

from flexifly.assistant.result import LegOutcome
from flexifly.assistant.session import Session
from flexifly.assistant.tasks.measure import (
    FURNITURE_CLEARANCE_M,
    ROOM_SENSE_HEIGHT_M,
    _guide,
    area_points,
)
from flexifly.assistant.tasks.places import room_matches
from flexifly.mission.layouts import PAD_CLEARANCE_M
from flexifly.sim.session import open_session
from flexifly.world import World
from flexifly.world.quantities import Quantity

# what the drone's parts read against the field at the same point and time (SHT3x +-0.2 °C / +-2 % RH, BH1750
# +-20 %, SCD4x +-(40 ppm + 5 %), settling noise included)
TOLERANCE = {Quantity.TEMPERATURE: 0.5, Quantity.HUMIDITY: 2.0, Quantity.CO2: 60.0}


def _check_against_truth(session: Session, leg: LegOutcome) -> int:
    q = Quantity(leg.modality)
    world = session.stager.world
    checked = 0
    for c in leg.candidates:
        assert c.value is not None and c.series, c
        true = world.sample(q, np.array([[c.x_m, c.y_m, c.z_m]]), c.series[-1].t_s)[0]
        assert abs(c.value - true) <= TOLERANCE[q], (c.label, c.value, true)
        checked += 1
    assert leg.value == pytest.approx(np.mean([c.value for c in leg.candidates]))
    return checked


def test_a_room_is_measured_across_its_air_and_the_answer_is_the_reading() -> None:
    session = open_session("home", seed=2, stage=False)
    result = session.ask("what is the temperature in the kitchen and the living room?")
    (leg,) = result.legs
    assert result.status == "answered" and leg.status == "done"
    assert leg.summary.startswith("Temperature in the kitchen: ") and "in the living room: " in leg.summary
    assert (
        _check_against_truth(session, leg) == 3
    )  # the 6 x 4.5 m living room gets two readings, the kitchen one
    rooms = {r.id: r for r in session.stager.world.scenario.rooms}
    for c in leg.candidates:
        assert c.z_m == ROOM_SENSE_HEIGHT_M
        assert session.stager.world.scenario.room_of(c.x_m, c.y_m) is rooms[c.label]
    assert {loc.label for loc in leg.locations} == {"kitchen", "living room"}


def test_air_quality_is_pm25_and_co2_with_the_guide_values() -> None:
    session = open_session("office", seed=2, stage=False)
    result = session.ask("check the air quality")
    pm, co2 = result.legs
    assert (pm.modality, co2.modality) == ("pm25", "co2") and pm.unit == "µg/m³" and co2.unit == "ppm"
    assert "WHO 24-hour guideline of 15 µg/m³" in pm.summary and "UBA" in co2.summary
    _check_against_truth(session, co2)
    # the CO2 sensor settles in about 40 s per point: one battery covers only some of the office's 6 points
    assert (
        len(pm.candidates) == 6 and 1 <= len(co2.candidates) < 6 and "one battery charge read" in co2.summary
    )
    # the home has no CO2 module: air quality there is what it can measure
    home = open_session("home", seed=2, stage=False).ask("check the air quality")
    assert [leg.modality for leg in home.legs] == ["pm25"] and home.status == "answered"


def test_guide_values_name_the_places_above_them() -> None:
    assert (
        _guide(Quantity.CO2, [("the office", 1250.0), ("the lab", 640.0)])
        .strip()
        .startswith("Above 1000 ppm")
    )
    assert "the office" in _guide(Quantity.CO2, [("the office", 2500.0)]) and "2000" in _guide(
        Quantity.CO2, [("the office", 2500.0)]
    )
    assert "All within" in _guide(Quantity.PM25, [("a", 3.0), ("b", 9.0)])
    assert _guide(Quantity.ALCOHOL, [("a", 40.0)]) == ""  # no indoor guide value for it
    assert "Warm, above" in _guide(Quantity.TEMPERATURE, [("a", 40.0), ("b", 21.0)])


def test_furniture_and_rooms_the_space_lacks() -> None:
    session = open_session("office", seed=2, stage=False)
    desks = session.ask("what's the humidity at my desk?")
    (leg,) = desks.legs
    n_desks = sum(f.kind == "desk" for f in session.stager.world.scenario.furniture)
    assert leg.summary.startswith(f"Humidity at the {n_desks} desks: ") and len(leg.candidates) == n_desks
    _check_against_truth(session, leg)
    for sc in ("office", "home"):  # a kitchen sink is no bathroom
        bath = open_session(sc, seed=2, stage=False).ask("what's the humidity in the bathroom?")
        assert "This space has no bathroom" in bath.answer and bath.sim_time_s == 0.0
    none = open_session("office", seed=2, stage=False).ask("how warm is the bedroom?")
    assert none.legs[0].status == "failed" and "no bedroom (its rooms: office)" in none.answer
    assert none.sim_time_s == 0.0  # nothing flown
    # the open-plan office has no kitchen room, but its stove, counter and sink make one
    kitchen = open_session("office", seed=2, stage=False).ask("how warm is the kitchen?")
    (k,) = kitchen.legs
    stove = next(f for f in session.stager.world.scenario.furniture if f.kind == "stove")
    assert k.status == "done" and k.summary.startswith("Temperature in the kitchen: ")
    assert all(np.hypot(c.x_m - stove.center[0], c.y_m - stove.center[1]) < 4.0 for c in k.candidates)


def test_a_closed_appliance_is_read_above_and_says_so() -> None:
    result = open_session("home", seed=2, stage=False).ask("how cold is the fridge?")
    (leg,) = result.legs
    fridge = next(f for f in World.load("home").scenario.furniture if f.kind == "fridge")
    assert leg.summary.startswith("Temperature at the fridge: ") and "cannot read inside it" in leg.summary
    (c,) = leg.candidates
    assert c.z_m > fridge.top_m and fridge.rect.contains(c.x_m, c.y_m)


def test_camera_and_sensor_baselines() -> None:
    camera = open_session("home", seed=2, stage=False).ask("how humid is the bedroom?", system="camera")
    assert "cannot measure humidity" in camera.answer and camera.legs[0].value is None
    sensor = open_session("home", seed=2, stage=False).ask("how humid is the bedroom?", system="sensor")
    (leg,) = sensor.legs
    assert leg.summary.startswith("Static sensors, interpolated: Humidity in the bedroom: ")
    assert leg.value is not None and 20.0 < leg.value < 80.0 and sensor.sim_time_s == 0.0


@pytest.mark.parametrize("name", ["office", "home", "lab"])
def test_room_points_are_in_free_air(name: str) -> None:
    world = World.load(name)
    session = open_session(name, seed=0, stage=False)
    from flexifly.assistant.tasks.context import LegContext
    from flexifly.assistant.tasks.places import NO_FLY_MARGIN_M, near_no_fly

    ctx = LegContext(session.space, None, "flexifly", lambda *a: None, lambda: False, lambda n, i: n)  # type: ignore[arg-type]
    for room in world.scenario.rooms:
        pts = area_points(ctx, room.box)
        assert pts, room.id
        pad = session.space.pad
        for x, y in pts:
            assert world.scenario.room_of(x, y) is room
            assert np.hypot(x - pad.x_m, y - pad.y_m) >= PAD_CLEARANCE_M
            assert not near_no_fly(ctx, x, y, NO_FLY_MARGIN_M)
            for f in world.scenario.furniture:
                assert not f.rect.contains(x, y) or f.top_m <= ROOM_SENSE_HEIGHT_M - FURNITURE_CLEARANCE_M


def test_room_names_match_the_space_rooms() -> None:
    rooms = {r.id: r for r in World.load("home").scenario.rooms}
    assert room_matches(rooms["living"], "living room") and room_matches(rooms["hall"], "hall")
    assert not room_matches(rooms["kitchen"], "bedroom") and room_matches(rooms["bedroom"], "bedroom")


def test_rooms_are_compared_by_their_air() -> None:
    session = open_session("home", seed=2, stage=False)
    result = session.ask("which room is the warmest?")
    (leg,) = result.legs
    world = session.stager.world
    true: dict[str, list[float]] = {}
    for c in leg.candidates:
        v = world.sample(Quantity.TEMPERATURE, np.array([[c.x_m, c.y_m, c.z_m]]), c.series[-1].t_s)[0]
        true.setdefault(c.label, []).append(float(v))
    assert set(true) == {r.id for r in world.scenario.rooms}  # every room read
    means = {k: float(np.mean(v)) for k, v in true.items()}
    best = max(means, key=means.__getitem__)
    said = next(r.id for r in world.scenario.rooms if room_matches(r, leg.locations[0].label))
    assert said == best or means[best] - means[said] < TOLERANCE[Quantity.TEMPERATURE], (said, means)
    assert leg.summary.startswith(f"The {leg.locations[0].label} is the warmest room: ")
    # one room: nothing to compare, nothing flown
    office = open_session("office", seed=2, stage=False).ask("what is the coolest room?")
    assert office.sim_time_s == 0.0 and "one room (the office)" in office.answer


def test_a_spot_in_a_named_room_is_in_that_room() -> None:
    session = open_session("home", seed=2, stage=False)
    result = session.ask("where's the coziest spot in the living room?")
    (leg,) = result.legs
    sc = session.stager.world.scenario
    living = next(r for r in sc.rooms if r.id == "living")
    assert leg.candidates and all(sc.room_of(c.x_m, c.y_m) is living for c in leg.candidates)
    assert sc.room_of(leg.locations[0].x_m, leg.locations[0].y_m) is living
    attic = open_session("office", seed=2, stage=False).ask("the warmest chair in the bedroom")
    assert "This space has no bedroom" in attic.answer and attic.sim_time_s == 0.0


def test_two_rooms_named_are_compared() -> None:
    result = open_session("home", seed=2, stage=False).ask("which is warmer, the kitchen or the bedroom?")
    (leg,) = result.legs
    assert {c.label for c in leg.candidates} == {"kitchen", "bedroom"}
    assert leg.locations[0].label in leg.summary and "warmest room" in leg.summary


def test_comfort_bands_say_what_a_reading_means() -> None:
    from flexifly.assistant.tasks.measure import _comfort

    assert _comfort(Quantity.LIGHT, [("the bedroom", 120.0)]) == (
        " That is dim for reading or desk work (EN 12464-1 asks 300-500 lux)."
    )
    assert "All within the 20-26 °C" in _comfort(Quantity.TEMPERATURE, [("a", 21.0), ("b", 23.5)])
    said = _comfort(Quantity.TEMPERATURE, [("the hall", 18.5), ("the kitchen", 27.0), ("the office", 22.0)])
    assert "Cool, below the 20-26 °C comfort band: the hall." in said and "Warm, above" in said
    assert "the office" not in said
    assert "Humid, above" in _comfort(Quantity.HUMIDITY, [("a", 70.0), ("b", 50.0)])


def test_a_station_that_stops_answering_fails_the_command_with_its_cause() -> None:
    """The mission ends on the pad with a station fault; the command fails naming what the station was doing
    and its error (not "could not measure", which hid the cause)."""
    from flexifly.errors import HardwareError

    session = open_session("office", seed=1)

    def broken(*args, **kwargs):  # type: ignore[no-untyped-def]
        raise HardwareError("Marlin did not answer 'G1' within 30 s")

    session.space.station.swap_module = broken  # type: ignore[method-assign]
    result = session.ask("What is the CO2 level in the office?")
    assert result.status == "failed"
    assert "ground station failed while swapping to co2" in result.answer and "'G1'" in result.answer
    assert not session.space.drone.flying


def test_every_quantity_has_one_name_and_precision_for_answers_and_dashboards() -> None:
    """A reading's name and decimals come from the quantity table (world.quantities), for the answer and for Home
    Assistant alike: a new sensor quantity adds them there, not in each layer."""
    from flexifly.bridge.homeassistant import Discovery, Topics
    from flexifly.world.quantities import READING_DIGITS, quantity_name

    assert [quantity_name(q) for q in Quantity] == [
        "Temperature", "Humidity", "Light", "PM2.5", "CO2", "Alcohol vapour"
    ]  # fmt: skip
    assert set(READING_DIGITS) == set(Quantity)
    ha = Discovery(Topics("flexifly", "n"))
    assert ha.reading("alcohol", "lab", "ppm")[1]["name"] == "Alcohol vapour lab"
    assert ha.reading("noise", "lab", "dB")[1]["name"] == "noise lab"  # not a quantity of ours: its own name
