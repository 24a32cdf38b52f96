"""``flexifly bench segmentation-sim``: the seed's segmentation figure on simulated mosaics (quick run, real stack)."""

from __future__ import annotations

import dataclasses
import itertools
import json
from pathlib import Path

import cv2
import numpy as np
import pytest

from flexifly.bench import segmentation_sim as seg
from flexifly.bench.registry import get_bench
from flexifly.errors import BackendError, ConfigError
from flexifly.models.sim_perception import PARAMS, create_vlm
from flexifly.models.types import VlmAnswer
from flexifly.models.vision import GENERAL_PROMPT, LabelLayer, question_for
from flexifly.registry import Address
from flexifly.vision.regions import REGION_METHODS, needs_features


@pytest.fixture(scope="module")
def run(tmp_path_factory: pytest.TempPathFactory) -> tuple[dict, Path]:
    out = tmp_path_factory.mktemp("seg")
    return get_bench("segmentation-sim")(seed=0, quick=True, out=out), out


def _is_fraction(r: float, n: int) -> bool:
    return 0.0 <= r <= 1.0 and abs(r * n - round(r * n)) < 1e-9


def test_shape_and_denominators(run: tuple[dict, Path]) -> None:
    doc, _ = run
    assert doc["mosaics"] == seg.QUICK_MOSAICS
    n = doc["objects"]
    assert 0 < n <= doc["objects_placed"]
    assert sum(doc["classes"].values()) == n
    assert set(doc["recall_vs_k"]) == {m for m in REGION_METHODS if not needs_features(m)}
    for per_k in doc["recall_vs_k"].values():
        assert list(per_k) == [str(k) for k in seg.KS]
        assert all(_is_fraction(r, n) for r in per_k.values())
    whole = list(doc["recall_vs_k"]["whole"].values())
    assert len(set(whole)) == 1  # one crop whatever k
    assert doc["vlm_calls"] > 0 and doc["wall_time_s"] > 0


def test_size_and_prompt_panels(run: tuple[dict, Path]) -> None:
    doc, _ = run
    n = doc["objects"]
    assert set(doc["recall_vs_size"]) == set(seg.SIZE_METHODS)
    for rows in [*doc["recall_vs_size"].values(), *doc["prompt_vs_size"].values()]:
        assert [r["bin"] for r in rows] == [list(b) for b in itertools.pairwise(seg.SIZE_EDGES)]
        assert sum(r["n"] for r in rows) == n - doc["objects_out_of_size_bins"]
        for r in rows:
            assert (r["recall"] is None) == (r["n"] == 0)
            if r["n"]:
                assert _is_fraction(r["recall"], r["n"])
    k = str(seg.PANEL_K)
    assert doc["prompt"]["specific"] == doc["recall_vs_k"][doc["prompt"]["method"]][k]
    assert doc["prompt_whole"]["specific"] == doc["recall_vs_k"]["whole"][k]
    for p in (doc["prompt"], doc["prompt_whole"]):
        assert _is_fraction(p["general"], n)
    # the size panel's rows are the same objects as the k panel
    aw = doc["recall_vs_size"]["arck-window"]
    if doc["objects_out_of_size_bins"] == 0:
        hits = sum(round(r["recall"] * r["n"]) for r in aw if r["n"])
        assert hits == round(doc["recall_vs_k"]["arck-window"][k] * n)


def test_files(run: tuple[dict, Path]) -> None:
    doc, out = run
    for name in ("seg_recall_vs_k.png", "seg_recall_vs_size.png", "seg_prompt.png"):
        img = cv2.imread(str(out / name))
        assert img is not None and img.shape[0] > 100 and img.shape[1] > 100 and img.std() > 1
    saved = json.loads((out / "segmentation.json").read_text())
    assert saved == json.loads(json.dumps({k: v for k, v in doc.items() if k != "outputs"}))
    assert set(doc["outputs"]) == {
        "segmentation_json", "seg_recall_vs_k_png", "seg_recall_vs_size_png", "seg_prompt_png",
    }  # fmt: skip


def test_one_mosaic_is_deterministic() -> None:
    a = seg.measure_mosaic("find_key", 0, 3)
    b = seg.measure_mosaic("find_key", 0, 3)
    assert a.objects == b.objects and a.vlm_calls == b.vlm_calls
    assert a.task == "find_key" and a.objects
    assert any(o.cls == "keys" for o in a.objects)  # the target is among the measured objects
    assert all(
        len(o.specific[m]) == len(seg.KS) for o in a.objects for m in REGION_METHODS if not needs_features(m)
    )


def test_bad_counts() -> None:
    with pytest.raises(ConfigError, match="mosaics"):
        seg.run(mosaics=0)
    with pytest.raises(ConfigError, match="workers"):
        seg.run(mosaics=1, workers=0)


