"""Finding a thing ("where is my phone?", "where are my keys?"): candidates from the ceiling cameras; FlexiFly flies
one close-up search over them and the surfaces things are left on, most likely spots first, until a close-up's
detector box is confirmed by the VLM asked about that box (two independent looks agreeing). People are found by the ceiling cameras alone (they are big enough; who is who they cannot
tell)."""

from __future__ import annotations

import dataclasses
import re
import statistics
from collections.abc import Sequence
from typing import Any, Protocol

import numpy as np

from flexifly.assistant.perception import Survey, merge_places
from flexifly.assistant.planning.plan import Leg, Modality, TargetKind, TaskPlan
from flexifly.assistant.result import CandidateEvidence, LegOutcome, Location
from flexifly.assistant.tasks.context import Job, LegContext, evidence_at, leg_outcome, location
from flexifly.assistant.tasks.places import on_item, place_id, surface_views, where_words
from flexifly.assistant.tasks.systems import BySystem
from flexifly.assistant.tasks.words import count_of, is_plural, plural_of
from flexifly.drone.modules import CAMERA
from flexifly.mission.layouts import SEARCH_HEIGHT_M
from flexifly.mission.result import Leg as MissionLeg
from flexifly.mission.result import LegKind, PointResult, Target
from flexifly.world.catalog import OBJECT_CLASSES
from flexifly.world.geometry import pixel_to_plane
from flexifly.world.model import CameraMount

CLOSEUP_HEIGHT_M = 0.9  # camera module height above a candidate's surface
CONFIRM_SCORE = 0.35  # a close-up confirms at Grounding DINO's usual box threshold
#: search prior (see ``search_prior``): a yes from the VLM for a crop multiplies the odds that the target is in it
#: by its likelihood ratio, recall / false-yes rate; POPE (Li et al. 2023) measures LLaVA-class models asking "Is
#: there a <object> in the image?" on COCO at about 0.8 recall and 0.1 false yes, so 8. A no is not used: small
#: things are often missed from the ceiling (a no is weak evidence), and every spot is searched anyway.
VLM_YES_LR = 8.0
#: a camera detection's spot against one close-up footprint elsewhere on the surfaces (a box above the detector's
#: threshold is right most of the time: look there first unless it is far off)
DETECTION_LR = 20.0


class Finder(Protocol):
    """How a system answers a find once the ceiling cameras have surveyed the space."""

    def find(self, ctx: LegContext, index: int, leg: Leg, survey: Survey) -> LegOutcome: ...


class CamerasFind:
    """The camera systems (and the sensor baseline, which has the same cameras): the candidates the crops show."""

    def find(self, ctx: LegContext, index: int, leg: Leg, survey: Survey) -> LegOutcome:
        what = ([t.label for t in leg.targets] or ["object"])[0]
        task, places = leg.task_class.value, survey.places
        if not places:
            return leg_outcome(
                index,
                task,
                "camera",
                "done",
                summary=f"I could not see your {what} from the ceiling cameras.",
            )
        return leg_outcome(
            index,
            task,
            "camera",
            "done",
            summary=f"The cameras see {count_of(len(places), f'possible {what} location')}.",
            locations=[location(p, p.score) for p in places],
            candidates=[evidence_at(p, None, None) for p in places],
        )


