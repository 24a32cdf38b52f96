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
from flexifly.vision.types import Mask, MaskSet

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


MAX_IMAGE_PX = 40_000_000
"""Largest image read from a file, pixels (40 MP: a mosaic of four 4K cameras). The header says the size before
anything is decoded: a 1.6 MB PNG of 24000 x 24000 px took 23 s and 3.5 GB to segment."""


def image_size_px(head: bytes) -> tuple[int, int] | None:
    """(width, height) from a PNG's IHDR or a JPEG's start-of-frame marker; None for other formats."""
    if head[:8] == b"\x89PNG\r\n\x1a\n" and len(head) >= 24:
        return int.from_bytes(head[16:20], "big"), int.from_bytes(head[20:24], "big")
    if head[:2] != b"\xff\xd8":
        return None
    i = 2
    while i + 9 < len(head):
        if head[i] != 0xFF:
            return None
        marker, length = head[i + 1], int.from_bytes(head[i + 2 : i + 4], "big")
        if 0xC0 <= marker <= 0xCF and marker not in (0xC4, 0xC8, 0xCC):  # a start-of-frame
            return int.from_bytes(head[i + 7 : i + 9], "big"), int.from_bytes(head[i + 5 : i + 7], "big")
        i += 2 + length
    return None


def read_image(path: str | Path) -> np.ndarray:
    """Read an image file as H x W x 3 uint8 RGB; unreadable or empty files, and images over ``MAX_IMAGE_PX``,
    raise :class:`ConfigError`."""
    import cv2

    p = Path(path)
    if not p.is_file():
        raise ConfigError(f"image file not found: {p}")
    data = np.fromfile(str(p), dtype=np.uint8)
    size = image_size_px(data[:262144].tobytes())
    if size is not None and size[0] * size[1] > MAX_IMAGE_PX:
        raise ConfigError(
            f"image {p} is {size[0]} x {size[1]} px; at most {MAX_IMAGE_PX // 1_000_000} megapixels are read"
        )
    raw = data.tobytes()
    # a PNG ends with its IEND chunk (type, then a 4-byte CRC); without it libpng complains on stderr
    end = raw.rfind(b"IEND")
    if raw.startswith(b"\x89PNG\r\n\x1a\n") and (end < 0 or len(raw) < end + 8):
        raise ConfigError(f"cannot read image {p} (a PNG cut short: no IEND chunk)")
    img = cv2.imdecode(data, cv2.IMREAD_COLOR) if data.size else None
    if img is None:
        raise ConfigError(f"cannot read image {p} (empty or not an image)")
    if img.shape[0] * img.shape[1] > MAX_IMAGE_PX:  # a format whose header is not read above
        raise ConfigError(f"image {p} is {img.shape[1]} x {img.shape[0]} px; at most {MAX_IMAGE_PX} pixels")
    return check_image(np.ascontiguousarray(img[:, :, ::-1]))


def mask_set(segmenter: Segmenter, image: np.ndarray, features: bool = False) -> MaskSet:
    """The :class:`MaskSet` of ``segmenter``'s masks of ``image``: from its own ``mask_set`` when it has one (the
    same arrays without building each mask's pixels), else gathered from :meth:`Segmenter.segment`.

    ``features=True`` asks for the object-evidence features of the learned region method: ``graph://`` computes
    its own from its label images (``graph-segment-v1``); any other segmenter's masks are measured on their own
    pixels (:func:`flexifly.vision.objectness.mask_features`, ``mask-pixels-v1``: where ``sam://`` masks enter).
    """
    fast = getattr(segmenter, "mask_set", None)
    if features:
        if fast is not None and getattr(segmenter, "gives_features", False):
            return fast(image, features=True)
        from flexifly.vision.objectness import MASK_FEATURE_SET, mask_features

        img = check_image(image)
        masks = segmenter.segment(img)
        ms = MaskSet.from_masks(masks, (img.shape[1], img.shape[0]))
        return MaskSet(
            ms.boxes, ms.centroids, ms.areas, ms.image_wh, mask_features(img, masks), MASK_FEATURE_SET
        )
    if fast is not None:
        return fast(image)
    h, w = image.shape[:2]
    return MaskSet.from_masks(segmenter.segment(image), (w, h))


