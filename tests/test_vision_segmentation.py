"""Segmentation: graph:// on a synthetic image, label images to masks, bad images, the regions CLI."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from flexifly.errors import ConfigError, UnknownBackendError
from flexifly.vision.segmentation import create_segmenter, label_stats, labels_to_masks, read_image


def _image() -> np.ndarray:
    img = np.full((240, 320, 3), 200, np.uint8)
    img[40:100, 30:120] = (200, 20, 20)
    img[150:200, 200:300] = (20, 20, 200)
    return img


def test_graph_finds_the_rectangles() -> None:
    masks = create_segmenter("graph://?min_size=20").segment(_image())
    boxes = np.array([m.box for m in masks])
    for rect in ((30, 40, 120, 100), (200, 150, 300, 200)):  # edges blur by the sigma 0.8 smoothing: +-4 px
        assert (np.abs(boxes - np.array(rect)).max(1) <= 4).any(), rect
    for m in masks:
        assert m.pixels.shape == (m.box[3] - m.box[1], m.box[2] - m.box[0]) and m.pixels.sum() == m.area_px


def test_downscaled_segmentation_reports_source_pixels() -> None:
    masks = create_segmenter("graph://?max_side=160&min_size=10&half=none").segment(_image())
    boxes = np.array([m.box for m in masks])
    assert boxes[:, 2].max() == 320 and boxes[:, 3].max() == 240  # source frame, not the 160 px working copy
    assert (np.abs(boxes - np.array((30, 40, 120, 100))).max(1) <= 6).any()
    assert sum(m.area_px for m in masks) == pytest.approx(320 * 240, rel=0.02)


def test_multiscale_levels_add_masks_and_bad_levels() -> None:
    one = create_segmenter("graph://?min_size=20&half=none").segment(_image())
    multi = create_segmenter("graph://?min_size=20&half=150:10,300:20").segment(_image())
    assert len(multi) > len(one)
    for m in multi:  # half-size levels still report source pixels
        x0, y0, x1, y1 = m.box
        assert 0 <= x0 < x1 <= 320 and 0 <= y0 < y1 <= 240
    boxes = np.array([m.box for m in multi[len(one) :]])
    assert (
        np.abs(boxes - np.array((30, 40, 120, 100))).max(1) <= 6
    ).any()  # the red rectangle at half size too
    for bad in ("graph://?half=150", "graph://?half=0:10", "graph://?k=-1"):
        with pytest.raises(ConfigError):
            create_segmenter(bad)


def test_labels_to_masks_exact() -> None:
    lab = np.zeros((4, 5), np.int32)
    lab[1:3, 2:5] = 3
    masks = labels_to_masks(lab)
    m = next(m for m in masks if m.box == (2, 1, 5, 3))
    assert m.area_px == 6 and m.centroid_px == pytest.approx((3.0, 1.5))


def test_bad_images(tmp_path: Path) -> None:
    (tmp_path / "empty.png").write_bytes(b"")
    (tmp_path / "junk.jpg").write_bytes(b"not an image")
    for name in ("empty.png", "junk.jpg", "missing.png"):
        with pytest.raises(ConfigError):
            read_image(tmp_path / name)
    with pytest.raises(ConfigError):
        create_segmenter().segment(np.zeros((1, 0, 3), np.uint8))
    with pytest.raises(ConfigError):
        create_segmenter().segment(np.zeros((10, 10, 3), np.float32))
    with pytest.raises(UnknownBackendError):
        create_segmenter("foo://")
    with pytest.raises(ConfigError):
        create_segmenter("graph://?k=abc")


def test_regions_cli_json_and_png(tmp_path: Path) -> None:
    import cv2

    src = tmp_path / "view.png"
    cv2.imwrite(str(src), _image())
    out = tmp_path / "annotated.png"
    proc = subprocess.run(
        [sys.executable, "-m", "flexifly.cli.main", "regions", str(src), "--k", "3", "--out", str(out), "--json"],
        capture_output=True, text=True, timeout=120,
    )  # fmt: skip
    assert proc.returncode == 0, proc.stderr
    doc = json.loads(proc.stdout)
    assert 1 <= len(doc["regions"]) <= 3 and doc["width_px"] == 320
    assert out.is_file() and cv2.imread(str(out)).shape == (240, 320, 3)
    bad = subprocess.run(
        [sys.executable, "-m", "flexifly.cli.main", "regions", str(tmp_path / "nope.png"), "--json"],
        capture_output=True, text=True, timeout=120,
    )  # fmt: skip
    assert bad.returncode != 0 and "not found" in bad.stderr


def _ties_image(seed: int) -> np.ndarray:
    """Flat blocks (many equal edge weights, zero and not), a ramp and noise in one corner."""
    rng = np.random.default_rng(seed)
    img = np.zeros((96, 128, 3), np.uint8)
    for _ in range(25):
        x, y = rng.integers(0, 120), rng.integers(0, 90)
        img[y : y + rng.integers(2, 30), x : x + rng.integers(2, 40)] = rng.integers(0, 256, 3)
    img[:, :, 1] += np.arange(128, dtype=np.uint8)[None, :] // 8
    img[60:, 80:] = rng.integers(0, 256, (36, 48, 3))
    return img


def _photo_like(seed: int) -> np.ndarray:
    """Shading, objects and sensor noise, as in a photo or a rendered frame (no two edges weigh the same)."""
    import cv2

    rng = np.random.default_rng(seed)
    img = cv2.resize(rng.uniform(40, 220, (6, 8, 3)), (320, 240), interpolation=cv2.INTER_CUBIC)
    for _ in range(12):
        x, y, r = rng.integers(0, 300), rng.integers(0, 220), int(rng.integers(4, 30))
        cv2.circle(img, (int(x), int(y)), r, rng.uniform(0, 255, 3).tolist(), -1)
    img += rng.normal(0.0, 3.0, img.shape)
    return np.clip(img, 0, 255).astype(np.uint8)


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_numba_kernel_gives_opencvs_labels(seed: int) -> None:
    """The compiled kernel numbers the same segments as OpenCV's GraphSegmentation on a photo-like image (three
    levels, as graph:// runs them), a grey copy and strips one or two pixels thin; on flat blocks (equal edge weights) the
    merge pass agrees too, and the small-region pass leaves no segment below min_size in either."""
    pytest.importorskip("numba")

    from flexifly.vision.felzenszwalb import segment_labels

    photo = _photo_like(seed)
    blocks = _ties_image(seed)
    cases = [
        (photo, 0.8, 300.0, 40),
        (photo, 0.0, 300.0, 1),  # no smoothing (OpenCV takes sigma <= 0 as 0.001): integer weights tie often
        (photo[::2, ::2].copy(), 0.8, 150.0, 10),
        (photo[::2, ::2].copy(), 0.8, 300.0, 20),
        (np.ascontiguousarray(photo[:, :, 1]), 0.8, 300.0, 20),
        (np.ascontiguousarray(photo[:2]), 0.8, 100.0, 5),
        (np.ascontiguousarray(photo[:, :1]), 0.8, 100.0, 5),
        (blocks, 0.8, 300.0, 1),
        (blocks, 0.5, 50.0, 1),
    ]
    for img, sigma, k, min_size in cases:
        ref = segment_labels(img, sigma, k, min_size, impl="opencv")
        got = segment_labels(img, sigma, k, min_size, impl="numba")
        assert got.dtype == np.int32 and got.shape == img.shape[:2]
        assert ref.max() > 0  # the cases have segments to get wrong
        np.testing.assert_array_equal(got, ref)
    for impl in ("opencv", "numba"):
        lab = segment_labels(blocks, 0.5, 50.0, 20, impl=impl)
        assert np.bincount(lab.ravel()).min() >= 20 and lab.max() > 20


def test_graph_impl_option() -> None:
    photo = _photo_like(3)
    a = create_segmenter("graph://?max_side=320&impl=opencv").segment(photo)
    b = create_segmenter("graph://?max_side=320").segment(photo)
    assert len(a) > 50
    assert [m.box for m in a] == [m.box for m in b] and [m.area_px for m in a] == [m.area_px for m in b]
    with pytest.raises(ConfigError, match="impl"):
        create_segmenter("graph://?impl=cuda")


@pytest.mark.parametrize("address", ["graph://?max_side=320", "graph://?max_side=200&half=none&min_size=5"])
def test_mask_set_equals_the_masks_gathered(address: str) -> None:
    """graph://'s MaskSet (no per-mask pixels) has exactly the arrays of its masks gathered, in the same order."""
    from flexifly.vision.segmentation import labels_to_mask_set, mask_set
    from flexifly.vision.types import MaskSet

    img = _photo_like(5)
    seg = create_segmenter(address)
    fast, slow = mask_set(seg, img), MaskSet.from_masks(seg.segment(img), (320, 240))
    assert len(fast) > 20 and fast.image_wh == slow.image_wh == (320, 240)
    for a, b in ((fast.boxes, slow.boxes), (fast.centroids, slow.centroids), (fast.areas, slow.areas)):
        assert a.dtype == b.dtype and np.array_equal(a, b)
    lab = np.repeat(np.repeat(np.arange(12, dtype=np.int32).reshape(3, 4), 3, 0), 5, 1)  # 9 x 20 blocks
    for scale, min_area in ((1.0, 1), (2.0, 1), (1.7, 60)):
        got = labels_to_mask_set(lab, (40, 18), scale, min_area)
        want = MaskSet.from_masks(labels_to_masks(lab, scale, min_area), (40, 18))
        assert np.array_equal(got.boxes, want.boxes) and np.array_equal(got.centroids, want.centroids)
        assert np.array_equal(got.areas, want.areas) and len(got) == (12 if min_area == 1 else 0)