class DroneFind:
    """FlexiFly: one close-up search over the camera candidates and the surfaces, until the detector confirms."""

    def find(self, ctx: LegContext, index: int, leg: Leg, survey: Survey) -> LegOutcome:
        labels = [t.label for t in leg.targets] or ["object"]
        what = labels[0]
        task = leg.task_class.value
        places = survey.places
        evidence: list[CandidateEvidence] = []
        found: list[Location] = []
        surface_z = {place_id(p): p.z_m for p in places}
        rejected = [0]  # detector boxes the VLM did not confirm

        def check(pt: PointResult) -> None:
            if pt.image is None:
                return
            z = surface_z.get(pt.target.id, pt.target.z_m - SEARCH_HEIGHT_M)
            layer = ctx.space.closeup_labels(pt.image.labels_view)
            dets = ctx.perception.detect(pt.image.image, [what], layer)
            dets = dets[dets.scores >= CONFIRM_SCORE]
            # a box is a find only when the VLM, asked about the box's crop, agrees: the detector's score says
            # nothing about what the box is on (a look-alike or a hallucination scores like the target)
            agreed = next(
                (
                    int(k)
                    for k in np.argsort(-dets.scores)
                    if ctx.perception.check_box(pt.image.image, _box(dets.boxes[k]), what, layer)
                ),
                None,
            )
            if agreed is None:
                rejected[0] += len(dets)
            ev = CandidateEvidence(
                **pt.target.point_fields(label=pt.target.id.split("@")[0]),
                z_m=z,
                source="camera" if pt.target.id in surface_z else "search",
                verdict=agreed is not None,
                image_ids=[ctx.image_sink(f"closeup {what}", pt.image.image)],
            )
            evidence.append(ev)
            if agreed is not None:
                k = agreed
                x, y = closeup_floor_xy(pt.image.view, _box(dets.boxes[k]), z)
                found.append(Location(x_m=x, y_m=y, z_m=z, label=what, score=float(dets.scores[k])))

        # one search: the candidates and every surface (the candidates' too, a second look from another framing; only
        # the named ones: "is my phone on the desk?"), in the order that finds the target soonest on average; it ends
        # as soon as a close-up confirms it
        named = {t.label.replace(" ", "_") for t in leg.targets[1:] if t.kind is TargetKind.PLACE}
        furniture = ctx.space.plan.furniture
        ids = {t.label.replace(" ", "") for t in leg.targets[1:]} & {f.id for f in furniture}  # "desk 2"
        kinds = sorted(named & {f.kind for f in furniture} | {f.kind for f in furniture if f.id in ids})
        tiles = surface_views(ctx, kinds)
        if ids:
            tiles = [t for t in tiles if t[0].id.split(":")[1] in ids]
        if kinds:  # "is there a cup on desk 2?": a cup the cameras see on the table is not the answer
            on = [f for f in furniture if (f.id in ids if ids else f.kind in kinds)]
            places = [p for p in places if any(on_item(f, p) for f in on)]
        footprint = statistics.fmean(a for _, a in tiles) if tiles else 1.0
        candidates = [
            (Target(**p.point_fields(label=place_id(p)), z_m=p.z_m + CLOSEUP_HEIGHT_M), footprint)
            for p in places
        ]
        targets = search_prior(candidates, tiles, survey.yes_areas_m)
        # "where are my laptops?" (the plural of a singular thing): every one, so the search does not end at the first
        every = (
            not is_plural(what)
            and re.search(rf"\b{re.escape(plural_of(what))}\b", leg.text.lower()) is not None
        )
        if targets:
            ctx.fly(
                [MissionLeg(f"leg{index}", LegKind.IMAGE, tuple(targets))],
                on_point=check,
                until=None if every else (lambda: bool(found)),
            )
        looked = sum(ev.source == "camera" for ev in evidence)
        searched = len(evidence) - looked
        if found:
            ranked = merge_places(found)  # one thing seen in two close-ups is one
            locs = ranked if every else ranked[:1]
            many = every and len(locs) > 1
            verb, it = ("are", "them") if is_plural(what) or many else ("is", "it")
            spots = []
            for loc in locs:
                words = where_words(ctx, loc.x_m, loc.y_m)
                spots.append(f"{words + ' ' if words else ''}at ({loc.x_m:.1f}, {loc.y_m:.1f}) m")
            name = plural_of(what) if many else what
            summary = (
                f"Your {name} {verb} {'; '.join(spots)}; the drone's detector found {it} in a close-up and the "
                f"vision-language model, asked about the detector's box, confirmed {it}."
            )
        else:
            doubt = (
                f" The detector marked {count_of(rejected[0], 'box', 'boxes')} that a second look did not confirm "
                f"(something that looks like a {what}, or nothing)."
                if rejected[0]
                else ""
            )
            summary = (
                f"The drone checked {count_of(looked, 'camera candidate')} and {count_of(searched, 'surface view')} "
                f"and did not find your {plural_of(what) if every else what}.{doubt}"
            )
            locs = []
        return leg_outcome(
            index, task, "camera", "done", summary=summary, locations=locs, candidates=evidence
        )


