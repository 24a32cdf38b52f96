"""Learned WINDOW objectness on coco-indoor-dev, cross-validated (issue 27, thirteenth session): measured, not kept.

Candidate object windows = every graph:// mask box plus the union box of every pair of adjacent segments of each
graph level (selective search's first grouping step). Per window the cues Alexe et al. (TPAMI 2012) found strongest:
superpixel straddling (SS, level 0 and level 2 superpixels, |s n w| from box overlap), colour contrast with the ring
(box grown 50 % a side; Lab mean distance and chi-square of a 4x4x4 Lab histogram), edge density (Canny) in the
inner ring (20 % of the side) and against the outer ring, multi-scale spectral-residual saliency (Hou & Zhang 2007,
32 and 64 px) inside / ring / Alexe's MS, plus size, aspect, position, border contact, fill, kind and level.
Label: box IoU >= 0.5 with any annotated instance (class-agnostic). Learner: the shipped scorer's
HistGradientBoosting settings. Folds as `flexifly bench regions` (dev image i in fold i % 5, each model fitted on
the other folds plus all of coco-objectness-train). The scored windows enter arck-window's greedy as weighted
box-masks beside (or instead of) the graph masks. Prints ROC AUC and zoom recall per variant; docs/vision.md has the
numbers. Run: .venv/bin/python scripts/window_objectness_cv.py (needs scikit-learn and the shared data; ~10 min
of CPU).
"""

from __future__ import annotations

import json
import sys
import time
from pathlib import Path

import cv2
import numpy as np
from sklearn.ensemble import HistGradientBoostingClassifier
from sklearn.metrics import roc_auc_score

from flexifly.bench.vision import GtObject, load_coco, score_crops
from flexifly.vision.arck import greedy_windows
from flexifly.vision.objectness_train import read_coco
from flexifly.vision.segmentation import _label_boxes, create_segmenter, label_stats, read_image
from flexifly.vision.types import MaskSet

DATA = Path("/work/shared/data")


def adjacency(lab):
    a = np.concatenate([lab[:, 1:].ravel(), lab[1:, :].ravel()]).astype(np.int64)
    b = np.concatenate([lab[:, :-1].ravel(), lab[:-1, :].ravel()]).astype(np.int64)
    m = a != b
    lo, hi = np.minimum(a[m], b[m]), np.maximum(a[m], b[m])
    n = int(lab.max()) + 1
    key, cnt = np.unique(lo * n + hi, return_counts=True)
    return key // n, key % n, cnt


def iou(a, b):
    ix = np.clip(np.minimum(a[:, None, 2], b[None, :, 2]) - np.maximum(a[:, None, 0], b[None, :, 0]), 0, None)
    iy = np.clip(np.minimum(a[:, None, 3], b[None, :, 3]) - np.maximum(a[:, None, 1], b[None, :, 1]), 0, None)
    inter = ix * iy
    aa = (a[:, 2] - a[:, 0]) * (a[:, 3] - a[:, 1])
    ab = (b[:, 2] - b[:, 0]) * (b[:, 3] - b[:, 1])
    return inter / (aa[:, None] + ab[None, :] - inter)


def sat(x):
    """summed-area table (H+1, W+1, C) float64 of x (H, W, C)."""
    s = np.zeros((x.shape[0] + 1, x.shape[1] + 1, x.shape[2]), np.float64)
    np.cumsum(np.cumsum(x, 0, dtype=np.float64), 1, out=s[1:, 1:])
    return s


def box_sums(S, b):
    x0, y0, x1, y1 = b[:, 0], b[:, 1], b[:, 2], b[:, 3]
    return S[y1, x1] - S[y0, x1] - S[y1, x0] + S[y0, x0]


