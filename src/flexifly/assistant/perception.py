"""Zoom-in perception for the assistant: snapshot the cameras, stitch, propose crops once, ask per target.

From the stitched, height-correct floor mosaic (each pixel shows the floor plan's surface point under it) to
candidate places in the world frame: a detector box's place is its centre's (x, y) on the surface there, so a phone
on a 0.75 m desk lands at its true position. Regions are computed once per snapshot and reused for every target
asked about.
"""

from __future__ import annotations

import dataclasses
import math
import time
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Protocol, TypeVar

import numpy as np

from flexifly.assistant.degraded import Blindness, TolerantDetector, TolerantVlm, Unanswered
from flexifly.assistant.space import SimChannel
from flexifly.cameras.base import Camera, Frame
from flexifly.cameras.base import LabelLayer as CameraLabels
from flexifly.cameras.stitch import FloorMap, SurfacePlan, stitch
from flexifly.errors import ConfigError
from flexifly.models.types import Detections, VlmAnswer
from flexifly.models.vision import LabelLayer, create_detector, create_vlm, question_for
from flexifly.pixels import mask_box
from flexifly.vision.grounding import ground
from flexifly.vision.regions import propose_regions
from flexifly.vision.segmentation import create_segmenter, mask_set
from flexifly.vision.types import MaskSet, Region
from flexifly.world.plan import FloorPlan
from flexifly.world.points import FloorPoint

#: segmenter for the 1 cm/px mosaic: worked at 800 px on the longer side (1.25 cm/px for the office) with segments
#: down to 26 px there, the same 0.4 dm² of floor as 40 px at full size, so phone-sized objects still get their own
#: masks; 20 % less wall time than full size on find-phone/find-key (30 trials each, accuracy within a trial)
MOSAIC_SEGMENTER = "graph://?max_side=800&min_size=26"
#: candidates closer than this on the floor are one place (the same object seen in two crops or cameras)
MERGE_RADIUS_M = 0.25
PER_CAMERA = "per-camera"
#: layout-change test between two mosaics (1 cm/px), on the chromaticity of 4 x 4 px block means (sensor noise
#: averages out there, and the sun or a lamp brightening a patch keeps its colour): a block has changed when its
#: chromaticity r/(r+g+b) or g or b moved by more than CHANGE_CHROMA (0.03: the sun's and the lamps' drift over a
#: 10-minute watch moves fewer than 50 blocks by that much, a spill about 160); the layout has changed when more than
#: CHANGE_BLOCKS blocks did (60 blocks = 0.1 m² of floor, a puddle or a person; small items do not matter to a watch)
CHANGE_BLOCK_PX = 4
#: a box asked about again (:meth:`Perception.check_box`) is cropped with this much context on every side (a
#: fraction of the box's size) and at least BOX_CONTEXT_MIN_PX: a VQA check of a detector's box needs to see the
#: thing whole and a little of what it lies on, as the crops of the ARCK pipeline do
BOX_CONTEXT = 0.5
BOX_CONTEXT_MIN_PX = 24
CHANGE_CHROMA = 0.03
CHANGE_BLOCKS = 60


@dataclass(frozen=True)
class Place(FloorPoint):
    """A candidate place: a floor point labelled with what was asked, ``z_m`` the height of the surface it rests
    on (m), the score, and the mosaic box (x0, y0, x1, y1 px) that supports it."""

    z_m: float
    score: float
    box_px: tuple[float, float, float, float]
    from_detector: bool = True


@dataclass(frozen=True)
class Survey:
    """What one look found: candidate places (best first) and the floor areas of the crops in which the VLM said a
    target is (world frame (x0, y0, x1, y1) metres, with or without a detector box there): where to search first."""

    places: list[Place]
    yes_areas_m: list[tuple[float, float, float, float]]


@dataclass
class PerceptionStats:
    """Model calls and time spent, accumulated over a command."""

    vlm_calls: int = 0
    detector_calls: int = 0
    model_time_s: float = 0.0
    segment_time_s: float = 0.0

    @property
    def total_s(self) -> float:
        """Model and segmentation time together (s, wall clock)."""
        return self.model_time_s + self.segment_time_s


