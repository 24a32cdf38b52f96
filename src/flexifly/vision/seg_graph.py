"""``graph://``: Felzenszwalb-Huttenlocher graph-based segmentation (OpenCV contrib ``ximgproc``).

Address options (query): ``sigma`` (Gaussian pre-smoothing, px, default 0.8), ``k`` (merge threshold; larger gives
larger segments, default 500), ``min_size`` (smallest segment, px at working resolution, default 80) and
``max_side`` (the image is downscaled so its longer side is at most this many px before segmenting, default 640;
0 keeps full size). Defaults: sigma 0.8 as Felzenszwalb & Huttenlocher (2004) suggest; k 500 / min_size 80 gave the best
zoom recall of k in {150, 300, 500} on coco-indoor-dev (docs/vision.md) and about 150 segments per 640 px photo; ``max_side`` 640 segments a 1280x720 mosaic in about a quarter of the full-size time.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from flexifly.errors import ConfigError
from flexifly.registry import Address
from flexifly.vision.segmentation import check_image, labels_to_masks
from flexifly.vision.types import Mask


@dataclass(frozen=True)
class GraphSegmenter:
    """Graph-based segmentation; see the module docstring for the parameters."""

    sigma: float = 0.8
    k: float = 500.0
    min_size: int = 80
    max_side: int = 640

    @classmethod
    def from_address(cls, address: Address) -> GraphSegmenter:
        q = address.query
        try:
            return cls(
                sigma=float(q.get("sigma", cls.sigma)),
                k=float(q.get("k", cls.k)),
                min_size=int(q.get("min_size", cls.min_size)),
                max_side=int(q.get("max_side", cls.max_side)),
            )
        except ValueError as exc:
            raise ConfigError(f"bad graph:// option in {address.raw!r}: {exc}") from exc

    def segment(self, image: np.ndarray) -> list[Mask]:
        import cv2

        img = check_image(image)
        h, w = img.shape[:2]
        scale = 1.0
        if self.max_side and max(h, w) > self.max_side:
            scale = max(h, w) / self.max_side
            img = cv2.resize(img, (round(w / scale), round(h / scale)), interpolation=cv2.INTER_AREA)
            scale = w / img.shape[1]
        seg = cv2.ximgproc.segmentation.createGraphSegmentation(self.sigma, self.k, self.min_size)
        labels = seg.processImage(np.ascontiguousarray(img))
        return labels_to_masks(labels, scale=scale)


def create(address: Address) -> GraphSegmenter:
    """Registry factory for ``graph://``."""
    return GraphSegmenter.from_address(address)
