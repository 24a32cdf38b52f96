"""Felzenszwalb-Huttenlocher graph segmentation with the partition of OpenCV contrib's ``GraphSegmentation``.

OpenCV's ``cv2.ximgproc.segmentation`` implementation (the reference, and the fallback) spends most of its time on
memory: it sorts four directed edges per pixel and then walks them in weight order, so every step of the union-find
lands on a random pixel. :func:`segment_labels` computes the same partition (the same labels, numbered the same way,
except for exact ties in the small-region pass, below) with a `numba <https://numba.pydata.org>`_ kernel about three times faster (90 ms against 300 ms for a 800 x 640
mosaic here): one edge per pixel pair, a stable radix sort that moves each edge's weight with its index, the edge's
pixels computed from its index, and path halving in the union-find.

Why the partition is the same. Each undirected edge appears twice in OpenCV's list; the second copy never changes
anything (after the first copy merged its pixels they share a root; when the first was refused, a root whose
threshold is below the current weight can never merge again, since later weights are no smaller). The order of
edges of equal weight does not matter for the merge pass: a merge within a group of equal weight ``w`` leaves the
new component's threshold ``w + k / size`` at or above ``w``, so which components can still merge is fixed at the
group's start. It can matter in the small-region pass: a region below ``min_size`` between two neighbours across
edges of exactly equal weight joins whichever comes first. std::sort leaves that order unspecified (it differs
between C++ libraries, so OpenCV's own labels can differ between platforms there); this kernel orders equal
weights by edge index (every horizontal edge, row by row, then every vertical one) on every platform, which is one
of the orders OpenCV could produce. Exact ties need flat colour with no sensor noise, or no smoothing (sigma 0
leaves integer pixel values): on drawn flat-colour images with ``min_size`` > 1 the labels can differ from OpenCV's here (about 1 % of the pixels in a test image); on the 47
photos of coco-indoor-dev (three levels each: 141 label images) and on the simulator's mosaics (``bench tasks
--trials 10`` gives the same document either way) they are identical, as the tests check on photo-like images.

numba is an optional speed-up (``pip install 'flexifly[fast]'``); without it OpenCV runs.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import NDArray

from flexifly.accel import HAVE_NUMBA, njit
from flexifly.errors import ConfigError

#: implementations by name: ``auto`` takes numba when it imports, else OpenCV
IMPLEMENTATIONS: tuple[str, ...] = ("auto", "numba", "opencv")
NUMBA_MISSING = "graph segmentation with impl=numba needs numba (pip install 'flexifly[fast]') and FLEXIFLY_NUMBA not set to 0"


def segment_labels(
    image: NDArray[np.uint8], sigma: float, k: float, min_size: int, impl: str = "auto"
) -> NDArray[np.int32]:
    """Segment ids (H x W int32, numbered 0.. in pixel scan order) of ``image`` (H x W x C or H x W uint8) after
    Gaussian smoothing by ``sigma`` (px); ``k`` is the merge threshold, ``min_size`` the smallest segment (px)."""
    if impl not in IMPLEMENTATIONS:
        raise ConfigError(
            f"unknown graph segmentation implementation {impl!r} (use {', '.join(IMPLEMENTATIONS)})"
        )
    if impl == "opencv" or not HAVE_NUMBA:
        if impl == "numba":
            raise ConfigError(NUMBA_MISSING)
        return _opencv(image, sigma, k, min_size)
    import cv2

    s = sigma if sigma > 0 else 0.001  # as OpenCV's setSigma (a blur of one tap: none)
    f = cv2.GaussianBlur(image.astype(np.float32), (0, 0), s, s)  # as OpenCV's own pre-filter
    if f.ndim == 2:
        f = f[:, :, None]
    return _segment(np.ascontiguousarray(f), np.float32(k), int(min_size))


def warm() -> None:
    """Compile (or load from numba's cache) the kernel now, before worker processes fork (nothing without numba)."""
    if HAVE_NUMBA:
        _segment(np.zeros((2, 2, 3), np.float32), np.float32(1.0), 1)


def _opencv(image: NDArray[np.uint8], sigma: float, k: float, min_size: int) -> NDArray[np.int32]:
    import cv2

    seg = cv2.ximgproc.segmentation.createGraphSegmentation(sigma, k, min_size)
    return np.asarray(seg.processImage(image), dtype=np.int32)


@njit
def _find(parent: Any, p: int) -> int:
    while parent[p] != p:
        parent[p] = parent[parent[p]]  # path halving: the same roots, shorter walks
        p = parent[p]
    return p


@njit
def _weights(f: Any) -> Any:
    # edge e < h (w - 1): pixel (r, c) to (r, c + 1), row by row; then (r, c) to (r + 1, c). The colour
    # distance is summed in double and stored in float per channel, then its float square root, as OpenCV does.
    h, w, nc = f.shape
    out = np.empty(h * (w - 1) + (h - 1) * w, np.float32)
    e = 0
    for dr, dc in ((0, 1), (1, 0)):
        for r in range(h - dr):
            for c in range(w - dc):
                t = np.float32(0.0)
                for ch in range(nc):
                    d = np.float64(f[r, c, ch] - f[r + dr, c + dc, ch])
                    t = np.float32(np.float64(t) + d * d)
                out[e] = np.sqrt(t)
                e += 1
    return out


@njit
def _radix_sort(keys: Any) -> Any:
    # stable LSD radix sort of non-negative float bit patterns (their order is the floats' order), 8 bits a pass
    n = keys.size
    k, idx = keys.copy(), np.arange(n, dtype=np.int32)
    k2, idx2 = np.empty_like(k), np.empty_like(idx)
    cnt = np.empty(256, np.int64)
    for shift in range(0, 32, 8):
        cnt[:] = 0
        for i in range(n):
            cnt[(k[i] >> shift) & 255] += 1
        if cnt.max() == n:  # every key has the same byte here
            continue
        s = 0
        for b in range(256):
            c = cnt[b]
            cnt[b] = s
            s += c
        for i in range(n):
            b = (k[i] >> shift) & 255
            j = cnt[b]
            k2[j] = k[i]
            idx2[j] = idx[i]
            cnt[b] = j + 1
        k, k2 = k2, k
        idx, idx2 = idx2, idx
    return k, idx


@njit
def _segment(f: Any, k: Any, min_size: int) -> Any:
    h, w, _ = f.shape
    n, nr = h * w, h * (w - 1)
    keys, idx = _radix_sort(_weights(f).view(np.uint32))
    ws = keys.view(np.float32)
    ne = ws.size
    ea, eb = np.empty(ne, np.int32), np.empty(ne, np.int32)
    for t in range(ne):  # the edges' pixels in sorted order, read sequentially below
        e = idx[t]
        if e < nr:
            r = e // (w - 1)
            ea[t] = e + r
            eb[t] = e + r + 1
        else:
            ea[t] = e - nr
            eb[t] = e - nr + w
    parent = np.arange(n, dtype=np.int32)
    size = np.ones(n, dtype=np.int32)
    thr = np.full(n, k, dtype=np.float32)
    merged = np.zeros(ne, dtype=np.bool_)
    for t in range(ne):
        a, b = _find(parent, ea[t]), _find(parent, eb[t])
        if a != b and ws[t] <= thr[a] and ws[t] <= thr[b]:
            if size[a] < size[b]:
                a, b = b, a
            parent[b] = a
            size[a] += size[b]
            thr[a] = ws[t] + k / np.float32(size[a])
            merged[t] = True
    for t in range(ne):  # regions below min_size join a neighbour, cheapest edge first
        if merged[t] or ws[t] <= 0:
            continue
        a, b = _find(parent, ea[t]), _find(parent, eb[t])
        if a != b and (size[a] < min_size or size[b] < min_size):
            if size[a] < size[b]:
                a, b = b, a
            parent[b] = a
            size[a] += size[b]
    out = np.empty(n, dtype=np.int32)
    mapped = np.full(n, -1, dtype=np.int32)
    last = 0
    for p in range(n):
        root = _find(parent, p)
        if mapped[root] == -1:
            mapped[root] = last
            last += 1
        out[p] = mapped[root]
    return out.reshape(h, w)
