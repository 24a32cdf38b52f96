"""Canonical vision types: segmentation masks, their array form for fast clustering, and crop regions.

Image frame: pixels, x right, y down. Boxes are ``(x0, y0, x1, y1)`` in pixels with ``x1``/``y1`` exclusive
(width = ``x1 - x0``), so a box of a single pixel at (3, 4) is ``(3, 4, 4, 5)``.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np

from flexifly.errors import ConfigError
from flexifly.pixels import BoxPx


@dataclass(frozen=True)
class Mask:
    """One segment of an image.

    ``pixels`` is a bool array covering only the mask's box (shape ``(y1 - y0, x1 - x0)``), so thousands of masks of
    a 1280x720 mosaic stay small; :meth:`full` expands it to the image. ``box`` is ``(x0, y0, x1, y1)`` px in the
    source image, ``area_px`` the number of set pixels, ``centroid_px`` ``(x, y)`` px, ``score`` the segmenter's
    confidence in [0, 1] (1 for classical segmenters).
    """

    pixels: np.ndarray
    box: BoxPx
    area_px: int
    centroid_px: tuple[float, float]
    score: float = 1.0

    @classmethod
    def from_full(cls, full: np.ndarray, score: float = 1.0) -> Mask:
        """Build a mask from an image-sized bool array; raises :class:`ConfigError` when it is empty."""
        full = np.asarray(full, dtype=bool)
        if full.ndim != 2:
            raise ConfigError(f"a mask must be a 2-D bool array, got shape {full.shape}")
        ys, xs = np.nonzero(full)
        if len(xs) == 0:
            raise ConfigError("a mask must have at least one set pixel")
        x0, y0, x1, y1 = int(xs.min()), int(ys.min()), int(xs.max()) + 1, int(ys.max()) + 1
        return cls(
            pixels=full[y0:y1, x0:x1].copy(),
            box=(x0, y0, x1, y1),
            area_px=len(xs),
            centroid_px=(float(xs.mean()), float(ys.mean())),
            score=float(score),
        )

    def full(self, shape_hw: tuple[int, int]) -> np.ndarray:
        """The mask as an image-sized bool array of shape ``shape_hw`` (height, width)."""
        out = np.zeros(shape_hw, dtype=bool)
        x0, y0, x1, y1 = self.box
        out[y0:y1, x0:x1] = self.pixels
        return out


@dataclass(frozen=True)
class MaskSet:
    """Struct-of-arrays view of N masks: what region proposal clusters on (never the pixels).

    ``boxes`` (N, 4) float px ``x0, y0, x1, y1``; ``centroids`` (N, 2) px ``x, y``; ``areas`` (N,) px;
    ``image_wh`` the source image's ``(width, height)`` in px. ``features`` (N, F) float32, optional: per-mask
    object-evidence features (:mod:`flexifly.vision.objectness`) for the learned region method; ``None`` when the
    segmenter was not asked for them.
    """

    boxes: np.ndarray
    centroids: np.ndarray
    areas: np.ndarray
    image_wh: tuple[int, int]
    features: np.ndarray | None = field(default=None, compare=False)
    #: which features ``features`` holds (:data:`flexifly.vision.objectness.FEATURE_SETS`); ``None`` without them
    feature_set: str | None = field(default=None, compare=False)

    def __post_init__(self) -> None:
        w, h = self.image_wh
        if w <= 0 or h <= 0:
            raise ConfigError(f"image size must be positive, got {self.image_wh}")
        n = len(self.boxes)
        if self.boxes.shape != (n, 4) or self.centroids.shape != (n, 2) or self.areas.shape != (n,):
            raise ConfigError(
                f"mask arrays disagree: boxes {self.boxes.shape}, centroids {self.centroids.shape}, "
                f"areas {self.areas.shape}"
            )
        if n and (
            np.any(self.boxes[:, 2] <= self.boxes[:, 0]) or np.any(self.boxes[:, 3] <= self.boxes[:, 1])
        ):
            raise ConfigError("degenerate mask box (x1 <= x0 or y1 <= y0)")
        if self.features is not None and (self.features.ndim != 2 or len(self.features) != n):
            raise ConfigError(f"mask features {self.features.shape} do not match {n} masks")

    def __len__(self) -> int:
        return len(self.boxes)

    @classmethod
    def from_masks(cls, masks: Sequence[Mask], image_wh: tuple[int, int]) -> MaskSet:
        """Gather the boxes, centroids and areas of ``masks``."""
        n = len(masks)
        boxes = np.array([m.box for m in masks], dtype=np.float64).reshape(n, 4)
        cents = np.array([m.centroid_px for m in masks], dtype=np.float64).reshape(n, 2)
        areas = np.array([m.area_px for m in masks], dtype=np.float64).reshape(n)
        return cls(boxes=boxes, centroids=cents, areas=areas, image_wh=(int(image_wh[0]), int(image_wh[1])))

    @classmethod
    def from_boxes(cls, boxes: np.ndarray, image_wh: tuple[int, int]) -> MaskSet:
        """Masks known only by their boxes (synthetic data, detections): centroid = box centre, area = box area."""
        b = np.asarray(boxes, dtype=np.float64).reshape(-1, 4)
        cents = np.stack([(b[:, 0] + b[:, 2]) / 2, (b[:, 1] + b[:, 3]) / 2], axis=1)
        areas = (b[:, 2] - b[:, 0]) * (b[:, 3] - b[:, 1])
        return cls(boxes=b, centroids=cents, areas=areas, image_wh=(int(image_wh[0]), int(image_wh[1])))

    def subset(self, index: np.ndarray) -> MaskSet:
        """The masks selected by ``index`` (bool mask or integer indices)."""
        feats = None if self.features is None else self.features[index]
        return MaskSet(
            self.boxes[index],
            self.centroids[index],
            self.areas[index],
            self.image_wh,
            feats,
            self.feature_set,
        )


@dataclass(frozen=True)
class Region:
    """A rectangular crop proposed for a closer look.

    ``box`` is ``(x0, y0, x1, y1)`` px in the source image (inside it, non-empty); ``members`` the indices of the
    masks the crop was built from; ``method`` the proposer that made it.
    """

    box: BoxPx
    members: tuple[int, ...] = field(default=())
    method: str = ""

    @property
    def width_px(self) -> int:
        return self.box[2] - self.box[0]

    @property
    def height_px(self) -> int:
        return self.box[3] - self.box[1]

    @property
    def aspect(self) -> float:
        """Width / height."""
        return self.width_px / self.height_px

    def crop(self, image: np.ndarray) -> np.ndarray:
        """The pixels of this region from ``image`` (H x W [x C])."""
        x0, y0, x1, y1 = self.box
        return image[y0:y1, x0:x1]