def clipbox(b, w, h):
    b = np.round(b).astype(np.int64)
    b[:, 0] = np.clip(b[:, 0], 0, w - 1)
    b[:, 1] = np.clip(b[:, 1], 0, h - 1)
    b[:, 2] = np.clip(b[:, 2], b[:, 0] + 1, w)
    b[:, 3] = np.clip(b[:, 3], b[:, 1] + 1, h)
    return b


def grow(b, f, w, h):
    bw, bh = b[:, 2] - b[:, 0], b[:, 3] - b[:, 1]
    return clipbox(
        np.stack([b[:, 0] - f * bw, b[:, 1] - f * bh, b[:, 2] + f * bw, b[:, 3] + f * bh], 1), w, h
    )


def spectral_saliency(grey, side=64):
    """Hou & Zhang 2007 spectral residual saliency at side x side, resized back."""
    g = cv2.resize(grey, (side, side), interpolation=cv2.INTER_AREA).astype(np.float64)
    F = np.fft.fft2(g)
    la = np.log(np.abs(F) + 1e-9)
    ph = np.angle(F)
    res = la - cv2.blur(la, (3, 3))
    s = np.abs(np.fft.ifft2(np.exp(res + 1j * ph))) ** 2
    s = cv2.GaussianBlur(s, (0, 0), 2.5)
    s = s / (s.max() + 1e-12)
    return cv2.resize(s.astype(np.float32), (grey.shape[1], grey.shape[0]), interpolation=cv2.INTER_LINEAR)


NAMES = [
    "log_area",
    "log_aspect",
    "cx",
    "cy",
    "border",
    "log_side",
    "kind",
    "level",
    "fill",
    "ss0",
    "ss2",
    "cc_mean",
    "cc_hist",
    "ed_inner",
    "ed_in",
    "ed_ring",
    "ed_ratio",
    "ms_in",
    "ms_ratio",
    "ms_alexe",
    "grad_in",
    "l_std_in",
]


