"""Floor-plan geometry for the task handlers: the items a label names, no-fly margins, where to read a place,
ambient references, room corners, free floor beside an item. Everything here reads the floor plan (a real
deployment has one too), never the simulator's truth."""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Sequence
from typing import Protocol

import numpy as np

from flexifly.assistant.perception import Place
from flexifly.assistant.planning.lexicon import (
    ROOM_PLACES,
    ROOMS,
    SEAT_LABELS,  # targets that make a "place to sit" question
)
from flexifly.assistant.planning.plan import Modality
from flexifly.assistant.space import Space
from flexifly.assistant.tasks.words import item_name
from flexifly.mission.layouts import SEAT_HEAD_M, reference_point, surface_tile_views
from flexifly.mission.result import Target
from flexifly.world.model import Furniture, NoFlyZone, Room
from flexifly.world.plan import OCCUPIED_RADIUS_M

AREA_MARGIN_M = 1.0  # a room made of fixtures (an office's kitchen corner) is the floor this far around them
NO_FLY_MARGIN_M = 0.35  # keep targets this far from no-fly zones (the route planner inflates them by 0.3 m)
PLAN_MERGE_RADIUS_M = 0.45  # a camera detection this close to a floor-plan item is that item
SURFACE_SPACING_M = 0.7  # sensing points along a long surface for "area" questions
CORNER_INSET_M = 0.4  # a room's corner as a place: this far from both walls (a poison bait box's reach)
SENSE_ABOVE_SURFACE_M = {Modality.LIGHT: 0.15}  # light is read just above the surface; air 0.3 m above it
LIGHT_REFERENCE_M = (
    1.5  # a lamp check's references: an 800 lm desk lamp adds ~10-60 lux there (margin 50 lux)
)
REFERENCE_CLEARANCE_M = 0.3  # above any furniture top
#: someone is "at" a desk, bench or table when within this of its footprint (m): on the chair or stool in front of
#: it (~0.5 m) plus the cameras' error locating a seated person (~0.3 m)
AT_ITEM_RADIUS_M = 0.8


class HasSpace(Protocol):
    """What the floor-plan helpers read: the space (a leg's context has one)."""

    @property
    def space(self) -> Space: ...


def sense_point(ctx: HasSpace, place: Place, modality: Modality, seat: bool) -> Target:
    """Where to read ``place``: a seated person's head over a seat, else just above the surface (m)."""
    above_m = SEAT_HEAD_M if seat else SENSE_ABOVE_SURFACE_M.get(modality, 0.3)
    return Target(**place.point_fields(label=place_id(place)), z_m=place.z_m + above_m)


def place_id(place: Place) -> str:
    """A sensing target's id for ``place``: its label and floor point."""
    return f"{place.label}@{place.x_m:.2f},{place.y_m:.2f}"


def reference_target(ctx: HasSpace, places: Sequence[Place], z_m: float, other_room: bool = False) -> Target:
    """An ambient reference clear of every candidate and close to the drone's way; with ``other_room``, in a room
    holding none of them where the floor plan has one (see ``reference_point``)."""
    pad = getattr(ctx.space, "pad", None)
    x, y, z = reference_point(
        ctx.space.plan,
        [(p.x_m, p.y_m, p.z_m) for p in places],
        z_m,
        (pad.x_m, pad.y_m) if pad else None,
        other_room=other_room,
    )
    return Target("ambient", x, y, z)


def light_references(ctx: HasSpace, place: Place, z_m: float) -> list[Target]:
    """Two ambient references for a lamp, LIGHT_REFERENCE_M either side of it at the same height and in its room
    (a free pair of opposite directions, else one free point): daylight changes over metres (a window, a sunbeam),
    a lamp's own light falls off as 1/d^2, so nearby points on both sides show the daylight at the lamp and not
    the lamp. Empty when no point around it is free (the far reference is used)."""
    plan = ctx.space.plan
    room = plan.room_of(place.x_m, place.y_m)
    r = LIGHT_REFERENCE_M

    def free(a: float) -> Target | None:
        x, y = place.x_m + r * math.cos(a), place.y_m + r * math.sin(a)
        if room is None or plan.room_of(x, y) is not room or near_no_fly(ctx, x, y):
            return None
        z = max(z_m, plan.surface_height_m(x, y) + REFERENCE_CLEARANCE_M)  # over a desk: 0.3 m above its top
        return Target("ambient", x, y, z)

    angles = [k * math.pi / 4 for k in range(8)]
    for a in angles[:4]:
        first, second = free(a), free(a + math.pi)
        if first is not None and second is not None:
            return [dataclasses.replace(t, label=f"ambient{n}") for n, t in enumerate((first, second))]
    one = next((t for a in angles if (t := free(a)) is not None), None)
    return [dataclasses.replace(one, label="ambient0")] if one else []


