"""Grounding: from a view and a target phrase to ranked candidate boxes (and floor points, via a hook).

mosaic -> masks -> regions -> one specific question per region ("Is there a {object} in the image?") -> detector
boxes inside the regions that said yes -> boxes mapped back to the source image -> duplicates merged across
overlapping crops (NMS) -> candidates ranked by score, each with the crop that supports it. Model calls are counted
and can run in a thread pool (``workers``) for network backends.

Floor coordinates are the cameras layer's job: pass ``to_floor(box_px) -> (x_m, y_m)`` (world frame, metres, at the
height of the surface under the box) and each candidate gets its ``floor`` point (a
:class:`~flexifly.world.points.FloorPoint` labelled with the target).
"""

from __future__ import annotations

import time
from collections.abc import Callable, Sequence
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass, field

import numpy as np

from flexifly.models.types import Detections, VlmAnswer
from flexifly.models.vision import Detector, LabelLayer, VisionLanguageModel, question_for
from flexifly.vision.regions import DEFAULT_METHOD, needs_features, propose_regions
from flexifly.vision.segmentation import Segmenter, check_image, mask_set
from flexifly.vision.types import Region
from flexifly.world.points import FloorPoint

#: Boxes from different crops are the same object when IoU >= this or when the smaller lies >= CONTAIN inside the other.
MERGE_IOU = 0.5
MERGE_CONTAIN = 0.8
#: Score of a candidate made from a yes-region where the detector found nothing (the region itself is the box), so a
#: VLM "yes" is never dropped silently but ranks below every detector box.
REGION_ONLY_SCORE = 0.05

FloorHook = Callable[[tuple[float, float, float, float]], tuple[float, float]]


@dataclass(frozen=True)
class Candidate:
    """A place where the target may be: ``box_px`` x0, y0, x1, y1 in the source image; ``score`` in [0, 1];
    ``region`` the crop that supports it best; ``support`` how many crops saw it; ``from_detector`` False for a
    yes-region without detector boxes; ``floor`` its floor point (world frame, metres, labelled with the target)
    when a floor hook was given."""

    box_px: tuple[float, float, float, float]
    score: float
    label: str
    region: Region
    support: int = 1
    from_detector: bool = True
    floor: FloorPoint | None = None


@dataclass(frozen=True)
class GroundingResult:
    """Candidates best first, with what produced them and how many model calls it took."""

    target: str
    candidates: list[Candidate]
    regions: list[Region]
    answers: list[VlmAnswer]
    n_masks: int
    vlm_calls: int
    detector_calls: int
    timings_ms: dict[str, float] = field(default_factory=dict)


