"""The learned scorer on masks known by their own pixels (where ``sam://`` masks enter, issue 27): per-mask
features agree with the graph features on a partition, overlapping masks are each measured alone, a model trained
on another segmenter's masks scores them, and a model of the other feature set is refused by name."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from flexifly.errors import ConfigError
from flexifly.vision.arck_learned import arck_learned_with
from flexifly.vision.objectness import (
    FEATURE_NAMES,
    FEATURE_SET,
    LEVEL_FEATURES,
    MASK_FEATURE_SET,
    level_features,
    load_model,
    mask_features,
    mask_layers,
    packaged_model_path,
)
from flexifly.vision.objectness_train import read_coco, train
from flexifly.vision.regions import ASPECT_MAX, ASPECT_MIN
from flexifly.vision.segmentation import create_segmenter, label_stats, labels_to_masks, mask_set
from flexifly.vision.types import Mask

pytest.importorskip("sklearn")
cv2 = pytest.importorskip("cv2")

from tests.test_vision_objectness import _coco, _scene  # noqa: E402


def test_mask_features_of_a_partition_equal_the_graph_level_features() -> None:
    img, _ = _scene(np.random.default_rng(4), 160, 120)
    seg = create_segmenter("graph://?max_side=0&half=none")
    labels = seg._levels(img)[0][1]  # type: ignore[attr-defined]
    ids, box, _, _, _ = label_stats(labels, 1.0, 1)
    masks = labels_to_masks(labels)
    assert len(mask_layers(masks, labels.shape)) == 1  # a partition packs into one layer
    got = mask_features(img, masks)
    assert got.shape == (len(masks), len(FEATURE_NAMES))
    want = level_features(img, labels, ids, box, 0)
    np.testing.assert_allclose(got[:, : len(LEVEL_FEATURES)], want, rtol=1e-5, atol=1e-5)


def test_each_overlapping_mask_is_measured_on_its_own_pixels() -> None:
    img, _ = _scene(np.random.default_rng(5), 160, 120)
    big = np.zeros((120, 160), bool)
    big[20:100, 30:130] = True
    small = np.zeros_like(big)
    cv2.circle(small.view(np.uint8), (70, 60), 15, 1, -1)
    masks = [Mask.from_full(big), Mask.from_full(small), Mask.from_full(big & ~small)]
    layers = mask_layers(masks, (120, 160))
    assert len(layers) == 2  # big overlaps both others, which do not overlap each other
    both = mask_features(img, masks)
    alone = mask_features(img, [masks[1]])
    np.testing.assert_allclose(both[1, : len(LEVEL_FEATURES)], alone[0, : len(LEVEL_FEATURES)], rtol=1e-6)
    assert np.all(np.isfinite(both))
    # the cross-mask features see the others: the small disc lies inside two masks of its box, alone in none
    containers = FEATURE_NAMES.index("log_containers")
    assert both[1, containers] > alone[0, containers] == 0
    assert mask_features(img, []).shape == (0, len(FEATURE_NAMES))


def test_learned_scorer_takes_the_masks_of_another_segmenter(tmp_path: Path) -> None:
    images, ann = _coco(tmp_path / "c", n=3, seed=2)
    uri = "selective://?mode=single&max_side=0"
    out = tmp_path / "sel.npz"
    doc = train([read_coco(images, ann)], out, segmenter=uri)
    assert doc["feature_set"] == MASK_FEATURE_SET
    model = load_model(out)
    assert model.feature_set == MASK_FEATURE_SET and model.meta["segmenter"] == uri
    img, _ = _scene(np.random.default_rng(9), 240, 160)
    ms = mask_set(create_segmenter(uri), img, features=True)
    assert ms.feature_set == MASK_FEATURE_SET and ms.features is not None
    assert ms.features.shape == (len(ms), len(FEATURE_NAMES))
    crops = arck_learned_with(ms, 3, model)
    assert 1 <= len(crops) <= 3 and all(ASPECT_MIN <= c.aspect <= ASPECT_MAX for c in crops)
    # the shipped model was fitted on graph:// features: refused for these masks, naming the file and the fix
    shipped = load_model(packaged_model_path())
    assert shipped.feature_set == FEATURE_SET
    with pytest.raises(ConfigError, match=r"objectness\.npz.*graph-segment-v1.*mask-pixels-v1.*--segmenter"):
        arck_learned_with(ms, 3, shipped)
    graph_masks = mask_set(create_segmenter("graph://"), img, features=True)
    with pytest.raises(ConfigError, match=r"sel\.npz.*mask-pixels-v1.*graph-segment-v1"):
        arck_learned_with(graph_masks, 3, model)
    assert len(arck_learned_with(graph_masks, 3, shipped)) <= 3


def test_train_cli_refuses_an_unknown_segmenter_in_one_line(tmp_path: Path) -> None:
    from tests.test_vision_objectness import _cli

    images, ann = _coco(tmp_path / "c", n=1)
    r = _cli("train", "objectness", "--out", str(tmp_path / "m.npz"), "--images", str(images),
             "--annotations", str(ann), "--segmenter", "nosuch://x")  # fmt: skip
    lines = r.stderr.strip().splitlines()
    assert r.returncode != 0 and len(lines) == 1 and "nosuch" in lines[0] and "Traceback" not in r.stderr
    assert not (tmp_path / "m.npz").exists()
