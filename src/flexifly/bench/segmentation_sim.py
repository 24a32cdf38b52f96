"""``flexifly bench segmentation-sim``: the seed's segmentation figure, measured on simulated office mosaics.

The seed (Fig. "Different clustering methods and thresholding evaluated for segmentation") plots object recall
(a) against the object's size relative to the frame for a general and a specific prompt, (b) per clustering method
at five crops and (c) against the number of crops. This reproduces the three on the simulator: each mosaic is a
find-phone or find-keys trial (the same worlds as ``bench tasks``' trials of those scenarios), rendered and stitched
by the assistant's :class:`~flexifly.assistant.perception.Perception` on its :class:`SimSpace`, segmented once with
the assistant's mosaic segmenter; every region method then proposes its crops for k = 1..8 from those masks.

An object counts as recalled by a method at k when the assistant's simulated VLM (``sim://`` with the trial's
seed, through ``ask``), asked "Is there a {class} in the image?" on a crop of that method that holds the object
(at least ``HOLD_FRACTION`` of its visible pixels), says yes. The general prompt ("Describe the image in detail.")
recalls it when the description of such a crop names its class. The objects are every small object the trial
generator placed (the target and the look-alike clutter), their classes read from the label layer.

Compute once, query many: a distinct crop is asked each question once (a VLM at temperature 0 answers the same crop
and question the same way), so the crops shared by several methods or values of k share their answers.
"""

from __future__ import annotations

import itertools
import math
import sys
import time
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from flexifly.bench.trials import default_workers, trial_seed
from flexifly.errors import ConfigError, FlexiFlyError
from flexifly.models.types import VlmAnswer
from flexifly.progress import track

#: the find trials whose mosaics are measured, alternating (mosaic i is trial i // 2 of TASKS[i % 2])
TASKS: tuple[str, ...] = ("find_phone", "find_key")
DEFAULT_MOSAICS = 20
QUICK_MOSAICS = 4
#: numbers of crops (the seed's panel c goes to 8 clusters)
KS: tuple[int, ...] = tuple(range(1, 9))
#: k of the size and prompt panels (the seed's final system: five crops)
PANEL_K = 5
#: a crop holds an object when it has at least half of the object's visible pixels (then a detector box from that
#: crop covers most of the object; the sim VLM's chance rises linearly from 30 % to 90 % inside)
HOLD_FRACTION = 0.5
#: relative size bins (object box area / mosaic area), log-spaced, half a decade each: 1e-5 .. 1e-2 spans keys
#: (~4e-5 of a 10 m x 8 m office at 1 cm/px) to a laptop (~1e-3)
SIZE_EDGES: tuple[float, ...] = tuple(float(10.0**e) for e in np.arange(-5.0, -1.99, 0.5))
#: the methods of the size panel: the default crops and the whole view (the camera baseline)
SIZE_METHODS: tuple[str, ...] = ("arck-window", "whole")


@dataclass(frozen=True)
class ObjectOutcome:
    """One small object in one mosaic: its class (label layer), ``rel_size`` (box area / mosaic area), whether the
    specific question recalled it for each method at k = 1..8 (``specific``: method -> one flag per k in KS), and
    whether the general description did at k = PANEL_K (``general``: method -> flag, for SIZE_METHODS)."""

    cls: str
    rel_size: float
    specific: dict[str, tuple[bool, ...]]
    general: dict[str, bool]


@dataclass(frozen=True)
class MosaicOutcome:
    """What one mosaic gave: its trial, objects placed / visible in the mosaic, their outcomes, VLM questions asked,
    masks, distinct crops, and the seconds spent on render+stitch, segmentation, region proposal and the VLM."""

    task: str
    seed: int
    placed: int
    objects: tuple[ObjectOutcome, ...]
    vlm_calls: int
    n_masks: int
    n_crops: int
    times_s: tuple[float, float, float, float]
    #: the mosaic and masks came from the bench tasks trial (then the first two times are not theirs)
    from_trial: bool = False