def window_features(img, levels, boxes_src, wh, kind, level, fill):
    """img working-res RGB uint8; levels label images; boxes in source frame."""
    H, W = img.shape[:2]
    s = W / wh[0]
    b = clipbox(boxes_src * s, W, H)
    lab = cv2.cvtColor(img.astype(np.float32) / 255, cv2.COLOR_RGB2Lab)
    grey = np.ascontiguousarray(lab[:, :, 0])
    grad = np.hypot(cv2.Sobel(grey, cv2.CV_32F, 1, 0), cv2.Sobel(grey, cv2.CV_32F, 0, 1))
    edges = cv2.Canny(img, 80, 160) > 0
    sal = np.maximum.reduce([spectral_saliency(grey, s_) for s_ in (32, 64)])  # multi-scale
    thr = sal > 0.25
    chans = np.concatenate(
        [
            lab,
            lab[:, :, :1] ** 2,
            grad[:, :, None],
            edges[:, :, None].astype(np.float32),
            sal[:, :, None],
            thr[:, :, None].astype(np.float32),
            (sal * thr)[:, :, None],
        ],
        2,
    )
    S = sat(chans)
    # colour histogram 4x4x4 at half res
    q = (
        np.clip(((lab[:, :, 0] / 100.001) * 4).astype(int), 0, 3) * 16
        + np.clip(((lab[:, :, 1] + 80) / 160.001 * 4).astype(int), 0, 3) * 4
        + np.clip(((lab[:, :, 2] + 80) / 160.001 * 4).astype(int), 0, 3)
    )
    qh = q[::2, ::2]
    oh = np.zeros((*qh.shape, 64), np.float32)
    np.put_along_axis(oh, qh[:, :, None], 1.0, axis=2)
    SH = sat(oh)
    area = ((b[:, 2] - b[:, 0]) * (b[:, 3] - b[:, 1])).astype(np.float64)
    inb = box_sums(S, b)
    rb = grow(b, 0.5, W, H)
    ra = ((rb[:, 2] - rb[:, 0]) * (rb[:, 3] - rb[:, 1])).astype(np.float64) - area
    ring = box_sums(S, rb) - inb
    shr = np.stack(
        [
            b[:, 0] + (b[:, 2] - b[:, 0]) * 0.2,
            b[:, 1] + (b[:, 3] - b[:, 1]) * 0.2,
            b[:, 2] - (b[:, 2] - b[:, 0]) * 0.2,
            b[:, 3] - (b[:, 3] - b[:, 1]) * 0.2,
        ],
        1,
    )
    shr = clipbox(shr, W, H)
    inner_a = area - ((shr[:, 2] - shr[:, 0]) * (shr[:, 3] - shr[:, 1]))
    inner = inb - box_sums(S, shr)
    ra_ = np.maximum(ra, 1)[:, None]
    mi, mr = inb / area[:, None], ring / ra_
    cc_mean = np.linalg.norm(mi[:, :3] - mr[:, :3], axis=1) / 100 * (ra > 0)
    hb, hr = b // 2, rb // 2
    hb[:, 2:] = np.maximum(hb[:, 2:], hb[:, :2] + 1)
    hr[:, 2:] = np.maximum(hr[:, 2:], hr[:, :2] + 1)
    hi_ = box_sums(SH, hb)
    ho = box_sums(SH, hr) - hi_
    hi_ /= np.maximum(hi_.sum(1, keepdims=True), 1)
    ho /= np.maximum(ho.sum(1, keepdims=True), 1)
    cc_hist = 0.5 * ((hi_ - ho) ** 2 / (hi_ + ho + 1e-9)).sum(1)
    ed_inner = inner[:, 5] / np.maximum(inner_a, 1)
    ed_in, ed_ring = mi[:, 5], mr[:, 5]
    ms_in = mi[:, 6]
    ms_ratio = ms_in / (mr[:, 6] + 1e-3)
    ms_alexe = inb[:, 8] / area * (inb[:, 7] / area)
    l_std = np.sqrt(np.maximum(mi[:, 3] - mi[:, 0] ** 2, 0)) / 100
    ss = []
    for li in (0, 2):
        L = levels[min(li, len(levels) - 1)]
        sc = L.shape[1] / W
        flat = L.ravel().astype(np.int64)
        n = int(flat.max()) + 1
        cnt = np.bincount(flat, minlength=n).astype(np.float64)
        ids = np.flatnonzero(cnt)
        sb = _label_boxes(flat, L.shape[1], cnt.astype(np.int64), ids).astype(np.float32)
        bb = (b * sc).astype(np.float32)
        ix = np.clip(
            np.minimum(bb[:, None, 2], sb[None, :, 2]) - np.maximum(bb[:, None, 0], sb[None, :, 0]), 0, None
        )
        iy = np.clip(
            np.minimum(bb[:, None, 3], sb[None, :, 3]) - np.maximum(bb[:, None, 1], sb[None, :, 1]), 0, None
        )
        sba = (sb[:, 2] - sb[:, 0]) * (sb[:, 3] - sb[:, 1])
        inside = ix * iy / sba[None, :] * cnt[ids][None, :].astype(np.float32)  # approx |s ∩ w|
        outside = cnt[ids][None, :] - inside
        ss.append(1 - np.minimum(inside, outside).sum(1) / (area * sc * sc))
    w0, h0 = wh
    bs = boxes_src
    bw, bh = bs[:, 2] - bs[:, 0], bs[:, 3] - bs[:, 1]
    border = (bs[:, 0] <= 1).astype(int) + (bs[:, 1] <= 1) + (bs[:, 2] >= w0 - 1) + (bs[:, 3] >= h0 - 1)
    F = np.stack(
        [
            np.log(bw * bh / (w0 * h0)),
            np.log(bw / bh),
            (bs[:, 0] + bs[:, 2]) / 2 / w0,
            (bs[:, 1] + bs[:, 3]) / 2 / h0,
            border,
            np.log(np.sqrt(bw * bh) / max(w0, h0)),
            kind,
            level,
            fill,
            ss[0],
            ss[1],
            cc_mean,
            cc_hist,
            ed_inner,
            ed_in,
            ed_ring,
            ed_inner / (ed_ring + 0.01),
            ms_in,
            ms_ratio,
            ms_alexe,
            mi[:, 4],
            l_std,
        ],
        1,
    )
    return F.astype(np.float32)


