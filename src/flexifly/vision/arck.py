"""ARCK-Means (Aspect Ratio Constrained K-Means) and improved variants.

* ``arck`` -- the seed: Ward clustering of all mask centroids into k; each cluster grows from the mask nearest its
  centre, and a mask joins only if the bounding rectangle keeps w/h in [0.67, 1.5]; masks that break it are dropped
  (the seed leaves their fate open).
* ``arck-pad`` -- every relevant mask is kept: the cluster's bounding rectangle is padded to the aspect range.
* ``arck-zoom`` -- divisive zoom under a crop budget: starting from one crop over all relevant masks, the crop in
  which the most masks would still be too small at the model's input (sqrt(area) * 336 / crop side < 32 px) is
  replaced by its two Ward children, until k crops. Covers every relevant mask, pads to the aspect range.
* ``arck-cover`` -- greedy maximum coverage over the padded crops of every Ward-tree node: pick the k crops that
  hold the most relevant masks intact and large enough; does not promise to cover every mask.
* ``arck-window`` (default) -- greedy soft maximum coverage over multi-scale sliding windows in the aspect range
  (adding the Ward-tree crops as candidates measured no better, docs/vision.md): a mask earns a crop a zoom credit that grows to 1 as it reaches the model's minimum size, so
  crops shrink onto clusters of small masks instead of spending one on nearly the whole image.

"Relevant" masks are object-sized: background segments (walls, floor, table tops) larger than
:data:`MAX_OBJECT_FRACTION` of the image are left out of the improved variants, since a crop enclosing them is the
whole view again. All of it works on boxes and centroids only (see :mod:`flexifly.vision.clustering`).
"""

from __future__ import annotations

import functools

import numpy as np

from flexifly.vision.clustering import ward_tree
from flexifly.vision.regions import (
    ASPECT_MAX,
    ASPECT_MIN,
    INPUT_SIDE_PX,
    MIN_SIDE_PX,
    check_k,
    pad_to_aspect,
    to_region,
    union_box,
)
from flexifly.vision.types import MaskSet, Region

#: Masks covering more than this fraction of the image are background for the improved variants (a 640x480 view:
#: 0.05 is 24% of each side, larger than any small-class COCO object in a room-scale view).
MAX_OBJECT_FRACTION = 0.05
#: Context margin added around each improved crop, as a fraction of its side, so objects whose segments fell into a
#: neighbouring cluster are still whole inside (detectors also do better with some context).
MARGIN_FRACTION = 0.10
#: ``arck-cover`` picks among many candidate crops and measured best without a margin (docs/vision.md).
COVER_MARGIN_FRACTION = 0.0


def arck_seed(masks: MaskSet, k: int = 5) -> list[Region]:
    """The seed's ARCK-Means (see the module docstring)."""
    check_k(k)
    labels = ward_tree(masks.centroids, masks.image_wh).cut(k)
    boxes = masks.boxes.tolist()
    cents = masks.centroids
    out = []
    for lab in range(int(labels.max()) + 1):
        idx = np.nonzero(labels == lab)[0]
        centre = cents[idx].mean(0)
        order = idx[np.argsort(((cents[idx] - centre) ** 2).sum(1), kind="stable")]
        x0, y0, x1, y1 = boxes[order[0]]
        kept = [int(order[0])]
        for i in order[1:].tolist():
            bx0, by0, bx1, by1 = boxes[i]
            nx0, ny0 = min(x0, bx0), min(y0, by0)
            nx1, ny1 = max(x1, bx1), max(y1, by1)
            aspect = (nx1 - nx0) / (ny1 - ny0)
            if ASPECT_MIN <= aspect <= ASPECT_MAX:
                x0, y0, x1, y1 = nx0, ny0, nx1, ny1
                kept.append(i)
        out.append(to_region(np.array([x0, y0, x1, y1]), masks.image_wh, np.array(kept), "arck"))
    return out


def relevant_index(masks: MaskSet, max_fraction: float | None = None) -> np.ndarray:
    """Indices of object-sized masks; all masks when none is (so a caller always gets crops)."""
    w, h = masks.image_wh
    frac = MAX_OBJECT_FRACTION if max_fraction is None else max_fraction
    idx = np.nonzero(masks.areas <= frac * w * h)[0]
    return idx if len(idx) else np.arange(len(masks))


def _finish(box: np.ndarray, masks: MaskSet, margin: float | None = None) -> np.ndarray:
    """Add the context margin and pad to the aspect range, inside the image."""
    margin = MARGIN_FRACTION if margin is None else margin
    b = np.array(box, dtype=np.float64).reshape(-1, 4)
    mw = (b[:, 2] - b[:, 0]) * margin
    mh = (b[:, 3] - b[:, 1]) * margin
    b = b + np.stack([-mw, -mh, mw, mh], axis=1)
    w, h = masks.image_wh
    b = np.clip(b, 0, [w, h, w, h])
    # aim 1 % inside the range so rounding to whole pixels cannot push a crop out of it
    return pad_to_aspect(b, masks.image_wh, ASPECT_MIN * 1.01, ASPECT_MAX / 1.01)


