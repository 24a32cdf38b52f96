"""Training the objectness scorer (``flexifly train objectness``): labels from COCO annotations, boosted trees.

Label (class-agnostic): a ``graph://`` segment is an object when its box has IoU >= :data:`POSITIVE_IOU` with the
box of any annotated instance of any class (crowd regions skipped). IoU on boxes, not pixel coverage, because the
region method uses a segment as a stand-in for an object's box: a fragment lying on an object but much smaller than
it (a label on a bottle) is not the object's box and should not pull a crop to it.

Learner: scikit-learn's HistGradientBoostingClassifier (the ``bench`` / ``test`` extras; imported only here) with
:data:`LEARNER` settings and a fixed seed, so the same images give the same file; the fitted trees are exported to
plain arrays (:class:`~flexifly.vision.objectness.ObjectnessModel`) that numpy evaluates at run time.
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from flexifly.errors import ConfigError, MissingExtraError
from flexifly.vision.objectness import FEATURE_NAMES, FEATURE_SET, FEATURE_SETS, ObjectnessModel
from flexifly.vision.segmentation import Segmenter, create_segmenter, mask_set, read_image

POSITIVE_IOU = 0.5
#: HistGradientBoostingClassifier settings: shallow trees, many small steps, a floor on leaf size so a leaf speaks
#: for dozens of segments (the data are ~60-100 photos); no early stopping (it would hold out a random split).
LEARNER: dict[str, Any] = {
    "max_iter": 200,
    "learning_rate": 0.05,
    "max_leaf_nodes": 15,
    "min_samples_leaf": 40,
    "l2_regularization": 1.0,
    "early_stopping": False,
}
SEED = 0


@dataclass(frozen=True)
class CocoImages:
    """The images of one COCO annotation file: ``images`` the image records (file_name, width, height, licence,
    flickr_url, ...), ``boxes`` per image id the non-crowd instance boxes (M, 4) x0, y0, x1, y1 px."""

    folder: Path
    annotations: Path
    images: list[dict[str, Any]]
    boxes: dict[int, np.ndarray]
    licences: dict[int, str]


def read_coco(images: Path, annotations: Path) -> CocoImages:
    """Read a COCO instances file for training; an unreadable file, a folder that is not there, no annotated
    instance or an image file that is missing raise :class:`ConfigError` naming it."""
    images, annotations = Path(images), Path(annotations)
    if not images.is_dir():
        raise ConfigError(f"image folder {images} not found")
    try:
        data = json.loads(annotations.read_text())
        recs = {int(im["id"]): im for im in data["images"]}
        anns = data["annotations"]
    except (OSError, ValueError, KeyError, TypeError) as exc:
        raise ConfigError(f"cannot read COCO annotations {annotations}: {exc}") from exc
    boxes: dict[int, list[list[float]]] = {i: [] for i in recs}
    for a in anns:
        x, y, w, h = a.get("bbox", (0, 0, 0, 0))
        if a.get("iscrowd", 0) or w <= 0 or h <= 0 or a.get("image_id") not in boxes:
            continue
        boxes[a["image_id"]].append([x, y, x + w, y + h])
    keep = sorted((im for i, im in recs.items() if boxes[i]), key=lambda im: im["file_name"])
    if not keep:
        raise ConfigError(f"{annotations} has no annotated instances to learn from (need COCO 'annotations')")
    missing = [im["file_name"] for im in keep if not (images / im["file_name"]).is_file()]
    if missing:
        raise ConfigError(f"{len(missing)} annotated images not in {images}, e.g. {missing[0]}")
    lic = {int(x["id"]): str(x.get("name", "")) for x in data.get("licenses", [])}
    return CocoImages(
        images, annotations, keep, {i: np.array(b, dtype=np.float64) for i, b in boxes.items() if b}, lic
    )


def positive(mask_boxes: np.ndarray, gt_boxes: np.ndarray, iou: float = POSITIVE_IOU) -> np.ndarray:
    """Label (N,) bool: the mask box has IoU >= ``iou`` with some ground-truth box (all boxes x0, y0, x1, y1 px)."""
    from flexifly.vision.objectness import _iou

    if len(gt_boxes) == 0 or len(mask_boxes) == 0:
        return np.zeros(len(mask_boxes), dtype=bool)
    return _iou(mask_boxes.astype(np.float64), gt_boxes.astype(np.float64)).max(1) >= iou


def image_examples(
    seg: Segmenter, folder: Path, image: dict[str, Any], gt: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """Features (N, F) and labels (N,) of one photo's masks (``graph://``'s, or any segmenter's per-mask ones)."""
    ms = mask_set(seg, read_image(folder / image["file_name"]), features=True)
    assert ms.features is not None  # mask_set(features=True) returns them or raises
    return ms.features, positive(ms.boxes, gt)


def feature_set_of(seg: Segmenter) -> str:
    """The feature set ``mask_set(seg, image, features=True)`` computes for this segmenter."""
    from flexifly.vision.objectness import MASK_FEATURE_SET

    has_own = getattr(seg, "mask_set", None) is not None and getattr(seg, "gives_features", False)
    return FEATURE_SET if has_own else MASK_FEATURE_SET