def pairs(lab, wh):
    """Union boxes (source px) and fill of every pair of adjacent segments of one level."""
    scale = wh[0] / lab.shape[1]
    ids, box, _, area, _ = label_stats(lab, scale, 1)
    n = int(lab.max()) + 1
    B = np.zeros((n, 4))
    B[ids] = box
    A = np.zeros(n)
    A[ids] = area / scale**2
    i, j, _ = adjacency(lab)
    pb = np.stack(
        [
            np.minimum(B[i, 0], B[j, 0]),
            np.minimum(B[i, 1], B[j, 1]),
            np.maximum(B[i, 2], B[j, 2]),
            np.maximum(B[i, 3], B[j, 3]),
        ],
        1,
    )
    fill = (A[i] + A[j]) / ((pb[:, 2] - pb[:, 0]) * (pb[:, 3] - pb[:, 1]))
    return pb * scale, fill


def image_windows(seg, img):
    ms = seg.mask_set(img, features=True)
    lv = seg._levels(img)
    wh = (img.shape[1], img.shape[0])
    mb = ms.boxes
    bx, kd, lvl, fl = (
        [mb],
        [np.zeros(len(mb))],
        [ms.features[:, 17]],
        [ms.areas / ((mb[:, 2] - mb[:, 0]) * (mb[:, 3] - mb[:, 1]))],
    )
    for li, (_, lab) in enumerate(lv):
        pb, f = pairs(lab, wh)
        bx.append(pb)
        kd.append(np.ones(len(pb)))
        lvl.append(np.full(len(pb), li))
        fl.append(f)
    boxes = np.concatenate(bx)
    F = window_features(
        lv[0][0],
        [lab for _, lab in lv],
        boxes,
        wh,
        np.concatenate(kd),
        np.concatenate(lvl),
        np.concatenate(fl),
    )
    return ms, boxes, F