def _iou_contain(a: np.ndarray, b: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    ix = np.clip(np.minimum(a[2], b[:, 2]) - np.maximum(a[0], b[:, 0]), 0, None)
    iy = np.clip(np.minimum(a[3], b[:, 3]) - np.maximum(a[1], b[:, 1]), 0, None)
    inter = ix * iy
    aa = (a[2] - a[0]) * (a[3] - a[1])
    ab = (b[:, 2] - b[:, 0]) * (b[:, 3] - b[:, 1])
    return inter / np.maximum(aa + ab - inter, 1e-9), inter / np.maximum(np.minimum(aa, ab), 1e-9)


def merge_duplicates(boxes: np.ndarray, scores: np.ndarray) -> list[tuple[int, list[int]]]:
    """Greedy NMS across crops: (kept index, indices merged into it), best score first."""
    order = list(np.argsort(-scores, kind="stable"))
    out = []
    while order:
        i = order.pop(0)
        if not order:
            out.append((int(i), [int(i)]))
            break
        rest = np.array(order)
        iou, contain = _iou_contain(boxes[i], boxes[rest])
        dup = (iou >= MERGE_IOU) | (contain >= MERGE_CONTAIN)
        out.append((int(i), [int(i), *rest[dup].tolist()]))
        order = rest[~dup].tolist()
    return out


def ground(
    image: np.ndarray,
    target: str,
    *,
    segmenter: Segmenter,
    vlm: VisionLanguageModel,
    detector: Detector,
    method: str = DEFAULT_METHOD,
    k: int = 5,
    labels: LabelLayer | None = None,
    to_floor: FloorHook | None = None,
    workers: int = 1,
    regions: Sequence[Region] | None = None,
) -> GroundingResult:
    """Find ``target`` in ``image`` (H x W x 3 uint8 RGB, e.g. a stitched mosaic); see the module docstring.

    ``labels`` is the simulator's label layer (same frame as ``image``) for ``sim://`` models. ``workers`` > 1 runs
    model calls in a thread pool (for network backends; keep 1 for a reproducible ``sim://`` run).
    """
    question = question_for(target)
    img = check_image(image)
    t0 = time.perf_counter()
    if regions is None:  # compute once, query many: callers asking several targets pass the regions back in
        masks = mask_set(segmenter, img, features=needs_features(method))
        n_masks = len(masks)
        t1 = time.perf_counter()
        regions = propose_regions(masks, k, method)
    else:
        n_masks, t1 = 0, t0
    regions = list(regions)
    t2 = time.perf_counter()
    crops = [(r.crop(img), labels.crop(r.box) if labels is not None else None) for r in regions]

    def ask(item: tuple[np.ndarray, LabelLayer | None]) -> VlmAnswer:
        return vlm.ask(np.ascontiguousarray(item[0]), question, target, item[1])

    def detect(item: tuple[np.ndarray, LabelLayer | None]) -> Detections:
        return detector.detect(np.ascontiguousarray(item[0]), [target], item[1])

    if workers <= 1:  # in this thread, in order: what a one-thread pool does, without a thread per call
        answers = [ask(c) for c in crops]
        t3 = time.perf_counter()
        yes = [i for i, a in enumerate(answers) if a.present]
        dets = [detect(crops[i]) for i in yes]
    else:
        with ThreadPoolExecutor(max_workers=workers) as pool:
            answers = list(pool.map(ask, crops))
            t3 = time.perf_counter()
            yes = [i for i, a in enumerate(answers) if a.present]
            dets = list(pool.map(detect, [crops[i] for i in yes]))
    t4 = time.perf_counter()
    boxes, scores, owner, from_det = [], [], [], []
    for i, d in zip(yes, dets, strict=True):
        r = regions[i]
        mapped = d.shifted(r.box[0], r.box[1])
        if len(mapped) == 0:
            boxes.append(np.array(r.box, dtype=np.float64))
            scores.append(REGION_ONLY_SCORE)
            owner.append(i)
            from_det.append(False)
        for b, s in zip(mapped.boxes, mapped.scores, strict=True):
            boxes.append(b)
            scores.append(float(s))
            owner.append(i)
            from_det.append(True)
    candidates: list[Candidate] = []
    if boxes:
        arr, sc = np.array(boxes), np.array(scores)
        for keep, group in merge_duplicates(arr, sc):
            x0, y0, x1, y1 = (float(v) for v in arr[keep])
            box = (x0, y0, x1, y1)
            candidates.append(
                Candidate(
                    box_px=box,
                    score=float(sc[keep]),
                    label=target,
                    region=regions[owner[keep]],
                    support=len({owner[g] for g in group}),
                    from_detector=from_det[keep],
                    floor=FloorPoint(target, *to_floor(box)) if to_floor is not None else None,
                )
            )
    return GroundingResult(
        target=target,
        candidates=candidates,
        regions=regions,
        answers=answers,
        n_masks=n_masks,
        vlm_calls=len(crops),
        detector_calls=len(yes),
        timings_ms={
            "segment": (t1 - t0) * 1000,
            "regions": (t2 - t1) * 1000,
            "vlm": (t3 - t2) * 1000,
            "detector": (t4 - t3) * 1000,
        },
    )
