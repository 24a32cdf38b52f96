"""Vision benchmarks: ``arck-speed`` (proposal time vs number of masks) and ``regions`` (crops on real photos).

``regions`` reads COCO-format annotations and scores every region method on the objects of small classes: an object
is *intact* in a crop when >= 90 % of its box lies inside it; it counts for *zoom recall* when some crop holds it
intact and sqrt(box area) >= MIN_SIDE_PX after that crop's longer side is resized to INPUT_SIDE_PX.
"""

from __future__ import annotations

import functools
import json
import os
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from flexifly.accel import HAVE_NUMBA
from flexifly.assistant.perception import Perception
from flexifly.errors import ConfigError
from flexifly.progress import track
from flexifly.sim.space import SimSpace
from flexifly.vision.objectness import FEATURE_NAMES, ObjectnessModel
from flexifly.vision.regions import (
    ASPECT_MAX,
    ASPECT_MIN,
    DEFAULT_METHOD,
    INPUT_SIDE_PX,
    MIN_SIDE_PX,
    REGION_METHODS,
    needs_features,
    propose_regions,
)
from flexifly.vision.segmentation import create_segmenter, mask_set, read_image
from flexifly.vision.types import MaskSet, Region
from flexifly.world.generator import make_trial


def _dev_set() -> Path:
    """The development photos: $FLEXIFLY_DEV_SET, else ``shared/`` beside the repository, else /work/shared."""
    env = os.environ.get("FLEXIFLY_DEV_SET")
    if env:
        return Path(env)
    beside = Path(__file__).resolve().parents[3].parent / "shared" / "data" / "coco-indoor-dev"
    return beside if beside.is_dir() else Path("/work/shared/data/coco-indoor-dev")


DEV_SET = _dev_set()
SMALL_CLASSES = (
    "cell phone", "cup", "bottle", "remote", "book", "mouse", "clock", "vase", "potted plant", "laptop",
    "wine glass", "keyboard", "scissors", "teddy bear", "bowl",
)  # fmt: skip
INTACT_FRACTION = 0.9


def synthetic_masks(n: int, rng: np.random.Generator, image_wh: tuple[int, int] = (1280, 720)) -> MaskSet:
    """``n`` mask boxes scattered over a mosaic: clumps of small objects plus a few large background segments."""
    w, h = image_wh
    centres = rng.uniform([0, 0], [w, h], size=(8, 2))
    which = rng.integers(0, 8, size=n)
    xy = centres[which] + rng.normal(0, 80, size=(n, 2))
    side = np.exp(rng.normal(np.log(25), 0.8, size=(n, 2)))
    b = np.concatenate([xy - side / 2, xy + side / 2], axis=1)
    b = np.clip(b, 0, [w - 1, h - 1, w, h])
    b[:, 2] = np.maximum(b[:, 2], b[:, 0] + 1)
    b[:, 3] = np.maximum(b[:, 3], b[:, 1] + 1)
    return MaskSet.from_boxes(b, image_wh)


def _time_ms(fn: Any, repeats: int) -> float:
    fn()  # warm-up (imports, caches)
    best = np.inf
    for _ in range(repeats):
        t = time.perf_counter()
        fn()
        best = min(best, time.perf_counter() - t)
    return float(best * 1000)


#: the speed goals of the default method, ms to propose k = 5 crops by number of masks (README's benchmark table):
#: a mosaic's few hundred masks must not slow a command; 3000 is a cluttered scene at full resolution
SPEED_GOALS_MS: dict[int, float] = {300: 3.0, 3000: 100.0}


