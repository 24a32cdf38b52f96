"""Learned object evidence: per-segment features from what ``graph://`` computes, and a small boosted-tree scorer.

Eleven sessions of single classical cues (size, fill, contrast, stability, priors) could not tell segments on objects
from texture fragments (docs/vision.md); together, and learned from annotated photos, they can. For each segment of
each graph level :func:`level_features` measures shape and size, position, colour and texture, the colour contrast
with a ring around its box and with the rest of its box, the edge strength along its boundary against the gradient
around it; :func:`cross_level_features` adds how well it is matched by a segment of the other levels and how
cluttered its box is. :class:`ObjectnessModel` scores them: a gradient-boosted tree ensemble (fitted by
``flexifly train objectness``, scikit-learn's HistGradientBoostingClassifier) exported to a ``.npz`` of plain arrays
that numpy evaluates, so the default install needs neither scikit-learn nor unpickling. The file carries
:data:`FEATURE_SET`; a file made for other features is refused on load.

Units: boxes x0, y0, x1, y1 px; positions are fractions of the image's width / height; areas fractions of the image.
"""

from __future__ import annotations

import functools
import json
import zipfile
from collections.abc import Sequence
from dataclasses import dataclass
from importlib import resources
from pathlib import Path

import numpy as np

from flexifly.errors import ConfigError
from flexifly.vision.types import Mask

#: Names the feature vector below computed from ``graph://``'s label images; a model file stamped with another name
#: (or other feature names) is refused.
FEATURE_SET = "graph-segment-v1"
#: The same names computed from masks known by their own pixels (``sam://``, any segmenter's ``segment()``, or masks
#: passed in; :func:`mask_features`): overlapping masks, no graph levels (``level`` 0, the cross-level IoUs 0), so
#: the values differ in kind from the graph ones and a model fitted on one set is refused for the other.
MASK_FEATURE_SET = "mask-pixels-v1"
FEATURE_SETS = (FEATURE_SET, MASK_FEATURE_SET)
LEVEL_FEATURES = (
    "log_area_frac", "log_aspect", "fill", "cx", "cy", "border_sides", "l_mean", "a_mean", "b_mean", "l_std",
    "grad_inside", "grad_boundary", "edge_ratio", "compactness", "ring_contrast", "box_contrast", "grad_ring",
    "level",
)  # fmt: skip
CROSS_FEATURES = (
    "iou_other_max",
    "iou_other_min",
    "log_centroids_inside",
    "log_containers",
    "log_masks",
    "log_side_frac",
)
FEATURE_NAMES: tuple[str, ...] = LEVEL_FEATURES + CROSS_FEATURES
#: The ring around a segment's box reaches this fraction of the box's width / height beyond each side.
RING_FRACTION = 0.5
#: The model shipped in the package (trained on coco-objectness-train + coco-indoor-dev; names in objectness.txt).
PACKAGED_MODEL = "objectness.npz"
TRAIN_HINT = "flexifly train objectness --out FILE"