def along_surface(ctx: HasSpace, place: Place) -> list[Place]:
    """A floor-plan surface as points every :data:`SURFACE_SPACING_M` along its longer side (camera detections and
    small furniture stay one point)."""
    if place.from_detector:
        return [place]
    f = furniture_under(ctx, place)
    if f is None:
        return [place]
    r = f.rect
    along_x = (r.x1 - r.x0) >= (r.y1 - r.y0)
    length = (r.x1 - r.x0) if along_x else (r.y1 - r.y0)
    n = max(1, math.ceil(length / SURFACE_SPACING_M))
    out = []
    for i in range(n):
        t = (i + 0.5) / n
        x = r.x0 + t * (r.x1 - r.x0) if along_x else f.center[0]
        y = f.center[1] if along_x else r.y0 + t * (r.y1 - r.y0)
        out.append(dataclasses.replace(place, x_m=x, y_m=y, from_detector=False))
    return out


def fixtures(ctx: HasSpace, labels: Sequence[str], avoid_no_fly: bool = True) -> list[Place]:
    """Fixed appliances and furniture of these kinds from the floor plan (a stove does not move), when the cameras
    miss them; a real deployment's floor plan lists them too."""
    return [
        Place(f.kind, f.center[0], f.center[1], f.top_m, 0.5, (0.0, 0.0, 0.0, 0.0), from_detector=False)
        for f in named_furniture(ctx, labels)
        if not (avoid_no_fly and near_no_fly(ctx, f.center[0], f.center[1]))
    ]


def named_furniture(ctx: HasSpace, labels: Sequence[str]) -> list[Furniture]:
    """The floor plan's items ``labels`` name: every item of a kind ("desk"), or one by its id ("bench 2" is
    bench2)."""
    kinds = {label.replace(" ", "_") for label in labels}
    ids = {label.replace(" ", "") for label in labels}
    return [
        f
        for f in ctx.space.plan.furniture
        if f.kind in kinds or f.id in ids or item_name(f) in labels  # "coffee table 1" is ctable1
    ]


def where_words(ctx: HasSpace, x_m: float, y_m: float) -> str:
    """ "on desk 2", "on the sofa", "in the kitchen": where floor point (x, y) is, as a person says it ("" when
    neither an item nor a named room holds it)."""
    furniture = ctx.space.plan.furniture
    under = [f for f in furniture if on_point(f, x_m, y_m)]
    if under:
        name = item_name(min(under, key=lambda f: f.rect.area), furniture)
        return f"on {name}" if name[-1:].isdigit() else f"on the {name}"
    room = ctx.space.plan.room_of(x_m, y_m)
    if room is not None and len(ctx.space.plan.rooms) > 1:
        return f"in the {ROOMS.get(room.id, room.id.replace('_', ' '))}"
    return ""


def on_point(f: Furniture, x_m: float, y_m: float, margin_m: float = 0.15) -> bool:
    r = f.rect
    return r.x0 - margin_m <= x_m <= r.x1 + margin_m and r.y0 - margin_m <= y_m <= r.y1 + margin_m


def no_fly_zone_at(ctx: HasSpace, x_m: float, y_m: float, margin_m: float = 0.0) -> NoFlyZone | None:
    """The no-fly zone whose footprint (grown by ``margin_m``) holds floor point (x, y), if any."""
    for z in ctx.space.plan.no_fly:
        x0, y0, x1, y1 = z.box
        if x0 - margin_m <= x_m <= x1 + margin_m and y0 - margin_m <= y_m <= y1 + margin_m:
            return z
    return None


def near_no_fly(ctx: HasSpace, x_m: float, y_m: float, margin_m: float = NO_FLY_MARGIN_M) -> bool:
    """Whether floor point (x, y) lies in (or within ``margin_m`` of) a no-fly zone's footprint."""
    return no_fly_zone_at(ctx, x_m, y_m, margin_m) is not None


