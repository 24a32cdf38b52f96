"""Issue 23: two places the readings cannot tell apart. A tie that more readings could settle gets one more,
longer look at those two (not at new places), and none when nothing could change; the answer says how sure it is
in words; and a two-criteria question ("a humid and bright spot") where one criterion cannot separate its best
places answers the one of them that is best on the other criterion (the T3 failures of the 10-trial run)."""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from flexifly.assistant.analysis import (
    SIGNIFICANCE_SIGMAS,
    Measured,
    Separation,
    best_on_others,
    decided,
    needed_uncertainty,
    separation,
)
from flexifly.assistant.perception import Perception, Place
from flexifly.assistant.planning.plan import Modality
from flexifly.assistant.tasks.context import LegContext, evidence_at
from flexifly.assistant.tasks.sense import Sensed, how_sure, read_tie_again
from flexifly.bench.trials import kit_seed
from flexifly.sim.session import open_session
from flexifly.world.generator import make_trial
from flexifly.world.quantities import Quantity

T = Quantity.TEMPERATURE

ROOM = """
name: tieroom
description: A closed room with two seats and nothing to warm either.
ceiling_m: 2.5
start_time: "22:00"
ambient: {temperature_c: 21.0, humidity_pct: 45.0, light_lux: 300.0, pm25_ugm3: 6.0, co2_ppm: 500.0}
rooms:
  - id: living_room
    box: [0, 0, 6, 4]
    doors:
      - {wall: west, from_m: 1.0, to_m: 2.0, sill_m: 0.0, head_m: 2.1}
furniture:
  - {id: sofa1, kind: sofa, center: [1.5, 3.2], size: [1.8, 0.8]}
  - {id: armchair1, kind: armchair, center: [4.8, 3.2], size: [0.8, 0.8]}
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
no_fly: []
"""


@pytest.fixture
def room(tmp_path: Path) -> str:
    path = tmp_path / "tieroom.yaml"
    path.write_text(ROOM)
    return str(path)


def test_separation_says_whether_more_readings_could_change_the_answer() -> None:
    acc = 0.2
    assert separation(Measured("a", 22.0, 0.02, acc), Measured("b", 21.0, 0.02, acc)) is Separation.APART
    assert separation(Measured("a", 22.0, 0.02, acc), Measured("b", 21.85, 0.02, acc)) is (
        Separation.WITHIN_ACCURACY
    )
    unsure = (Measured("a", 22.0, 0.15, acc), Measured("b", 21.8, 0.15, acc))
    assert separation(*unsure) is Separation.UNSURE and not decided(*unsure)
    # far inside the accuracy whatever the noise: "about the same" cannot change
    assert separation(Measured("a", 22.0, 0.01, acc), Measured("b", 21.98, 0.01, acc)) is Separation.SAME
    # the uncertainty a second look needs makes the same gap decided
    need = needed_uncertainty(*unsure)
    assert decided(Measured("a", 22.0, need, acc), Measured("b", 21.8, need, acc))
    assert not decided(Measured("a", 22.0, need * 1.2, acc), Measured("b", 21.8, need * 1.2, acc))
    assert need == pytest.approx(max(0.2, 0.0) / SIGNIFICANCE_SIGMAS / math.sqrt(2))


def _context(path: str) -> LegContext:
    session = open_session(path, seed=0, stage=False)
    space = session.space
    perception = Perception(space.plan, space.cameras, sim=space.sim, seed=0)

    def emit(kind: Any, data: dict[str, Any]) -> None:
        return None

    return LegContext(space, perception, "flexifly", emit, lambda: False, lambda name, rgb: name)


SEATS = [
    Place("sofa", 1.5, 3.2, 0.45, 0.5, (0.0, 0.0, 0.0, 0.0), from_detector=False),
    Place("armchair", 4.8, 3.2, 0.45, 0.5, (0.0, 0.0, 0.0, 0.0), from_detector=False),
]