def arck_speed(seed: int = 0, quick: bool = False, out: Path | None = None) -> dict[str, Any]:
    """Milliseconds (best of a few runs) to propose k = 5 crops from 100..3000 synthetic masks, per method, with
    scikit-learn KMeans and SciPy Ward linkage timed on the same centroids as references; ``goals_met`` says
    whether the default method stays within :data:`SPEED_GOALS_MS` (a wall-clock goal: checked here, not in the
    tests, since it depends on the machine and its load)."""
    from scipy.cluster.hierarchy import fcluster, linkage
    from sklearn.cluster import KMeans

    rng = np.random.default_rng(seed)
    repeats = 2 if quick else 5
    sizes = (100, 300, 1000, 3000)
    k = 5
    result: dict[str, Any] = {"k": k, "method": DEFAULT_METHOD, "masks": {}, "methods": {}, "baselines": {}}
    for n in sizes:
        ms = synthetic_masks(n, rng)
        result["masks"][str(n)] = round(
            _time_ms(lambda ms=ms: propose_regions(ms, k, DEFAULT_METHOD), repeats), 3
        )
        # the learned method's time includes scoring its features (random ones here: the trees walk as deep)
        ms_f = MaskSet(
            ms.boxes, ms.centroids, ms.areas, ms.image_wh, rng.normal(size=(n, len(FEATURE_NAMES)))
        )
        for name in REGION_METHODS:
            src = ms_f if needs_features(name) else ms
            t = _time_ms(lambda ms=src, name=name: propose_regions(ms, k, name), repeats)
            result["methods"].setdefault(name, {})[str(n)] = round(t, 3)
        pts = ms.centroids
        km = _time_ms(lambda pts=pts: KMeans(n_clusters=k, n_init=1, random_state=seed).fit(pts), repeats)
        hc = _time_ms(lambda pts=pts: fcluster(linkage(pts, "ward"), k, "maxclust"), repeats)
        result["baselines"].setdefault("sklearn_kmeans", {})[str(n)] = round(km, 3)
        result["baselines"].setdefault("scipy_ward", {})[str(n)] = round(hc, 3)
    result["goals_ms"] = {str(n): goal for n, goal in SPEED_GOALS_MS.items()}
    result["goals_met"] = {str(n): result["masks"][str(n)] <= goal for n, goal in SPEED_GOALS_MS.items()}
    return result


@dataclass(frozen=True)
class GtObject:
    """One annotated object: ``box`` x0, y0, x1, y1 px; ``image_side`` the image's longer side px."""

    box: np.ndarray
    label: str
    image_area: float


def load_coco(annotations: Path) -> tuple[list[dict[str, Any]], dict[int, list[GtObject]]]:
    """Images and the small-class objects of each (crowd annotations skipped)."""
    try:
        data = json.loads(Path(annotations).read_text())
    except (OSError, ValueError) as exc:
        raise ConfigError(f"cannot read COCO annotations {annotations}: {exc}") from exc
    cats = {c["id"]: c["name"] for c in data["categories"]}
    images = {im["id"]: im for im in data["images"]}
    objs: dict[int, list[GtObject]] = {i: [] for i in images}
    for a in data["annotations"]:
        name = cats.get(a["category_id"])
        if name not in SMALL_CLASSES or a.get("iscrowd", 0):
            continue
        x, y, w, h = a["bbox"]
        if w <= 0 or h <= 0:
            continue
        im = images[a["image_id"]]
        objs[a["image_id"]].append(GtObject(np.array([x, y, x + w, y + h]), name, im["width"] * im["height"]))
    return list(images.values()), objs


def score_crops(crops: list[Region], objects: list[GtObject]) -> tuple[np.ndarray, np.ndarray]:
    """Per object: intact in some crop (bool), and zoom-recalled (bool)."""
    if not objects:
        return np.zeros(0, bool), np.zeros(0, bool)
    ob = np.array([o.box for o in objects])
    cb = np.array([c.box for c in crops], dtype=np.float64).reshape(-1, 4)
    ix = np.clip(
        np.minimum(cb[:, None, 2], ob[None, :, 2]) - np.maximum(cb[:, None, 0], ob[None, :, 0]), 0, None
    )
    iy = np.clip(
        np.minimum(cb[:, None, 3], ob[None, :, 3]) - np.maximum(cb[:, None, 1], ob[None, :, 1]), 0, None
    )
    area = (ob[:, 2] - ob[:, 0]) * (ob[:, 3] - ob[:, 1])
    intact = ix * iy >= INTACT_FRACTION * area[None, :]
    crop_side = np.maximum(cb[:, 2] - cb[:, 0], cb[:, 3] - cb[:, 1])
    big = np.sqrt(area)[None, :] * INPUT_SIDE_PX / crop_side[:, None] >= MIN_SIDE_PX
    return intact.any(0), (intact & big).any(0)


#: Folds of the leave-images-out cross-validation of the learned method on the dev set (images by file-name order,
#: image i in fold i % CV_FOLDS); each fold's model is fitted on the other folds plus coco-objectness-train.
CV_FOLDS = 5
ORACLE = "oracle (GT boxes)"


