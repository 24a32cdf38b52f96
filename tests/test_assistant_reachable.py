"""Issue 23: the points FlexiFly chooses and the route planner that flies them agree. On a floor plan the tests
write (a compact flat whose kitchen counter ends beside a cooker's no-fly zone), a sensing point along the counter
lies just outside the zone but inside the planner's inflated one; it is moved clear, never failing the command. The
same plan checks that two places closer than the module's stated accuracy are a tie, said in words (no sigma)."""

from __future__ import annotations

from pathlib import Path

import pytest

from flexifly.assistant.analysis import Measured
from flexifly.assistant.perception import Place
from flexifly.assistant.session import Session
from flexifly.assistant.tasks.places import NO_FLY_MARGIN_M, reachable
from flexifly.assistant.tasks.sense import runner_up_words, stated_accuracy
from flexifly.mission.result import Target
from flexifly.mission.route import FlightSpace
from flexifly.sim.session import open_session
from flexifly.world.quantities import Quantity

FLAT = """
name: flat
description: A compact flat of 6 x 4 m, a kitchen counter beside a cooker's no-fly zone.
ceiling_m: 2.5
start_time: "11:00"
ambient: {temperature_c: 21.0, humidity_pct: 45.0, light_lux: 300.0, pm25_ugm3: 6.0, co2_ppm: 500.0}
rooms:
  - id: living_room
    box: [0, 0, 6, 4]
    windows:
      - {wall: north, from_m: 2.0, to_m: 4.0, sill_m: 0.9, head_m: 2.2}
    doors:
      - {wall: west, from_m: 1.0, to_m: 2.0, sill_m: 0.0, head_m: 2.1}
furniture:
  - {id: counter1, kind: counter, center: [3.0, 1.05], size: [3.0, 0.5]}
  - {id: sofa1, kind: sofa, center: [1.5, 3.2], size: [1.8, 0.8]}
  - {id: table1, kind: table, center: [4.5, 2.8], size: [1.0, 0.8]}
objects:
  - {id: plant1, cls: plant, at: [1.8, 1.05], on: counter1}
people: []
station:
  id: station
  at: [0.6, 0.6]
  pad: grooved
  slots: [camera, temp_moisture, light, pm25, alcohol, 'actuator:poison']
cameras:
  - {id: cam0, at: [1.5, 1.0, 2.45], hfov_deg: 120}
  - {id: cam1, at: [4.5, 1.0, 2.45], hfov_deg: 120}
  - {id: cam2, at: [1.5, 3.0, 2.45], hfov_deg: 120}
  - {id: cam3, at: [4.5, 3.0, 2.45], hfov_deg: 120}
no_fly:
  # the counter's last sensing point (every 0.7 m along it: x = 4.2) is 0.2 m from this zone, inside the planner's
  # 0.3 m inflation
  - {id: cooker_zone, box: [4.4, 0.0, 5.2, 0.8], z_m: [0.0, 2.0]}
"""


@pytest.fixture
def flat(tmp_path: Path) -> str:
    path = tmp_path / "flat.yaml"
    path.write_text(FLAT)
    return str(path)


@pytest.mark.parametrize(
    "command", ["find a humid and bright spot for a plant", "put poison in the warmest area"]
)
def test_a_sensing_point_beside_a_no_fly_zone_is_flown_not_refused(flat: str, command: str) -> None:
    result = open_session(flat, seed=0, stage=False).ask(command)
    assert result.status == "answered", result.answer
    assert "no-fly" not in result.answer and "lies inside" not in result.answer


def test_an_unreachable_point_moves_to_the_nearest_one_the_planner_flies(flat: str) -> None:
    session = open_session(flat, seed=0, stage=False)
    space = FlightSpace(session.space.no_fly)
    holder = _Holder(session)
    t = Target("counter@4.20,1.05", 4.2, 1.05, 1.2)
    assert space.inside(t.x_m, t.y_m)  # what the planner refused
    moved = reachable(holder, t)
    assert moved is not None and moved.id == t.id and not space.inside(moved.x_m, moved.y_m)
    assert 0.0 < ((moved.x_m - 4.2) ** 2 + (moved.y_m - 1.05) ** 2) ** 0.5 <= NO_FLY_MARGIN_M
    assert reachable(holder, Target("in", 4.8, 0.4, 1.2)) is None  # deep inside the zone: left out
    clear = Target("free", 2.0, 2.0, 1.2)
    assert reachable(holder, clear) is clear


class _Holder:
    """What ``reachable`` reads: the session's space (the floor plan)."""

    def __init__(self, session: Session) -> None:
        self.space = session.space


def test_the_stated_accuracy_is_the_datasheets() -> None:
    assert stated_accuracy(Quantity.TEMPERATURE, 22.0) == pytest.approx(0.2)  # SHT3x ±0.2 °C
    assert stated_accuracy(Quantity.HUMIDITY, 40.0) == pytest.approx(2.0)  # SHT3x ±2 % RH
    assert stated_accuracy(Quantity.LIGHT, 500.0) == pytest.approx(100.0)  # BH1750 ±20 %


def test_a_runner_up_within_the_accuracy_is_about_the_same_and_one_beyond_it_is_not(flat: str) -> None:
    ctx = _Holder(open_session(flat, seed=0, stage=False))
    sofa = Place("sofa", 1.5, 3.2, 0.45, 0.5, (0.0, 0.0, 0.0, 0.0), from_detector=False)
    tie = runner_up_words(ctx, Quantity.TEMPERATURE, True, 21.3, sofa, Measured("sofa", 21.2, 0.02))  # type: ignore[arg-type]
    assert tie.startswith("the sofa at (1.5, 3.2) m is 0.1 °C lower, within the sensor's accuracy"), tie
    assert "about the same" in tie and "σ" not in tie
    apart = runner_up_words(ctx, Quantity.TEMPERATURE, False, 20.0, sofa, Measured("sofa", 21.0, 0.02))  # type: ignore[arg-type]
    assert (
        "1.0 °C higher" in apart
        and "more than the sensor's accuracy" in apart
        and "about the same" not in apart
    )


def test_a_sensing_point_inside_a_no_fly_zone_is_left_out_with_a_word(tmp_path: Path) -> None:
    path = tmp_path / "flat_zone_over_counter.yaml"  # the cooker's zone now covers the counter's east end
    path.write_text(FLAT.replace("box: [4.4, 0.0, 5.2, 0.8]", "box: [3.9, 0.5, 5.2, 1.6]"))
    result = open_session(str(path), seed=0, stage=False).ask("find a humid and bright spot for a plant")
    assert result.status == "answered", result.answer
    assert "left out: no point near it is clear of the no-fly zones" in result.answer, result.answer
    assert "lies inside" not in result.answer