def arck_pad(masks: MaskSet, k: int = 5) -> list[Region]:
    """Ward clusters of relevant masks, every member kept, rectangle padded to the aspect range."""
    check_k(k)
    rel = relevant_index(masks)
    labels = ward_tree(masks.centroids[rel], masks.image_wh).cut(k)
    out = []
    for lab in range(int(labels.max()) + 1):
        idx = rel[labels == lab]
        box = _finish(union_box(masks.boxes[idx]), masks)[0]
        out.append(to_region(box, masks.image_wh, idx, "arck-pad"))
    return out


class _Tree:
    """Per-node boxes and members of the Ward tree over relevant masks (node ids as in :class:`WardTree`)."""

    def __init__(self, masks: MaskSet, rel: np.ndarray, margin: float | None = None) -> None:
        tree = ward_tree(masks.centroids[rel], masks.image_wh)
        self.n_leaves = tree.n_leaves
        self.merges = tree.merges
        leaf_members = [rel[tree.leaf_of == i] for i in range(tree.n_leaves)]
        self.members: list[np.ndarray] = list(leaf_members)
        for a, b in tree.merges:
            self.members.append(np.concatenate([self.members[a], self.members[b]]))
        self.raw = np.array([union_box(masks.boxes[m]) for m in self.members])
        self.boxes = _finish(self.raw, masks, margin)

    def children(self, node: int) -> tuple[int, int] | None:
        if node < self.n_leaves:
            return None
        a, b = self.merges[node - self.n_leaves]
        return int(a), int(b)


def _object_side(masks: MaskSet) -> np.ndarray:
    """sqrt of each mask's box area, px: the size the zoom criterion uses."""
    b = masks.boxes
    return np.sqrt((b[:, 2] - b[:, 0]) * (b[:, 3] - b[:, 1]))


def _need_side(boxes: np.ndarray) -> np.ndarray:
    """Object side (px in the source) needed to reach MIN_SIDE_PX after resizing each crop to INPUT_SIDE_PX."""
    side = np.maximum(boxes[:, 2] - boxes[:, 0], boxes[:, 3] - boxes[:, 1])
    return MIN_SIDE_PX * side / INPUT_SIDE_PX


def arck_zoom(masks: MaskSet, k: int = 5) -> list[Region]:
    """Divisive zoom under a budget of k crops (see the module docstring)."""
    check_k(k)
    rel = relevant_index(masks)
    tree = _Tree(masks, rel)
    obj = _object_side(masks)
    need = _need_side(tree.boxes)
    deficit = np.array([(obj[m] < need[i]).sum() for i, m in enumerate(tree.members)])
    current = [len(tree.members) - 1]
    while len(current) < k:
        splittable = [n for n in current if tree.children(n) is not None and deficit[n] > 0]
        if not splittable:
            break
        worst = max(splittable, key=lambda n: deficit[n])
        current.remove(worst)
        current.extend(tree.children(worst))  # type: ignore[arg-type]
    return [to_region(tree.boxes[n], masks.image_wh, tree.members[n], "arck-zoom") for n in current]


def arck_cover(masks: MaskSet, k: int = 5) -> list[Region]:
    """Greedy maximum coverage over Ward-tree crops (see the module docstring)."""
    check_k(k)
    rel = relevant_index(masks)
    tree = _Tree(masks, rel, COVER_MARGIN_FRACTION)
    cand = tree.boxes
    b = masks.boxes[rel]
    ix = np.clip(
        np.minimum(cand[:, None, 2], b[None, :, 2]) - np.maximum(cand[:, None, 0], b[None, :, 0]), 0, None
    )
    iy = np.clip(
        np.minimum(cand[:, None, 3], b[None, :, 3]) - np.maximum(cand[:, None, 1], b[None, :, 1]), 0, None
    )
    area = (b[:, 2] - b[:, 0]) * (b[:, 3] - b[:, 1])
    intact = ix * iy >= 0.9 * area[None, :]
    ok = intact & (_object_side(masks)[rel][None, :] >= _need_side(cand)[:, None])
    gain_w = ok.astype(np.float64) + 0.25 * intact
    covered = np.zeros(len(rel), dtype=bool)
    chosen: list[int] = []
    for _ in range(min(k, len(cand))):
        gain = (gain_w * ~covered[None, :]).sum(1)
        gain[chosen] = -1
        best = int(np.argmax(gain))
        if gain[best] <= 0:
            break
        chosen.append(best)
        covered |= ok[best]
    return [to_region(cand[n], masks.image_wh, tree.members[n], "arck-cover") for n in chosen]