def regions(
    seed: int = 0,
    quick: bool = False,
    out: Path | None = None,
    images: Path | None = None,
    annotations: Path | None = None,
    segmenter: str = "graph://",
    k: int = 5,
) -> dict[str, Any]:
    """Score every region method on real photos (default: the coco-indoor-dev set); see the module docstring.

    The learned method (``arck-learned``) is cross-validated on the dev set (:data:`CV_FOLDS` folds, each model
    trained on the other folds plus coco-objectness-train, which needs scikit-learn); on other photos it uses the
    shipped model. ``oracle (GT boxes)`` is ``arck-window`` fed the small-class objects' boxes as masks.
    """
    from flexifly.vision.arck import arck_window
    from flexifly.vision.arck_learned import arck_learned_with
    from flexifly.vision.objectness import default_model

    img_dir = Path(images) if images else DEV_SET / "images"
    ann = Path(annotations) if annotations else (DEV_SET / "instances.json" if not images else None)
    if ann is None:
        raise ConfigError("--images needs --annotations (a COCO instances JSON)")
    image_list, objects = load_coco(ann)
    all_list = sorted(image_list, key=lambda im: im["file_name"])
    if quick:  # the first 8 photos with small-class objects (no cross-validation: the shipped model)
        all_list = [im for im in all_list if objects[im["id"]]][:8]
    cv = img_dir.resolve() == (DEV_SET / "images").resolve()
    seg = create_segmenter(segmenter)
    learned = segmenter.startswith("graph://")
    masks_of: dict[int, MaskSet] = {}
    seg_ms: dict[int, float] = {}
    for im in track(all_list, "bench regions: segmenting"):
        img = read_image(img_dir / im["file_name"])
        t0 = time.perf_counter()
        masks_of[im["id"]] = mask_set(seg, img, features=learned)
        seg_ms[im["id"]] = (time.perf_counter() - t0) * 1000
    models: dict[int, ObjectnessModel] = {}
    train_s = 0.0
    if learned and cv and not quick:
        t0 = time.perf_counter()
        models = _cv_models(all_list, masks_of, ann, seg, seed)
        train_s = time.perf_counter() - t0
    elif learned:
        models = {im["id"]: default_model() for im in all_list}
    image_list = [im for im in all_list if objects[im["id"]]]
    fold = {im["id"]: i % CV_FOLDS for i, im in enumerate(all_list)}
    methods = [m for m in REGION_METHODS if learned or not needs_features(m)] + [ORACLE]
    ks = (1, 2, 3, 4, 5, 6, 8, 10) if out else (k,)
    per: dict[str, dict[int, list[np.ndarray]]] = {m: {kk: [] for kk in ks} for m in methods}
    stats: dict[str, dict[str, list[float]]] = {m: {"crops": [], "aspect": [], "ms": []} for m in methods}
    rel_size: list[float] = []
    folds: list[int] = []
    for im in image_list:
        masks = masks_of[im["id"]]
        w, h = masks.image_wh
        objs = objects[im["id"]]
        folds.extend([fold[im["id"]]] * len(objs))
        rel_size.extend(float(np.sqrt((o.box[2] - o.box[0]) * (o.box[3] - o.box[1]) / (w * h))) for o in objs)
        gt_masks = MaskSet.from_boxes(np.array([o.box for o in objs]), (w, h))
        for m in methods:
            for kk in ks:
                t0 = time.perf_counter()
                if m == ORACLE:
                    crops = arck_window(gt_masks, kk)
                elif needs_features(m):
                    crops = arck_learned_with(masks, kk, models[im["id"]])
                else:
                    crops = propose_regions(masks, kk, m)
                dt = (time.perf_counter() - t0) * 1000
                intact, zoom = score_crops(crops, objs)
                per[m][kk].append(np.stack([intact, zoom]))
                if kk == k:
                    stats[m]["ms"].append(dt)
                    stats[m]["crops"].append(len(crops))
                    stats[m]["aspect"].extend(ASPECT_MIN <= c.aspect <= ASPECT_MAX for c in crops)
    n_obj = len(rel_size)
    fold_arr = np.array(folds)
    doc: dict[str, Any] = {
        "images": len(image_list),
        "objects": n_obj,
        "input_side_px": INPUT_SIDE_PX,
        "min_side_px": MIN_SIDE_PX,
        "k": k,
        "segmenter": segmenter,
        "segment_ms_per_image": round(float(np.mean([seg_ms[im["id"]] for im in image_list])), 2),
        "segment_features": learned,
        "learned": (
            f"{CV_FOLDS}-fold leave-images-out cross-validation ({train_s:.0f} s of training)"
            if cv and learned and not quick
            else (
                ("shipped model (trained on these photos: not a held-out number)" if cv else "shipped model")
                if learned
                else "not run (needs graph:// masks)"
            )
        ),
        "methods": {},
        "data": f"{img_dir} (COCO 2017 images under Flickr licences; annotations CC BY 4.0; see its README)",
    }
    for m in methods:
        arr = np.concatenate(per[m][k], axis=1)
        by_fold = [float(arr[1][fold_arr == f].mean()) for f in range(CV_FOLDS) if np.any(fold_arr == f)]
        doc["methods"][m] = {
            "zoom_recall": round(float(arr[1].mean()), 4),
            "intact_rate": round(float(arr[0].mean()), 4),
            "zoom_recall_by_fold": [round(v, 4) for v in by_fold],
            "fold_sd": round(float(np.std(by_fold)), 4),
            "mean_crops": round(float(np.mean(stats[m]["crops"])), 3),
            "max_crops": int(np.max(stats[m]["crops"])),
            "aspect_ok_rate": round(float(np.mean(stats[m]["aspect"])), 4),
            "ms_per_image": round(float(np.mean(stats[m]["ms"])), 3),
        }
    if out:
        doc["plots"] = _plots(Path(out), per, ks, k, np.array(rel_size), img_dir)
    return doc


