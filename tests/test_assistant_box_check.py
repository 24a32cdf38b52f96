"""Issue 23: a detector's box is asked about again by the VLM on the box's crop (Perception.check_box), on the
simulated models of the honest twin, where a look-alike's or a hallucinated box scores like the target's."""

from __future__ import annotations

import numpy as np

from flexifly.assistant.perception import Perception, box_crop
from flexifly.cameras.sim import SimScene
from flexifly.models.vision import LabelLayer
from flexifly.world.plan import FloorPlan
from flexifly.world.world import World


def _close_up() -> tuple[np.ndarray, LabelLayer, dict[str, tuple[int, int, int, int]]]:
    """A 640 x 480 close-up of a desk holding a phone, a remote and a laptop (box x0, y0, x1, y1 px of each)."""
    lab = np.zeros((480, 640), np.int32)
    lab[:, :] = 1  # the desk top
    boxes = {"phone": (100, 100, 150, 190), "remote": (300, 120, 330, 230), "laptop": (420, 250, 620, 420)}
    for lid, (x0, y0, x1, y1) in zip((2, 3, 4), boxes.values(), strict=True):
        lab[y0:y1, x0:x1] = lid
    return (
        np.zeros((480, 640, 3), np.uint8),
        LabelLayer(lab, {1: "desk", 2: "phone", 3: "remote", 4: "laptop"}),
        boxes,
    )


def test_the_vlm_on_the_box_crop_confirms_the_phone_and_seldom_a_look_alike_or_a_hallucination() -> None:
    world = World.load("office")
    perception = Perception(FloorPlan.from_scenario(world.scenario), SimScene(world).cameras(), seed=3)
    image, layer, boxes = _close_up()
    n = 300
    rates = {
        name: sum(perception.check_box(image, box, "phone", layer) for _ in range(n)) / n
        for name, box in boxes.items()
    }
    # a phone filling the crop is answered at the model's ceiling (0.95); a resolved remote at 0.95 x 0.15 (POPE's
    # adversarial false-yes); a laptop only by a hallucination at the rate for its few things (a few per cent)
    assert rates["phone"] >= 0.88, rates
    assert rates["remote"] <= 0.25, rates
    assert rates["laptop"] <= 0.08, rates
    assert perception.stats.vlm_calls == 3 * n


def test_a_box_crop_has_context_and_stays_inside_the_image() -> None:
    assert box_crop((100, 100, 150, 190), 640, 480) == (75, 55, 175, 235)  # half the box on every side
    assert box_crop((0, 0, 10, 10), 640, 480) == (0, 0, 34, 34)  # at least 24 px, cut at the border
    assert box_crop((630, 470, 640, 480), 640, 480) == (606, 446, 640, 480)
    assert box_crop((700, 500, 710, 510), 640, 480) is None  # wholly outside: nothing to ask about
