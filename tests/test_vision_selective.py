"""selective://: selective search proposals as box masks, alone and with graph:// masks; bad options."""

from __future__ import annotations

import numpy as np
import pytest

from flexifly.errors import ConfigError
from flexifly.vision.seg_selective import box_mask
from flexifly.vision.segmentation import create_segmenter

OBJECT = (200, 90, 224, 114)  # x0, y0, x1, y1 px: a 24 px object of four 12 px parts in different colours


def _image(seed: int = 0) -> np.ndarray:
    """Grey noisy background with one small object made of four strongly different colours (a phone, a label)."""
    rng = np.random.default_rng(seed)
    img = np.clip(128 + rng.integers(-6, 7, (240, 320, 3)), 0, 255).astype(np.uint8)
    x, y = OBJECT[:2]
    for i, colour in enumerate(((230, 30, 30), (30, 30, 230), (30, 200, 30), (240, 240, 40))):
        dx, dy = (i % 2) * 12, (i // 2) * 12
        img[y + dy : y + dy + 12, x + dx : x + dx + 12] = colour
    return img


def _best_iou(boxes: np.ndarray, box: tuple[int, int, int, int]) -> float:
    b = np.asarray(boxes, dtype=np.float64).reshape(-1, 4)
    ix = np.clip(np.minimum(b[:, 2], box[2]) - np.maximum(b[:, 0], box[0]), 0, None)
    iy = np.clip(np.minimum(b[:, 3], box[3]) - np.maximum(b[:, 1], box[1]), 0, None)
    inter = ix * iy
    area = (b[:, 2] - b[:, 0]) * (b[:, 3] - b[:, 1])
    ref = (box[2] - box[0]) * (box[3] - box[1])
    return float((inter / (area + ref - inter)).max())


def test_proposals_hold_a_multicoloured_object_that_graph_only_gets_in_parts() -> None:
    img = _image()
    graph = create_segmenter("graph://").segment(img)
    sel = create_segmenter("selective://").segment(img)
    assert _best_iou(np.array([m.box for m in graph]), OBJECT) < 0.9  # graph: a part or two, never the whole
    assert _best_iou(np.array([m.box for m in sel]), OBJECT) >= 0.9  # the hierarchy merges the parts into one
    for m in sel:  # box masks in the source frame
        x0, y0, x1, y1 = m.box
        assert 0 <= x0 < x1 <= 320 and 0 <= y0 < y1 <= 240
        assert m.area_px == (x1 - x0) * (y1 - y0) == m.pixels.sum()


def test_downscaled_search_reports_source_pixels_and_max_box_keeps_small_ones() -> None:
    big = np.repeat(np.repeat(_image(), 2, axis=0), 2, axis=1)  # 640 x 480, object at twice the coordinates
    masks = create_segmenter("selective://?max_side=320").segment(big)
    assert _best_iou(np.array([m.box for m in masks]), tuple(2 * v for v in OBJECT)) >= 0.8
    assert max(m.box[2] for m in masks) <= 640 and max(m.box[3] for m in masks) <= 480
    small = create_segmenter("selective://?max_side=320&max_box=0.1").segment(big)
    assert 0 < len(small) < len(masks)
    assert all(np.sqrt(m.area_px) <= 0.1 * 640 + 1e-9 for m in small)
    assert _best_iou(np.array([m.box for m in small]), tuple(2 * v for v in OBJECT)) >= 0.8


def test_graph_option_adds_the_graph_masks() -> None:
    img = _image()
    graph = create_segmenter("graph://").segment(img)
    alone = create_segmenter("selective://").segment(img)
    both = create_segmenter("selective://?graph=1").segment(img)
    assert len(both) == len(graph) + len(alone)
    assert [m.box for m in both[: len(graph)]] == [m.box for m in graph]


def test_box_mask_is_cheap_and_exact() -> None:
    m = box_mask((3, 4, 13, 9))
    assert m.area_px == 50 and m.pixels.shape == (5, 10) and m.pixels.all()
    assert m.centroid_px == pytest.approx((7.5, 6.0))
    full = m.full((12, 20))
    assert full.sum() == 50 and full[4, 3] and not full[9, 3]
    with pytest.raises(ConfigError):
        box_mask((5, 5, 5, 9))


@pytest.mark.parametrize(
    "bad",
    [
        "selective://?mode=slow",
        "selective://?max_side=-1",
        "selective://?max_side=4",
        "selective://?max_box=0",
        "selective://?max_box=1.5",
        "selective://?max_box=abc",
        "selective://?graph=maybe",
        "selective://?k=300",
    ],
)
def test_bad_options_raise_config_error(bad: str) -> None:
    with pytest.raises(ConfigError):
        create_segmenter(bad)


def test_bad_images_raise_config_error() -> None:
    seg = create_segmenter("selective://")
    with pytest.raises(ConfigError):
        seg.segment(np.zeros((1, 1, 3), np.uint8))
    with pytest.raises(ConfigError):
        seg.segment(np.zeros((10, 10, 3), np.float32))
