"""Region proposal: group masks into at most ``k`` rectangular crops for a closer look.

Every method is a function ``propose(masks: MaskSet, k: int) -> list[Region]`` registered by name in
:data:`REGION_METHODS` (imported lazily). Methods never touch mask pixels: they work on boxes, centroids and areas.
"""

from __future__ import annotations

import importlib
from collections.abc import Callable

import numpy as np

from flexifly.errors import ConfigError
from flexifly.vision.types import MaskSet, Region

#: The aspect range (w / h) the seed constrains crops to: typical training images (640x480 = 1.33, 480x640 = 0.75).
ASPECT_MIN = 0.67
ASPECT_MAX = 1.5

DEFAULT_METHOD = "arck-window"

REGION_METHODS: dict[str, str] = {
    "whole": "flexifly.vision.region_baselines:whole",
    "grid": "flexifly.vision.region_baselines:grid",
    "kmeans": "flexifly.vision.region_baselines:kmeans",
    "hierarchical": "flexifly.vision.region_baselines:hierarchical",
    "arck": "flexifly.vision.arck:arck_seed",
    "arck-pad": "flexifly.vision.arck:arck_pad",
    "arck-zoom": "flexifly.vision.arck:arck_zoom",
    "arck-cover": "flexifly.vision.arck:arck_cover",
    "arck-window": "flexifly.vision.arck:arck_window",
    "arck-learned": "flexifly.vision.arck_learned:arck_learned",
}
#: Methods that read the masks' object-evidence features (``mask_set(..., features=True)``, ``graph://``'s own or per-mask ones).
FEATURE_METHODS = frozenset({"arck-learned"})

ProposeFn = Callable[[MaskSet, int], list[Region]]


def get_region_method(name: str) -> ProposeFn:
    """The proposer registered as ``name``; unknown names raise :class:`ConfigError` listing the known ones."""
    target = REGION_METHODS.get(name)
    if target is None:
        raise ConfigError(f"unknown region method '{name}'; known: {', '.join(sorted(REGION_METHODS))}")
    module_name, _, attr = target.partition(":")
    return getattr(importlib.import_module(module_name), attr)


def propose_regions(masks: MaskSet, k: int = 5, method: str = DEFAULT_METHOD) -> list[Region]:
    """Crops of ``masks`` by ``method``: at most ``k`` regions, each inside the image and non-empty.

    Zero masks fall back to the whole image (documented, so a caller still gets one crop to look at); ``k < 1``
    raises :class:`ConfigError`. ``k`` larger than the number of masks is allowed (fewer crops come back).
    """
    check_k(k)
    if len(masks) == 0:
        w, h = masks.image_wh
        return [Region(box=(0, 0, w, h), members=(), method=method)]
    regions = get_region_method(method)(masks, k)
    return regions[:k]


def needs_features(method: str) -> bool:
    """Whether ``method`` needs the masks' object-evidence features (see :data:`FEATURE_METHODS`)."""
    return method in FEATURE_METHODS


def check_k(k: int) -> None:
    if not isinstance(k, int | np.integer) or k < 1:
        raise ConfigError(f"k (number of crops) must be a positive integer, got {k!r}")


def union_box(boxes: np.ndarray) -> np.ndarray:
    """The smallest box ``(x0, y0, x1, y1)`` holding every row of ``boxes`` (M, 4)."""
    return np.array([boxes[:, 0].min(), boxes[:, 1].min(), boxes[:, 2].max(), boxes[:, 3].max()])


def pad_to_aspect(
    box: np.ndarray, image_wh: tuple[int, int], lo: float = ASPECT_MIN, hi: float = ASPECT_MAX
) -> np.ndarray:
    """Grow ``box`` (x0, y0, x1, y1 px, float) around its centre until w/h lies in [lo, hi], then shift it inside
    the image. Where the image is too small to grow into (a box wider than ``hi`` x the image height), the long side
    is trimmed around the centre instead, so the result always lies in [lo, hi] when the image allows any such box.
    Vectorised over a (M, 4) array as well.
    """
    b = np.array(box, dtype=np.float64, copy=True)
    single = b.ndim == 1
    b = b.reshape(-1, 4)
    w_img, h_img = image_wh
    w = np.maximum(b[:, 2] - b[:, 0], 1.0)
    h = np.maximum(b[:, 3] - b[:, 1], 1.0)
    new_w = np.minimum(np.maximum(w, lo * h), w_img)
    new_h = np.minimum(np.maximum(h, new_w / hi), h_img)
    new_w = np.minimum(np.maximum(new_w, lo * new_h), w_img)
    new_w = np.minimum(new_w, hi * new_h)  # trim where growing hit the image border
    new_h = np.minimum(new_h, new_w / lo)
    cx = (b[:, 0] + b[:, 2]) / 2
    cy = (b[:, 1] + b[:, 3]) / 2
    x0 = np.clip(cx - new_w / 2, 0, w_img - new_w)
    y0 = np.clip(cy - new_h / 2, 0, h_img - new_h)
    out = np.stack([x0, y0, x0 + new_w, y0 + new_h], axis=1)
    return out[0] if single else out


def to_region(box: np.ndarray, image_wh: tuple[int, int], members: np.ndarray, method: str) -> Region:
    """Round a float box outward to integer pixels inside the image and wrap it as a :class:`Region`."""
    w_img, h_img = image_wh
    x0 = int(np.clip(np.floor(box[0]), 0, w_img - 1))
    y0 = int(np.clip(np.floor(box[1]), 0, h_img - 1))
    x1 = int(np.clip(np.ceil(box[2]), x0 + 1, w_img))
    y1 = int(np.clip(np.ceil(box[3]), y0 + 1, h_img))
    return Region(box=(x0, y0, x1, y1), members=tuple(int(i) for i in members), method=method)


#: A VLM sees a crop resized so its longer side is this many px (LLaVA-1.5 / CLIP ViT-L/14-336 input).
INPUT_SIDE_PX = 336
#: An object needs about this many px (sqrt of box area) at the model's input to be recognised reliably
#: (COCO's "small" object bound is 32 x 32 px; detectors' recall drops sharply below it).
MIN_SIDE_PX = 32