def fit(
    x: np.ndarray,
    y: np.ndarray,
    seed: int = SEED,
    meta: dict[str, Any] | None = None,
    feature_set: str = FEATURE_SET,
) -> ObjectnessModel:
    """Fit the boosted trees on features ``x`` (N, F) of ``feature_set`` and labels ``y`` (N,) and export them to
    numpy arrays stamped with that set."""
    try:
        from sklearn.ensemble import HistGradientBoostingClassifier
    except ImportError as exc:
        raise MissingExtraError("training the objectness model", "bench", "scikit-learn") from exc
    if x.ndim != 2 or x.shape[1] != len(FEATURE_NAMES) or len(x) != len(y):
        raise ConfigError(f"training features must be (N, {len(FEATURE_NAMES)}) with N labels, got {x.shape}")
    if y.all() or not y.any():
        raise ConfigError("training needs both object and non-object segments; got only one kind")
    if feature_set not in FEATURE_SETS:
        raise ConfigError(f"unknown feature set {feature_set!r}; known: {', '.join(FEATURE_SETS)}")
    clf = HistGradientBoostingClassifier(random_state=seed, **LEARNER).fit(x, y.astype(int))
    return export(
        clf,
        {**(meta or {}), "seed": seed, "learner": LEARNER, "positives": int(y.sum()), "examples": len(y)},
        feature_set,
    )


def export(clf: Any, meta: dict[str, Any], feature_set: str = FEATURE_SET) -> ObjectnessModel:
    """Flatten a fitted binary HistGradientBoostingClassifier into :class:`ObjectnessModel` arrays."""
    import sklearn

    parts = [pred[0].nodes for pred in clf._predictors]
    sizes = np.array([len(p) for p in parts])
    offsets = np.concatenate([[0], np.cumsum(sizes)[:-1]])
    nodes = np.concatenate(parts)
    shift = np.repeat(offsets, sizes)
    leaf = nodes["is_leaf"].astype(bool)
    left = np.where(leaf, 0, nodes["left"].astype(np.int64) + shift)
    right = np.where(leaf, 0, nodes["right"].astype(np.int64) + shift)
    return ObjectnessModel(
        feature=np.where(leaf, 0, nodes["feature_idx"]).astype(np.int64),
        threshold=nodes["num_threshold"].astype(np.float32),
        left=left,
        right=right,
        is_leaf=leaf,
        value=np.where(leaf, nodes["value"], 0.0).astype(np.float32),
        roots=offsets.astype(np.int64),
        baseline=float(np.ravel(clf._baseline_prediction)[0]),
        depth=int(nodes["depth"].max()) + 1,
        meta={
            "feature_set": feature_set,
            "feature_names": list(FEATURE_NAMES),
            "positive_iou": POSITIVE_IOU,
            "sklearn": sklearn.__version__,
            **meta,
        },
    )


def train(
    sources: list[CocoImages], out: Path, segmenter: str = "graph://", seed: int = SEED
) -> dict[str, Any]:
    """Train on every annotated image of ``sources``, write the model to ``out`` and the names, sources and
    licences of the training images beside it (``out`` with suffix ``.txt``); returns a summary."""
    seg = create_segmenter(segmenter)
    xs, ys, names = [], [], []
    for src in sources:
        for im in src.images:
            x, y = image_examples(seg, src.folder, im, src.boxes[int(im["id"])])
            xs.append(x)
            ys.append(y)
            names.append(f"{src.folder.parent.name}/{im['file_name']}")
    x, y = np.concatenate(xs), np.concatenate(ys)
    fset = feature_set_of(seg)
    model = fit(x, y, seed, {"segmenter": segmenter, "images": names}, fset)
    out = Path(out)
    out.parent.mkdir(parents=True, exist_ok=True)
    try:
        model.save(out)
        sidecar = out.with_suffix(".txt")
        lines = [
            f"objectness model {out.name}: feature set {fset} ({segmenter} masks), trained by `flexifly train objectness` "
            f"(seed {seed}) on {len(names)} COCO 2017 photos ({int(y.sum())} object segments of {len(y)}).",
            "Photos: Flickr, under the licence named per line; COCO annotations CC BY 4.0.",
        ]
        for src in sources:
            for im in src.images:
                lines.append(
                    f"{src.folder.parent.name}/{im['file_name']}\t{src.licences.get(int(im.get('license', -1)), '?')}"
                    f"\t{im.get('flickr_url') or im.get('coco_url', '')}"
                )
        sidecar.write_text("\n".join(lines) + "\n")
    except OSError as exc:
        raise ConfigError(f"cannot write the model to {out}: {exc}") from exc
    return {"out": str(out), "sources": str(sidecar), "images": len(names), "examples": len(y),
            "positives": int(y.sum()), "feature_set": fset, "bytes": out.stat().st_size}  # fmt: skip