def mentions(answer: VlmAnswer, name: str) -> bool:
    """Whether a VLM answer names ``name`` (in its object list or, as a word, in its description)."""
    n = name.strip().lower()
    if any(o.strip().lower() == n for o in answer.objects):
        return True
    text = " " + "".join(c if c.isalnum() else " " for c in answer.description.lower()) + " "
    return f" {n} " in text


def measure_mosaic(
    task: str, index: int, seed: int, trial: Any = None, snapshot: Any = None
) -> MosaicOutcome:
    """Render, segment and question one mosaic: trial ``index`` of ``task`` for the run seed ``seed``.

    ``bench tasks`` passes the trial it has just run (``trial``) and that trial's shared snapshot at t = 0 with its
    masks (``snapshot``: the same mosaic and masks this would compute, as its systems saw them), so that only the
    region proposals and questions are done again; their render and segmentation times are then not counted."""
    from flexifly.assistant.perception import Perception
    from flexifly.models.vision import GENERAL_PROMPT, question_for
    from flexifly.sim.space import SimSpace
    from flexifly.vision.regions import REGION_METHODS, needs_features, propose_regions
    from flexifly.vision.segmentation import mask_set
    from flexifly.world.generator import make_trial
    from flexifly.world.scenario import load_scenario

    t0 = time.perf_counter()
    tseed = trial_seed(seed, task, index)
    if trial is None:
        trial = make_trial(task, tseed, "office", "natural")  # the bench's headline trials
    space = SimSpace.build(trial.world, tseed)  # as the assistant's Session does, with the trial's seed
    perc = Perception(space.plan, space.cameras, sim=space.sim, seed=tseed)
    reused = snapshot is not None and snapshot.own_masks is not None
    snap = snapshot if reused else perc.snapshot()
    labels = snap.labels
    if labels is None:
        raise FlexiFlyError("the simulated mosaic has no label layer")
    t1 = time.perf_counter()
    img = snap.rgb()  # what Perception.regions segments (RGB)
    h, w = img.shape[:2]
    own = snapshot.own_masks if snapshot is not None else None
    masks = own if own is not None else mask_set(perc.segmenter, img)  # (reused: the trial's own masks)
    t2 = time.perf_counter()
    crops: dict[str, list[list[tuple[int, int, int, int]]]] = {
        m: [[r.box for r in propose_regions(masks, k, m)] for k in KS]
        for m in REGION_METHODS
        if not needs_features(m)
    }
    t3 = time.perf_counter()

    base_ids = {o.id for o in load_scenario("office").objects}
    placed = {o.id for o in trial.world.scenario.objects if o.id not in base_ids}
    objs = []  # (label id, class, xs, ys, relative size) of each placed object visible in the mosaic
    for lid, info in sorted(snap.floor_map.label_info.items()):
        if info.kind != "object" or info.id not in placed:
            continue
        ys, xs = np.nonzero(labels.labels == lid)
        if len(xs) == 0:
            continue
        area = float((xs.max() + 1 - xs.min()) * (ys.max() + 1 - ys.min()))
        objs.append((lid, labels.names[lid], xs, ys, area / float(w * h)))

    def held(box: tuple[int, int, int, int]) -> list[bool]:
        x0, y0, x1, y1 = box
        return [
            float(np.mean((xs >= x0) & (xs < x1) & (ys >= y0) & (ys < y1))) >= HOLD_FRACTION
            for _, _, xs, ys, _ in objs
        ]

    holds: dict[tuple[int, int, int, int], list[bool]] = {}
    for per_k in crops.values():
        for boxes in per_k:
            for b in boxes:
                if b not in holds:
                    holds[b] = held(b)

    def crop_of(box: tuple[int, int, int, int]) -> tuple[np.ndarray, Any]:
        x0, y0, x1, y1 = box
        return img[y0:y1, x0:x1], labels.crop(box)

    calls = 0
    yes: dict[tuple[tuple[int, int, int, int], str], bool] = {}
    for box, hold in holds.items():  # each distinct crop asked once per class it holds
        classes = sorted({objs[i][1] for i, hd in enumerate(hold) if hd})
        if not classes:
            continue
        crop, layer = crop_of(box)
        for cls in classes:
            yes[(box, cls)] = perc.vlm.ask(crop, question_for(cls), cls, layer).present
            calls += 1
    named: dict[tuple[int, int, int, int], VlmAnswer] = {}
    for m in SIZE_METHODS:
        for box in crops[m][KS.index(PANEL_K)]:
            if box not in named and any(holds[box]):
                crop, layer = crop_of(box)
                named[box] = perc.vlm.ask(crop, GENERAL_PROMPT, "", layer)
                calls += 1
    t4 = time.perf_counter()

    outcomes = []
    for i, (_, cls, _, _, rel) in enumerate(objs):
        specific = {
            m: tuple(any(holds[b][i] and yes[(b, cls)] for b in boxes) for boxes in per_k)
            for m, per_k in crops.items()
        }
        general = {
            m: any(holds[b][i] and mentions(named[b], cls) for b in crops[m][KS.index(PANEL_K)])
            for m in SIZE_METHODS
        }
        outcomes.append(ObjectOutcome(cls, rel, specific, general))
    return MosaicOutcome(
        task,
        tseed,
        len(placed),
        tuple(outcomes),
        calls,
        len(masks),
        len(holds),
        (t1 - t0, t2 - t1, t3 - t2, t4 - t3),
        reused,
    )


