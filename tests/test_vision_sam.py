"""sam:// on a tiny randomly initialised SAM that the test builds and saves (offline, no downloaded weights)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

torch = pytest.importorskip("torch")
transformers = pytest.importorskip("transformers")

from flexifly.errors import ConfigError  # noqa: E402
from flexifly.vision.seg_sam import box_nms  # noqa: E402
from flexifly.vision.segmentation import create_segmenter  # noqa: E402


@pytest.fixture(scope="module")
def tiny_sam(tmp_path_factory: pytest.TempPathFactory) -> Path:
    from transformers import (
        SamConfig,
        SamImageProcessor,
        SamMaskDecoderConfig,
        SamModel,
        SamProcessor,
        SamPromptEncoderConfig,
        SamVisionConfig,
    )

    torch.manual_seed(0)
    vision = SamVisionConfig(
        hidden_size=32, num_hidden_layers=2, num_attention_heads=2, mlp_dim=64, output_channels=32,
        image_size=128, patch_size=16, global_attn_indexes=[1], window_size=4, num_pos_feats=16,
    )  # fmt: skip
    prompt = SamPromptEncoderConfig(hidden_size=32, image_size=128, patch_size=16, mask_input_channels=4)
    decoder = SamMaskDecoderConfig(
        hidden_size=32, num_hidden_layers=2, num_attention_heads=2, mlp_dim=64, iou_head_hidden_dim=32
    )
    model = SamModel(
        SamConfig(vision_config=vision, prompt_encoder_config=prompt, mask_decoder_config=decoder)
    )
    path = tmp_path_factory.mktemp("sam")
    model.save_pretrained(path)
    proc = SamProcessor(SamImageProcessor(size={"longest_edge": 128}, pad_size={"height": 128, "width": 128}))
    proc.save_pretrained(path)
    return path


def test_tiny_sam_masks(tiny_sam: Path) -> None:
    img = np.random.default_rng(0).integers(0, 255, (96, 128, 3), dtype=np.uint8)
    seg = create_segmenter(f"sam://{tiny_sam}?points_per_side=4&pred_iou_thresh=-10")
    masks = seg.segment(img)
    assert masks, "a random SAM still returns masks when the IoU threshold is off"
    for m in masks:
        x0, y0, x1, y1 = m.box
        assert 0 <= x0 < x1 <= 128 and 0 <= y0 < y1 <= 96
        assert m.pixels.sum() == m.area_px
    boxes = np.array([m.box for m in masks], float)
    assert len(box_nms(boxes, np.array([m.score for m in masks]), 0.7)) == len(masks)  # already de-duplicated


def test_missing_weights(tmp_path: Path) -> None:
    with pytest.raises(ConfigError, match="no SAM weights"):
        create_segmenter(f"sam://{tmp_path}").segment(np.zeros((8, 8, 3), np.uint8))


def test_box_nms() -> None:
    boxes = np.array([[0, 0, 10, 10], [0, 0, 10, 9], [20, 20, 30, 30]], float)
    assert box_nms(boxes, np.array([0.5, 0.9, 0.1]), 0.7).tolist() == [1, 2]


def test_tiny_sam_masks_carry_per_mask_features_for_the_learned_scorer(tiny_sam: Path) -> None:
    from flexifly.vision.objectness import FEATURE_NAMES, MASK_FEATURE_SET, mask_features
    from flexifly.vision.segmentation import mask_set

    img = np.random.default_rng(1).integers(0, 255, (96, 128, 3), dtype=np.uint8)
    seg = create_segmenter(f"sam://{tiny_sam}?points_per_side=4&pred_iou_thresh=-10")
    ms = mask_set(seg, img, features=True)
    assert ms.feature_set == MASK_FEATURE_SET and ms.features is not None
    assert ms.features.shape == (len(ms), len(FEATURE_NAMES)) and np.all(np.isfinite(ms.features))
    np.testing.assert_allclose(ms.features, mask_features(img, seg.segment(img)), rtol=1e-6)
