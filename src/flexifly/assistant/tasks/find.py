"""Finding a thing ("where is my phone?", "where are my keys?"): candidates from the ceiling cameras; FlexiFly flies
one close-up search over them and the surfaces things are left on, most likely spots first, until a close-up's
detector box is confirmed by the VLM asked about that box (two independent looks agreeing). People are found by the ceiling cameras alone (they are big enough; who is who they cannot
tell)."""

from __future__ import annotations

import dataclasses
import math
import re
import statistics
from collections.abc import Sequence
from typing import Any, Protocol

import numpy as np

from flexifly.assistant.degraded import Unanswered
from flexifly.assistant.perception import MERGE_RADIUS_M, Survey, merge_places
from flexifly.assistant.planning.plan import Leg, Modality, TargetKind, TaskPlan
from flexifly.assistant.result import CandidateEvidence, LegOutcome, Location
from flexifly.assistant.tasks.context import Job, LegContext, evidence_at, leg_outcome, location
from flexifly.assistant.tasks.places import (
    near_no_fly,
    on_item,
    place_id,
    reachable,
    surface_views,
    where_words,
)
from flexifly.assistant.tasks.systems import BySystem
from flexifly.assistant.tasks.words import count_of, is_plural, plural_of
from flexifly.drone.modules import CAMERA
from flexifly.drone.params import DEFAULT_PARAMS
from flexifly.mission.layouts import SEARCH_HEIGHT_M
from flexifly.mission.result import Leg as MissionLeg
from flexifly.mission.result import LegKind, PointResult, Target
from flexifly.world.catalog import OBJECT_CLASSES
from flexifly.world.geometry import pixel_to_plane, project
from flexifly.world.model import CameraMount

