"""What is there: "what's on the kitchen counter?", "describe my desk", "what do you see?".

A describe leg (camera, decision ``describe``) names surfaces. FlexiFly flies its camera module over each of them
(the close-up views a search of those surfaces uses) and asks the VLM the general prompt ("Describe the image in
detail.") about each view; the camera systems ask it about the part of the ceiling mosaic over each surface. The
answer lists what the VLM named on each surface, the surface itself and the room's furniture left out. Nothing
named: the ceiling cameras' crops of the whole space (no flight: a close-up tour of every surface is a search).
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Protocol

import numpy as np

from flexifly.assistant.planning.plan import Decision, Leg
from flexifly.assistant.result import CandidateEvidence, LegOutcome
from flexifly.assistant.tasks.context import METHOD_BY_SYSTEM, Job, LegContext, item_location, leg_outcome
from flexifly.assistant.tasks.places import room_matches, surface_views
from flexifly.assistant.tasks.systems import BySystem
from flexifly.assistant.tasks.words import count_of, item_name
from flexifly.mission.result import Leg as MissionLeg
from flexifly.mission.result import LegKind, PointResult
from flexifly.models.vision import GENERAL_PROMPT
from flexifly.world.model import Furniture

NOT_ON_SURFACES = frozenset(
    {"person", "floor", "wall"}
)  # what a description names that is not left on a surface
MAX_LISTED = 6  # surfaces listed one by one in the answer; the rest are counted


def _kinds(ctx: LegContext, label: str) -> str | None:
    """The floor-plan furniture kind ``label`` names ("kitchen counter" is a counter), None when the plan has none."""
    kinds = {f.kind for f in ctx.space.plan.furniture}
    for cand in (label.replace(" ", "_"), label.split()[-1] if label.split() else ""):
        if cand in kinds:
            return cand
    return None


def _names(objects: Sequence[str], furniture: set[str]) -> list[str]:
    """What a description named, without the furniture and people ("coffee table" is the kind coffee_table)."""
    out = []
    for o in objects:
        name = o.strip().lower().replace("_", " ")
        if (
            name
            and name.replace(" ", "_") not in furniture
            and name not in NOT_ON_SURFACES
            and name not in out
        ):
            out.append(name)
    return out


def _the(name: str) -> str:
    """ "the coffee table", "desk 2" (a numbered item takes no article)."""
    return name if name[-1:].isdigit() else f"the {name}"


def _listing(names: Sequence[str]) -> str:
    items = [n if n.endswith("s") else f"{'an' if n[:1] in 'aeiou' else 'a'} {n}" for n in names]
    return items[0] if len(items) == 1 else ", ".join(items[:-1]) + " and " + items[-1]


def _from_closeups(
    ctx: LegContext, index: int, items: Sequence[Furniture]
) -> tuple[dict[str, list[str]], list]:
    """Fly the camera module over ``items`` and describe each close-up; names per furniture id."""
    kinds = sorted({f.kind for f in items})
    ids = {f.id for f in items}
    tiles = [t for t, _ in surface_views(ctx, kinds) if t.id.split(":")[1] in ids]
    furniture = {f.kind for f in ctx.space.plan.furniture}
    named: dict[str, list[str]] = {f.id: [] for f in items}
    evidence: list[CandidateEvidence] = []

    def describe(pt: PointResult) -> None:
        if pt.image is None:
            return
        layer = ctx.space.closeup_labels(pt.image.labels_view)
        answer = ctx.perception.ask(pt.image.image, GENERAL_PROMPT, "object", layer)
        fid = pt.target.id.split(":")[1]
        found = _names(answer.objects, furniture)
        named[fid] += [n for n in found if n not in named[fid]]
        evidence.append(
            CandidateEvidence(
                **pt.target.point_fields(label=fid),
                z_m=pt.target.z_m,
                source="closeup",
                verdict=bool(found),
                image_ids=[ctx.image_sink(f"closeup {fid}", pt.image.image)],
            )
        )

    if tiles:
        targets = tuple(tiles)
        ctx.fly([MissionLeg(f"leg{index}", LegKind.IMAGE, targets)], on_point=describe)
    return named, evidence


def _from_ceiling(ctx: LegContext, items: Sequence[Furniture]) -> dict[str, list[str]]:
    """Describe the part of the ceiling mosaic over each of ``items`` (10 cm around it)."""
    if ctx.snapshot is None:
        ctx.snapshot = ctx.perception.snapshot()
    fmap, labels = ctx.snapshot.floor_map, ctx.snapshot.labels
    furniture = {f.kind for f in ctx.space.plan.furniture}
    h, w = fmap.image.shape[:2]
    out: dict[str, list[str]] = {}
    for f in items:
        r = f.rect
        u0, v0 = fmap.floor_to_px(
            r.x0 - 0.1, r.y1 + 0.1
        )  # the mosaic shows each surface point above its (x, y)
        u1, v1 = fmap.floor_to_px(r.x1 + 0.1, r.y0 - 0.1)
        x0, x1 = sorted((int(max(0, min(u0, u1))), int(min(w, max(u0, u1)))))
        y0, y1 = sorted((int(max(0, min(v0, v1))), int(min(h, max(v0, v1)))))
        if x1 - x0 < 2 or y1 - y0 < 2:
            out[f.id] = []
            continue
        crop = np.ascontiguousarray(fmap.image[y0:y1, x0:x1])
        layer = labels.crop((x0, y0, x1, y1)) if labels is not None else None
        answer = ctx.perception.ask(crop, GENERAL_PROMPT, "object", layer)
        out[f.id] = _names(answer.objects, furniture)
    return out


class Describer(Protocol):
    """How a system says what is on surfaces."""

    #: what looked, as the answer says it
    how: str

    def cannot(self, index: int) -> LegOutcome | None:
        """The outcome when this system cannot see (None when it can)."""
        ...

    def names(
        self, ctx: LegContext, index: int, items: Sequence[Furniture]
    ) -> tuple[dict[str, list[str]], list[CandidateEvidence]]:
        """What is on each of ``items`` (names per furniture id) and the evidence."""
        ...


class FromCloseups:
    """FlexiFly: the camera module's close-ups of each surface."""

    how = "the drone's camera"

    def cannot(self, index: int) -> LegOutcome | None:
        return None

    def names(
        self, ctx: LegContext, index: int, items: Sequence[Furniture]
    ) -> tuple[dict[str, list[str]], list[CandidateEvidence]]:
        return _from_closeups(ctx, index, items)


