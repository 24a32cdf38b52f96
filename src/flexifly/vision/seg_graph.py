"""``graph://``: Felzenszwalb-Huttenlocher graph-based segmentation (OpenCV contrib ``ximgproc``), multi-scale.

One graph segmentation partitions the image at one scale, so an object is either one segment or pieces of one, or is
merged into its surroundings; which happens depends on the merge threshold. The default therefore segments at three
scales and returns the union of their (overlapping) masks, as selective search does (Uijlings et al. 2013): region
proposal then sees each object at the scale where it is a segment, and clutter (many small objects) gives many votes.

Address options (query): ``sigma`` (Gaussian pre-smoothing, px, default 0.8), ``k`` (merge threshold of the full
resolution level; larger gives larger segments, default 300), ``min_size`` (smallest segment, px at working
resolution, default 40), ``max_side`` (the image is downscaled so its longer side is at most this many px before
segmenting, default 640; 0 keeps full size), ``half`` (extra levels on a half-size copy as ``k:min_size`` pairs,
default ``150:10,300:20``; ``none`` for one level), ``impl`` (``auto``: the numba kernel of
:mod:`~flexifly.vision.felzenszwalb` when numba is installed, else OpenCV's own; ``opencv``; ``numba``: the same
labels on photos and rendered frames, the kernel about three times faster; drawn flat colour can differ where a
tiny region touches two neighbours across exactly equal edges, see that module). Sources: sigma 0.8 from Felzenszwalb & Huttenlocher (2004); the
levels were chosen on the even-indexed images of coco-indoor-dev and checked on the odd ones (docs/vision.md). Half-size
levels cost about a quarter of the full-size one (about 25 ms vs 110 ms at 640 px here).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar

import numpy as np

from flexifly.accel import HAVE_NUMBA
from flexifly.errors import ConfigError
from flexifly.registry import Address
from flexifly.vision.felzenszwalb import IMPLEMENTATIONS, NUMBA_MISSING, segment_labels
from flexifly.vision.segmentation import check_image, label_stats, labels_to_masks
from flexifly.vision.types import Mask, MaskSet

#: Default extra levels on the half-size copy: (k, min_size px at half resolution).
DEFAULT_HALF_LEVELS: tuple[tuple[float, int], ...] = ((150.0, 10), (300.0, 20))


def _parse_levels(text: str) -> tuple[tuple[float, int], ...]:
    if text.strip().lower() == "none":
        return ()
    levels = []
    for part in text.split(","):
        part = part.strip()
        if not part:
            continue
        k, sep, mn = part.partition(":")
        if not sep:
            raise ValueError(f"level '{part}' is not k:min_size")
        levels.append((float(k), int(mn)))
    return tuple(levels)


@dataclass(frozen=True)
class GraphSegmenter:
    """Multi-scale graph-based segmentation; see the module docstring for the parameters."""

    sigma: float = 0.8
    k: float = 300.0
    min_size: int = 40
    max_side: int = 640
    half: tuple[tuple[float, int], ...] = DEFAULT_HALF_LEVELS
    impl: str = "auto"
    #: ``mask_set(image, features=True)`` computes the learned region method's features
    gives_features: ClassVar[bool] = True

    @classmethod
    def from_address(cls, address: Address) -> GraphSegmenter:
        q = address.query
        try:
            seg = cls(
                sigma=float(q.get("sigma", cls.sigma)),
                k=float(q.get("k", cls.k)),
                min_size=int(q.get("min_size", cls.min_size)),
                max_side=int(q.get("max_side", cls.max_side)),
                half=_parse_levels(q["half"]) if "half" in q else DEFAULT_HALF_LEVELS,
                impl=q.get("impl", cls.impl),
            )
        except ValueError as exc:
            raise ConfigError(f"bad graph:// option in {address.raw!r}: {exc}") from exc
        if seg.sigma < 0 or seg.k <= 0 or seg.min_size < 1 or seg.max_side < 0:
            raise ConfigError(f"graph:// options out of range in {address.raw!r}")
        if any(k <= 0 or mn < 1 for k, mn in seg.half):
            raise ConfigError(f"graph:// half levels need k > 0 and min_size >= 1 in {address.raw!r}")
        if seg.impl not in IMPLEMENTATIONS:
            raise ConfigError(f"graph:// impl must be one of {', '.join(IMPLEMENTATIONS)} in {address.raw!r}")
        if seg.impl == "numba" and not HAVE_NUMBA:
            raise ConfigError(f"{address.raw!r}: {NUMBA_MISSING}")
        return seg

    def segment(self, image: np.ndarray) -> list[Mask]:
        """Masks of every level, in the source frame (they overlap across levels)."""
        img = check_image(image)
        w = img.shape[1]
        return [m for _, lab in self._levels(img) for m in labels_to_masks(lab, scale=w / lab.shape[1])]

    def mask_set(self, image: np.ndarray, features: bool = False) -> MaskSet:
        """:meth:`segment` as a :class:`MaskSet` (the same arrays, in the same order), without each mask's pixels.

        ``features=True`` also computes each mask's object-evidence features (:mod:`flexifly.vision.objectness`,
        ~15-25 ms per 640 px photo) for the learned region method.
        """
        from flexifly.vision.objectness import FEATURE_SET, cross_level_features, level_features

        img = check_image(image)
        wh = (img.shape[1], img.shape[0])
        boxes, cents, areas, feats, level = [], [], [], [], []
        for i, (level_img, lab) in enumerate(self._levels(img)):
            ids, box, src, area, cent = label_stats(lab, wh[0] / lab.shape[1], 1)
            boxes.append(src.astype(np.float64))
            cents.append(cent)
            areas.append(area.astype(np.float64))
            level.append(np.full(len(ids), i))
            if features:
                feats.append(level_features(level_img, lab, ids, box, i))
        b, c = np.concatenate(boxes), np.concatenate(cents)
        f = None
        if features:
            f = np.concatenate(
                [np.concatenate(feats), cross_level_features(b, c, np.concatenate(level), wh)], axis=1
            )
        return MaskSet(
            boxes=b,
            centroids=c,
            areas=np.concatenate(areas),
            image_wh=wh,
            features=f,
            feature_set=FEATURE_SET if features else None,
        )

    def _levels(self, img: np.ndarray) -> list[tuple[np.ndarray, np.ndarray]]:
        """(image, label image) of each level of a checked image (working resolution, then the half levels)."""
        import cv2

        h, w = img.shape[:2]
        if self.max_side and max(h, w) > self.max_side:
            s = max(h, w) / self.max_side
            img = cv2.resize(img, (round(w / s), round(h / s)), interpolation=cv2.INTER_AREA)
        img = np.ascontiguousarray(img)
        levels = [(img, segment_labels(img, self.sigma, self.k, self.min_size, self.impl))]
        if self.half and min(img.shape[:2]) >= 8:
            small = cv2.resize(img, (img.shape[1] // 2, img.shape[0] // 2), interpolation=cv2.INTER_AREA)
            levels += [(small, segment_labels(small, self.sigma, k, mn, self.impl)) for k, mn in self.half]
        return levels


def create(address: Address) -> GraphSegmenter:
    """Registry factory for ``graph://``."""
    return GraphSegmenter.from_address(address)