CLOSEUP_HEIGHT_M = 0.9  # camera module height above a candidate's surface
#: a close-up's detector boxes scoring at least this go to the VLM's box check. Lower than Grounding DINO's usual
#: 0.35 box threshold: a detector's score tells how well a thing was seen, not what it is (a look-alike scores like
#: the target, GroundingDINO #84), so the check on the box's crop carries the precision and the threshold only
#: trades boxes asked about against targets missed. Calibrated on the development runs (bench tasks --seed 101, the
#: two find scenarios, 20 trials a space): at 0.35 the phone or keys, seen whole in a close-up, got a box scoring
#: 0.28-0.34 and went unconfirmed in 3 of 120 trials (then the search went on and missed it)
CONFIRM_SCORE = 0.2
#: a close-up of a surface spot inside a no-fly footprint (a bed under a "no flying over the bed" zone) is taken from
#: the nearest point clear of the zone at most EDGE_MAX_SHIFT_M away, high enough that the spot is in the frame at
#: least EDGE_FRAME_MARGIN of the frame from its border, but never higher than CEILING_CLEARANCE_M under the
#: ceiling (a small quadrotor's ceiling effect draws it up within a few rotor diameters; 0.4 m keeps it clear)
EDGE_MAX_SHIFT_M = 1.2
#: a spot no close-up can see is looked at in a ceiling-mosaic crop this many times its tile's side (the tiles
#: overlap a little; a thing on a tile's border is then whole in one crop)
HIDDEN_CROP_SCALE = 1.4
#: a detector box the VLM refused is looked at again after a search that found nothing, from this height above its
#: surface (the search's is SEARCH_HEIGHT_M: a lower look, about 1.6 times the pixels on a side), at most this many
SECOND_LOOK_HEIGHT_M = 0.7
SECOND_LOOKS = 4
#: a find confirmed in one close-up is checked again from closer before the search ends (a look-alike is taken for
#: the target in one look in a few per cent of views, the target is confirmed again nearly always): a close-up
#: centred on it from each of these heights above its surface in turn, until one confirms (RECHECK_SETTLE_S of
#: hover first, as a search point's); with none, the find is kept as probable and the search goes on
RECHECK_HEIGHTS_M = (0.7, 0.9)
RECHECK_SETTLE_S = 0.3
EDGE_FRAME_MARGIN = 0.08
CEILING_CLEARANCE_M = 0.4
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
        camera_ids = set(surface_z)

        def source_of(target_id: str) -> str:
            if target_id in camera_ids:
                return "camera"
            return "second look" if target_id.startswith("again:") else "search"

        rejected = [0]  # detector boxes the VLM, asked about them, said no to
        refused: list[Target] = []  # a second look's viewpoint over each refused box (surface z in surface_z)
        unasked = [0]  # detector boxes whose VLM check failed (a model error: no answer, not a no)

        probable: list[Location] = []  # confirmed in one close-up, not in the closer looks that followed

        def confirmed_in(
            image: np.ndarray, labels_view: Any, view: Any, z: float, main: bool
        ) -> tuple[float, float, float] | None:
            """The floor (x, y) m and score of the best box the VLM confirms in one close-up; a ``main`` look
            (not a re-check) counts its refused and unchecked boxes and queues the refused ones for a second look."""
            layer = ctx.space.closeup_labels(labels_view)
            dets = ctx.perception.detect(image, [what], layer)
            dets = dets[dets.scores >= CONFIRM_SCORE]
            # a box is a find only when the VLM, asked about the box's crop, agrees: the detector's score says
            # nothing about what the box is on (a look-alike or a hallucination scores like the target)
            for k in np.argsort(-dets.scores):
                answer = ctx.perception.box_answer(image, _box(dets.boxes[k]), what, layer)
                bx, by = closeup_floor_xy(view, _box(dets.boxes[k]), z)
                if answer is not None and answer.present:
                    return bx, by, float(dets.scores[k])
                if not main:
                    continue
                if isinstance(answer, Unanswered):
                    unasked[0] += 1
                else:
                    rejected[0] += 1
                    again = f"again:{len(refused)}"
                    surface_z[again] = z
                    refused.append(Target(again, bx, by, z + SECOND_LOOK_HEIGHT_M, float(dets.scores[k])))
            return None

        def recheck(x: float, y: float, z: float, back_z: float) -> bool:
            """Whether a closer close-up centred on a find, from each of RECHECK_HEIGHTS_M above its surface in
            turn, confirms it again (one agreeing look is enough; a spot the drone may not fly to counts as
            confirmed: the one look stands). The drone hovers there and returns to its search point after."""
            drone = ctx.space.drone
            here = drone.pose()
            tried = False
            for h in RECHECK_HEIGHTS_M:
                t = reachable(ctx, Target("recheck", x, y, z + h))
                if t is None or math.hypot(t.x_m - x, t.y_m - y) > 0.05:
                    return not tried
                tried = True
                if not drone.go_to(x, y, z + h).arrived:
                    break
                drone.hover(RECHECK_SETTLE_S)
                shot = drone.carrier.capture()
                got = confirmed_in(shot.image, shot.labels_view, shot.view, z, main=False)
                if got is not None and math.hypot(got[0] - x, got[1] - y) < MERGE_RADIUS_M:
                    drone.go_to(here.x_m, here.y_m, back_z)
                    return True
            drone.go_to(here.x_m, here.y_m, back_z)
            return not tried

        def check(pt: PointResult) -> None:
            if pt.image is None:
                return
            z = surface_z.get(pt.target.id, pt.target.z_m - SEARCH_HEIGHT_M)
            got = confirmed_in(pt.image.image, pt.image.labels_view, pt.image.view, z, main=True)
            sure = got is not None and recheck(got[0], got[1], z, pt.target.z_m)
            ev = CandidateEvidence(
                **pt.target.point_fields(label=pt.target.id.split("@")[0]),
                z_m=z,
                source=source_of(pt.target.id),
                verdict=sure,
                image_ids=[ctx.image_sink(f"closeup {what}", pt.image.image)],
            )
            evidence.append(ev)
            if got is not None:
                loc = Location(x_m=got[0], y_m=got[1], z_m=z, label=what, score=got[2])
                (found if sure else probable).append(loc)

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
        surface_area = {t.id: a for t, a in tiles}
        surface_z.update({t.id: t.z_m - SEARCH_HEIGHT_M for t, _ in tiles})  # edge views fly higher
        tiles, hidden = edge_views(ctx, tiles)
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
        # spots no close-up can see first (no flight): the ceiling cameras' zoomed crop over each, the detector's
        # box confirmed by the VLM as in a close-up; a probable find (fewer pixels than a close-up has) that ends
        # the search as a close-up's would
        zoomed = False
        snap = ctx.snapshot
        for t in hidden:
            if snap is None:  # no survey picture to zoom into (never after ``find``'s survey)
                break
            half = HIDDEN_CROP_SCALE * math.sqrt(surface_area.get(t.id, 1.0)) / 2
            area = (t.x_m - half, t.y_m - half, t.x_m + half, t.y_m + half)
            for p in ctx.perception.zoom(snap, area, what, CONFIRM_SCORE):
                found.append(Location(x_m=p.x_m, y_m=p.y_m, z_m=p.z_m, label=what, score=p.score))
                zoomed = True
            if found and not every:
                break
        if targets and not (zoomed and not every):
            ctx.fly(
                [MissionLeg(f"leg{index}", LegKind.IMAGE, tuple(targets))],
                on_point=check,
                until=None if every else (lambda: bool(found)),
            )
        if not found and refused:
            # a box the VLM refused is ambiguous (a look-alike, or the target the VLM missed): a second close-up,
            # lower and centred on the box, is a new look at more pixels; the likeliest (highest scored) first
            looks: list[Target] = []
            for t in sorted(refused, key=lambda t: -t.find_probability):
                if all(math.hypot(t.x_m - u.x_m, t.y_m - u.y_m) >= MERGE_RADIUS_M for u in looks):
                    looks.append(t)
            ctx.fly(
                [MissionLeg(f"leg{index}again", LegKind.IMAGE, tuple(_as_search(looks[:SECOND_LOOKS])))],
                on_point=check,
                until=None if every else (lambda: bool(found)),
            )
        unsure = not found and bool(probable)
        if unsure:
            found = probable
        looked = sum(ev.source == "camera" for ev in evidence)
        again = sum(ev.source == "second look" for ev in evidence)
        searched = len(evidence) - looked - again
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
            if unsure:
                summary = (
                    f"Your {name} {verb} probably {'; '.join(spots)}: the drone's detector found {it} in a close-up "
                    f"and the vision-language model, asked about the box, confirmed {it}, but a closer look did not "
                    f"confirm {it} again (something that looks like a {what} may be there instead)."
                )
            if zoomed:
                summary = (
                    f"Your {name} {verb} probably {'; '.join(spots)}: no close-up could look there (a no-fly "
                    f"zone), but in the ceiling cameras' zoomed view the detector marked {it} and the "
                    f"vision-language model, asked about the box, confirmed {it}."
                )
        else:
            closer = count_of(again, "refused box", "refused boxes")
            summary = (
                f"The drone checked {count_of(looked, 'camera candidate')} and {count_of(searched, 'surface view')}"
                f"{f', looked again at {closer} from closer,' if again else ''}"
                f" and did not find your {plural_of(what) if every else what}."
                f"{doubt_words(what, rejected[0], unasked[0])}{hidden_words(ctx, hidden)}"
            )
            locs = []
        return leg_outcome(
            index, task, "camera", "done", summary=summary, locations=locs, candidates=evidence
        )


