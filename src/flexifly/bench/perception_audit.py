"""``flexifly bench perception-audit``: does the simulated detector's or VLM's confidence give away identity?

Issue 21: a look-alike's box used to be scored at 0.15 x its recognition chance, so a threshold of 0.35 told a phone
from a remote perfectly. This audit asks the ``sim://`` detector and VLM about a target on crops at the model's
input resolution (so an object's drawn side is its apparent side) holding, at matched apparent sizes and clutter,
either the target itself, a look-alike from the model's table, or neither (an unrelated object of the same size:
an "empty" crop). It reports, per model and kind of crop, the share of crops with an output (a box on the object,
any box on an empty crop; a "yes" for the VLM), the 5/50/95 % quantiles of those outputs' confidences, and the ROC
AUC between true-target and look-alike confidences (``auc``: of the outputs; ``auc_with_misses``: a crop without
an output counts as confidence 0). Goals: ``auc`` <= 0.9 and the look-alikes' 95th percentile above 0.35
(FlexiFly's confirmation threshold), for both models. Synthetic label layers only: about ten seconds.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from flexifly.errors import ConfigError
from flexifly.models.sim_perception import PARAMS, SimDetector, SimPerceptionParams, SimVlm, _Perception
from flexifly.models.vision import LabelLayer, question_for
from flexifly.progress import track

#: (target asked about, a look-alike of it from the model's table)
PAIRS: tuple[tuple[str, str], ...] = (("phone", "remote"), ("keys", "scissors"))
#: clutter classes: look-alikes of neither target
UNRELATED: tuple[str, ...] = ("cup", "plant", "laptop", "chair", "lamp")
SIDES_PX: tuple[int, ...] = (8, 12, 16, 24, 32, 48, 64)
CLUTTER: tuple[int, ...] = (0, 2, 4, 8)
KINDS: tuple[str, ...] = ("true", "lookalike", "empty")
GOAL_AUC_MAX = 0.9
GOAL_LOOKALIKE_P95_MIN = 0.35  # FlexiFly confirms a close-up at this detector score
MATCH_IOU = 0.5  # a box is "on" the object when its IoU with the object's box is at least this
_GRID = 4  # the crop is a 4 x 4 grid of cells, one object per cell


@dataclass(frozen=True)
class _Cell:
    """One matched condition: apparent side of the object asked about (px at the model's input) and clutter."""

    side_px: int
    clutter: int


def _layer(
    rng: np.random.Generator, side: int, clutter: int, name: str
) -> tuple[LabelLayer, tuple[int, ...]]:
    """A crop of the model's input size: the object ``name`` (label 1, ``side`` px square) and ``clutter``
    unrelated objects (20-100 px squares), one per grid cell at a random place in it; and label 1's box."""
    n = PARAMS.input_side_px
    cell = n // _GRID
    lab = np.zeros((n, n), np.int32)
    cells = rng.permutation(_GRID * _GRID)[: clutter + 1]
    names = {1: name}
    box: tuple[int, ...] = ()
    for k, c in enumerate(cells.tolist()):
        s = side if k == 0 else int(rng.integers(20, 101))
        cy, cx = divmod(c, _GRID)
        y0 = cy * cell + int(rng.integers(0, cell - s + 1))
        x0 = cx * cell + int(rng.integers(0, cell - s + 1))
        lab[y0 : y0 + s, x0 : x0 + s] = k + 1
        if k == 0:
            box = (x0, y0, x0 + s, y0 + s)
        else:
            names[k + 1] = UNRELATED[int(rng.integers(len(UNRELATED)))]
    return LabelLayer(lab, names), box


def _iou(boxes: np.ndarray, box: Sequence[int]) -> np.ndarray:
    ix = np.clip(np.minimum(boxes[:, 2], box[2]) - np.maximum(boxes[:, 0], box[0]), 0, None)
    iy = np.clip(np.minimum(boxes[:, 3], box[3]) - np.maximum(boxes[:, 1], box[1]), 0, None)
    inter = ix * iy
    union = (boxes[:, 2] - boxes[:, 0]) * (boxes[:, 3] - boxes[:, 1]) + (box[2] - box[0]) * (box[3] - box[1])
    return inter / np.maximum(union - inter, 1e-9)


def auc(positive: Sequence[float], negative: Sequence[float]) -> float | None:
    """ROC AUC: the chance that a random ``positive`` scores above a random ``negative`` (ties count half);
    None when either is empty."""
    pos, neg = np.asarray(positive, float), np.sort(np.asarray(negative, float))
    if not len(pos) or not len(neg):
        return None
    below = np.searchsorted(neg, pos, side="left")
    ties = np.searchsorted(neg, pos, side="right") - below
    return float((below.sum() + 0.5 * ties.sum()) / (len(pos) * len(neg)))


def _summary(conf: list[float], asked: int) -> dict[str, Any]:
    q = np.quantile(conf, [0.05, 0.5, 0.95]).tolist() if conf else [None, None, None]
    return {
        "asked": asked,
        "outputs": len(conf),
        "rate": len(conf) / asked if asked else None,
        "quantiles": {"p5": q[0], "p50": q[1], "p95": q[2]},
    }


#: one model's output on one crop: the confidence of its output about the object (None: no output)
_Ask = Callable[[LabelLayer, tuple[int, ...], str, str], "float | None"]


def _detector_ask(det: SimDetector) -> _Ask:
    def ask(layer: LabelLayer, box: tuple[int, ...], target: str, kind: str) -> float | None:
        img = np.zeros((*layer.labels.shape, 3), np.uint8)
        dets = det.detect(img, [target], layer)
        if not len(dets):
            return None
        if kind == "empty":  # any box is a false positive
            return float(dets.scores.max())
        on = _iou(dets.boxes, box) >= MATCH_IOU
        return float(dets.scores[on].max()) if on.any() else None

    return ask


def _vlm_ask(vlm: SimVlm) -> _Ask:
    def ask(layer: LabelLayer, box: tuple[int, ...], target: str, kind: str) -> float | None:
        img = np.zeros((*layer.labels.shape, 3), np.uint8)
        answer, conf = vlm.ask_scored(img, question_for(target), target, layer)
        return conf if answer.present else None

    return ask


def _audit(ask: _Ask, layouts: int, repeats: int, seed: int, name: str = "model") -> dict[str, Any]:
    """Ask one model about every (pair, cell, kind) on ``layouts`` random layouts, ``repeats`` times each."""
    rng = np.random.default_rng([seed, 21])
    conf: dict[tuple[str, int, int], list[float]] = {}
    asked: dict[tuple[str, int, int], int] = {}
    misses: dict[tuple[str, int, int], int] = {}
    for target, alike in track(PAIRS, f"perception-audit: {name}, pairs"):
        for side in SIDES_PX:
            for clutter in CLUTTER:
                for kind in KINDS:
                    name = {"true": target, "lookalike": alike, "empty": UNRELATED[0]}[kind]
                    key = (kind, side, clutter)
                    for _ in range(layouts):
                        layer, box = _layer(rng, side, clutter, name)
                        for _ in range(repeats):
                            c = ask(layer, box, target, kind)
                            asked[key] = asked.get(key, 0) + 1
                            if c is None:
                                misses[key] = misses.get(key, 0) + 1
                            else:
                                conf.setdefault(key, []).append(c)

    def pooled(
        kind: str, sides: Sequence[int] = SIDES_PX, clutters: Sequence[int] = CLUTTER
    ) -> tuple[list[float], int]:
        keys = [(kind, s, c) for s in sides for c in clutters]
        vals = [v for k in keys for v in conf.get(k, [])]
        return vals, sum(asked.get(k, 0) for k in keys)

    def block(sides: Sequence[int] = SIDES_PX, clutters: Sequence[int] = CLUTTER) -> dict[str, Any]:
        out: dict[str, Any] = {}
        for kind in KINDS:
            vals, n = pooled(kind, sides, clutters)
            out[kind] = _summary(vals, n)
        (t, nt), (a, na) = pooled("true", sides, clutters), pooled("lookalike", sides, clutters)
        out["auc"] = auc(t, a)
        out["auc_with_misses"] = auc(t + [0.0] * (nt - len(t)), a + [0.0] * (na - len(a)))
        return out

    doc = block()
    doc["by_size"] = [{"side_px": s, **block(sides=(s,))} for s in SIDES_PX]
    doc["empty_rate_by_clutter"] = [
        {"other_objects": c, "rate": _summary(*pooled("empty", clutters=(c,)))["rate"]} for c in CLUTTER
    ]
    return doc


def run(
    seed: int = 0, quick: bool = False, out: Path | None = None, params: SimPerceptionParams | None = None
) -> dict[str, Any]:
    """The audit's JSON document (see the module docstring); ``quick`` asks fewer crops."""
    p = params or PARAMS
    if p.input_side_px // _GRID < max(max(SIDES_PX), 100):
        raise ConfigError(f"perception-audit needs input_side_px >= {_GRID * 100}; got {p.input_side_px}")
    layouts, repeats = (3, 4) if quick else (8, 8)
    t0 = time.perf_counter()
    models = {
        "detector": _detector_ask(SimDetector(_Perception(p, np.random.default_rng([seed, 1])))),
        "vlm": _vlm_ask(SimVlm(_Perception(p, np.random.default_rng([seed, 2])))),
    }
    doc: dict[str, Any] = {
        "bench": "perception-audit",
        "seed": seed,
        "pairs": [list(x) for x in PAIRS],
        "sides_px": list(SIDES_PX),
        "clutter": list(CLUTTER),
        "crops_per_cell": layouts * repeats,
    }
    for name, ask in models.items():
        doc[name] = _audit(ask, layouts, repeats, seed, name)
    goals = {}
    for name in models:
        a, p95 = doc[name]["auc"], doc[name]["lookalike"]["quantiles"]["p95"]
        goals[name] = {
            "auc_le_0_9": a is not None and a <= GOAL_AUC_MAX,
            "lookalike_p95_above_0_35": p95 is not None and p95 > GOAL_LOOKALIKE_P95_MIN,
        }
    doc["goals"] = {**goals, "met": all(all(g.values()) for g in goals.values())}
    doc["wall_time_s"] = time.perf_counter() - t0
    return doc