def main() -> None:
    seg = create_segmenter("graph://")
    rec = {}
    t_win = []
    for name in ("coco-objectness-train", "coco-indoor-dev"):
        d = DATA / name
        src = read_coco(d / "images", d / "instances.json")
        _, small = load_coco(d / "instances.json")
        for im in sorted(
            json.loads((d / "instances.json").read_text())["images"], key=lambda r: r["file_name"]
        ):
            img = read_image(d / "images" / im["file_name"])
            t0 = time.process_time()
            ms, boxes, F = image_windows(seg, img)
            t_win.append(time.process_time() - t0)
            gt = src.boxes.get(int(im["id"]), np.zeros((0, 4)))
            y = iou(boxes, gt).max(1) >= 0.5 if len(gt) else np.zeros(len(boxes), bool)
            rec[(name, im["file_name"])] = dict(
                ms=ms,
                boxes=boxes,
                F=F,
                y=y,
                wh=ms.image_wh,
                small=np.array([o.box for o in small[im["id"]]]).reshape(-1, 4),
            )
    print(
        f"segmentation + windows + features: {1000 * np.mean(t_win):.0f} ms CPU per photo, "
        f"{np.mean([len(r['y']) for r in rec.values()]):.0f} windows"
    )
    dev = sorted(k for k in rec if k[0] == "coco-indoor-dev")
    train = [k for k in rec if k[0] != "coco-indoor-dev"]
    fold = {k: i % 5 for i, k in enumerate(dev)}
    P = {}
    for f in range(5):
        keys = train + [k for k in dev if fold[k] != f]
        clf = HistGradientBoostingClassifier(
            max_iter=200,
            learning_rate=0.05,
            max_leaf_nodes=15,
            min_samples_leaf=40,
            l2_regularization=1.0,
            early_stopping=False,
            random_state=0,
        )
        clf.fit(np.concatenate([rec[k]["F"] for k in keys]), np.concatenate([rec[k]["y"] for k in keys]))
        te = [k for k in dev if fold[k] == f]
        for k in te:
            P[k] = clf.predict_proba(rec[k]["F"])[:, 1]
        yt = np.concatenate([rec[k]["y"] for k in te])
        print(
            f"fold {f}: AUC learned {roc_auc_score(yt, np.concatenate([P[k] for k in te])):.3f}, "
            f"log box area {roc_auc_score(yt, np.concatenate([rec[k]['F'][:, 0] for k in te])):.3f}"
        )
    y = np.concatenate([rec[k]["y"] for k in dev])
    p = np.concatenate([P[k] for k in dev])
    F = np.concatenate([rec[k]["F"] for k in dev])
    a = F[:, 0]
    q = np.quantile(a, [0, 0.25, 0.5, 0.75, 1])
    print(
        "AUC within box-area quartiles:",
        [
            round(roc_auc_score(y[(a >= q[i]) & (a <= q[i + 1])], p[(a >= q[i]) & (a <= q[i + 1])]), 3)
            for i in range(4)
        ],
    )
    low = a <= q[2]
    print(
        "single-cue AUC, lower half of box area:",
        {
            n: round(max(s, 1 - s), 3)
            for j, n in enumerate(NAMES)
            if j not in (0, 5)
            for s in [roc_auc_score(y[low], F[low, j])]
        },
    )

    def run(weight_fn):
        z, it, fl = [], [], []
        for k in dev:
            r = rec[k]
            if not len(r["small"]):
                continue
            ms, wb = r["ms"], r["boxes"]
            w_masks, w_cand = weight_fn(P[k], len(ms))
            boxes = np.concatenate([ms.boxes, wb])
            areas = np.concatenate([ms.areas, (wb[:, 2] - wb[:, 0]) * (wb[:, 3] - wb[:, 1])])
            weight = np.concatenate([w_masks, w_cand])
            keep = weight > 0
            bb = boxes[keep]
            m = MaskSet(
                bb, np.stack([(bb[:, 0] + bb[:, 2]) / 2, (bb[:, 1] + bb[:, 3]) / 2], 1), areas[keep], r["wh"]
            )
            i_, z_ = score_crops(
                greedy_windows(m, 5, weight[keep], "x"), [GtObject(b, "x", 1) for b in r["small"]]
            )
            z.append(z_)
            it.append(i_)
            fl.extend([fold[k]] * len(z_))
        z, it, fl = np.concatenate(z), np.concatenate(it), np.array(fl)
        return z.mean(), it.mean(), [z[fl == f].mean() for f in range(5)]

    variants = [("arck-window (graph masks, weight 1)", lambda p, n: (np.ones(n), np.zeros(len(p))))]
    variants += [
        (f"masks 1 + windows lam * p, lam {lam}", lambda p, n, lam=lam: (np.ones(n), lam * p))
        for lam in (0.5, 1, 2, 5)
    ]
    variants += [(f"windows only, p^{g}", lambda p, n, g=g: (np.zeros(n), p**g)) for g in (0.5, 1, 2)]
    variants += [
        (f"masks 1 + windows with p > {t}, weight 1", lambda p, n, t=t: (np.ones(n), (p > t) * 1.0))
        for t in (0.1, 0.2, 0.3, 0.5)
    ]
    for name, fn in variants:
        zr, ir, byf = run(fn)
        print(
            f"{name:45s} zoom {zr:.3f} intact {ir:.3f} folds {' / '.join(f'{v:.3f}' for v in byf)} sd {np.std(byf):.3f}"
        )


if __name__ == "__main__":
    sys.exit(main())