def _as_search(spots: Sequence[Target]) -> list[Target]:
    """``spots`` (their ``find_probability`` holding the detector's score) as a search: probabilities in
    proportion to the scores, so the mission looks at the likeliest first and ends when one confirms."""
    total = sum(t.find_probability for t in spots) or 1.0
    return [dataclasses.replace(t, find_probability=min(1.0, t.find_probability / total)) for t in spots]


def doubt_words(what: str, rejected: int, unasked: int) -> str:
    """What the detector's unconfirmed boxes of a failed search were: ``rejected`` boxes the VLM, asked about
    each, said no to (a look-alike, or nothing), ``unasked`` boxes whose check failed (the model did not answer: a
    find there is neither confirmed nor ruled out)."""
    out = ""
    if rejected:
        out += (
            f" The detector marked {count_of(rejected, 'box', 'boxes')} that the vision-language model, asked "
            f"about {'it' if rejected == 1 else 'each'}, did not confirm (something that looks like a {what}, or "
            "nothing)."
        )
    if unasked:
        out += (
            f" The detector marked {count_of(unasked, 'box', 'boxes')} that could not be checked: the "
            f"vision-language model failed to answer, so {'it' if unasked == 1 else 'they'} may be your {what}."
        )
    return out


def edge_views(
    ctx: LegContext, tiles: Sequence[tuple[Target, float]]
) -> tuple[list[tuple[Target, float]], list[Target]]:
    """``tiles`` (surface close-up views, each with its area m²) that the drone can fly, and those it cannot.

    A tile over a no-fly footprint (a bed under a zone that keeps the drone off it) is imaged from beside the zone:
    of the first points clear of it (``near_no_fly``) in 16 directions, at most EDGE_MAX_SHIFT_M away and in a room,
    the one from which the nadir camera frames the tile's centre (EDGE_FRAME_MARGIN inside the frame) lowest, at
    most CEILING_CLEARANCE_M under the ceiling; a tile whose centre no such view holds is returned as hidden."""
    plan = ctx.space.plan
    top_m = plan.ceiling_m - CEILING_CLEARANCE_M
    kept: list[tuple[Target, float]] = []
    hidden: list[Target] = []
    for t, area in tiles:
        if reachable(ctx, t) is not None:
            kept.append((t, area))
            continue
        best: tuple[float, float, float] | None = None  # (z, x, y) of the lowest view
        for a in np.linspace(0.0, 2 * math.pi, 16, endpoint=False):
            for r in np.arange(0.05, EDGE_MAX_SHIFT_M + 1e-9, 0.05):
                x, y = t.x_m + r * math.cos(a), t.y_m + r * math.sin(a)
                if near_no_fly(ctx, x, y):
                    continue
                z = _lowest_view_m(t, float(x), float(y), top_m) if plan.room_of(x, y) else None
                if z is not None and (best is None or z < best[0]):
                    best = (z, float(x), float(y))
                break  # the first clear point this way: farther out is only higher
        if best is None:
            hidden.append(t)
        else:
            z, x, y = best
            kept.append((dataclasses.replace(t, x_m=x, y_m=y, z_m=round(z, 2)), area))
    return kept, hidden