def _scene(small_px: int) -> tuple[np.ndarray, LabelLayer]:
    """A 400 x 400 crop: a desk (label 1, 200 x 300 px), a chair (2, 60 x 60) and a phone (3, small_px side)."""
    lab = np.zeros((400, 400), dtype=np.int32)
    lab[50:250, 20:320] = 1
    lab[300:360, 300:360] = 2
    lab[100 : 100 + small_px, 100 : 100 + small_px] = 3
    return np.zeros((400, 400, 3), np.uint8), LabelLayer(lab, {1: "desk", 2: "chair", 3: "phone"})


def test_general_description_names_by_size_with_a_cap() -> None:
    img, layer = _scene(30)
    vlm = create_vlm(Address.parse("sim://?seed=1"))
    answers = [vlm.ask(img, GENERAL_PROMPT, "", layer) for _ in range(200)]
    assert all(len(a.objects) <= PARAMS.description_max_objects for a in answers)
    full = [a for a in answers if len(a.objects) == 3]
    assert full and all(a.objects == ["desk", "chair", "phone"] for a in full)  # largest in the crop first
    assert all(not a.present for a in answers)  # nothing was asked about
    assert seg.mentions(full[0], "phone") and not seg.mentions(full[0], "keys")
    # the cap: with a cap of one name, only the largest recognised object is named
    from dataclasses import replace

    from flexifly.models.sim_perception import create_vlm as make

    one = make(Address.parse("sim://?seed=1"), replace(PARAMS, description_max_objects=1))
    assert all(len(one.ask(img, GENERAL_PROMPT, "", layer).objects) <= 1 for _ in range(50))
    assert not any("phone" in one.ask(img, GENERAL_PROMPT, "", layer).objects for _ in range(50))


def test_general_description_has_the_resolution_limit() -> None:
    """A 1-px phone in a 1000-px view is far below the model's resolution: rarely named (the logistic size curve's
    tail, the same chance as a yes to the specific question), while the desk is named almost always."""
    lab = np.zeros((1000, 1000), dtype=np.int32)
    lab[:500, :700] = 1
    lab[800, 800] = 3
    layer = LabelLayer(lab, {1: "desk", 3: "phone"})
    img = np.zeros((1, 1, 3), np.uint8)  # the sim model reads only the label layer's shape and labels
    vlm = create_vlm(Address.parse("sim://?seed=2"))
    with pytest.raises(ConfigError, match="does not match"):
        vlm.ask(img, GENERAL_PROMPT, "", layer)
    img = np.zeros((1000, 1000, 3), np.uint8)
    named = [vlm.ask(img, GENERAL_PROMPT, "phone", layer) for _ in range(200)]
    assert all(a.present == ("phone" in a.objects) for a in named)
    assert sum("phone" in a.objects for a in named) < 50
    assert sum("desk" in a.objects for a in named) > 170
    with pytest.raises(BackendError, match="label layer"):
        vlm.ask(img, GENERAL_PROMPT, "", None)


def test_specific_question_unchanged_by_the_describe_branch() -> None:
    img, layer = _scene(30)
    a = create_vlm(Address.parse("sim://?seed=4"))
    got = [a.ask(img, question_for("phone"), "phone", layer) for _ in range(50)]
    assert all(isinstance(x, VlmAnswer) for x in got)
    assert sum(x.present for x in got) > 35  # a 30-px phone in a 400-px crop is seen most of the time


def test_results_md_section(run: tuple[dict, Path]) -> None:
    from flexifly.bench.report import segmentation_section

    doc, _ = run
    md = segmentation_section(doc)
    for m, per_k in doc["recall_vs_k"].items():
        assert f"| {m} | " + " | ".join(f"{v:.2f}" for v in per_k.values()) + " |" in md
    assert f"specific {doc['prompt']['specific']:.2f} vs general {doc['prompt']['general']:.2f}" in md
    assert "levels out at about 90 %" in md  # the seed's finding beside ours


def test_figure_mosaic_from_a_bench_trial_is_the_same() -> None:
    """A bench tasks trial that is one of the figure's mosaics measures it on the snapshot its systems shared at
    t = 0 (no second render or segmentation): the same outcome as measuring it afresh; the figure then takes it."""
    from flexifly.bench.tasks import plan_units, run_unit

    unit = next(u for u in plan_units(1, ["find_key"], ["flexifly", "arck"], 0) if u.index == 0)
    res = run_unit(dataclasses.replace(unit, figure_seed=0))
    assert [r.system for r in res.records] == ["flexifly", "arck"]
    fresh = seg.measure_mosaic("find_key", 0, 0)
    got = res.mosaic
    assert got is not None and got.from_trial and not fresh.from_trial
    assert got.objects == fresh.objects and got.objects
    assert (got.seed, got.placed, got.vlm_calls, got.n_masks, got.n_crops) == (
        fresh.seed, fresh.placed, fresh.vlm_calls, fresh.n_masks, fresh.n_crops,
    )  # fmt: skip
    doc = seg.run(seed=0, mosaics=2, workers=1, measured=[got])
    assert doc["mosaics"] == 2 and doc["mosaics_from_trials"] == 1
    assert run_unit(unit).mosaic is None  # only units asked for a mosaic measure one