def figure_jobs(mosaics: int, seed: int) -> list[tuple[str, int, int]]:
    """(task, trial index, run seed) of each of ``mosaics`` mosaics, in order."""
    return [(TASKS[i % len(TASKS)], i // len(TASKS), seed) for i in range(mosaics)]


def _measure(args: tuple[str, int, int]) -> MosaicOutcome:
    return measure_mosaic(*args)


def _recall(flags: Sequence[bool]) -> float | None:
    return sum(flags) / len(flags) if flags else None


def summarize(mosaics: Sequence[MosaicOutcome]) -> dict[str, Any]:
    """The JSON document (without wall time) of measured mosaics."""
    objs = [o for m in mosaics for o in m.objects]
    methods = list(objs[0].specific) if objs else []
    recall_vs_k = {
        m: {str(k): _recall([o.specific[m][j] for o in objs]) for j, k in enumerate(KS)} for m in methods
    }
    j5 = KS.index(PANEL_K)
    bins = list(itertools.pairwise(SIZE_EDGES))

    def by_size(flag: Any) -> list[dict[str, Any]]:
        rows = []
        for lo, hi in bins:
            inside = [o for o in objs if lo <= o.rel_size < hi]
            rows.append({"bin": [lo, hi], "n": len(inside), "recall": _recall([flag(o) for o in inside])})
        return rows

    recall_vs_size = {m: by_size(lambda o, m=m: o.specific[m][j5]) for m in SIZE_METHODS}
    prompt_vs_size = {
        "specific": by_size(lambda o: o.specific[SIZE_METHODS[0]][j5]),
        "general": by_size(lambda o: o.general[SIZE_METHODS[0]]),
    }
    out_of_bins = sum(1 for o in objs if not SIZE_EDGES[0] <= o.rel_size < SIZE_EDGES[-1])
    classes: dict[str, int] = {}
    for o in objs:
        classes[o.cls] = classes.get(o.cls, 0) + 1
    return {
        "mosaics": len(mosaics),
        "objects": len(objs),
        "objects_placed": sum(m.placed for m in mosaics),
        "objects_out_of_size_bins": out_of_bins,
        "classes": dict(sorted(classes.items())),
        "k": PANEL_K,
        "hold_fraction": HOLD_FRACTION,
        "recall_vs_k": recall_vs_k,
        "recall_vs_size": recall_vs_size,
        "prompt": {
            "method": SIZE_METHODS[0],
            "specific": _recall([o.specific[SIZE_METHODS[0]][j5] for o in objs]),
            "general": _recall([o.general[SIZE_METHODS[0]] for o in objs]),
        },
        "prompt_whole": {
            "specific": _recall([o.specific["whole"][j5] for o in objs]),
            "general": _recall([o.general["whole"] for o in objs]),
        },
        "prompt_vs_size": prompt_vs_size,
        "vlm_calls": sum(m.vlm_calls for m in mosaics),
        "masks_per_mosaic": _mean([m.n_masks for m in mosaics]),
        "crops_per_mosaic": _mean([m.n_crops for m in mosaics]),
        # render and segmentation times only of mosaics rendered here, not of those taken from bench tasks trials
        # (null when every mosaic came from the trials: their render and segmentation are in the trials' time)
        "time_per_mosaic_s": {
            name: _mean([m.times_s[i] for m in mosaics if i >= 2 or not m.from_trial])
            for i, name in enumerate(("render_stitch", "segment", "regions", "vlm"))
        },
    }


def _mean(values: Sequence[float]) -> float | None:
    return round(float(np.mean(values)), 4) if values else None


def run(
    seed: int = 0,
    quick: bool = False,
    out: Path | None = None,
    mosaics: int | None = None,
    workers: int | None = None,
    measured: Sequence[MosaicOutcome] = (),
) -> dict[str, Any]:
    """Measure ``mosaics`` mosaics (default 20, ``quick`` 4) in ``workers`` processes (default: the CPUs); with
    ``out``, write seg_recall_vs_k.png, seg_recall_vs_size.png, seg_prompt.png and segmentation.json there.
    ``measured``: mosaics already measured (by :func:`measure_mosaic` in ``bench tasks``' trials), not redone."""
    n = mosaics if mosaics is not None else (QUICK_MOSAICS if quick else DEFAULT_MOSAICS)
    if not isinstance(n, int) or n < 1:
        raise ConfigError(f"the number of mosaics must be a positive integer; got {n!r}")
    w = default_workers() if workers is None else workers
    if w < 1:
        raise ConfigError(f"workers must be at least 1; got {w}")
    jobs = figure_jobs(n, seed)
    done = {(m.task, m.seed): m for m in measured}
    todo = [j for j in jobs if (j[0], trial_seed(seed, j[0], j[1])) not in done]
    t0 = time.perf_counter()
    if w == 1 or len(todo) <= 1:
        fresh = [_measure(j) for j in track(todo, "bench segmentation-sim: mosaics")]
    else:
        from flexifly.bench.pool import process_pool

        with process_pool(min(w, len(todo))) as pool:
            fresh = list(
                track(pool.imap(_measure, todo, chunksize=1), "bench segmentation-sim: mosaics", len(todo))
            )
    done.update({(m.task, m.seed): m for m in fresh})
    results = [done[(task, trial_seed(seed, task, i))] for task, i, _ in jobs]
    doc: dict[str, Any] = {"seed": seed, **summarize(results)}
    doc["mosaics_from_trials"] = len(jobs) - len(todo)
    doc["wall_time_s"] = round(time.perf_counter() - t0, 2)  # of the mosaics measured here
    if out is not None:
        try:
            doc["outputs"] = {k: str(p) for k, p in write_outputs(doc, Path(out)).items()}
        except OSError as exc:
            raise FlexiFlyError(f"could not write the segmentation results to {out}: {exc}") from exc
    reused = f" ({len(jobs) - len(todo)} measured in the trials)" if len(todo) < len(jobs) else ""
    sys.stderr.write(
        f"bench segmentation-sim: {n} mosaics{reused}, {doc['objects']} objects, {doc['vlm_calls']} VLM questions, "
        f"{doc['wall_time_s']:.1f} s\n"
    )
    return doc


def write_outputs(doc: dict[str, Any], out: Path) -> dict[str, Path]:
    """segmentation.json and the three PNGs into ``out`` (created); what was written, by name."""
    import json

    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    out.mkdir(parents=True, exist_ok=True)
    paths = {"segmentation_json": out / "segmentation.json"}
    paths["segmentation_json"].write_text(
        json.dumps({k: v for k, v in doc.items() if k != "outputs"}, indent=2) + "\n"
    )
    title = f"{doc['mosaics']} simulated office mosaics, {doc['objects']} objects"

    fig, ax = plt.subplots(figsize=(7, 4.5))
    for m, per_k in doc["recall_vs_k"].items():
        ks = [int(k) for k in per_k]
        ax.plot(ks, [np.nan if v is None else v for v in per_k.values()], marker="o", ms=3,
                lw=2.2 if m == "arck-window" else 1.2, label=m)  # fmt: skip
    ax.set_xlabel("number of crops k")
    ax.set_ylabel("recall (specific prompt)")
    ax.set_ylim(0, 1.02)
    ax.set_title(f"Recall vs number of clusters\n{title}", fontsize=10)
    ax.legend(fontsize=7, ncol=3, loc="lower right")
    fig.tight_layout()
    paths["seg_recall_vs_k_png"] = out / "seg_recall_vs_k.png"
    fig.savefig(paths["seg_recall_vs_k_png"], dpi=110)
    plt.close(fig)

    def size_axis(ax: Any, series: dict[str, list[dict[str, Any]]]) -> None:
        for name, rows in series.items():
            pts = [(math.sqrt(r["bin"][0] * r["bin"][1]), r["recall"], r["n"]) for r in rows if r["n"]]
            ax.plot([p[0] for p in pts], [p[1] for p in pts], marker="o", label=name)
            for x, y, nn in pts:
                ax.annotate(
                    str(nn), (x, y), textcoords="offset points", xytext=(0, 5), fontsize=6, ha="center"
                )
        ax.set_xscale("log")
        ax.set_xlabel("object box area / mosaic area (bin centre; n objects marked)")
        ax.set_ylabel("recall")
        ax.set_ylim(0, 1.05)
        ax.legend(fontsize=8)

    fig, ax = plt.subplots(figsize=(7, 4.5))
    size_axis(ax, {f"{m}, k={doc['k']}": rows for m, rows in doc["recall_vs_size"].items()})
    ax.set_title(f"Recall vs relative object size (specific prompt)\n{title}", fontsize=10)
    fig.tight_layout()
    paths["seg_recall_vs_size_png"] = out / "seg_recall_vs_size.png"
    fig.savefig(paths["seg_recall_vs_size_png"], dpi=110)
    plt.close(fig)

    fig, (a1, a2) = plt.subplots(1, 2, figsize=(11, 4.5), gridspec_kw={"width_ratios": [1, 1.6]})
    groups = [
        (f"{doc['prompt']['method']}, k={doc['k']}", doc["prompt"]),
        ("whole view", doc["prompt_whole"]),
    ]
    x = np.arange(len(groups))
    for j, (prompt, label) in enumerate(
        (("specific", '"Is there a {object} in the image?"'), ("general", '"Describe the image in detail."'))
    ):
        vals = [np.nan if g[prompt] is None else g[prompt] for _, g in groups]
        a1.bar(x - 0.2 + 0.4 * j, vals, 0.4, label=label)
    a1.set_xticks(x, [g for g, _ in groups])
    a1.set_ylim(0, 1.05)
    a1.set_ylabel("recall")
    a1.legend(fontsize=7, loc="upper right")
    a1.set_title("Specific vs general prompt", fontsize=10)
    size_axis(a2, doc["prompt_vs_size"])
    a2.set_title(f"By relative size ({doc['prompt']['method']}, k={doc['k']})", fontsize=10)
    fig.suptitle(title, fontsize=10)
    fig.tight_layout()
    paths["seg_prompt_png"] = out / "seg_prompt.png"
    fig.savefig(paths["seg_prompt_png"], dpi=110)
    plt.close(fig)
    return paths