def fixtures_area(ctx: HasSpace, label: str) -> tuple[float, float, float, float] | None:
    """The floor around the fixtures that make ``label`` a room ("the kitchen" of an open-plan office: its stove,
    counter and sink), AREA_MARGIN_M beyond them; None unless the space has two kinds of them outside any room of
    another name."""
    sc = ctx.space.plan
    kinds = {k.replace(" ", "_") for k in ROOM_PLACES.get(label, ())}

    def open_plan(f: Furniture) -> bool:
        """Not in a room of another name (a home's kitchen sink is no bathroom)."""
        room = sc.room_of(*f.center)
        return (
            len(sc.rooms) == 1 or room is None or not any(room_matches(room, n) for n in set(ROOMS.values()))
        )

    found = [f for f in sc.furniture if f.kind in kinds and open_plan(f)]
    if len({f.kind for f in found}) < 2:  # one sink is no bathroom: a room is several of its fixtures
        return None
    rects = [f.rect for f in found]
    b = ctx.space.plan.bounds
    m = AREA_MARGIN_M
    return (
        max(b.x0, min(r.x0 for r in rects) - m),
        max(b.y0, min(r.y0 for r in rects) - m),
        min(b.x1, max(r.x1 for r in rects) + m),
        min(b.y1, max(r.y1 for r in rects) + m),
    )


def room_matches(room: Room, label: str) -> bool:
    """Whether the space's ``room`` is the one ``label`` names ("living room" is the room with id "living")."""

    def key(s: str) -> str:
        return "".join(c for c in s.lower() if c.isalnum())

    canonical = ROOMS.get(key(room.id)) or ROOMS.get(room.id.lower().replace("_", " "))
    a, b = key(room.id), key(label)
    return a == b or a + "room" == b or b + "room" == a or (canonical is not None and key(canonical) == b)


def surface_views(ctx: HasSpace, kinds: Sequence[str] = ()) -> list[tuple[Target, float]]:
    """Close-up viewpoints covering every surface small things are left on (desks, tables, benches, counters,
    sofas, ...; only those of ``kinds`` when given), each with the floor area it covers (m²)."""
    return [(t.target, t.area_m2) for t in surface_tile_views(ctx.space.plan, kinds)]


def people_radius(f: Furniture) -> float:
    """How close to ``f`` a person counts as on (a seat) or at (a desk, bench, table) it (m)."""
    return OCCUPIED_RADIUS_M if f.kind in SEAT_LABELS else AT_ITEM_RADIUS_M


def on_item(f: Furniture, p: Place, margin_m: float = 0.1) -> bool:
    """Whether ``p`` lies on ``f``'s top (its footprint, ``margin_m`` around it for a detection's error)."""
    r = f.rect
    return r.x0 - margin_m <= p.x_m <= r.x1 + margin_m and r.y0 - margin_m <= p.y_m <= r.y1 + margin_m


def room_corners(ctx: HasSpace) -> list[Place]:
    """The floor in each room's corners, CORNER_INSET_M from both walls, where no furniture stands and the drone
    may fly ("put rat poison in the darkest corner")."""
    plan = ctx.space.plan
    out = []
    for room in plan.rooms:
        x0, y0, x1, y1 = room.box
        d = CORNER_INSET_M
        for x, y in ((x0 + d, y0 + d), (x1 - d, y0 + d), (x0 + d, y1 - d), (x1 - d, y1 - d)):
            if near_no_fly(ctx, x, y) or any(f.rect.contains(x, y) for f in plan.furniture):
                continue
            out.append(Place("corner", x, y, 0.0, 0.5, (0.0, 0.0, 0.0, 0.0), from_detector=False))
    return out


def furniture_under(ctx: HasSpace, place: Place) -> Furniture | None:
    """The floor-plan furniture of ``place``'s kind whose footprint holds it."""
    kind = place.label.replace(" ", "_")
    return next(
        (f for f in ctx.space.plan.furniture if f.kind == kind and f.rect.contains(place.x_m, place.y_m)),
        None,
    )