def _cv_models(
    images: list[dict[str, Any]], masks_of: dict[int, MaskSet], ann: Path, seg: Any, seed: int
) -> dict[int, ObjectnessModel]:
    """Per dev image, the objectness model of its fold: fitted on the other folds' segments and on every segment
    of coco-objectness-train (beside the dev set), labelled as ``flexifly train objectness`` does."""
    from flexifly.vision.objectness_train import fit, image_examples, positive, read_coco

    extra_dir = DEV_SET.parent / "coco-objectness-train"
    if not extra_dir.is_dir():
        raise ConfigError(f"cross-validating arck-learned needs {extra_dir} (the training photos)")
    extra = read_coco(extra_dir / "images", extra_dir / "instances.json")
    xs, ys = [], []
    for im in extra.images:
        x, y = image_examples(seg, extra.folder, im, extra.boxes[int(im["id"])])
        xs.append(x)
        ys.append(y)
    dev = read_coco(DEV_SET / "images", ann)
    by_fold: list[list[tuple[np.ndarray, np.ndarray]]] = [[] for _ in range(CV_FOLDS)]
    for i, im in enumerate(images):
        ms = masks_of[im["id"]]
        gt = dev.boxes.get(int(im["id"]), np.zeros((0, 4)))
        assert ms.features is not None
        by_fold[i % CV_FOLDS].append((ms.features, positive(ms.boxes, gt)))
    models: dict[int, ObjectnessModel] = {}
    for f in range(CV_FOLDS):
        rows = [r for g in range(CV_FOLDS) if g != f for r in by_fold[g]]
        x = np.concatenate(xs + [r[0] for r in rows])
        y = np.concatenate(ys + [r[1] for r in rows])
        model = fit(x, y, seed)
        for i, im in enumerate(images):
            if i % CV_FOLDS == f:
                models[im["id"]] = model
    return models