@dataclass
class Snapshot:
    """One stitched view of the space with its crops (computed once per method, reused for every target)."""

    floor_map: FloorMap
    t_s: float
    labels: LabelLayer | None
    _masks: MaskSet | None = None
    _regions: dict[str, list[Region]] = field(default_factory=dict)
    _coarse: np.ndarray | None = None
    _rgb: np.ndarray | None = None
    _basis: Snapshot | None = None  # the snapshot whose pixels the masks were segmented from (None: this one)
    frames: tuple[Frame, ...] = ()
    _standing: Snapshot | None = None

    def standing(self, plan: FloorPlan, sim: SimChannel | None) -> Snapshot:
        """The same frames on the floor plane (z = 0) instead of the surfaces, for people: they stand on the floor,
        and there a body smears straight away from its camera's nadir from the feet, which locates them (``sim``:
        the simulator's channel that names the labels simulated models read)."""
        if self._standing is None:
            b = plan.bounds
            fmap = stitch(list(self.frames), (b.x0, b.y0, b.x1, b.y1))
            self._standing = Snapshot(fmap, self.t_s, _labels(fmap, sim))
        return self._standing

    @property
    def own_masks(self) -> MaskSet | None:
        """The masks segmented from this snapshot's own pixels (None before any crops were asked for, or when they
        were kept from an earlier snapshot of the same layout)."""
        return self._masks if self._basis is None else None

    def rgb(self) -> np.ndarray:
        """The mosaic as a contiguous RGB image (read-only; made once, for segmenting and every grounding)."""
        if self._rgb is None:
            self._rgb = np.ascontiguousarray(self.floor_map.image[:, :, ::-1])
            self._rgb.setflags(write=False)
        return self._rgb

    def coarse(self) -> np.ndarray:
        """Chromaticity of the mosaic's block means (float32), for the layout-change test."""
        if self._coarse is None:
            import cv2

            img = self.floor_map.image
            h, w = img.shape[:2]
            b = CHANGE_BLOCK_PX
            c = cv2.resize(img, (max(w // b, 1), max(h // b, 1)), interpolation=cv2.INTER_AREA).astype(
                np.float32
            )
            # +30 DN: dark blocks have no stable colour
            self._coarse = c / (c.sum(axis=2, keepdims=True) + 30.0)
        return self._coarse


def layout_changed(a: Snapshot, b: Snapshot) -> bool:
    """Whether ``b`` shows a different layout from ``a`` (something appeared, vanished or moved): more than
    CHANGE_BLOCKS blocks changed colour by more than CHANGE_CHROMA."""
    ca, cb = a.coarse(), b.coarse()
    if ca.shape != cb.shape:
        return True
    moved = np.abs(ca - cb).max(axis=2) > CHANGE_CHROMA
    return int(np.count_nonzero(moved)) > CHANGE_BLOCKS


class Perception:
    """Cameras -> mosaic -> crops -> VLM question per crop -> detector boxes -> places on the floor."""

    def __init__(
        self,
        plan: FloorPlan,
        cameras: Sequence[Camera],
        *,
        sim: SimChannel | None = None,
        segmenter: str = MOSAIC_SEGMENTER,
        vlm: str = "sim://",
        detector: str = "sim://",
        k: int = 5,
        seed: int = 0,
        cache: dict[float, Snapshot] | None = None,
    ) -> None:
        """``sim``: the simulator's channel (label layers for simulated models, the shared-render key; None on
        devices); ``cache`` (simulated time -> snapshot) lets several systems run on one world share its renders,
        masks and crops (the benchmark runs four systems on every trial)."""
        if not cameras:
            raise ConfigError("perception needs at least one camera")
        self.plan = plan
        self.sim = sim
        self.cameras = list(cameras)
        self.segmenter = create_segmenter(segmenter)
        self.blind = Blindness()  # what a failing model server could not look at (a degraded answer says so)
        self.vlm = TolerantVlm(create_vlm(_seeded(vlm, seed)), self.blind)
        self.detector = TolerantDetector(create_detector(_seeded(detector, seed + 1)), self.blind)
        self.k = k
        self.cache = cache
        self.stats = PerceptionStats()
        self._last: Snapshot | None = None
        for cam in self.cameras:
            cam.connect()

    def ask(
        self, image: np.ndarray, question: str, target: str, labels: LabelLayer | None = None
    ) -> VlmAnswer:
        """One VLM question about ``image`` outside the crop pipeline (a close-up), counted and timed."""
        t0 = time.perf_counter()
        answer = self.vlm.ask(image, question, target, labels)
        self.stats.model_time_s += time.perf_counter() - t0
        self.stats.vlm_calls += 1
        return answer

    def detect(
        self, image: np.ndarray, phrases: Sequence[str], labels: LabelLayer | None = None
    ) -> Detections:
        """The detector on ``image`` outside the crop pipeline (a close-up), counted and timed."""
        t0 = time.perf_counter()
        dets = self.detector.detect(image, phrases, labels)
        self.stats.model_time_s += time.perf_counter() - t0
        self.stats.detector_calls += 1
        return dets

    def check_box(
        self,
        image: np.ndarray,
        box_px: tuple[float, float, float, float],
        target: str,
        labels: LabelLayer | None = None,
    ) -> bool:
        """Whether the VLM, asked about the box's crop (:meth:`box_answer`), says a ``target`` is there."""
        answer = self.box_answer(image, box_px, target, labels)
        return answer is not None and answer.present

    def box_answer(
        self,
        image: np.ndarray,
        box_px: tuple[float, float, float, float],
        target: str,
        labels: LabelLayer | None = None,
    ) -> VlmAnswer | None:
        """A second, independent opinion on a detector's box (x0, y0, x1, y1 px of ``image``): the VLM asked "Is
        there a ``target`` in the image?" about the box's crop with some context around it.

        Open-vocabulary detectors put confident boxes on look-alikes and on things that are not there at all, with
        the same scores as on true targets (Grounding DINO's confident false positives, IDEA-Research/GroundingDINO
        #84); their usual mitigation is a VQA model asked about the box. A true target fills the crop and is
        answered almost always, a look-alike or a box on something else seldom. Each box is asked about once: a VLM
        at temperature 0 (the Ollama backend's setting) answers the same crop the same way, so asking again would be
        no new evidence, although the simulated one draws afresh.

        None for a box with no pixels in the image; an :class:`~flexifly.assistant.degraded.Unanswered` when the
        model failed (then it did not disagree: it did not answer)."""
        crop = box_crop(box_px, image.shape[1], image.shape[0])
        if crop is None:
            return None
        x0, y0, x1, y1 = crop
        layer = labels.crop(crop) if labels is not None else None
        return self.ask(np.ascontiguousarray(image[y0:y1, x0:x1]), question_for(target), target, layer)

    def zoom(
        self,
        snap: Snapshot,
        area_m: tuple[float, float, float, float],
        target: str,
        min_score: float,
    ) -> list[Place]:
        """Places of ``target`` in one zoomed crop of the ceiling mosaic over floor area ``area_m`` (x0, y0, x1,
        y1 m, world frame): the detector on the crop, each of its boxes scoring at least ``min_score`` asked about
        again (:meth:`box_answer`), the confirmed ones on the floor; best first.

        For a spot no close-up can reach (a surface under a no-fly zone): a crop of a metre or so of the 1 cm/px
        mosaic, resized to the models' input, shows a phone or keys at several times the pixels that the space's
        whole-room crops do, as ARCK's zoomed crops do."""
        fmap = snap.floor_map
        w, h = fmap.size_px
        u0, v1 = fmap.floor_to_px(area_m[0], area_m[1])
        u1, v0 = fmap.floor_to_px(area_m[2], area_m[3])
        x0, y0 = max(math.floor(min(u0, u1)), 0), max(math.floor(min(v0, v1)), 0)
        x1, y1 = min(math.ceil(max(u0, u1)), w), min(math.ceil(max(v0, v1)), h)
        if x1 - x0 < 2 or y1 - y0 < 2:
            return []
        img = np.ascontiguousarray(snap.rgb()[y0:y1, x0:x1])
        layer = snap.labels.crop((x0, y0, x1, y1)) if snap.labels is not None else None
        dets = self.detect(img, [target], layer)
        places = []
        for k in np.argsort(-dets.scores):
            score = float(dets.scores[k])
            if score < min_score:
                continue
            bx0, by0, bx1, by1 = (float(v) for v in dets.boxes[k])
            answer = self.box_answer(img, (bx0, by0, bx1, by1), target, layer)
            if answer is None or not answer.present:
                continue
            box = (bx0 + x0, by0 + y0, bx1 + x0, by1 + y0)
            xyz = self._to_world(fmap, box)
            if xyz is not None:
                places.append(Place(target, *xyz, score, box))
        return merge_places(places)

    def snapshot(self) -> Snapshot:
        """Read every camera and stitch the frames into a floor map (from the cache when one was given).

        A watch takes a snapshot every few tens of seconds of a room that mostly stays put; when the new mosaic shows
        the same layout as this perception's previous one (``layout_changed``), its masks and crops are kept instead
        of segmenting again (the crops are still read from the new pixels), as change-gated surveillance does."""
        self.blind.at = None  # the ceiling cameras look now, not the drone's
        shared_s = self.sim.shared_frame_s() if self.sim is not None else None
        t_s = (
            -1.0 if shared_s is None else shared_s
        )  # None: the drone is in view, the frame is this system's own
        if self.cache is not None and t_s >= 0 and t_s in self.cache:
            shared = self.cache[t_s]
            self._last = self._reuse(self._last, shared, copy=True) if shared._masks is None else shared
            return self._last
        snap = self._reuse(self._last, self._snapshot())
        if self.cache is not None and t_s >= 0:
            self.cache[t_s] = snap
        self._last = snap
        return snap

    @staticmethod
    def _reuse(prev: Snapshot | None, snap: Snapshot, copy: bool = False) -> Snapshot:
        """``snap`` with ``prev``'s masks and crops when its layout is unchanged since their basis (a ``copy`` of
        ``snap`` for a shared snapshot, which stays as it is for the systems sharing it)."""
        basis = prev._basis or prev if prev is not None else None
        if prev is None or basis is None or prev._masks is None or layout_changed(basis, snap):
            return snap
        if copy:
            snap = dataclasses.replace(snap, _regions=dict(snap._regions))
        snap._basis = basis
        snap._masks = prev._masks
        snap._regions.update(
            {m: r for m, r in prev._regions.items() if m != PER_CAMERA and m not in snap._regions}
        )
        return snap

    def _snapshot(self) -> Snapshot:
        frames: list[Frame] = [cam.read() for cam in self.cameras]
        b = self.plan.bounds
        fmap = stitch(frames, (b.x0, b.y0, b.x1, b.y1), plan=SurfacePlan.from_scenario(self.plan))
        return Snapshot(fmap, frames[0].t_s, _labels(fmap, self.sim), frames=tuple(frames))

    def regions(self, snap: Snapshot, method: str) -> list[Region]:
        """Crops of ``snap`` by ``method`` (``whole`` for the camera baseline, an ``arck`` variant otherwise;
        ``per-camera``: each camera's own area, for big targets such as people waving at a camera)."""
        if method == PER_CAMERA and method not in snap._regions:
            prov = snap.floor_map.provenance
            boxes = []
            for c in range(len(snap.floor_map.camera_ids)):
                box = mask_box(prov == c)
                if box is not None:
                    boxes.append(Region(box, (), PER_CAMERA))
            w, h = snap.floor_map.size_px
            # and the whole view, for someone across a seam
            boxes.append(Region((0, 0, w, h), (), PER_CAMERA))
            snap._regions[method] = boxes
        if method == "whole" and method not in snap._regions:  # one crop: nothing to segment
            w, h = snap.floor_map.size_px
            snap._regions[method] = [Region((0, 0, w, h), (), "whole")]
        if method not in snap._regions:
            t0 = time.perf_counter()
            if snap._masks is None:
                snap._masks = mask_set(self.segmenter, snap.rgb())
            snap._regions[method] = propose_regions(snap._masks, self.k, method)
            self.stats.segment_time_s += time.perf_counter() - t0
        return snap._regions[method]

    def locate(self, snap: Snapshot, targets: Sequence[str], method: str) -> list[Place]:
        """Places where any of ``targets`` is, best first, merged across targets, crops and cameras (people on the
        floor-plane mosaic, everything else on the surface mosaic)."""
        return self.survey(snap, targets, method).places

    def survey(self, snap: Snapshot, targets: Sequence[str], method: str) -> Survey:
        """:meth:`locate`'s places and the floor areas of the crops the VLM said yes for."""
        people = bool(targets) and all(t.startswith("person") for t in targets)
        if people and snap.frames:
            snap = snap.standing(self.plan, self.sim)
        regions = self.regions(snap, method)
        img = snap.rgb()
        places: list[Place] = []
        areas: list[tuple[float, float, float, float]] = []
        fmap = snap.floor_map
        for target in targets:
            t0 = time.perf_counter()
            det_calls = self.detector.calls
            res = ground(
                img,
                target,
                segmenter=self.segmenter,
                vlm=self.vlm,
                detector=self.detector,
                k=self.k,
                labels=snap.labels,
                regions=regions,
            )
            self.stats.model_time_s += time.perf_counter() - t0
            self.stats.vlm_calls += res.vlm_calls
            self.stats.detector_calls += res.detector_calls
            self._name_unseen(snap, res.regions, res.answers, det_calls)
            for region, answer in zip(res.regions, res.answers, strict=True):
                if answer.present:
                    x0, y0 = fmap.px_to_floor(region.box[0], region.box[1])
                    x1, y1 = fmap.px_to_floor(region.box[2], region.box[3])
                    areas.append((min(x0, x1), min(y0, y1), max(x0, x1), max(y0, y1)))
            for c in res.candidates:
                if not c.from_detector:  # a yes-crop without a box names no place (its centre is arbitrary)
                    continue
                xy = self._to_world(snap.floor_map, c.box_px, person=target.startswith("person"))
                if xy is None:
                    continue
                x, y, z = xy
                places.append(Place(target, x, y, z, c.score, c.box_px, c.from_detector))
        return Survey(merge_places(places), areas)

    def _name_unseen(
        self, snap: Snapshot, regions: Sequence[Region], answers: Sequence[VlmAnswer], det_calls: int
    ) -> None:
        """Name the crops whose model calls failed in one grounding: which camera, where on the floor. The detector
        is asked about the crops the VLM said yes for, in order, from call number ``det_calls`` on."""
        fmap, n = snap.floor_map, len(regions)

        def crop_words(i: int) -> str:
            x0, y0, x1, y1 = regions[i].box
            ax, ay = fmap.px_to_floor(x0, y1)
            bx, by = fmap.px_to_floor(x1, y0)
            c = fmap.camera_at((x0 + x1) / 2, (y0 + y1) / 2)
            cam = f"{fmap.camera_ids[c]}, " if 0 <= c < len(fmap.camera_ids) else ""
            lo, hi = _xy_m(min(ax, bx), min(ay, by)), _xy_m(max(ax, bx), max(ay, by))
            return f"ceiling-camera crop {i + 1} of {n} ({cam}floor {lo}-{hi} m)"

        for i, answer in enumerate(answers):
            if isinstance(answer, Unanswered):
                self.blind.name(answer.unseen, crop_words(i))
        yes = [i for i, a in enumerate(answers) if a.present]
        for k, i in enumerate(yes):
            failed = self.detector.failed.get(det_calls + k)
            if failed is not None:
                self.blind.name(failed, crop_words(i))

    def _to_world(
        self, fmap: FloorMap, box: tuple[float, float, float, float], person: bool = False
    ) -> tuple[float, float, float] | None:
        """World (x, y, surface z) of a mosaic box, or None outside the rooms or where no camera saw it.

        The mosaic is height-correct (each pixel shows the floor plan's surface point under it), so an object's place
        is the (x, y) of its box centre and z the surface height there. A person stands with the feet on the floor:
        the feet are the box point nearest the providing camera's nadir (the body leans away from the camera), z 0.
        """
        cu, cv = (box[0] + box[2]) / 2, (box[1] + box[3]) / 2
        c = fmap.camera_at(cu, cv)
        if c < 0:
            return None
        if person:  # on the floor-plane mosaic: the feet are the box point nearest the camera's nadir
            cam = fmap.calibrations[c].t
            nu, nv = fmap.floor_to_px(float(cam[0]), float(cam[1]))
            x, y = fmap.px_to_floor(min(max(nu, box[0]), box[2]), min(max(nv, box[1]), box[3]))
            return (x, y, 0.0) if self.plan.room_of(x, y) is not None else None
        x, y = fmap.px_to_floor(cu, cv)
        if self.plan.room_of(x, y) is None:
            return None
        return (x, y, fmap.surface_m(cu, cv))


def _xy_m(x_m: float, y_m: float) -> str:
    """``(1.2, 3.4)``: to 0.1 m, never ``-0.0``."""
    return f"({round(x_m, 1) + 0.0:.1f}, {round(y_m, 1) + 0.0:.1f})"


def box_crop(
    box_px: tuple[float, float, float, float], width_px: int, height_px: int
) -> tuple[int, int, int, int] | None:
    """The crop (x0, y0, x1, y1 px, whole pixels inside the image) that :meth:`Perception.check_box` asks about:
    the box grown by BOX_CONTEXT of its size on every side (at least BOX_CONTEXT_MIN_PX); None for an empty one."""
    x0, y0, x1, y1 = box_px
    mx = max((x1 - x0) * BOX_CONTEXT, BOX_CONTEXT_MIN_PX)
    my = max((y1 - y0) * BOX_CONTEXT, BOX_CONTEXT_MIN_PX)
    c = (
        max(math.floor(x0 - mx), 0),
        max(math.floor(y0 - my), 0),
        min(math.ceil(x1 + mx), width_px),
        min(math.ceil(y1 + my), height_px),
    )
    return c if c[2] > c[0] and c[3] > c[1] else None


def _labels(fmap: FloorMap, sim: SimChannel | None) -> LabelLayer | None:
    """The mosaic's label layer for simulated models (None from real cameras, which have none)."""
    if fmap.labels is None or sim is None:
        return None
    return LabelLayer(fmap.labels, sim.label_names(CameraLabels(fmap.labels, fmap.label_info)))


class _Scored(Protocol):
    """A floor point (m) with a score (read-only members: frozen dataclasses match)."""

    @property
    def x_m(self) -> float: ...
    @property
    def y_m(self) -> float: ...
    @property
    def score(self) -> float | None: ...


S = TypeVar("S", bound=_Scored)


def merge_places(places: Sequence[S], radius_m: float = MERGE_RADIUS_M) -> list[S]:
    """Greedy merge of places (or anything with x_m, y_m and a score) closer than ``radius_m``, keeping the
    best-scored one; best first."""
    kept: list[S] = []
    for p in sorted(places, key=lambda p: -(p.score or 0.0)):
        if all(math.hypot(p.x_m - q.x_m, p.y_m - q.y_m) >= radius_m for q in kept):
            kept.append(p)
    return kept


def _seeded(address: str, seed: int) -> str:
    if not address.startswith("sim://") or "seed=" in address:
        return address
    return address + ("&" if "?" in address else "?") + f"seed={seed}"
