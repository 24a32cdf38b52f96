"""Issue 23: a state check's ambient reference is read where the thing cannot warm the air. A hob that is on warms
its whole kitchen (the far field, world/fields.py), so a reference in the same room hid it: the home's stove trials
read 39 °C above the hob against 34 °C 'ambient' three metres away and said 'off'. On a floor plan the tests write
(a small kitchen beside a hall holding the station), the reference goes to the hall; on a one-room plan it stays
in the room, clear of the thing."""

from __future__ import annotations

import math
from pathlib import Path

import pytest

from flexifly.mission.layouts import REFERENCE_CLEARANCE_M, reference_point
from flexifly.sim.session import open_session
from flexifly.world.plan import FloorPlan
from flexifly.world.world import World

FLAT = """
name: galley
description: A galley kitchen of 3.5 x 3 m beside a hall with the station.
ceiling_m: 2.5
start_time: "12:00"
ambient: {temperature_c: 21.0, humidity_pct: 45.0, light_lux: 300.0, pm25_ugm3: 6.0, co2_ppm: 500.0}
rooms:
  - id: kitchen
    box: [0, 0, 3.5, 3]
    doors:
      - {wall: east, from_m: 1.0, to_m: 2.0, sill_m: 0.0, head_m: 2.1}
  - id: hall
    box: [3.5, 0, 7, 3]
    doors:
      - {wall: west, from_m: 1.0, to_m: 2.0, sill_m: 0.0, head_m: 2.1}
furniture:
  - {id: stove1, kind: stove, center: [0.6, 0.4]}
  - {id: counter1, kind: counter, center: [2.0, 0.3], size: [1.8, 0.6]}
objects:
  - {id: pot1, cls: pot, at: [0.6, 0.4], on: stove1}
sources: SOURCES
people: []
station:
  id: station
  at: [6.0, 2.2]
  pad: grooved
  slots: [camera, temp_moisture, light, pm25, alcohol, 'actuator:poison']
cameras:
  - {id: cam0, at: [1.75, 1.5, 2.45], hfov_deg: 120}
  - {id: cam1, at: [5.25, 1.5, 2.45], hfov_deg: 120}
no_fly: []
"""
ON = "\n  - {id: hob, kind: stove, on_object: pot1}"


def _plan(tmp_path: Path, sources: str, one_room: bool = False) -> str:
    text = FLAT.replace("sources: SOURCES", f"sources:{sources}" if sources else "sources: []")
    if one_room:  # the wall gone: one room of 7 x 3 m
        text = text.replace(
            "  - id: kitchen\n    box: [0, 0, 3.5, 3]", "  - id: kitchen\n    box: [0, 0, 7, 3]"
        )
        text = text.split("  - id: hall")[0] + "furniture:" + text.split("furniture:")[1]
        text = text.replace(
            "    doors:\n      - {wall: east, from_m: 1.0, to_m: 2.0, sill_m: 0.0, head_m: 2.1}\n", ""
        )
    path = tmp_path / "galley.yaml"
    path.write_text(text)
    return str(path)


@pytest.mark.parametrize("sources, word", [(ON, "ON"), ("", "off")], ids=["on", "off"])
def test_the_stove_is_judged_against_the_hall(tmp_path: Path, sources: str, word: str) -> None:
    result = open_session(_plan(tmp_path, sources), seed=0, stage=False).ask("is the stove on?")
    assert result.status == "answered", result.answer
    assert f"The stove is {word}" in result.answer, result.answer
    assert "in the hall" in result.answer, result.answer


def test_the_reference_is_in_another_room_when_there_is_one(tmp_path: Path) -> None:
    world = World.load(_plan(tmp_path, ON))
    stove = (0.6, 0.4, 1.2)
    ref = reference_point(FloorPlan.from_scenario(world.scenario), [stove], 1.2, other_room=True)
    room = world.scenario.room_of(ref[0], ref[1])
    assert room is not None and room.id == "hall"
    assert world.surface_height_m(ref[0], ref[1]) == 0 and not world.in_no_fly(*ref)
    # without asking for it the reference may share the thing's room (a spill patrol's, a lamp's far one)
    same = reference_point(FloorPlan.from_scenario(world.scenario), [stove], 1.2)
    assert math.dist(same[:2], stove[:2]) >= REFERENCE_CLEARANCE_M


def test_a_one_room_plan_keeps_the_reference_in_the_room_clear_of_the_thing(tmp_path: Path) -> None:
    world = World.load(_plan(tmp_path, ON, one_room=True))
    assert len(world.scenario.rooms) == 1
    stove = (0.6, 0.4, 1.2)
    ref = reference_point(FloorPlan.from_scenario(world.scenario), [stove], 1.2, other_room=True)
    assert math.dist(ref[:2], stove[:2]) >= REFERENCE_CLEARANCE_M
