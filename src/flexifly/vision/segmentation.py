"""Segmentation backends, chosen by address: ``graph://`` (default, OpenCV), ``sam://PATH`` (Segment Anything) or
``selective://`` (selective search proposals as box masks).

A segmenter turns an image (H x W x 3 uint8, RGB or BGR alike) into a list of :class:`~flexifly.vision.types.Mask`.
"""

from __future__ import annotations

from pathlib import Path
from typing import Protocol

import numpy as np

from flexifly.errors import ConfigError
from flexifly.registry import Address, Registry
from flexifly.vision.types import Mask

DEFAULT_SEGMENTER = "graph://"

SEGMENTERS: Registry[Segmenter] = Registry(
    "segmenter",
    {
        "graph": "flexifly.vision.seg_graph:create",
        "sam": "flexifly.vision.seg_sam:create",
        "selective": "flexifly.vision.seg_selective:create",
    },
)


class Segmenter(Protocol):
    """Image -> masks."""

    def segment(self, image: np.ndarray) -> list[Mask]:
        """Masks of ``image`` (H x W x 3 uint8) in its own pixel frame."""
        ...


def create_segmenter(address: str | Address = DEFAULT_SEGMENTER) -> Segmenter:
    """The segmenter named by ``address`` (``graph://?k=300&max_side=640``, ``sam:///models/sam-vit-base``)."""
    return SEGMENTERS.create(address)


def check_image(image: np.ndarray) -> np.ndarray:
    """Validate an H x W x 3 (or H x W) uint8 image; raise :class:`ConfigError` naming what is wrong."""
    if not isinstance(image, np.ndarray):
        raise ConfigError(f"an image must be a numpy array, got {type(image).__name__}")
    if image.ndim == 2:
        image = np.repeat(image[:, :, None], 3, axis=2)
    if image.ndim != 3 or image.shape[2] not in (3, 4):
        raise ConfigError(f"an image must be H x W x 3, got shape {image.shape}")
    if image.shape[0] < 2 or image.shape[1] < 2:
        raise ConfigError(f"the image is empty or too small: {image.shape[1]}x{image.shape[0]} px")
    if image.dtype != np.uint8:
        raise ConfigError(f"an image must be uint8, got {image.dtype}")
    return image[:, :, :3]


def read_image(path: str | Path) -> np.ndarray:
    """Read an image file as H x W x 3 uint8 RGB; unreadable or empty files raise :class:`ConfigError`."""
    import cv2

    p = Path(path)
    if not p.is_file():
        raise ConfigError(f"image file not found: {p}")
    data = np.fromfile(str(p), dtype=np.uint8)
    img = cv2.imdecode(data, cv2.IMREAD_COLOR) if data.size else None
    if img is None:
        raise ConfigError(f"cannot read image {p} (empty or not an image)")
    return check_image(np.ascontiguousarray(img[:, :, ::-1]))


def labels_to_masks(labels: np.ndarray, scale: float = 1.0, min_area_px: int = 1) -> list[Mask]:
    """Turn an int label image (one id per segment, ids >= 0) into masks.

    ``scale`` maps label-image pixels to source pixels (``> 1`` when the segmenter ran on a downscaled copy); boxes,
    areas and centroids are given in the source frame, ``pixels`` stays at label resolution upscaled by nearest
    neighbour only when ``scale != 1``.
    """
    import cv2
    from scipy.ndimage import find_objects

    h, w = labels.shape
    flat = labels.ravel().astype(np.int64)
    n = int(flat.max()) + 1 if flat.size else 0
    counts = np.bincount(flat, minlength=n)
    # coordinate sums are whole numbers far below 2^53, so they are exact in any order
    sx = np.bincount(flat, weights=np.tile(np.arange(w, dtype=np.float64), h), minlength=n)
    sy = np.bincount(flat, weights=np.repeat(np.arange(h, dtype=np.float64), w), minlength=n)
    boxes = find_objects(flat.reshape(h, w) + 1, n)  # bounding slices of label i at index i
    ids = np.flatnonzero(counts)
    masks: list[Mask] = []
    for lab in ids.tolist():
        area = int(counts[lab] * scale * scale)
        if area < min_area_px:
            continue
        rows, cols = boxes[lab]
        bx0, by0, bx1, by1 = cols.start, rows.start, cols.stop, rows.stop
        pix = labels[by0:by1, bx0:bx1] == lab
        box = (bx0, by0, bx1, by1)
        if scale != 1.0:
            box = (
                int(bx0 * scale),
                int(by0 * scale),
                max(int(np.ceil(bx1 * scale)), int(bx0 * scale) + 1),
                max(int(np.ceil(by1 * scale)), int(by0 * scale) + 1),
            )
            pix = cv2.resize(
                pix.astype(np.uint8), (box[2] - box[0], box[3] - box[1]), interpolation=cv2.INTER_NEAREST
            ).astype(bool)
        c = ((sx[lab] / counts[lab] + 0.5) * scale - 0.5, (sy[lab] / counts[lab] + 0.5) * scale - 0.5)
        masks.append(Mask(pixels=pix, box=box, area_px=area, centroid_px=(float(c[0]), float(c[1]))))
    return masks
