"""Fast clustering of mask centroids (numpy only): Ward agglomeration over grid leaves, and Lloyd K-means.

Why leaves: exact agglomerative clustering of N points costs O(N^2) memory and time (SciPy's ``linkage`` on 3000
masks takes tens of ms). Masks are first binned into at most ``max_leaves`` occupied cells of a grid laid over the
image (O(N), one ``bincount``); Ward's criterion is then run exactly on the weighted cell centroids. With k = 5 and
48 leaves the cut differs from exact Ward only inside cells of about 1/7 of the image side.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

#: Leaves for the Ward stage: about 7 x 7 cells; enough for k <= 16 crops, small enough for a sub-ms merge loop.
MAX_LEAVES = 48


@dataclass(frozen=True)
class WardTree:
    """A Ward dendrogram over ``L`` leaves.

    ``leaf_of`` (N,) leaf index of every input point; ``merges`` (L - 1, 2) node ids merged at each step (ids < L
    are leaves, id ``L + s`` is the node made at step ``s``); ``leaf_weight`` (L,) points per leaf.
    """

    leaf_of: np.ndarray
    merges: np.ndarray
    leaf_weight: np.ndarray

    @property
    def n_leaves(self) -> int:
        return len(self.leaf_weight)

    def cut(self, k: int) -> np.ndarray:
        """Cluster label (0..k'-1, k' = min(k, L)) of every input point after undoing the last k - 1 merges."""
        n_leaves = self.n_leaves
        k = max(1, min(k, n_leaves))
        parent = np.arange(2 * n_leaves - 1)
        for s, (a, b) in enumerate(self.merges[: n_leaves - k]):
            parent[a] = parent[b] = n_leaves + s
        while True:  # pointer doubling: every node ends pointing at its top-most ancestor
            nxt = parent[parent]
            if np.array_equal(nxt, parent):
                break
            parent = nxt
        root = parent[:n_leaves]
        _, leaf_label = np.unique(root, return_inverse=True)
        return leaf_label[self.leaf_of]

    def node_leaves(self) -> list[np.ndarray]:
        """The leaf indices under every node id (leaves first, then merged nodes in merge order)."""
        nodes: list[np.ndarray] = [np.array([i]) for i in range(self.n_leaves)]
        for a, b in self.merges:
            nodes.append(np.concatenate([nodes[a], nodes[b]]))
        return nodes


def grid_leaves(points: np.ndarray, image_wh: tuple[int, int], max_leaves: int = MAX_LEAVES) -> np.ndarray:
    """Leaf index (0..L-1) of each point (N, 2 px): occupied cells of a grid shaped like the image."""
    n = len(points)
    if n <= max_leaves:
        return np.arange(n)
    w, h = image_wh
    gx = max(1, round(np.sqrt(max_leaves * w / h)))
    gy = max(1, max_leaves // gx)
    cx = np.clip((points[:, 0] * (gx / w)).astype(np.int64), 0, gx - 1)
    cy = np.clip((points[:, 1] * (gy / h)).astype(np.int64), 0, gy - 1)
    cell = cy * gx + cx
    _, leaf = np.unique(cell, return_inverse=True)
    return leaf


def ward_tree(points: np.ndarray, image_wh: tuple[int, int], max_leaves: int = MAX_LEAVES) -> WardTree:
    """Ward agglomeration of ``points`` (N, 2 px, N >= 1) over grid leaves; see the module docstring."""
    leaf_of = grid_leaves(points, image_wh, max_leaves)
    n_leaves = int(leaf_of.max()) + 1
    weight = np.bincount(leaf_of, minlength=n_leaves).astype(np.float64)
    cent = (
        np.stack(
            [
                np.bincount(leaf_of, weights=points[:, 0], minlength=n_leaves),
                np.bincount(leaf_of, weights=points[:, 1], minlength=n_leaves),
            ],
            axis=1,
        )
        / weight[:, None]
    )
    size = 2 * n_leaves - 1
    c = np.zeros((size, 2))
    c[:n_leaves] = cent
    wt = np.zeros(size)
    wt[:n_leaves] = weight
    active = np.zeros(size, dtype=bool)
    active[:n_leaves] = True
    # Ward merge cost between clusters i and j: n_i n_j / (n_i + n_j) * |c_i - c_j|^2
    d = np.full((size, size), np.inf)
    diff = cent[:, None, :] - cent[None, :, :]
    d[:n_leaves, :n_leaves] = (weight[:, None] * weight[None, :] / (weight[:, None] + weight[None, :])) * (
        diff**2
    ).sum(-1)
    np.fill_diagonal(d, np.inf)
    merges = np.zeros((n_leaves - 1, 2), dtype=np.int64)
    for s in range(n_leaves - 1):
        flat = int(np.argmin(d))
        a, b = divmod(flat, size)
        m = n_leaves + s
        wt[m] = wt[a] + wt[b]
        c[m] = (c[a] * wt[a] + c[b] * wt[b]) / wt[m]
        merges[s] = (a, b)
        active[a] = active[b] = False
        d[a, :] = d[:, a] = d[b, :] = d[:, b] = np.inf
        idx = np.nonzero(active)[0]
        if len(idx):
            cost = wt[m] * wt[idx] / (wt[m] + wt[idx]) * ((c[idx] - c[m]) ** 2).sum(-1)
            d[m, idx] = cost
            d[idx, m] = cost
        active[m] = True
    return WardTree(leaf_of=leaf_of, merges=merges, leaf_weight=weight)


def kmeans_labels(points: np.ndarray, k: int, seed: int = 0, iters: int = 20) -> np.ndarray:
    """Lloyd K-means with k-means++ seeding (numpy); labels (N,) in 0..min(k, N)-1 with every label used."""
    n = len(points)
    k = max(1, min(k, n))
    rng = np.random.default_rng(seed)
    centres = [points[rng.integers(n)]]
    d2 = ((points - centres[0]) ** 2).sum(1)
    for _ in range(1, k):
        total = d2.sum()
        j = int(rng.choice(n, p=d2 / total)) if total > 0 else int(rng.integers(n))
        centres.append(points[j])
        d2 = np.minimum(d2, ((points - points[j]) ** 2).sum(1))
    cen = np.array(centres, dtype=np.float64)
    labels = np.zeros(n, dtype=np.int64)
    for _ in range(iters):
        dist = ((points[:, None, :] - cen[None, :, :]) ** 2).sum(-1)
        new = dist.argmin(1)
        if _ and np.array_equal(new, labels):
            break
        labels = new
        cnt = np.bincount(labels, minlength=k)
        for ax in (0, 1):
            s = np.bincount(labels, weights=points[:, ax], minlength=k)
            cen[:, ax] = np.where(cnt > 0, s / np.maximum(cnt, 1), cen[:, ax])
    _, labels = np.unique(labels, return_inverse=True)
    return labels