def level_features(
    image: np.ndarray, labels: np.ndarray, ids: np.ndarray, box: np.ndarray, level: int
) -> np.ndarray:
    """Features (N, len(LEVEL_FEATURES)) float32 of the segments ``ids`` of one level.

    ``image`` H x W x 3 uint8 RGB at the label image's resolution; ``labels`` H x W int; ``box`` (N, 4) int the
    segments' boxes at that resolution (x1, y1 exclusive); ``level`` the level's index (0 = finest working level).
    """
    import cv2

    h, w = labels.shape
    lab = cv2.cvtColor(
        image.astype(np.float32) / np.float32(255), cv2.COLOR_RGB2Lab
    )  # L 0..100, a/b ~ -100..100
    grey = np.ascontiguousarray(lab[:, :, 0])
    grad = np.hypot(cv2.Sobel(grey, cv2.CV_32F, 1, 0, ksize=3), cv2.Sobel(grey, cv2.CV_32F, 0, 1, ksize=3))
    flat = labels.ravel().astype(np.int64)
    n = int(flat.max()) + 1
    chans = [lab[:, :, 0].ravel(), lab[:, :, 1].ravel(), lab[:, :, 2].ravel(), grad.ravel()]
    cnt = np.bincount(flat, minlength=n).astype(np.float64)
    sums = np.stack([np.bincount(flat, weights=c, minlength=n) for c in chans], axis=1)  # (n, 4)
    l_sq = np.bincount(flat, weights=chans[0].astype(np.float64) ** 2, minlength=n)
    edge = np.zeros((h, w), dtype=bool)
    dx = labels[:, 1:] != labels[:, :-1]
    dy = labels[1:, :] != labels[:-1, :]
    edge[:, 1:] |= dx
    edge[:, :-1] |= dx
    edge[1:, :] |= dy
    edge[:-1, :] |= dy
    on = edge.ravel()
    perim = np.bincount(flat[on], minlength=n).astype(np.float64)
    g_edge = np.bincount(flat[on], weights=chans[3][on], minlength=n)
    # summed-area table of L, a, b and gradient for the box and ring sums (the pixel count of a box is its area)
    sat = cv2.integral(
        np.ascontiguousarray(np.concatenate([lab, grad[:, :, None]], axis=2)), sdepth=cv2.CV_64F
    )

    def box_sum(b: np.ndarray) -> np.ndarray:
        x0, y0, x1, y1 = b[:, 0], b[:, 1], b[:, 2], b[:, 3]
        s4 = sat[y1, x1] - sat[y0, x1] - sat[y1, x0] + sat[y0, x0]
        return np.concatenate([s4, ((x1 - x0) * (y1 - y0))[:, None].astype(np.float64)], axis=1)

    b = box.astype(np.int64)
    bw, bh = b[:, 2] - b[:, 0], b[:, 3] - b[:, 1]
    gx, gy = np.ceil(bw * RING_FRACTION).astype(np.int64), np.ceil(bh * RING_FRACTION).astype(np.int64)
    ring_box = np.stack(
        [np.maximum(b[:, 0] - gx, 0), np.maximum(b[:, 1] - gy, 0), np.minimum(b[:, 2] + gx, w),
         np.minimum(b[:, 3] + gy, h)], axis=1,
    )  # fmt: skip
    c = cnt[ids]
    own = np.concatenate([sums[ids], c[:, None]], axis=1)  # (N, 5): L, a, b, grad, count
    in_box = box_sum(b)
    ring = box_sum(ring_box) - in_box
    rest = in_box - own
    mean = own[:, :3] / c[:, None]

    def mean_of(s: np.ndarray) -> np.ndarray:
        return s[:, :4] / np.maximum(s[:, 4:5], 1.0)

    ring_m, rest_m = mean_of(ring), mean_of(rest)
    ring_contrast = np.where(ring[:, 4] > 0, np.linalg.norm(mean - ring_m[:, :3], axis=1), 0.0)
    box_contrast = np.where(rest[:, 4] > 0, np.linalg.norm(mean - rest_m[:, :3], axis=1), 0.0)
    grad_in = own[:, 3] / c
    grad_b = g_edge[ids] / np.maximum(perim[ids], 1.0)
    l_var = np.maximum(l_sq[ids] / c - mean[:, 0] ** 2, 0.0)
    cx = (
        np.bincount(flat, weights=np.tile(np.arange(w, dtype=np.float64), h), minlength=n)[ids] / c + 0.5
    ) / w
    cy = (
        np.bincount(flat, weights=np.repeat(np.arange(h, dtype=np.float64), w), minlength=n)[ids] / c + 0.5
    ) / h
    border = (b[:, 0] == 0).astype(int) + (b[:, 1] == 0) + (b[:, 2] == w) + (b[:, 3] == h)
    out = np.stack(
        [
            np.log(c / (h * w)),
            np.log(bw / bh),
            c / (bw * bh),
            cx,
            cy,
            border,
            mean[:, 0] / 100,
            mean[:, 1] / 100,
            mean[:, 2] / 100,
            np.sqrt(l_var) / 100,
            grad_in,
            grad_b,
            grad_b / (ring_m[:, 3] + 1.0),
            perim[ids] / np.sqrt(c),
            ring_contrast / 100,
            box_contrast / 100,
            ring_m[:, 3],
            np.full(len(ids), level, dtype=np.float64),
        ],
        axis=1,
    )
    return out.astype(np.float32)


