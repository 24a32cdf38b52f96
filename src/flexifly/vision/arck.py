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
  (adding the Ward-tree crops as candidates measured no better, docs/vision.md): a mask earns a crop a zoom credit
  that grows to 1 as it reaches the model's minimum size, so crops shrink onto clusters of small masks instead of
  spending one on nearly the whole image. It counts masks up to :data:`WINDOW_OBJECT_FRACTION` of the image, so a
  crop earns for a big object only when it holds it whole.

"Relevant" masks are object-sized: background segments (walls, floor, table tops) larger than
:data:`MAX_OBJECT_FRACTION` of the image are left out of the improved variants, since a crop enclosing them is the
whole view again. All of it works on boxes and centroids only (see :mod:`flexifly.vision.clustering`).
"""

from __future__ import annotations

import functools
from dataclasses import dataclass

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
        splits = {n: pair for n in current if (pair := tree.children(n)) is not None and deficit[n] > 0}
        if not splits:
            break
        worst = max(splits, key=lambda n: deficit[n])
        current.remove(worst)
        current.extend(splits[worst])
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
#: ... at these aspects (w / h): the seed's whole range [0.67, 1.5] (2 % inside it, so rounding to whole pixels
#: keeps every crop in range) plus 3:4, 1:1 and 4:3. The ends let a crop match a 3:2 photo or an elongated cluster
#: (the whole view of a 640x427 photo is a candidate only at 1.5).
WINDOW_ASPECTS = (ASPECT_MIN * 1.02, 0.75, 1.0, 4 / 3, ASPECT_MAX / 1.02)
#: ... slid by this fraction of the crop's size.
WINDOW_STRIDE = 0.25
#: Soft zoom credit of a mask in a crop: (sqrt(area) * 336 / crop side / 32) ** ZOOM_POWER, capped at 1, so a crop
#: earns most for masks that reach the model's minimum size and a little for those just below it. The power and the
#: intact credit below were chosen on the even-indexed coco-indoor-dev images and checked on the odd ones.
ZOOM_POWER = 4.0
#: Credit for a mask merely intact (whole) in a crop, relative to one that is intact and large enough.
INTACT_CREDIT = 0.05
#: ``arck-window`` counts masks up to this fraction of the image as object-sized (the other variants use
#: :data:`MAX_OBJECT_FRACTION`): a laptop, keyboard or potted plant near the camera fills 5-20 % of a photo, and
#: a crop must hold such a mask whole to earn for it, which keeps crops from cutting big objects. Larger segments
#: (walls, floor, table tops) are background. 0.2 beat 0.05 on both halves of coco-indoor-dev (docs/vision.md).
WINDOW_OBJECT_FRACTION = 0.2
#: A mask is intact in a crop when at least this fraction of its box lies inside (the bench's criterion).
INTACT_FRACTION = 0.9


@dataclass(frozen=True)
class WindowGrid:
    """The ``arck-window`` candidates of one image size, grouped by window size.

    Window ``j`` of size class ``c`` has its top-left corner at ``(xs[c][ix], ys[c][iy])`` with
    ``j = offsets[c] + iy * len(xs[c]) + ix``; ``sizes`` (C, 2) are (width, height) px. ``boxes`` (M, 4) lists
    every window in that order (x0, y0, x1, y1 px).
    """

    sizes: np.ndarray
    xs: tuple[np.ndarray, ...]
    ys: tuple[np.ndarray, ...]
    offsets: np.ndarray
    boxes: np.ndarray


@functools.lru_cache(maxsize=32)
def window_grid(image_wh: tuple[int, int]) -> WindowGrid:
    """Multi-scale sliding windows inside the image, every aspect in the seed's range (cached, read-only)."""
    w, h = image_wh
    longer = max(w, h)
    seen: set[tuple[float, float]] = set()
    sizes, xs_all, ys_all, boxes = [], [], [], []
    for s in WINDOW_SCALES:
        for a in WINDOW_ASPECTS:
            cw, ch = (s * longer, s * longer / a) if a >= 1 else (s * longer * a, s * longer)
            shrink = min(1.0, w / cw, h / ch)  # keep the aspect, fit inside the image
            cw, ch = round(cw * shrink, 3), round(ch * shrink, 3)
            if (cw, ch) in seen:
                continue
            seen.add((cw, ch))
            nx = int(np.ceil((w - cw) / (WINDOW_STRIDE * cw) - 1e-9)) + 1
            ny = int(np.ceil((h - ch) / (WINDOW_STRIDE * ch) - 1e-9)) + 1
            xs, ys = np.linspace(0, w - cw, nx), np.linspace(0, h - ch, ny)
            gx, gy = np.meshgrid(xs, ys)
            boxes.append(np.stack([gx.ravel(), gy.ravel(), gx.ravel() + cw, gy.ravel() + ch], axis=1))
            sizes.append((cw, ch))
            xs_all.append(xs.astype(np.float32))
            ys_all.append(ys.astype(np.float32))
    counts = [len(x) * len(y) for x, y in zip(xs_all, ys_all, strict=True)]
    grid = WindowGrid(
        sizes=np.array(sizes, dtype=np.float32),
        xs=tuple(xs_all),
        ys=tuple(ys_all),
        offsets=np.concatenate([[0], np.cumsum(counts)]).astype(np.int64),
        boxes=np.concatenate(boxes),
    )
    for arr in (grid.sizes, grid.offsets, grid.boxes, *grid.xs, *grid.ys):
        arr.setflags(write=False)
    return grid