class FromCeiling:
    """The camera systems: the ceiling mosaic over each surface."""

    how = "the ceiling cameras"

    def cannot(self, index: int) -> LegOutcome | None:
        return None

    def names(
        self, ctx: LegContext, index: int, items: Sequence[Furniture]
    ) -> tuple[dict[str, list[str]], list[CandidateEvidence]]:
        return _from_ceiling(ctx, items), []


class Blind:
    """The static sensor network sees nothing."""

    how = "the static sensors"

    def cannot(self, index: int) -> LegOutcome | None:
        return leg_outcome(
            index, "state", "camera", "done", summary="The static sensors cannot see anything."
        )

    def names(
        self, ctx: LegContext, index: int, items: Sequence[Furniture]
    ) -> tuple[dict[str, list[str]], list[CandidateEvidence]]:
        return {}, []


def _whole_view(ctx: LegContext, index: int) -> LegOutcome:
    """ "what do you see?": the VLM's descriptions of this system's crops of the ceiling mosaic."""
    if ctx.snapshot is None:
        ctx.snapshot = ctx.perception.snapshot()
    snap = ctx.snapshot
    regions = ctx.perception.regions(snap, METHOD_BY_SYSTEM[ctx.system])
    furniture = {f.kind for f in ctx.space.plan.furniture}
    seen: list[str] = []
    for r in regions:
        x0, y0, x1, y1 = (int(v) for v in r.box)
        crop = np.ascontiguousarray(snap.floor_map.image[y0:y1, x0:x1])
        layer = snap.labels.crop((x0, y0, x1, y1)) if snap.labels is not None else None
        answer = ctx.perception.ask(crop, GENERAL_PROMPT, "object", layer)
        seen += [n for n in _names(answer.objects, furniture) if n not in seen]
    summary = (
        f"The ceiling cameras see {_listing(seen)} (in {len(regions)} crops of their view)."
        if seen
        else "The ceiling cameras see nothing they can name."
    )
    return leg_outcome(index, "state", "camera", "done", summary=summary)