def _iou(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Box IoU matrix (len(a), len(b))."""
    ix = np.clip(np.minimum(a[:, None, 2], b[None, :, 2]) - np.maximum(a[:, None, 0], b[None, :, 0]), 0, None)
    iy = np.clip(np.minimum(a[:, None, 3], b[None, :, 3]) - np.maximum(a[:, None, 1], b[None, :, 1]), 0, None)
    inter = ix * iy
    area_a = (a[:, 2] - a[:, 0]) * (a[:, 3] - a[:, 1])
    area_b = (b[:, 2] - b[:, 0]) * (b[:, 3] - b[:, 1])
    return inter / (area_a[:, None] + area_b[None, :] - inter)


def cross_level_features(
    boxes: np.ndarray, centroids: np.ndarray, level: np.ndarray, image_wh: tuple[int, int]
) -> np.ndarray:
    """Features (N, len(CROSS_FEATURES)) float32 that compare each mask with the others of the image.

    ``boxes`` (N, 4) and ``centroids`` (N, 2) px in the source frame, ``level`` (N,) int the graph level of each.
    Agreement across scales: the best box IoU with a mask of each other level (max and min over those levels; 0
    with one level). Clutter: how many mask centroids lie in the box, how many masks hold >= 90 % of it.
    """
    n = len(boxes)
    b = boxes.astype(np.float32)
    ix = np.minimum(b[:, None, 2], b[None, :, 2])
    ix -= np.maximum(b[:, None, 0], b[None, :, 0])
    np.maximum(ix, 0, out=ix)
    iy = np.minimum(b[:, None, 3], b[None, :, 3])
    iy -= np.maximum(b[:, None, 1], b[None, :, 1])
    np.maximum(iy, 0, out=iy)
    inter = ix
    inter *= iy  # (n, n) box intersections px^2
    del iy
    area = (b[:, 2] - b[:, 0]) * (b[:, 3] - b[:, 1])
    containers = (inter >= np.float32(0.9) * area[:, None]).sum(1) - 1  # masks (other than itself) holding it
    union = area[:, None] + area[None, :]
    union -= inter
    iou = np.divide(inter, union, out=union)
    levels = np.unique(level)
    if len(levels) > 1:
        best = np.stack([iou[:, level == lv].max(1) for lv in levels], axis=1).astype(np.float64)
        best[np.arange(n), np.searchsorted(levels, level)] = np.nan
        iou_max, iou_min = np.nanmax(best, 1), np.nanmin(best, 1)
    else:
        iou_max = iou_min = np.zeros(n)
    cx, cy = centroids[:, 0].astype(np.float32), centroids[:, 1].astype(np.float32)
    inside = (cx[None, :] >= b[:, None, 0]) & (cx[None, :] < b[:, None, 2])
    inside &= (cy[None, :] >= b[:, None, 1]) & (cy[None, :] < b[:, None, 3])
    w, h = image_wh
    out = np.stack(
        [
            iou_max,
            iou_min,
            np.log1p(inside.sum(1) - 1),
            np.log1p(containers),
            np.full(n, np.log(max(n, 1))),
            np.log(np.sqrt(area) / max(w, h)),
        ],
        axis=1,
    )
    return out.astype(np.float32)


def mask_layers(masks: Sequence[Mask], shape_hw: tuple[int, int]) -> list[np.ndarray]:
    """Pack possibly overlapping masks into label images of masks that do not overlap (0 = no mask, ``i + 1`` =
    mask ``i``), largest masks first, each into the first layer where none of its pixels is taken."""
    layers: list[np.ndarray] = []
    for i in sorted(range(len(masks)), key=lambda j: -masks[j].area_px):
        m = masks[i]
        x0, y0, x1, y1 = m.box
        pix = np.asarray(m.pixels, dtype=bool)
        for lab in layers:
            window = lab[y0:y1, x0:x1]
            if not np.any(window[pix]):
                window[pix] = i + 1
                break
        else:
            lab = np.zeros(shape_hw, dtype=np.int32)
            lab[y0:y1, x0:x1][pix] = i + 1
            layers.append(lab)
    return layers


def mask_features(image: np.ndarray, masks: Sequence[Mask]) -> np.ndarray:
    """:data:`MASK_FEATURE_SET` features (N, len(FEATURE_NAMES)) float32 of masks known by their pixels.

    ``image`` H x W x 3 uint8 RGB, the masks in its frame (boxes px, ``pixels`` over each box, as ``sam://`` and
    every segmenter's ``segment()`` give them). Each mask is measured on its own pixels: the masks are packed into
    layers that do not overlap (:func:`mask_layers`) and each layer goes through :func:`level_features` as a label
    image, so a mask's boundary, ring and box contrast are the same whatever other masks there are; the
    cross-mask features (clutter, containers) come from :func:`cross_level_features` over all masks as one level.
    """
    n = len(masks)
    if n == 0:
        return np.zeros((0, len(FEATURE_NAMES)), dtype=np.float32)
    h, w = image.shape[:2]
    out = np.zeros((n, len(LEVEL_FEATURES)), dtype=np.float32)
    for lab in mask_layers(masks, (h, w)):
        present = np.unique(lab)
        ids = present[present > 0]
        idx = ids - 1
        box = np.array([masks[i].box for i in idx], dtype=np.int64).reshape(-1, 4)
        out[idx] = level_features(image, lab, ids, box, 0)
    boxes = np.array([m.box for m in masks], dtype=np.float64)
    cents = np.array([m.centroid_px for m in masks], dtype=np.float64)
    cross = cross_level_features(boxes, cents, np.zeros(n, dtype=np.int64), (w, h))
    return np.concatenate([out, cross], axis=1)


@dataclass(frozen=True)
class ObjectnessModel:
    """A boosted tree ensemble over :data:`FEATURE_NAMES`: ``score(features)`` is P(segment is an object).

    Trees are flattened: node ``i`` tests ``x[feature[i]] <= threshold[i]`` and goes to ``left[i]`` / ``right[i]``
    (indices into the same arrays); leaves carry ``value[i]`` (a raw log-odds contribution). ``roots`` holds each
    tree's root node. ``meta`` the stamp and provenance (feature set, training images, learner settings).
    """

    feature: np.ndarray
    threshold: np.ndarray
    left: np.ndarray
    right: np.ndarray
    is_leaf: np.ndarray
    value: np.ndarray
    roots: np.ndarray
    baseline: float
    depth: int
    meta: dict[str, object]
    #: the file it was read from ("" for a model fitted in this process), for error messages
    path: str = ""

    @property
    def feature_set(self) -> str:
        """The features it was fitted on (:data:`FEATURE_SET` or :data:`MASK_FEATURE_SET`)."""
        return str(self.meta.get("feature_set", ""))

    def check_features(self, feature_set: str | None) -> None:
        """Refuse masks whose features are named as another set than this model was fitted on (a clear error,
        what to run); features built by hand without a set name (``None``) are taken as they are."""
        if feature_set is not None and feature_set != self.feature_set:
            where = f"objectness model {self.path}" if self.path else "this objectness model"
            raise ConfigError(
                f"{where} was trained on {self.feature_set!r} features but the masks carry {feature_set!r} "
                f"(from another segmenter); train one on that segmenter's masks with "
                f"`flexifly train objectness --segmenter URI --out FILE`"
            )

    def score(self, features: np.ndarray) -> np.ndarray:
        """P(object) (N,) float32 for features (N, len(FEATURE_NAMES)); every tree walked in one vectorised pass."""
        x = np.asarray(features, dtype=np.float32)
        if x.ndim != 2 or x.shape[1] != len(FEATURE_NAMES):
            raise ConfigError(f"objectness features must be (N, {len(FEATURE_NAMES)}), got {x.shape}")
        n, t = len(x), len(self.roots)
        node = np.tile(self.roots, n)  # (N * T,) one walker per (sample, tree), sample-major
        where = np.repeat(np.arange(n) * x.shape[1], t)  # offset of each walker's sample in x.ravel()
        flat = x.ravel()
        active = np.flatnonzero(~self.is_leaf[node])
        for _ in range(self.depth):  # each step moves only the walkers not yet at a leaf
            if not len(active):
                break
            cur = node[active]
            go_left = flat[where[active] + self.feature[cur]] <= self.threshold[cur]
            nxt = np.where(go_left, self.left[cur], self.right[cur])
            node[active] = nxt
            active = active[~self.is_leaf[nxt]]
        node = node.reshape(n, t)
        raw = self.baseline + self.value[node].sum(1, dtype=np.float64)
        return (1.0 / (1.0 + np.exp(-raw))).astype(np.float32)

    def save(self, path: Path) -> None:
        """Write the ensemble as a ``.npz`` of plain arrays plus the JSON stamp (no pickles)."""
        np.savez_compressed(
            path,
            feature=self.feature.astype(np.int16),
            threshold=self.threshold.astype(np.float32),
            left=self.left.astype(np.int32),
            right=self.right.astype(np.int32),
            is_leaf=self.is_leaf.astype(bool),
            value=self.value.astype(np.float32),
            roots=self.roots.astype(np.int32),
            baseline=np.float64(self.baseline),
            depth=np.int32(self.depth),
            meta=np.array(json.dumps(self.meta)),
        )


def load_model(path: Path | str) -> ObjectnessModel:
    """Read a model file written by :meth:`ObjectnessModel.save`; a missing, corrupt or other-feature-set file
    raises :class:`ConfigError` naming it and the command that makes a new one."""
    p = Path(path)
    fix = f"make one with `{TRAIN_HINT}`"
    if not p.is_file():
        raise ConfigError(f"objectness model {p} not found; {fix}")
    try:
        with np.load(p, allow_pickle=False) as z:
            arrays = {k: z[k] for k in z.files}
        meta = json.loads(str(arrays["meta"]))
        model = ObjectnessModel(
            feature=arrays["feature"].astype(np.int64),
            threshold=arrays["threshold"].astype(np.float32),
            left=arrays["left"].astype(np.int64),
            right=arrays["right"].astype(np.int64),
            is_leaf=arrays["is_leaf"].astype(bool),
            value=arrays["value"].astype(np.float32),
            roots=arrays["roots"].astype(np.int64),
            baseline=float(arrays["baseline"]),
            depth=int(arrays["depth"]),
            meta=meta,
            path=str(p),
        )
    except (OSError, ValueError, KeyError, TypeError, EOFError, zipfile.BadZipFile) as exc:
        raise ConfigError(f"objectness model {p} is corrupt ({type(exc).__name__}: {exc}); {fix}") from exc
    n = len(model.feature)
    if not isinstance(meta, dict) or any(len(a) != n for a in (model.threshold, model.left, model.right,
                                                                model.is_leaf, model.value)):  # fmt: skip
        raise ConfigError(f"objectness model {p} is corrupt (node arrays disagree); {fix}")
    if meta.get("feature_set") not in FEATURE_SETS or tuple(meta.get("feature_names", ())) != FEATURE_NAMES:
        raise ConfigError(
            f"objectness model {p} was trained on features {meta.get('feature_set')!r}, this code computes "
            f"{' or '.join(repr(f) for f in FEATURE_SETS)}; retrain with `{TRAIN_HINT}`"
        )
    inner = ~model.is_leaf
    if n == 0 or np.any(model.feature[inner] < 0) or np.any(model.feature[inner] >= len(FEATURE_NAMES)) or np.any(
        (model.left[inner] < 0) | (model.left[inner] >= n) | (model.right[inner] < 0) | (model.right[inner] >= n)
    ) or np.any((model.roots < 0) | (model.roots >= n)):  # fmt: skip
        raise ConfigError(f"objectness model {p} is corrupt (node indices out of range); {fix}")
    return model


def packaged_model_path() -> Path:
    """Where the shipped model file lies inside the installed package."""
    return Path(str(resources.files("flexifly.vision").joinpath("data", PACKAGED_MODEL)))


@functools.lru_cache(maxsize=4)
def default_model(path: str | None = None) -> ObjectnessModel:
    """The shipped model (or ``path``), loaded once per process."""
    return load_model(path or packaged_model_path())