def window_boxes(image_wh: tuple[int, int]) -> np.ndarray:
    """All ``arck-window`` candidates (M, 4) px, x0, y0, x1, y1 (cached, read-only)."""
    return window_grid(image_wh).boxes


def _window_credit(grid: WindowGrid, b: np.ndarray) -> np.ndarray:
    """Credit (N, M) float32 of each mask box ``b`` (N, 4) in each window: the soft zoom credit plus
    :data:`INTACT_CREDIT` where >= :data:`INTACT_FRACTION` of the box is inside, else 0.

    Per size class the overlap is separable (x overlap at each column times y overlap at each row), so the N x M
    matrix costs one multiply, one compare and one scale per entry; the overlaps of all classes come in one go.
    """
    n = len(b)
    bw, bh = b[:, 2] - b[:, 0], b[:, 3] - b[:, 1]
    need = (np.float32(INTACT_FRACTION) * bw * bh)[:, None, None]
    xs, ys = np.concatenate(grid.xs), np.concatenate(grid.ys)
    nxs = [len(x) for x in grid.xs]
    nys = [len(y) for y in grid.ys]
    cw = np.repeat(grid.sizes[:, 0], nxs)
    ch = np.repeat(grid.sizes[:, 1], nys)
    ox = np.minimum(xs + cw, b[:, 2:3]) - np.maximum(xs, b[:, 0:1])  # (N, sum nx)
    oy = np.minimum(ys + ch, b[:, 3:4]) - np.maximum(ys, b[:, 1:2])  # (N, sum ny)
    np.maximum(ox, 0, out=ox)
    np.maximum(oy, 0, out=oy)
    side = grid.sizes.max(1)
    zoom = np.minimum(
        np.sqrt(bw * bh)[:, None] * np.float32(INPUT_SIDE_PX / MIN_SIDE_PX) / side, np.float32(1)
    )
    zoom **= np.float32(ZOOM_POWER)
    zoom += np.float32(INTACT_CREDIT)  # (N, C)
    out = np.empty((n, int(grid.offsets[-1])), dtype=np.float32)
    hit = np.empty(out.shape, dtype=bool)
    x0 = y0 = 0
    for c, (nx, ny) in enumerate(zip(nxs, nys, strict=True)):
        lo, hi = grid.offsets[c], grid.offsets[c + 1]
        block = out[:, lo:hi].reshape(n, ny, nx)
        np.multiply(oy[:, y0 : y0 + ny, None], ox[:, None, x0 : x0 + nx], out=block)
        hblock = hit[:, lo:hi].reshape(n, ny, nx)
        np.greater_equal(block, need, out=hblock)
        np.multiply(hblock, zoom[:, c, None, None], out=block)
        x0 += nx
        y0 += ny
    return out


def arck_window(masks: MaskSet, k: int = 5) -> list[Region]:
    """Greedy soft maximum coverage over multi-scale windows (see the module docstring).

    Each object-sized mask (area <= :data:`WINDOW_OBJECT_FRACTION` of the image) earns a crop its soft zoom credit
    (see :data:`ZOOM_POWER`) when >= 90 % of its box lies inside, plus :data:`INTACT_CREDIT`; a crop's gain is the
    improvement over the credit the chosen crops already give each mask (diminishing returns: a mask counts once,
    at its best crop), and the k crops of largest gain are taken one by one. With multi-scale masks (the
    ``graph://`` default) a cluttered area votes with many masks, so small crops go where many small things are.
    The gains are updated incrementally: after a pick only the masks it improved are re-scored.
    """
    return greedy_windows(masks, k, None, "arck-window")


def greedy_windows(masks: MaskSet, k: int, weight: np.ndarray | None, method: str) -> list[Region]:
    """The greedy of :func:`arck_window`, each mask's credits scaled by ``weight`` (N,) >= 0 when given (the
    learned method's object evidence; ``None`` = every mask 1). Masks of zero weight earn nothing."""
    check_k(k)
    rel = relevant_index(masks, WINDOW_OBJECT_FRACTION)
    grid = window_grid(masks.image_wh)
    credit = _window_credit(grid, masks.boxes[rel].astype(np.float32))  # (N, M)
    if weight is not None:
        credit *= np.asarray(weight, dtype=np.float32)[rel, None]
    best = np.zeros(len(rel), dtype=np.float32)
    gain = credit.sum(0)  # improvement of each window over `best`
    chosen: list[int] = []
    for _ in range(min(k, credit.shape[1])):
        gain[chosen] = -1.0
        j = int(np.argmax(gain))
        if gain[j] <= 1e-6:
            break
        chosen.append(j)
        changed = np.nonzero(credit[:, j] > best)[0]
        if len(changed):
            # a mask's share of a window's gain drops from max(c - old, 0) to max(c - new, 0), i.e. by
            # clip(c, old, new) - old
            old, new = best[changed, None], credit[changed, j, None]
            sub = credit[changed]
            np.clip(sub, old, new, out=sub)
            gain -= sub.sum(0) - old.sum()
            best[changed] = new[:, 0]
    boxes = grid.boxes
    return [to_region(boxes[j], masks.image_wh, rel[credit[:, j] > 0], method) for j in chosen]