def search_prior(
    candidates: Sequence[tuple[Target, float]],
    tiles: Sequence[tuple[Target, float]],
    yes_areas_m: Sequence[tuple[float, float, float, float]],
) -> list[Target]:
    """Camera candidates and surface tiles with the probability that the search ends at each (Bayesian search).

    The prior is uniform over the searched surface area; each crop the VLM said yes for multiplies the odds of the
    spots in it by VLM_YES_LR, and a detector's candidate weighs DETECTION_LR footprints. ``candidates`` and
    ``tiles`` pair each target with its area (m²)."""

    def weight(t: Target, area: float, lr: float) -> float:
        n_yes = sum(a[0] <= t.x_m <= a[2] and a[1] <= t.y_m <= a[3] for a in yes_areas_m)
        return area * lr * VLM_YES_LR**n_yes

    items = [(t, weight(t, a, DETECTION_LR)) for t, a in candidates] + [
        (t, weight(t, a, 1.0)) for t, a in tiles
    ]
    total = sum(w for _, w in items)
    if total <= 0:
        return [t for t, _ in items]
    return [dataclasses.replace(t, find_probability=min(1.0, w / total)) for t, w in items]


def _box(row: np.ndarray) -> tuple[float, float, float, float]:
    """One detector box row as (x0, y0, x1, y1) px."""
    x0, y0, x1, y1 = (float(v) for v in row)
    return (x0, y0, x1, y1)


def closeup_floor_xy(
    view: Any, box: tuple[float, float, float, float], surface_z_m: float
) -> tuple[float, float]:
    """World (x, y) of a close-up detection box on a surface at ``surface_z_m`` (the view is the drone's estimate)."""
    mount = CameraMount(
        id="closeup",
        at=(view.x_m, view.y_m, min(view.z_m, 9.0)),
        yaw_deg=view.yaw_deg,
        pitch_deg=-90.0,
        hfov_deg=view.hfov_deg,
        resolution=(view.width_px, view.height_px),
    )
    uv = np.array([[(box[0] + box[2]) / 2, (box[1] + box[3]) / 2]])
    x, y, _ = pixel_to_plane(mount, uv, surface_z_m)[0]
    return (float(x), float(y))


def find(ctx: LegContext, index: int, leg: Leg, how: Finder) -> LegOutcome:
    """ID with the camera: people from the ceiling cameras; anything else from the crops, then ``how`` answers
    (FlexiFly searches the candidates and surfaces with close-ups, most likely spots first)."""
    labels = [t.label for t in leg.targets] or ["object"]
    what = labels[0]
    if what.startswith(
        "person"
    ):  # people are big enough for the ceiling cameras; who is who they cannot tell
        seen = ctx.look([what])
        where = "; ".join(f"({p.x_m:.1f}, {p.y_m:.1f}) m" for p in seen)
        return leg_outcome(
            index,
            leg.task_class.value,
            "camera",
            "done",
            summary=(
                f"The cameras see {count_of(len(seen), 'person', 'people')}: {where} (they cannot tell who is who)."
                if seen
                else "The cameras see nobody."
            ),
            locations=[location(p, p.score) for p in seen],
            candidates=[evidence_at(p, None, None) for p in seen],
        )
    # a search always flies close-ups: the station fits the camera while the models look
    ctx.prefit(CAMERA.name)
    return how.find(ctx, index, leg, ctx.survey(labels))


def run(ctx: LegContext, job: Job, how: Finder) -> list[LegOutcome]:
    """The find row's handler: one leg."""
    return [find(ctx, job.index, job.leg, how)]


def trial(plan: TaskPlan) -> str | None:
    """The phone and key trials, or a trial hiding an object of the catalogue the command names."""
    first = plan.legs[0]
    if first.modality is not Modality.CAMERA:
        return None
    name = first.targets[0].label if first.targets else ""
    return {"phone": "find_phone", "keys": "find_key", "key": "find_key"}.get(
        name, f"find:{name}" if name in OBJECT_CLASSES else None
    )


STRATEGIES: BySystem[Finder] = BySystem(
    flexifly=DroneFind(), camera=CamerasFind(), arck=CamerasFind(), sensor=CamerasFind()
)