#: ``arck-window`` candidate crops: longer side as these fractions of the image's longer side ...
WINDOW_SCALES = (0.25, 0.33, 0.42, 0.5, 0.6, 0.72, 0.85, 1.0)
#: ... at these aspects (w / h, inside the seed's range) ...
WINDOW_ASPECTS = (0.75, 1.0, 4 / 3)
#: ... slid by this fraction of the crop's size.
WINDOW_STRIDE = 0.25
#: Soft zoom credit of a mask in a crop: (sqrt(area) * 336 / crop side / 32) ** ZOOM_POWER, capped at 1, so a crop
#: earns most for masks that reach the model's minimum size and a little for those just below it. The power and the
#: intact credit below were chosen on the even-indexed coco-indoor-dev images and checked on the odd ones.
ZOOM_POWER = 4.0
#: Credit for a mask merely intact (whole) in a crop, relative to one that is intact and large enough.
INTACT_CREDIT = 0.05


@functools.lru_cache(maxsize=32)
def window_boxes(image_wh: tuple[int, int]) -> np.ndarray:
    """Multi-scale sliding windows (M, 4) px inside the image, every aspect in the seed's range (cached, read-only)."""
    w, h = image_wh
    longer = max(w, h)
    out = []
    for s in WINDOW_SCALES:
        for a in WINDOW_ASPECTS:
            cw, ch = (s * longer, s * longer / a) if a >= 1 else (s * longer * a, s * longer)
            shrink = min(1.0, w / cw, h / ch)  # keep the aspect, fit inside the image
            cw, ch = cw * shrink, ch * shrink
            nx = int(np.ceil((w - cw) / (WINDOW_STRIDE * cw) - 1e-9)) + 1
            ny = int(np.ceil((h - ch) / (WINDOW_STRIDE * ch) - 1e-9)) + 1
            xs, ys = np.meshgrid(np.linspace(0, w - cw, nx), np.linspace(0, h - ch, ny))
            xs, ys = xs.ravel(), ys.ravel()
            out.append(np.stack([xs, ys, xs + cw, ys + ch], axis=1))
    boxes = np.unique(np.round(np.concatenate(out), 3), axis=0).astype(np.float32)
    boxes.setflags(write=False)
    return boxes


def arck_window(masks: MaskSet, k: int = 5) -> list[Region]:
    """Greedy soft maximum coverage over multi-scale windows (see the module docstring).

    Each object-sized mask earns a crop its soft zoom credit (see :data:`ZOOM_POWER`) when >= 90 % of its box lies
    inside, plus :data:`INTACT_CREDIT`; a crop's gain is the improvement over the credit the chosen crops already give
    each mask, and the k crops of largest gain are taken one by one. With multi-scale masks (the ``graph://``
    default) a cluttered area votes with many masks, so small crops go where many small things are.
    """
    check_k(k)
    rel = relevant_index(masks)
    cand = window_boxes(masks.image_wh)
    b = masks.boxes[rel].astype(np.float32)
    ix = np.minimum(cand[:, 2:3], b[:, 2])
    ix -= np.maximum(cand[:, 0:1], b[:, 0])
    iy = np.minimum(cand[:, 3:4], b[:, 3])
    iy -= np.maximum(cand[:, 1:2], b[:, 1])
    np.maximum(ix, 0, out=ix)
    np.maximum(iy, 0, out=iy)
    ix *= iy
    area = (b[:, 2] - b[:, 0]) * (b[:, 3] - b[:, 1])
    intact = ix >= np.float32(0.9) * area
    side = np.maximum(cand[:, 2] - cand[:, 0], cand[:, 3] - cand[:, 1])
    sides, which = np.unique(side, return_inverse=True)  # windows share few sizes: power once per size
    zoom = np.sqrt(area) * np.float32(INPUT_SIDE_PX / MIN_SIDE_PX) / sides[:, None]
    np.minimum(zoom, 1.0, out=zoom)
    zoom **= np.float32(ZOOM_POWER)
    zoom += np.float32(INTACT_CREDIT)
    credit = zoom[which.ravel()]
    credit *= intact
    best = np.zeros(len(rel), dtype=np.float32)
    chosen: list[int] = []
    for _ in range(min(k, len(cand))):
        gain = np.maximum(credit, best).sum(1)  # = sum(best) + improvement; same argmax
        gain[chosen] = -1
        j = int(np.argmax(gain))
        if gain[j] <= best.sum() + 1e-6:
            break
        chosen.append(j)
        best = np.maximum(best, credit[j])
    boxes = cand.astype(np.float64)
    return [_window_region(boxes[j], masks, rel[intact[j]]) for j in chosen]


def _window_region(box: np.ndarray, masks: MaskSet, members: np.ndarray) -> Region:
    return to_region(box, masks.image_wh, members, "arck-window")