def _lowest_view_m(tile: Target, x_m: float, y_m: float, top_m: float) -> float | None:
    """The lowest height (m, from the tile's own up to ``top_m``) from which the nadir close-up camera at
    (``x_m``, ``y_m``) frames the surface point under ``tile`` EDGE_FRAME_MARGIN inside the frame; None if none."""
    cam = DEFAULT_PARAMS.camera
    spot = np.array([[tile.x_m, tile.y_m, tile.z_m - SEARCH_HEIGHT_M]])
    mu, mv = EDGE_FRAME_MARGIN * cam.width_px, EDGE_FRAME_MARGIN * cam.height_px
    for z in np.arange(tile.z_m, top_m + 1e-9, 0.05):
        mount = CameraMount(
            id="edge",
            at=(x_m, y_m, float(z)),
            pitch_deg=-90.0,
            hfov_deg=cam.hfov_deg,
            resolution=(cam.width_px, cam.height_px),
        )
        uv, front = project(mount, spot)
        u, v = float(uv[0, 0]), float(uv[0, 1])
        if front[0] and mu <= u <= cam.width_px - mu and mv <= v <= cam.height_px - mv:
            return float(z)
    return None


def hidden_words(ctx: LegContext, hidden: Sequence[Target]) -> str:
    """The surfaces some of whose spots no close-up could see (no-fly zones), for a failed search's answer."""
    ids = list(dict.fromkeys(t.id.split(":")[1] for t in hidden if t.id.count(":") >= 2))
    if not ids:
        return ""
    kinds = {f.id: f.kind.replace("_", " ") for f in ctx.space.plan.furniture}
    names = [f"the {kinds.get(i, i)} ({i})" for i in ids]
    return (
        f" Part of {', '.join(names)} lies in a no-fly zone where no close-up could see it: it may be there."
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