def label_stats(
    labels: np.ndarray, scale: float, min_area_px: int
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Per segment kept (area >= ``min_area_px`` in source pixels), in label order: its label, box at label
    resolution (N, 4) int, box in the source frame (N, 4) int, area (source px) and centroid (N, 2) px."""
    h, w = labels.shape
    flat = labels.ravel().astype(np.int64)
    n = int(flat.max()) + 1 if flat.size else 0
    counts = np.bincount(flat, minlength=n)
    # coordinate sums are whole numbers far below 2^53, so they are exact in any order
    sx = np.bincount(flat, weights=np.tile(np.arange(w, dtype=np.float64), h), minlength=n)
    sy = np.bincount(flat, weights=np.repeat(np.arange(h, dtype=np.float64), w), minlength=n)
    ids = np.flatnonzero(counts)
    area = (counts[ids] * scale * scale).astype(np.int64)  # truncated, as int() of the float
    keep = area >= min_area_px
    box = _label_boxes(flat, w, counts, ids)[keep]
    ids, area = ids[keep], area[keep]
    if scale != 1.0:
        x0, y0 = (box[:, 0] * scale).astype(np.int64), (box[:, 1] * scale).astype(np.int64)
        src = np.stack(
            [
                x0,
                y0,
                np.maximum(np.ceil(box[:, 2] * scale).astype(np.int64), x0 + 1),
                np.maximum(np.ceil(box[:, 3] * scale).astype(np.int64), y0 + 1),
            ],
            axis=1,
        )
    else:
        src = box
    c = counts[ids]
    cent = np.stack([(sx[ids] / c + 0.5) * scale - 0.5, (sy[ids] / c + 0.5) * scale - 0.5], axis=1)
    return ids, box, src, area, cent


def _label_boxes(flat: np.ndarray, w: int, counts: np.ndarray, ids: np.ndarray) -> np.ndarray:
    """Bounding box (x0, y0, x1, y1) px, stop exclusive, of each label in ``ids`` (those present, ascending) in the
    row-major labels ``flat`` of width ``w``: per-label minima and maxima of the pixels' columns and rows, which is
    what scipy.ndimage.find_objects gives, without importing scipy.ndimage (a quarter of a second) for it."""
    if ids.size == 0:
        return np.zeros((0, 4), np.int64)
    order = np.argsort(flat, kind="stable")  # pixels grouped by label, each label's in row-major order
    starts = (np.cumsum(counts) - counts)[ids]
    col = order % w
    row = order // w
    return np.stack(
        [
            np.minimum.reduceat(col, starts),
            row[starts],  # the first pixel of a label in row-major order is on its top row
            np.maximum.reduceat(col, starts) + 1,
            row[starts + counts[ids] - 1] + 1,  # and the last on its bottom row
        ],
        axis=1,
    ).astype(np.int64)


def labels_to_mask_set(
    labels: np.ndarray, image_wh: tuple[int, int], scale: float = 1.0, min_area_px: int = 1
) -> MaskSet:
    """:func:`labels_to_masks` gathered into a :class:`MaskSet` (the same boxes, centroids and areas) without
    building each mask's pixels: what region proposal needs."""
    _, _, src, area, cent = label_stats(labels, scale, min_area_px)
    return MaskSet(
        boxes=src.astype(np.float64),
        centroids=cent,
        areas=area.astype(np.float64),
        image_wh=(int(image_wh[0]), int(image_wh[1])),
    )


def labels_to_masks(labels: np.ndarray, scale: float = 1.0, min_area_px: int = 1) -> list[Mask]:
    """Turn an int label image (one id per segment, ids >= 0) into masks.

    ``scale`` maps label-image pixels to source pixels (``> 1`` when the segmenter ran on a downscaled copy); boxes,
    areas and centroids are given in the source frame, ``pixels`` stays at label resolution upscaled by nearest
    neighbour only when ``scale != 1``.
    """
    import cv2

    ids, box, src, area, cent = label_stats(labels, scale, min_area_px)
    masks: list[Mask] = []
    for lab, (bx0, by0, bx1, by1), sbox, a, c in zip(
        ids.tolist(), box.tolist(), src.tolist(), area.tolist(), cent.tolist(), strict=True
    ):
        pix = labels[by0:by1, bx0:bx1] == lab
        if scale != 1.0:
            pix = cv2.resize(
                pix.astype(np.uint8), (sbox[2] - sbox[0], sbox[3] - sbox[1]), interpolation=cv2.INTER_NEAREST
            ).astype(bool)
        masks.append(Mask(pixels=pix, box=tuple(sbox), area_px=a, centroid_px=(c[0], c[1])))
    return masks
