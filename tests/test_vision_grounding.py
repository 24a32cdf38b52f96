"""The grounding pipeline on a synthetic view with the simulated perception model (sim://)."""

from __future__ import annotations

import numpy as np
import pytest

from flexifly.errors import BackendError, ConfigError
from flexifly.models.sim_perception import PARAMS, SimPerceptionParams
from flexifly.models.vision import LabelLayer, create_detector, create_vlm
from flexifly.vision.grounding import ground, merge_duplicates
from flexifly.vision.segmentation import create_segmenter

PHONE = (900, 500, 916, 510)  # x0, y0, x1, y1 px: 16 x 10 px in a 1280 x 720 view


def scene() -> tuple[np.ndarray, LabelLayer]:
    """A floor, a desk with a phone, a remote (look-alike), two cups and a book; label layer alongside."""
    rng = np.random.default_rng(0)
    img = np.full((720, 1280, 3), 170, np.uint8)
    labels = np.zeros((720, 1280), np.int32)
    img[420:620, 820:1160] = (120, 80, 40)  # desk
    objects = {
        1: ("cell phone", PHONE, (20, 20, 20)),
        2: ("remote", (1000, 540, 1024, 548), (60, 60, 60)),
        3: ("cup", (850, 450, 866, 466), (230, 230, 230)),
        4: ("cup", (200, 200, 216, 216), (200, 30, 30)),
        5: ("book", (1080, 450, 1120, 480), (30, 30, 200)),
    }
    for lab, (_, (x0, y0, x1, y1), colour) in objects.items():
        img[y0:y1, x0:x1] = colour
        labels[y0:y1, x0:x1] = lab
    img = np.clip(img.astype(int) + rng.integers(-4, 5, img.shape), 0, 255).astype(np.uint8)
    return img, LabelLayer(labels, {lab: v[0] for lab, v in objects.items()})


def _found(result) -> bool:  # type: ignore[no-untyped-def]
    for c in result.candidates:
        x0, y0, x1, y1 = c.box_px
        if x0 < PHONE[2] and x1 > PHONE[0] and y0 < PHONE[3] and y1 > PHONE[1] and c.from_detector:
            return True
    return False


def test_pipeline_finds_small_phone_and_counts_calls() -> None:
    img, labels = scene()
    # full resolution, one level: the phone is its own segment
    seg = create_segmenter("graph://?max_side=0&min_size=40&k=500&half=none")
    hits = {"arck-cover": 0, "arck-zoom": 0, "arck-window": 0, "whole": 0}
    for method in hits:
        for seed in range(8):
            vlm, det = create_vlm(f"sim://?seed={seed}"), create_detector(f"sim://?seed={seed}")
            res = ground(
                img, "cell phone", segmenter=seg, vlm=vlm, detector=det, method=method, labels=labels,
                to_floor=lambda b: ((b[0] + b[2]) / 200, (b[1] + b[3]) / 200),
            )  # fmt: skip
            assert res.vlm_calls == len(res.regions) == vlm.calls <= 5
            assert res.detector_calls == det.calls == sum(a.present for a in res.answers)
            assert [c.score for c in res.candidates] == sorted(
                (c.score for c in res.candidates), reverse=True
            )
            for c in res.candidates:
                assert c.floor is not None and c.floor.label == "cell phone"
                assert c.floor.xy == ((c.box_px[0] + c.box_px[2]) / 200, (c.box_px[1] + c.box_px[3]) / 200)
                rx0, ry0, rx1, ry1 = c.region.box
                assert rx0 <= c.box_px[0] + 1 and c.box_px[2] <= rx1 + 1
                assert ry0 <= c.box_px[1] + 1 and c.box_px[3] <= ry1 + 1
            hits[method] += _found(res)
    # the mechanism, not a scripted outcome: zooming makes the 16 x 10 px phone large enough to be recognised
    assert min(hits["arck-cover"], hits["arck-zoom"], hits["arck-window"]) > hits["whole"], hits
    assert max(hits["arck-cover"], hits["arck-zoom"], hits["arck-window"]) >= 4, hits


def test_same_seed_same_answer() -> None:
    img, labels = scene()
    seg = create_segmenter("graph://")
    runs = [
        ground(img, "cell phone", segmenter=seg, vlm=create_vlm("sim://?seed=3"), detector=create_detector("sim://?seed=3"), labels=labels)
        for _ in range(2)
    ]  # fmt: skip
    assert [c.box_px for c in runs[0].candidates] == [c.box_px for c in runs[1].candidates]


def test_sim_recognition_falls_with_size_and_cut_off() -> None:
    vlm = create_vlm("sim://?seed=0")
    perception = vlm.perception  # type: ignore[attr-defined]

    def prob(side: int, crop_side: int, inside: float = 1.0) -> float:
        lab = np.zeros((crop_side, crop_side), np.int32)
        w = max(1, int(side * inside))
        lab[:side, :w] = 1
        layer = LabelLayer(lab, {1: "cell phone"}, {1: side * side})
        return perception.recognition(np.zeros((crop_side, crop_side, 3), np.uint8), layer)[0][2]

    assert prob(20, 1000) < prob(20, 300) < prob(20, 100)
    assert prob(40, 200, inside=0.4) < prob(40, 200, inside=1.0)
    assert isinstance(PARAMS, SimPerceptionParams)


def test_sim_without_labels_and_bad_inputs() -> None:
    img = np.zeros((50, 50, 3), np.uint8)
    with pytest.raises(BackendError, match="label layer"):
        create_vlm("sim://").ask(img, "q", "cup")
    with pytest.raises(ConfigError):
        ground(
            np.zeros((0, 0, 3), np.uint8),
            "cup",
            segmenter=create_segmenter(),
            vlm=create_vlm(),
            detector=create_detector(),
        )
    with pytest.raises(ConfigError):
        ground(img, "", segmenter=create_segmenter(), vlm=create_vlm(), detector=create_detector())


def test_merge_duplicates_across_crops() -> None:
    boxes = np.array([[0, 0, 10, 10], [1, 1, 10, 10], [50, 50, 60, 60], [2, 2, 8, 8]], float)
    groups = merge_duplicates(boxes, np.array([0.9, 0.8, 0.7, 0.95]))
    assert [g[0] for g in groups] == [3, 2]
    assert sorted(groups[0][1]) == [0, 1, 3]