def describe(ctx: LegContext, index: int, leg: Leg, how: Describer) -> LegOutcome:
    """Say what is on the surfaces ``leg`` names (FlexiFly from close-ups, the camera systems from the mosaic)."""
    cannot = how.cannot(index)
    if cannot is not None:
        return cannot
    if not leg.targets:
        return _whole_view(ctx, index)
    furniture = ctx.space.plan.furniture
    items: list[Furniture] = []
    missing: list[str] = []
    for t in leg.targets:
        one = [f for f in furniture if f.id == t.label.replace(" ", "")]  # "bench 2" is the item bench2
        kind = _kinds(ctx, t.label)
        rooms = [r for r in ctx.space.plan.rooms if room_matches(r, t.label)]
        if one:
            items += [f for f in one if f not in items]
        elif kind is None and rooms:  # "what is in the living room?": every item of furniture in it
            items += [
                f for f in furniture if any(r.rect.contains(*f.center) for r in rooms) and f not in items
            ]
        elif kind is None:
            missing.append(f"This space has no {t.label}.")
        else:
            items += [f for f in furniture if f.kind == kind and f not in items]
    named, evidence = how.names(ctx, index, items)
    with_things = [f for f in items if named.get(f.id)]
    parts = [
        f"on {_the(item_name(f, furniture))} at ({f.center[0]:.1f}, {f.center[1]:.1f}) m: {_listing(named[f.id])}"
        for f in with_things[:MAX_LISTED]
    ]
    more = len(with_things) - MAX_LISTED
    empty = len(items) - len(with_things)
    text, looked = "", how.how
    if parts:
        text = "; ".join(parts)
        text = f"{looked[0].upper()}{looked[1:]} saw {text}" + (
            f"; and things on {more} more" if more > 0 else ""
        )
        if empty and with_things:
            kind = items[0].kind.replace("_", " ") if len({f.kind for f in items}) == 1 else "surface"
            text += (
                f"; nothing on the other {kind}."
                if empty == 1
                else f"; nothing on the other {empty} {kind}s."
            )
        else:
            text += "."
    elif items:
        text = f"{looked[0].upper()}{looked[1:]} saw nothing on the {count_of(len(items), items[0].kind.replace('_', ' '))}."
    summary = " ".join(s for s in (text, *missing) if s)
    return leg_outcome(
        index,
        "state",
        "camera",
        "done" if items else "failed",
        summary=summary,
        locations=[item_location(f, furniture) for f in with_things],
        candidates=evidence,
        state=bool(with_things) if items else None,
    )


def run(ctx: LegContext, job: Job, how: Describer) -> list[LegOutcome]:
    """The describe row's handler: one leg."""
    return [describe(ctx, job.index, job.leg, how)]


def takes(leg: Leg) -> bool:
    """A describe leg ("what's on my desk?")."""
    return leg.decision is Decision.DESCRIBE


STRATEGIES: BySystem[Describer] = BySystem(
    flexifly=FromCloseups(), camera=FromCeiling(), arck=FromCeiling(), sensor=Blind()
)
