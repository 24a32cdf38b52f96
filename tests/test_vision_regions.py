"""Region proposal: types, ARCK-Means and baselines, budgets, aspect constraint, and the region benches."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from flexifly.bench.vision import ORACLE, arck_speed, score_crops, synthetic_masks
from flexifly.bench.vision import regions as regions_bench
from flexifly.errors import ConfigError
from flexifly.vision.arck import arck_seed, relevant_index
from flexifly.vision.clustering import kmeans_labels, ward_tree
from flexifly.vision.objectness import FEATURE_NAMES
from flexifly.vision.regions import (
    ASPECT_MAX,
    ASPECT_MIN,
    REGION_METHODS,
    get_region_method,
    needs_features,
    pad_to_aspect,
    propose_regions,
)
from flexifly.vision.types import Mask, MaskSet


def _masks(n: int = 200, seed: int = 0) -> MaskSet:
    return synthetic_masks(n, np.random.default_rng(seed))


def test_mask_from_full_box_area_centroid() -> None:
    full = np.zeros((10, 20), bool)
    full[2:5, 3:9] = True
    m = Mask.from_full(full)
    assert m.box == (3, 2, 9, 5)
    assert m.area_px == 18
    assert m.centroid_px == pytest.approx((5.5, 3.0))
    assert np.array_equal(m.full((10, 20)), full)
    with pytest.raises(ConfigError):
        Mask.from_full(np.zeros((4, 4), bool))


def test_degenerate_boxes_rejected() -> None:
    with pytest.raises(ConfigError, match="degenerate"):
        MaskSet.from_boxes(np.array([[10, 10, 10, 20]]), (100, 100))


@pytest.mark.parametrize("method", sorted(REGION_METHODS))
def test_every_method_respects_budget_and_image(method: str) -> None:
    ms = _masks()
    if needs_features(method):  # any finite features: the shipped scorer must still keep the budget
        rng = np.random.default_rng(0)
        ms = MaskSet(
            ms.boxes, ms.centroids, ms.areas, ms.image_wh, rng.normal(size=(len(ms), len(FEATURE_NAMES)))
        )
    for k in (1, 3, 5, 8):
        crops = propose_regions(ms, k, method)
        assert 1 <= len(crops) <= k
        for c in crops:
            x0, y0, x1, y1 = c.box
            assert 0 <= x0 < x1 <= 1280 and 0 <= y0 < y1 <= 720


def test_improved_variants_keep_aspect_range() -> None:
    ms = _masks(500, seed=3)
    for method in ("arck-pad", "arck-zoom", "arck-cover", "arck-window"):
        for c in propose_regions(ms, 5, method):
            assert ASPECT_MIN <= c.aspect <= ASPECT_MAX, (method, c)


def test_seed_arck_enforces_constraint_on_joined_masks() -> None:
    ms = _masks(300, seed=1)
    for r in arck_seed(ms, 5):
        members = np.array(r.members)
        assert len(members) >= 1
        b = ms.boxes[members]
        if len(members) > 1:
            w = b[:, 2].max() - b[:, 0].min()
            h = b[:, 3].max() - b[:, 1].min()
            assert ASPECT_MIN <= w / h <= ASPECT_MAX


@pytest.mark.parametrize("method", ["arck-pad", "arck-zoom"])
def test_covering_variants_hold_every_relevant_mask(method: str) -> None:
    ms = _masks(400, seed=2)
    crops = propose_regions(ms, 5, method)
    cb = np.array([c.box for c in crops], float)
    for i in relevant_index(ms):
        b = ms.boxes[i]
        inside = (
            (cb[:, 0] <= b[0] + 1) & (cb[:, 1] <= b[1] + 1) & (cb[:, 2] >= b[2] - 1) & (cb[:, 3] >= b[3] - 1)
        )
        assert inside.any(), (method, i)


def test_zoom_variant_zooms_into_small_objects() -> None:
    # two tight clumps of tiny objects at opposite corners of a big view: a single crop would make them too small
    rng = np.random.default_rng(0)
    a = rng.uniform([50, 50], [150, 150], (30, 2))
    b = rng.uniform([1100, 550], [1200, 650], (30, 2))
    xy = np.concatenate([a, b])
    boxes = np.concatenate([xy, xy + 8], axis=1)
    ms = MaskSet.from_boxes(boxes, (1280, 720))
    crops = propose_regions(ms, 5, "arck-zoom")
    assert max(max(c.width_px, c.height_px) for c in crops) < 400


def test_window_variant_zooms_onto_clutter_not_the_whole_view() -> None:
    # two clumps of 10 px objects in a 1280x720 view: the whole view makes them 2.6 px at 336 px input; the winner
    # must put small crops (longer side <= 10 * 336 / 32 = 105 px would be ideal; < 400 px is required) on both clumps
    rng = np.random.default_rng(1)
    a = rng.uniform([100, 100], [180, 160], (25, 2))
    b = rng.uniform([1000, 500], [1080, 560], (25, 2))
    xy = np.concatenate([a, b])
    ms = MaskSet.from_boxes(np.concatenate([xy, xy + 10], axis=1), (1280, 720))
    crops = propose_regions(ms, 5)  # the default method
    assert crops[0].method == "arck-window"
    for clump in (a, b):
        holding = [c for c in crops if c.box[0] <= clump[:, 0].min() and c.box[2] >= clump[:, 0].max() + 10]
        assert holding and min(max(c.width_px, c.height_px) for c in holding) < 400
    assert all(ASPECT_MIN <= c.aspect <= ASPECT_MAX for c in crops)


def test_window_variant_members_are_intact_in_their_crop() -> None:
    ms = _masks(300, seed=4)
    for c in propose_regions(ms, 5, "arck-window"):
        assert c.members, c
        b = ms.boxes[np.array(c.members)]
        ix = np.clip(np.minimum(b[:, 2], c.box[2]) - np.maximum(b[:, 0], c.box[0]), 0, None)
        iy = np.clip(np.minimum(b[:, 3], c.box[3]) - np.maximum(b[:, 1], c.box[1]), 0, None)
        assert np.all(ix * iy >= 0.9 * (b[:, 2] - b[:, 0]) * (b[:, 3] - b[:, 1]) - 1)


def test_zero_masks_fall_back_to_whole_image_and_bad_k() -> None:
    empty = MaskSet.from_boxes(np.zeros((0, 4)), (64, 48))
    assert [c.box for c in propose_regions(empty, 5)] == [(0, 0, 64, 48)]
    with pytest.raises(ConfigError, match="k"):
        propose_regions(_masks(10), 0)
    few = _masks(3)
    assert len(propose_regions(few, 10, "arck")) <= 3
    with pytest.raises(ConfigError, match="unknown region method"):
        get_region_method("nope")


@settings(max_examples=60, deadline=None)
@given(
    st.floats(0, 500), st.floats(0, 300), st.floats(1, 640), st.floats(1, 480),
)  # fmt: skip
def test_pad_to_aspect_grows_and_stays_inside(x0: float, y0: float, w: float, h: float) -> None:
    img = (640, 480)
    box = np.array([x0, y0, min(x0 + w, 640), min(y0 + h, 480)])
    if box[2] - box[0] < 1 or box[3] - box[1] < 1:
        return
    out = pad_to_aspect(box, img)
    assert out[0] >= -1e-9 and out[1] >= -1e-9 and out[2] <= 640 + 1e-9 and out[3] <= 480 + 1e-9
    bw, bh = box[2] - box[0], box[3] - box[1]
    if ASPECT_MIN <= bw / bh <= ASPECT_MAX or (bw <= ASPECT_MAX * 480 and bh <= 640 / ASPECT_MIN):
        assert out[2] - out[0] >= min(bw, ASPECT_MAX * 480) - 1e-6 and out[3] - out[1] >= bh - 1e-6
    assert ASPECT_MIN - 1e-9 <= (out[2] - out[0]) / (out[3] - out[1]) <= ASPECT_MAX + 1e-9


def test_ward_matches_scipy_on_few_points() -> None:
    from scipy.cluster.hierarchy import fcluster, linkage

    rng = np.random.default_rng(5)
    pts = np.concatenate([rng.normal(c, 5, (8, 2)) for c in ([50, 50], [300, 60], [150, 300], [400, 400])])
    ours = ward_tree(pts, (500, 500)).cut(4)
    ref = fcluster(linkage(pts, "ward"), 4, "maxclust")
    # same partition up to label names
    assert len({(a, b) for a, b in zip(ours, ref, strict=True)}) == 4
    assert len(np.unique(kmeans_labels(pts, 4))) == 4


def test_score_crops_intact_and_zoom() -> None:
    from flexifly.bench.vision import GtObject
    from flexifly.vision.types import Region

    obj = [GtObject(np.array([100.0, 100.0, 120.0, 120.0]), "cup", 640 * 480)]
    whole = [Region((0, 0, 640, 480))]
    tight = [Region((50, 50, 250, 200))]
    cut = [Region((0, 0, 110, 480))]
    assert score_crops(whole, obj)[0][0] and not score_crops(whole, obj)[1][0]  # 20 px * 336 / 640 < 32
    assert score_crops(tight, obj)[1][0]  # 20 * 336 / 200 = 33.6
    assert not score_crops(cut, obj)[0][0]


def test_regions_bench_quick_on_dev_set(tmp_path) -> None:  # type: ignore[no-untyped-def]
    doc = regions_bench(seed=0, quick=True, out=None)
    assert doc["images"] == 8 and doc["objects"] > 0
    assert doc["input_side_px"] == 336 and doc["min_side_px"] == 32
    assert set(doc["methods"]) == set(REGION_METHODS) | {ORACLE}
    assert doc["methods"]["arck-learned"]["max_crops"] <= 5
    assert doc["methods"]["whole"]["intact_rate"] == 1.0
    for m in doc["methods"].values():
        assert 0 <= m["zoom_recall"] <= m["intact_rate"] <= 1 and m["mean_crops"] <= 5


def test_arck_speed_bench_reports_the_speed_goals() -> None:
    """The proposal speed goals (3 ms at 300 masks, 100 ms at 3000) are judged by ``flexifly bench arck-speed``
    (wall clock depends on the machine), which reports each goal beside the time it measured."""
    doc = arck_speed(seed=0, quick=True)
    assert doc["goals_ms"] == {"300": 3.0, "3000": 100.0}
    assert doc["goals_met"] == {n: doc["masks"][n] <= goal for n, goal in doc["goals_ms"].items()}
