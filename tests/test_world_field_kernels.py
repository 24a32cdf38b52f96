"""The field model's compiled path for small point sets (a drone's sensor module) gives the numpy path's numbers
bit for bit, for every quantity, in rooms and outside them, before and after sources switch on, with lamps on and
off, blinds open and drawn, the sun up and down."""

from __future__ import annotations

import numpy as np
import pytest

from flexifly.world import fields as fields_module
from flexifly.world.fields import FieldModel
from flexifly.world.generator import make_trial
from flexifly.world.quantities import Quantity

pytest.importorskip("numba")
if not fields_module.HAVE_NUMBA:
    pytest.skip("numba kernels are turned off (FLEXIFLY_NUMBA=0)", allow_module_level=True)

QUANTITIES = (
    Quantity.TEMPERATURE,
    Quantity.HUMIDITY,
    Quantity.PM25,
    Quantity.CO2,
    Quantity.ALCOHOL,
    Quantity.LIGHT,
)
#: trials whose sources cover steady emitters (people), timed ones (a burning pan, an evaporating spill), lamps,
#: drawn blinds, sunny and overcast scenes, and every space
TRIALS = (
    ("sit_light", 0, "home"),
    ("sit_light", 2, "office"),
    ("chemical_spill", 3, "home"),
    ("food_burning", 1, "office"),
    ("sit_temperature", 4, "lab"),
    ("stove", 2, "home"),
)


@pytest.mark.parametrize(("task", "seed", "space"), TRIALS)
def test_compiled_small_sets_equal_the_numpy_path(
    task: str, seed: int, space: str, monkeypatch: pytest.MonkeyPatch
) -> None:
    scenario = make_trial(task, seed, space, "natural").world.scenario
    compiled, plain = FieldModel(scenario), FieldModel(scenario)
    rng = np.random.default_rng(seed)
    x1 = max(r.box[2] for r in scenario.rooms)
    y1 = max(r.box[3] for r in scenario.rooms)
    sources = [e.position_m for e in compiled._emitters]
    assert sources
    emitters = {q: compiled._by_quantity.get(q, ()) for q in QUANTITIES}
    changed = 0
    for k in range(40):
        n = int(rng.integers(1, 7))
        if k % 2:  # around a source (the near field matters)
            pts = sources[int(rng.integers(len(sources)))] + rng.normal(0.0, 0.4, (n, 3))
        else:  # anywhere, a little outside the rooms too
            pts = np.column_stack(
                [rng.uniform(-0.3, x1 + 0.3, n), rng.uniform(-0.3, y1 + 0.3, n), rng.uniform(0.0, 3.0, n)]
            )
        t_s = float(rng.choice([0.0, rng.uniform(0.0, 600.0), rng.uniform(600.0, 5000.0)]))
        for q in QUANTITIES if k % 3 else QUANTITIES[::-1]:  # humidity before and after temperature
            a = compiled.sample(q, pts, t_s)
            with monkeypatch.context() as m:
                m.setattr(fields_module, "HAVE_NUMBA", False)
                b = plain.sample(q, pts, t_s)
            assert a.tobytes() == b.tobytes(), (q, t_s)
            changed += bool(emitters[q])
    assert changed  # the sources' terms were exercised


def test_compiled_path_is_taken_for_small_sets_only(monkeypatch: pytest.MonkeyPatch) -> None:
    """A camera-sized point set keeps the numpy path; a module's five points take the kernels."""
    model = FieldModel(make_trial("sit_temperature", 1, "office", "natural").world.scenario)
    calls: list[int] = []
    original = FieldModel._sample_compiled

    def spy(self: FieldModel, quantity: Quantity, pts: np.ndarray, t_s: float) -> np.ndarray:
        calls.append(len(pts))
        return original(self, quantity, pts, t_s)

    monkeypatch.setattr(FieldModel, "_sample_compiled", spy)
    model.sample(Quantity.CO2, np.ones((5, 3)), 10.0)
    model.sample(Quantity.CO2, np.ones((fields_module.GEOMETRY_CACHE_MIN_POINTS, 3)), 10.0)
    assert calls == [5]