def _plots(
    out: Path,
    per: dict[str, dict[int, list[np.ndarray]]],
    ks: tuple[int, ...],
    k: int,
    rel_size: np.ndarray,
    img_dir: Path,
) -> list[str]:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    out.mkdir(parents=True, exist_ok=True)
    credit = "Photos: COCO 2017 (Flickr, CC licences), annotations CC BY 4.0"
    fig, ax = plt.subplots(figsize=(6, 4))
    for m, by_k in per.items():
        ax.plot(ks, [np.concatenate(by_k[kk], axis=1)[1].mean() for kk in ks], label=m, **_style(m))
    ax.set_xlabel("k (crops)")
    ax.set_ylabel("zoom recall")
    ax.set_ylim(0, 1)
    ax.legend(fontsize=7)
    ax.set_title("Zoom recall vs number of crops", fontsize=9)
    fig.subplots_adjust(bottom=0.2)
    fig.text(0.01, 0.01, credit, fontsize=6)
    p1 = out / "regions_recall_vs_k.png"
    fig.savefig(p1, dpi=120)
    plt.close(fig)
    edges = np.quantile(rel_size, np.linspace(0, 1, 6))
    bins = np.clip(np.searchsorted(edges, rel_size, side="right") - 1, 0, 4)
    centres = [(edges[i] + edges[i + 1]) / 2 for i in range(5)]
    fig, ax = plt.subplots(figsize=(6, 4))
    for m, by_k in per.items():
        z = np.concatenate(by_k[k], axis=1)[1]
        ax.plot(
            centres,
            [z[bins == b].mean() if np.any(bins == b) else np.nan for b in range(5)],
            label=m,
            **_style(m),
        )
    ax.set_xscale("log")
    ax.set_xlabel("object size relative to the image (sqrt of area fraction)")
    ax.set_ylabel(f"zoom recall at k = {k}")
    ax.set_ylim(0, 1)
    ax.legend(fontsize=7)
    fig.subplots_adjust(bottom=0.2)
    fig.text(0.01, 0.01, credit, fontsize=6)
    p2 = out / "regions_recall_vs_size.png"
    fig.savefig(p2, dpi=120)
    plt.close(fig)
    (out / "ATTRIBUTION.txt").write_text(
        f"{credit}. Per-image licence and source URL: {img_dir.parent}/instances.json\n"
    )
    return [str(p1), str(p2)]


def _style(method: str) -> dict[str, Any]:
    """Line style per method: the oracle black dashed, the learned method dashed over its unweighted twin, the
    rest solid with markers (11 methods are more than matplotlib's 10 default colours)."""
    if method == ORACLE:
        return {"color": "black", "linestyle": "--", "marker": "x"}
    if needs_features(method):
        return {"color": "tab:cyan", "linestyle": "--", "marker": "s", "markersize": 4}
    return {"marker": "o"}


def segment_speed(seed: int = 0, quick: bool = False, out: Path | None = None) -> dict[str, Any]:
    """Milliseconds (best of a few runs) of one graph segmentation level with OpenCV's GraphSegmentation and with
    the numba kernel, in the same run, on a simulated office mosaic (800 x 640, the assistant's working size) and on
    the coco-indoor-dev photos when they are there (640 px, the default level), and whether the labels agree."""
    import cv2

    from flexifly.vision.felzenszwalb import segment_labels, warm  # numba: compiled on import

    if not HAVE_NUMBA:
        raise ConfigError(
            "bench segment-speed compares the numba kernel with OpenCV: pip install 'flexifly[fast]'"
        )
    warm()
    repeats = 2 if quick else 5
    trial = make_trial("find_phone", seed + 1, "office")
    space = SimSpace.build(trial.world, seed + 1)
    snap = Perception(space.plan, space.cameras, sim=space.sim, seed=seed + 1).snapshot()
    mosaic = snap.rgb()
    h, w = mosaic.shape[:2]
    s = max(h, w) / 800
    images = {"mosaic": cv2.resize(mosaic, (round(w / s), round(h / s)), interpolation=cv2.INTER_AREA)}
    photos = sorted((DEV_SET / "images").glob("*.jpg"))[: 3 if quick else 10] if DEV_SET.is_dir() else []
    for p in photos:
        images[p.name] = read_image(p)
    rows: dict[str, Any] = {}
    for name, img in images.items():
        args = (img, 0.8, 300.0, 26 if name == "mosaic" else 40)
        ocv = _time_ms(functools.partial(segment_labels, *args, impl="opencv"), repeats)
        nb = _time_ms(functools.partial(segment_labels, *args, impl="numba"), repeats)
        same = bool(np.array_equal(segment_labels(*args, impl="opencv"), segment_labels(*args, impl="numba")))
        rows[name] = {"size": [img.shape[1], img.shape[0]], "opencv_ms": round(ocv, 2), "numba_ms": round(nb, 2),
                      "same_labels": same}  # fmt: skip
    photo_rows = [r for n, r in rows.items() if n != "mosaic"]
    return {
        "mosaic": rows["mosaic"],
        "photos": {
            "n": len(photo_rows),
            "opencv_ms": round(float(np.mean([r["opencv_ms"] for r in photo_rows])), 2)
            if photo_rows
            else None,
            "numba_ms": round(float(np.mean([r["numba_ms"] for r in photo_rows])), 2) if photo_rows else None,
            "same_labels": all(r["same_labels"] for r in photo_rows),
        },
        "speedup": round(rows["mosaic"]["opencv_ms"] / rows["mosaic"]["numba_ms"], 2),
        "by_image": rows,
    }