def test_segment_speed_bench_compares_in_one_run() -> None:
    """``bench segment-speed`` times both implementations on a simulated mosaic in the same run and checks that
    their labels agree (no timing is asserted: this machine is shared)."""
    pytest.importorskip("numba")
    from flexifly.bench.registry import get_bench

    doc = get_bench("segment-speed")(seed=0, quick=True)
    m = doc["mosaic"]
    assert m["size"] == [800, 640] and m["same_labels"] is True
    assert (
        m["opencv_ms"] > 0
        and m["numba_ms"] > 0
        and doc["speedup"] == round(m["opencv_ms"] / m["numba_ms"], 2)
    )
    assert doc["photos"]["n"] == len(doc["by_image"]) - 1
    assert doc["photos"]["same_labels"] is True


def test_label_boxes_match_scipy_find_objects() -> None:
    """label_stats' boxes (numpy, no scipy.ndimage import at start-up) equal scipy.ndimage.find_objects' slices on
    random and blocky label images with gaps in the label ids, at several scales and minimum areas."""
    from scipy.ndimage import find_objects

    rng = np.random.default_rng(0)
    for trial in range(60):
        h, w = (int(v) for v in rng.integers(1, 50, 2))
        k = int(rng.integers(1, 30))
        lab = rng.integers(0, k, (h, w))
        if trial % 3 == 0:
            lab = np.repeat(np.repeat(rng.integers(0, k, ((h + 3) // 4, (w + 3) // 4)), 4, 0), 4, 1)[:h, :w]
        if trial % 5 == 0:
            lab = lab * 3
        for scale, min_area in ((1.0, 1), (2.0, 5), (1.5, 20)):
            ids, box, _, _, _ = label_stats(lab, scale, min_area)
            slices = find_objects(lab + 1, int(lab.max()) + 1)
            want = [(s[1].start, s[0].start, s[1].stop, s[0].stop) for s in (slices[i] for i in ids.tolist())]
            assert box.dtype == np.int64
            assert box.tolist() == [list(b) for b in want]
