"""Issue 23: "the most humid and brightest place" when no place is both. The z-score compromise used to be every
leg's answer, so a humid counter and a sunlit bench gave the bench for "most humid" too (T3 on the honest twin).
A place counts as best on all criteria only when it is within the module's stated accuracy of the best on each;
otherwise each criterion keeps its own place and the answer says none is both, naming the best balance. And the
free seats such questions compare: a person the cameras see takes their seat, a 'seat' on a sink is nobody's."""

from __future__ import annotations

from pathlib import Path

from flexifly.assistant.perception import Place
from flexifly.assistant.session import Session
from flexifly.assistant.tasks.sense import (
    free_seats,
    near_best_on_all,
    on_other_furniture,
    stated_accuracy,
)
from flexifly.sim.session import open_session
from flexifly.world.quantities import Quantity

H, L = Quantity.HUMIDITY, Quantity.LIGHT


def test_a_place_within_the_accuracy_of_both_bests_is_best_on_all() -> None:
    # humidity: 70.0 and 69.0 % RH are within ±2 % RH; light: 800 and 900 lux within BH1750's ±20 % (±180 lux)
    humid = [70.0, 69.0, 50.0]
    light = [800.0, 900.0, 300.0]
    assert near_best_on_all([humid, light], [True, True], [H, L]) == [0, 1]
    # a brighter third place puts the first two behind by more than the accuracy: none is both
    assert near_best_on_all([humid, [800.0, 900.0, 2000.0]], [True, True], [H, L]) == []


def test_no_place_is_both_when_each_best_is_far_behind_on_the_other() -> None:
    # the humid counter is dark; the sunlit bench is dry (each gap far beyond the stated accuracy)
    humid = [94.0, 60.0]
    light = [300.0, 18000.0]
    assert stated_accuracy(H, 94.0) < 94.0 - 60.0 and stated_accuracy(L, 18000.0) < 18000.0 - 300.0
    assert near_best_on_all([humid, light], [True, True], [H, L]) == []


def test_a_minimum_criterion_counts_from_the_lowest() -> None:
    darkest_and_dry = near_best_on_all([[40.0, 41.0], [20.0, 500.0]], [False, False], [H, L])
    assert darkest_and_dry == [0]


def _seat(label: str, x: float, y: float, detector: bool = False) -> Place:
    return Place(label, x, y, 0.45, 0.5, (0.0, 0.0, 0.0, 0.0), from_detector=detector)


def test_a_seated_person_seen_half_a_metre_off_takes_their_seat_and_only_that_one() -> None:
    """A lab trial: Carol on stool 4 at (7.0, 4.4) was seen at (7.5, 4.1), 0.58 m off, so the drone flew to her
    head and called her stool the warmest seat (her own 75 W and a heater beside her)."""
    seats = [_seat("stool", 7.0, 4.4), _seat("stool", 7.0, 5.5), _seat("stool", 3.2, 1.4)]
    carol = _seat("person", 7.5, 4.1, detector=True)
    free = free_seats(seats, [carol])
    assert [(p.x_m, p.y_m) for p in free] == [(7.0, 5.5), (3.2, 1.4)]
    # nobody near any seat: all free
    assert free_seats(seats, [_seat("person", 5.0, 3.0, detector=True)]) == seats


def test_one_seat_found_twice_is_taken_twice() -> None:
    seats = [_seat("chair", 2.0, 1.0), _seat("chair", 2.3, 1.1, detector=True), _seat("chair", 3.5, 1.0)]
    free = free_seats(seats, [_seat("person", 2.1, 1.0, detector=True)])
    assert [(p.x_m, p.y_m) for p in free] == [(3.5, 1.0)]


def test_a_seat_the_cameras_put_on_a_sink_is_nobodys_seat(tmp_path: Path) -> None:
    plan = tmp_path / "kitchen.yaml"
    plan.write_text(KITCHEN)
    ctx = _Holder(open_session(str(plan), seed=0, stage=False))
    assert on_other_furniture(ctx, _seat("stool", 9.6, 1.9, detector=True))  # on the sink's footprint
    assert not on_other_furniture(ctx, _seat("stool", 8.7, 2.6, detector=True))  # on the floor
    assert not on_other_furniture(ctx, _seat("stool", 9.6, 1.9))  # the floor plan's own places are kept


class _Holder:
    def __init__(self, session: Session) -> None:
        self.space = session.space


KITCHEN = """
name: kitchen
description: A kitchen of 4 x 4 m with a sink and two stools.
ceiling_m: 2.5
start_time: "11:00"
ambient: {temperature_c: 21.0, humidity_pct: 45.0, light_lux: 300.0, pm25_ugm3: 6.0, co2_ppm: 500.0}
rooms:
  - id: kitchen
    box: [6, 0, 10, 4]
furniture:
  - {id: sink1, kind: sink, center: [9.55, 1.9], size: [0.6, 0.8]}
  - {id: stool1, kind: stool, center: [8.7, 2.6]}
objects: []
people: []
station:
  id: station
  at: [6.6, 3.4]
  pad: grooved
  slots: [camera, temp_moisture, light]
cameras:
  - {id: cam0, at: [8.0, 2.0, 2.45], hfov_deg: 120}
no_fly: []
"""