def test_a_tie_the_readings_cannot_settle_gets_one_longer_look_at_those_two(room: str) -> None:
    ctx = _context(room)
    first = Sensed(
        [Measured("sofa", 21.05, 0.12, 0.2), Measured("armchair", 21.0, 0.12, 0.2)],
        [evidence_at(p, None, None) for p in SEATS],
        None,
    )
    measured, evidence, said = read_tie_again(ctx, "leg0", T, SEATS, first, Modality.TEMPERATURE, True)
    assert said.startswith("I read the two closest places a second time")
    (mission,) = ctx.missions  # one more flight, over those two only
    assert sorted(p.target.id.split("@")[0] for p in mission.done()) == ["armchair", "sofa"]
    # each reading settled to what the decision needs (tighter than the first look's 0.1 °C), then combined
    need = needed_uncertainty(*first.measured)
    assert need < 0.1 and all(r.settled for p in mission.done() for r in p.readings)
    assert all(m.uncertainty <= need + 1e-9 for m in measured)
    assert all(ev.value is not None and np.isfinite(ev.value) for ev in evidence)


def test_no_second_look_when_the_readings_already_decide(room: str) -> None:
    ctx = _context(room)
    for pair in (
        [Measured("sofa", 22.0, 0.02, 0.2), Measured("armchair", 21.0, 0.02, 0.2)],  # apart
        [Measured("sofa", 21.0, 0.01, 0.2), Measured("armchair", 20.99, 0.01, 0.2)],  # the same, surely
    ):
        first = Sensed(pair, [evidence_at(p, None, None) for p in SEATS], None)
        measured, _, said = read_tie_again(ctx, "leg0", T, SEATS, first, Modality.TEMPERATURE, True)
        assert said == "" and measured == pair
    assert ctx.missions == []


def test_how_sure_is_said_in_words() -> None:
    acc = 0.2
    words = {
        how_sure(Measured("a", 22.0, 0.02, acc), Measured("b", 21.0, 0.02, acc), None, ""),
        how_sure(Measured("a", 22.0, 0.02, acc), Measured("b", 21.85, 0.02, acc), None, ""),
        how_sure(Measured("a", 22.0, 0.15, acc), Measured("b", 21.8, 0.15, acc), None, ""),
        how_sure(Measured("a", 22.0, 0.02, acc), None, None, ""),
    }
    assert len(words) == 4
    assert all("σ" not in w and "sigma" not in w for w in words)
    assert any(w.startswith("I am sure") for w in words) and any(w.startswith("I am not sure") for w in words)


def test_ask_says_how_sure_and_that_the_sensor_was_zeroed(room: str) -> None:
    result = open_session(room, seed=0, stage=False).ask("where is the warmest place to sit?")
    assert result.status == "answered"
    text = result.answer
    assert "σ" not in text and "sigma" not in text
    assert "about the same" in text or "I am sure" in text or "I am not sure" in text, text
    assert "zeroed against the station's reference thermometer (±0.1 °C)" in text, text


def test_best_on_others_breaks_a_tie_by_the_other_criterion() -> None:
    # light cannot tell a sunlit bench (3700 lux) from a table under a lamp (3300 lux, within ±20 %); the table is
    # the humid one (the kettle on it): it is the light leg's answer too
    humidity = [50.0, 80.0, 51.0]
    light = [3700.0, 3300.0, 400.0]
    assert best_on_others([humidity, light], [True, True], 1, [0, 1]) == 1
    # humid and dark: of the two humidity leaves tied, the darker
    assert best_on_others([humidity, light], [True, False], 0, [1, 2]) == 2


def test_a_plant_spot_with_the_lamp_by_the_kettle_beats_a_sunlit_bench() -> None:
    """A natural-protocol T3 trial of the 10-trial run (office, seed 101, trial 1): the kettle and a lamp on one
    table, a sunlit bench by the window. The light at the lamp read at 0.15 m lost to the bench (2,000 lux against
    3,800); read at the plant's height, around the lamp, it ties with the bench, and the table is the humid one."""
    trial = make_trial("plant_spot", 1783078205, "office", "natural", None, unit_seed=kit_seed(101))
    result = open_session(trial=trial, seed=1783078205).ask(trial.truth.command)
    truth = result.ground_truth
    assert truth is not None and truth["correct"], [leg.summary for leg in result.legs]