def beside(ctx: HasSpace, place: Place) -> Place:
    """A free floor spot just beside the furniture under ``place``: the nearest point 0.3-0.9 m off its footprint
    that is on the floor, in a room and clear of no-fly zones (preferring the side facing the room's centre)."""
    plan = ctx.space.plan
    kind = place.label.replace(" ", "_")
    furniture = [f for f in plan.furniture if f.kind == kind] or list(plan.furniture)
    f = min(furniture, key=lambda f: math.hypot(f.center[0] - place.x_m, f.center[1] - place.y_m))
    r = f.rect
    cx, cy = plan.bounds.center
    for off in (0.3, 0.5, 0.7, 0.9):
        options = [
            (min(max(x, r.x0 - off), r.x1 + off), min(max(y, r.y0 - off), r.y1 + off))
            for x, y in [
                (r.x0 - off, f.center[1]),
                (r.x1 + off, f.center[1]),
                (f.center[0], r.y0 - off),
                (f.center[0], r.y1 + off),
            ]
        ]
        free = [
            o
            for o in options
            if plan.room_of(*o) is not None
            and plan.surface_height_m(*o) == 0.0
            and not near_no_fly(ctx, o[0], o[1], NO_FLY_MARGIN_M)
        ]
        if free:
            x, y = min(free, key=lambda o: math.hypot(o[0] - cx, o[1] - cy))
            return dataclasses.replace(place, x_m=x, y_m=y, z_m=0.0)
    return dataclasses.replace(place, x_m=f.center[0], y_m=f.center[1], z_m=f.top_m)


def clear_of_no_fly(ctx: HasSpace, place: Place, max_shift_m: float = 0.5) -> Place:
    """``place``, or the nearest floor point at most ``max_shift_m`` away that keeps NO_FLY_MARGIN_M from every
    no-fly zone (a person standing by a shelf zone still gets the payload at their feet, not nothing)."""
    if not near_no_fly(ctx, place.x_m, place.y_m):
        return place
    xy = _clear_xy(ctx, place.x_m, place.y_m, max_shift_m)
    return place if xy is None else dataclasses.replace(place, x_m=xy[0], y_m=xy[1])


def _clear_xy(ctx: HasSpace, x_m: float, y_m: float, max_shift_m: float) -> tuple[float, float] | None:
    """(x_m, y_m) when it keeps NO_FLY_MARGIN_M from every no-fly zone, else the nearest floor point in a room that
    does, searched on rings 5 cm apart up to ``max_shift_m``; None when there is none."""
    if not near_no_fly(ctx, x_m, y_m):
        return x_m, y_m
    plan = ctx.space.plan
    for r in np.arange(0.05, max_shift_m + 1e-9, 0.05):
        for a in np.linspace(0.0, 2 * math.pi, 24, endpoint=False):
            x, y = x_m + r * math.cos(a), y_m + r * math.sin(a)
            if not near_no_fly(ctx, x, y) and plan.room_of(x, y) is not None:
                return float(x), float(y)
    return None


def reachable(ctx: HasSpace, target: Target, max_shift_m: float = 0.5) -> Target | None:
    """``target`` where the route planner will fly it: as it is when it keeps NO_FLY_MARGIN_M from every no-fly
    zone (more than the planner's own inflation), else moved to the nearest such floor point in a room at most
    ``max_shift_m`` away (a reading 0.2 m along a counter is still that counter's), else None: it cannot be
    reached and is left out. The sensing points, close-ups and drops FlexiFly chooses all pass through here, so
    the points it picks and the planner that flies them agree."""
    if not near_no_fly(ctx, target.x_m, target.y_m):
        return target
    xy = _clear_xy(ctx, target.x_m, target.y_m, max_shift_m)
    return None if xy is None else dataclasses.replace(target, x_m=xy[0], y_m=xy[1])


def at_any(ctx: HasSpace, p: Place, labels: Sequence[str]) -> bool:
    """Whether ``p`` is in one of the rooms or on (or beside) one of the furniture items ``labels`` names (a kind
    or a numbered item)."""
    sc = ctx.space.plan
    room = sc.room_of(p.x_m, p.y_m)
    for label in labels:
        if room is not None and room_matches(room, label):
            return True
        if any(on_item(f, p, people_radius(f)) for f in named_furniture(ctx, [label])):
            return True
        area = fixtures_area(ctx, label) if room is None or not room_matches(room, label) else None
        if area is not None and area[0] <= p.x_m <= area[2] and area[1] <= p.y_m <= area[3]:
            return True  # the kitchen corner of an open-plan office
    return False
