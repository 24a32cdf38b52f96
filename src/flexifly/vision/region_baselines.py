"""Baseline region proposers: the whole image, a fixed grid, K-means and unconstrained hierarchical clustering.

K-means and hierarchical cluster the centroids of *all* masks into k groups and crop the minimum axis-aligned
rectangle over each group's masks, as in the seed's comparison (its Figure "clustering" b and c).
"""

from __future__ import annotations

import numpy as np

from flexifly.vision.clustering import kmeans_labels, ward_tree
from flexifly.vision.regions import check_k, to_region, union_box
from flexifly.vision.types import MaskSet, Region


def whole(masks: MaskSet, k: int = 5) -> list[Region]:
    """One crop: the whole image (the seed's camera baseline)."""
    w, h = masks.image_wh
    return [Region(box=(0, 0, w, h), members=tuple(range(len(masks))), method="whole")]


def grid(masks: MaskSet, k: int = 5) -> list[Region]:
    """The largest rows x cols <= k grid whose cells keep an aspect in [0.5, 2] (k=5 on 4:3 gives 2 x 2)."""
    check_k(k)
    w, h = masks.image_wh
    best = (1, 1)
    for rows in range(1, k + 1):
        for cols in range(1, k // rows + 1):
            aspect = (w / cols) / (h / rows)
            if 0.5 <= aspect <= 2.0 and rows * cols > best[0] * best[1]:
                best = (rows, cols)
    rows, cols = best
    xs = np.linspace(0, w, cols + 1)
    ys = np.linspace(0, h, rows + 1)
    out = []
    cx, cy = masks.centroids[:, 0], masks.centroids[:, 1]
    for r in range(rows):
        for c in range(cols):
            box = np.array([xs[c], ys[r], xs[c + 1], ys[r + 1]])
            inside = np.nonzero((cx >= box[0]) & (cx < box[2]) & (cy >= box[1]) & (cy < box[3]))[0]
            out.append(to_region(box, masks.image_wh, inside, "grid"))
    return out


def _clusters_to_regions(masks: MaskSet, labels: np.ndarray, method: str) -> list[Region]:
    out = []
    for lab in range(int(labels.max()) + 1):
        idx = np.nonzero(labels == lab)[0]
        out.append(to_region(union_box(masks.boxes[idx]), masks.image_wh, idx, method))
    return out


def kmeans(masks: MaskSet, k: int = 5) -> list[Region]:
    """K-means (k-means++ seeded, seed 0) on mask centroids; one bounding rectangle per cluster."""
    check_k(k)
    return _clusters_to_regions(masks, kmeans_labels(masks.centroids, k), "kmeans")


def hierarchical(masks: MaskSet, k: int = 5) -> list[Region]:
    """Ward hierarchical clustering on mask centroids, no aspect constraint; one bounding rectangle per cluster."""
    check_k(k)
    return _clusters_to_regions(masks, ward_tree(masks.centroids, masks.image_wh).cut(k), "hierarchical")
