"""The space as data: rooms, furniture, objects, people, sources, station, cameras, no-fly zones.

All positions are metres in the world frame (x east, y north, z up); boxes are ``[x0, y0, x1, y1]`` in metres with
x0 < x1 and y0 < y1. Times are simulated seconds since the scenario start. The same model describes a simulated
space and a real deployment's floor plan.

Bounds where a floor plan enters (issue 24: a room of 1e300 m was a traceback, one of 2000 m a MemoryError, one of
300 m took 34 s and 1.3 GB; ``ceiling_m: .inf`` was accepted): every number is finite; a coordinate lies within
``MAX_COORD_M`` of the origin; the space's bounding box is at most ``MAX_SPACE_M`` on a side; ``ceiling_m`` lies in
``CEILING_M``; ids are 1-64 printable characters; camera images are at most ``MAX_RESOLUTION_PX`` on a side; lists
are capped (``MAX_ITEMS``); a no-fly zone's z range is ordered, the station is not inside one, and none closes a
whole room. Each bound's reason is at its constant.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Annotated, Literal

from pydantic import AfterValidator, BaseModel, ConfigDict, Field, field_validator, model_validator

from flexifly.world.catalog import FURNITURE_KINDS, OBJECT_CLASSES
from flexifly.world.sources import SOURCE_KINDS

MAX_COORD_M = 1000.0
"""Largest |x| or |y| of any point, m: a floor plan is drawn in a local frame near its origin (and a kilometre keeps
millimetre precision in float32 geometry)."""
MAX_SPACE_M = 100.0
"""Longest side of the space's bounding box, m: a large open-plan floor (the built-in spaces are 10-12 m). The
simulator's fields and plan renders grow with the area (a 300 m space took 34 s and 1.3 GB), and a drone with a
~7 min battery covers about 400 m of flight: a larger space is several deployments."""
CEILING_M = (1.8, 10.0)
"""Plausible ceiling heights, m: below 1.8 m nobody stands and the drone has no flight band above the furniture;
above 10 m (a hall) ceiling cameras no longer resolve the objects the assistant looks for."""
MAX_RESOLUTION_PX = 4096
"""Largest camera image side, px (DCI 4K): renders and the detector's work grow with the pixel count."""
MAX_ITEMS = {"rooms": 100, "furniture": 500, "objects": 1000, "people": 50, "sources": 200, "events": 1000}
"""List caps per scenario: far beyond a home or an office floor (the built-in ones hold under 40 of each), and the
overlap checks are quadratic in the furniture count."""
MAX_CAMERAS, MAX_NO_FLY, MAX_OPENINGS = 32, 100, 20


def _printable_id(v: str) -> str:
    if not v.isprintable():
        bad = next(c for c in v if not c.isprintable())
        raise ValueError(f"id {v!r} contains the unprintable character U+{ord(bad):04X}")
    return v


PositiveM = Annotated[float, Field(gt=0)]
Coord = Annotated[float, Field(ge=-MAX_COORD_M, le=MAX_COORD_M)]
Id = Annotated[str, Field(min_length=1, max_length=64), AfterValidator(_printable_id)]
Vec2 = tuple[Coord, Coord]
Vec3 = tuple[Coord, Coord, Coord]
BoxM = tuple[Coord, Coord, Coord, Coord]
Wall = Literal["north", "south", "east", "west"]


class _Strict(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True, allow_inf_nan=False)


def _check_box(box: tuple[float, float, float, float]) -> tuple[float, float, float, float]:
    x0, y0, x1, y1 = box
    if not (x1 > x0 and y1 > y0):
        raise ValueError(f"box must be [x0, y0, x1, y1] with x1 > x0 and y1 > y0, got {list(box)}")
    return box


class Box(_Strict):
    """An axis-aligned rectangle on the floor in metres."""

    x0: float
    y0: float
    x1: float
    y1: float

    def contains(self, x: float, y: float, margin_m: float = 0.0) -> bool:
        return self.x0 - margin_m <= x <= self.x1 + margin_m and self.y0 - margin_m <= y <= self.y1 + margin_m

    def overlap_area(self, other: Box) -> float:
        w = min(self.x1, other.x1) - max(self.x0, other.x0)
        h = min(self.y1, other.y1) - max(self.y0, other.y0)
        return max(w, 0.0) * max(h, 0.0)

    @property
    def center(self) -> Vec2:
        return ((self.x0 + self.x1) / 2, (self.y0 + self.y1) / 2)

    @property
    def area(self) -> float:
        return (self.x1 - self.x0) * (self.y1 - self.y0)


class Opening(_Strict):
    """A window or door on one wall of a room, spanning ``from_m``..``to_m`` along that wall (x for north/south
    walls, y for east/west walls), between ``sill_m`` and ``head_m`` above the floor."""

    wall: Wall
    from_m: float
    to_m: float
    sill_m: float = Field(0.9, ge=0)
    head_m: float = Field(2.2, gt=0)
    #: fraction of daylight (diffuse and sun) the window lets in past its blind: 1 = open (doors ignore it)
    shading: float = Field(1.0, ge=0, le=1)

    @model_validator(mode="after")
    def _ordered(self) -> Opening:
        if self.to_m <= self.from_m:
            raise ValueError(f"to_m ({self.to_m}) must be greater than from_m ({self.from_m})")
        if self.head_m <= self.sill_m:
            raise ValueError(f"head_m ({self.head_m}) must be greater than sill_m ({self.sill_m})")
        return self


class Room(_Strict):
    """A rectangular room with windows and doors."""

    id: Id
    box: BoxM
    windows: list[Opening] = Field([], max_length=MAX_OPENINGS)
    doors: list[Opening] = Field([], max_length=MAX_OPENINGS)

    _box = field_validator("box")(_check_box)

    @property
    def rect(self) -> Box:
        return Box(x0=self.box[0], y0=self.box[1], x1=self.box[2], y1=self.box[3])


class Furniture(_Strict):
    """A piece of furniture: axis-aligned footprint ``size`` (x, y) in m centred on ``center``, top at ``height_m``."""

    id: Id
    kind: str
    center: Vec2
    size: tuple[PositiveM, PositiveM] | None = None
    height_m: PositiveM | None = None

    @field_validator("kind")
    @classmethod
    def _known_kind(cls, v: str) -> str:
        if v not in FURNITURE_KINDS:
            raise ValueError(f"unknown furniture kind '{v}'; known: {', '.join(sorted(FURNITURE_KINDS))}")
        return v

    @property
    def footprint_m(self) -> tuple[float, float]:
        return self.size or FURNITURE_KINDS[self.kind].size_m

    @property
    def top_m(self) -> float:
        return self.height_m if self.height_m is not None else FURNITURE_KINDS[self.kind].height_m

    @property
    def rect(self) -> Box:
        w, d = self.footprint_m
        x, y = self.center
        return Box(x0=x - w / 2, y0=y - d / 2, x1=x + w / 2, y1=y + d / 2)

    @property
    def is_seat(self) -> bool:
        return FURNITURE_KINDS[self.kind].seat


class WorldObject(_Strict):
    """A small object of a known class at ``at`` (x, y), resting on furniture ``on`` or on the floor.

    ``state`` is a visible state ("on", "open", "tipped"); ``appear_s``/``vanish_s`` bound when it exists.
    """

    id: Id
    cls: str
    at: Vec2
    on: str | None = None
    size: tuple[PositiveM, PositiveM, PositiveM] | None = None
    yaw_deg: float = 0.0
    state: str | None = None
    appear_s: float | None = None
    vanish_s: float | None = None

    @field_validator("cls")
    @classmethod
    def _known_class(cls, v: str) -> str:
        if v not in OBJECT_CLASSES:
            raise ValueError(f"unknown object class '{v}'; known: {', '.join(sorted(OBJECT_CLASSES))}")
        return v

    @property
    def dims_m(self) -> tuple[float, float, float]:
        return self.size or OBJECT_CLASSES[self.cls].size_m

    def exists_at(self, t_s: float) -> bool:
        return (self.appear_s is None or t_s >= self.appear_s) and (
            self.vanish_s is None or t_s < self.vanish_s
        )


class Person(_Strict):
    """A person at ``at`` with a posture; waving people ask for a delivery."""

    id: Id
    at: Vec2
    posture: Literal["sitting", "standing", "waving"] = "standing"
    facing_deg: float = 0.0


class Interval(_Strict):
    """A time interval in simulated seconds; ``start_s`` None means since long before the start (steady state)."""

    start_s: float | None = None
    stop_s: float | None = None

    @model_validator(mode="after")
    def _ordered(self) -> Interval:
        if self.start_s is not None and self.stop_s is not None and self.stop_s <= self.start_s:
            raise ValueError(f"stop_s ({self.stop_s}) must be after start_s ({self.start_s})")
        return self


class Source(_Strict):
    """A physical source of heat, vapour, particles, gas or light (see ``sources.py`` for the kinds).

    Placed at ``at`` (x, y) or on object ``on_object``; ``z_m`` defaults to the kind's height above the surface.
    ``strength`` scales the preset emission. ``active`` lists when it runs (default: always, steady state).
    """

    id: Id
    kind: str
    at: Vec2 | None = None
    on_object: str | None = None
    z_m: float | None = None
    strength: float = Field(1.0, ge=0)
    active: list[Interval] = [Interval()]

    @field_validator("kind")
    @classmethod
    def _known_kind(cls, v: str) -> str:
        if v not in SOURCE_KINDS:
            raise ValueError(f"unknown source kind '{v}'; known: {', '.join(sorted(SOURCE_KINDS))}")
        return v

    @model_validator(mode="after")
    def _placed(self) -> Source:
        if (self.at is None) == (self.on_object is None):
            raise ValueError("a source needs exactly one of 'at' (x, y) or 'on_object' (an object id)")
        return self


class Event(_Strict):
    """A scheduled switch of a source: ``start`` or ``stop`` source ``source`` at ``at_s``."""

    at_s: float = Field(ge=0)
    source: str
    action: Literal["start", "stop"]


class Station(_Strict):
    """The ground station: funnel pad (plain or grooved) at ``at``, pad top at ``pad_height_m``, module rack
    (``slots``: module names, ``actuator:medicine`` for a loaded actuator, null for an empty slot).

    The slots stay text here: which modules exist is the drone layer's to know, and it checks them when it builds
    the rack (:func:`flexifly.drone.station.base.rack_slots`; ``flexifly scenario validate`` runs that check)."""

    id: Id = "station"
    at: Vec2
    pad: Literal["plain", "grooved"] = "grooved"
    pad_height_m: PositiveM = 0.35
    slots: list[str | None] = []


class CameraMount(_Strict):
    """A ceiling camera: position (m), yaw (deg, 0 = image x axis points east, counter-clockwise), pitch (deg,
    -90 = straight down), horizontal field of view (deg) and resolution (px)."""

    id: Id
    at: Vec3
    yaw_deg: float = 0.0
    pitch_deg: float = Field(-90.0, ge=-90.0, le=0.0)
    hfov_deg: float = Field(90.0, gt=10.0, lt=170.0)
    resolution: tuple[int, int] = (1280, 720)

    @field_validator("resolution")
    @classmethod
    def _positive(cls, v: tuple[int, int]) -> tuple[int, int]:
        if v[0] < 16 or v[1] < 16:
            raise ValueError(f"resolution must be at least 16 x 16 px, got {list(v)}")
        if max(v) > MAX_RESOLUTION_PX:
            raise ValueError(f"resolution must be at most {MAX_RESOLUTION_PX} px on a side, got {list(v)}")
        return v


class NoFlyZone(_Strict):
    """A volume the drone must not enter: floor box (m) between ``z_m[0]`` and ``z_m[1]``."""

    id: Id
    box: BoxM
    z_m: tuple[float, float] = (0.0, 10.0)

    _box = field_validator("box")(_check_box)

    @field_validator("z_m")
    @classmethod
    def _z_ordered(cls, v: tuple[float, float]) -> tuple[float, float]:
        if not v[1] > v[0]:
            raise ValueError(f"z_m must be [bottom, top] with top > bottom, got {list(v)}")
        return v


class Ambient(_Strict):
    """Ambient levels away from every source, and the daylight outside."""

    temperature_c: float = Field(22.0, ge=-30, le=60)
    humidity_pct: float = Field(40.0, ge=0, le=100)
    light_lux: float = Field(300.0, ge=0)
    pm25_ugm3: float = Field(8.0, ge=0)
    co2_ppm: float = Field(450.0, ge=0)
    alcohol_ppm: float = Field(0.0, ge=0)
    #: diffuse daylight on an outside horizontal surface at noon, lux (overcast ~10 klux, bright sky ~25 klux)
    daylight_lux: float = Field(15000.0, ge=0)
    #: direct-beam sunlight through clear glass, normal incidence, lux (clear sky ~100 klux x 0.7 glazing); 0 = overcast
    sun_lux: float = Field(70000.0, ge=0)


class Scenario(_Strict):
    """A whole space. Validation checks references, placement and overlaps; errors name the place in the file."""

    name: str
    description: str = ""
    ceiling_m: float = Field(3.0, ge=CEILING_M[0], le=CEILING_M[1])
    start_time: str = "14:00"
    seed: int = 0
    ambient: Ambient = Ambient()
    rooms: list[Room] = Field(min_length=1, max_length=MAX_ITEMS["rooms"])
    furniture: list[Furniture] = Field([], max_length=MAX_ITEMS["furniture"])
    objects: list[WorldObject] = Field([], max_length=MAX_ITEMS["objects"])
    people: list[Person] = Field([], max_length=MAX_ITEMS["people"])
    sources: list[Source] = Field([], max_length=MAX_ITEMS["sources"])
    events: list[Event] = Field([], max_length=MAX_ITEMS["events"])
    station: Station | None = None
    cameras: list[CameraMount] = Field([], max_length=MAX_CAMERAS)
    no_fly: list[NoFlyZone] = Field([], max_length=MAX_NO_FLY)

    @field_validator("start_time")
    @classmethod
    def _clock(cls, v: str) -> str:
        hh, sep, mm = v.partition(":")
        if not (sep and hh.isdigit() and mm.isdigit() and 0 <= int(hh) < 24 and 0 <= int(mm) < 60):
            raise ValueError(f"start_time must be 'HH:MM' (24 h), got '{v}'")
        return v

    @property
    def start_hour(self) -> float:
        hh, _, mm = self.start_time.partition(":")
        return int(hh) + int(mm) / 60.0

    @property
    def bounds(self) -> Box:
        """The rooms' bounding box (m)."""
        return rooms_bounds(self.rooms)

    def room_of(self, x: float, y: float) -> Room | None:
        """The room containing floor point (x, y) in metres, or None."""
        return room_containing(self.rooms, x, y)

    @model_validator(mode="after")
    def _consistent(self) -> Scenario:
        span = self.bounds
        if max(span.x1 - span.x0, span.y1 - span.y0) > MAX_SPACE_M:
            raise ValueError(
                f"rooms: the space spans {span.x1 - span.x0:g} x {span.y1 - span.y0:g} m; at most {MAX_SPACE_M:g} m on a side "
                "(split a larger building into several deployments)"
            )
        problems: list[str] = []
        ids: dict[str, str] = {}
        for group in ("rooms", "furniture", "objects", "people", "sources", "cameras", "no_fly"):
            for i, item in enumerate(getattr(self, group)):
                if item.id in ids:
                    problems.append(
                        f"{group}[{i}].id: duplicate id '{item.id}' (already used in {ids[item.id]})"
                    )
                ids[item.id] = f"{group}[{i}]"
        furniture = {f.id: f for f in self.furniture}
        objects = {o.id: o for o in self.objects}
        sources = {s.id for s in self.sources}
        for i, r in enumerate(self.rooms):
            for kind in ("windows", "doors"):
                for j, w in enumerate(getattr(r, kind)):
                    lo, hi = (r.box[0], r.box[2]) if w.wall in ("north", "south") else (r.box[1], r.box[3])
                    if w.from_m < lo - 1e-9 or w.to_m > hi + 1e-9:
                        problems.append(
                            f"rooms[{i}].{kind}[{j}]: spans {w.from_m}..{w.to_m} m, outside the {w.wall} wall "
                            f"({lo}..{hi} m)"
                        )
        for i, f in enumerate(self.furniture):
            rect = f.rect
            if not any(
                r.rect.contains(rect.x0, rect.y0, 1e-6) and r.rect.contains(rect.x1, rect.y1, 1e-6)
                for r in self.rooms
            ):
                problems.append(f"furniture[{i}] '{f.id}': footprint {_fmt_box(rect)} is not inside any room")
            if f.top_m >= self.ceiling_m:
                problems.append(
                    f"furniture[{i}] '{f.id}': height {f.top_m} m reaches the ceiling ({self.ceiling_m} m)"
                )
        for i, a in enumerate(self.furniture):
            for j in range(i + 1, len(self.furniture)):
                b = self.furniture[j]
                if FURNITURE_KINDS[a.kind].tucks_under or FURNITURE_KINDS[b.kind].tucks_under:
                    continue  # chairs and stools tuck under desks and tables
                area = a.rect.overlap_area(b.rect)
                if area > 0.01:
                    problems.append(
                        f"furniture[{j}] '{b.id}': overlaps furniture[{i}] '{a.id}' by {area:.2f} m² "
                        "(only chairs and stools may overlap other furniture)"
                    )
        for i, o in enumerate(self.objects):
            if self.room_of(*o.at) is None:
                problems.append(f"objects[{i}] '{o.id}': position {list(o.at)} is outside every room")
            if o.on is not None:
                under = furniture.get(o.on)
                if under is None:
                    problems.append(f"objects[{i}].on: unknown furniture '{o.on}'")
                elif not under.rect.contains(*o.at, 1e-6):
                    problems.append(
                        f"objects[{i}] '{o.id}': position {list(o.at)} is not on '{o.on}' {_fmt_box(under.rect)}"
                    )
        for i, p in enumerate(self.people):
            if self.room_of(*p.at) is None:
                problems.append(f"people[{i}] '{p.id}': position {list(p.at)} is outside every room")
        for i, s in enumerate(self.sources):
            if s.on_object is not None and s.on_object not in objects:
                problems.append(f"sources[{i}].on_object: unknown object '{s.on_object}'")
            if s.at is not None and self.room_of(*s.at) is None:
                problems.append(f"sources[{i}] '{s.id}': position {list(s.at)} is outside every room")
        for i, e in enumerate(self.events):
            if e.source not in sources:
                problems.append(f"events[{i}].source: unknown source '{e.source}'")
        if self.station is not None and self.room_of(*self.station.at) is None:
            problems.append(f"station: position {list(self.station.at)} is outside every room")
        for i, z in enumerate(self.no_fly):
            zone = Box(x0=z.box[0], y0=z.box[1], x1=z.box[2], y1=z.box[3])
            if self.station is not None and zone.contains(*self.station.at):
                problems.append(
                    f"no_fly[{i}] '{z.id}': contains the station at {list(self.station.at)}; the drone could not "
                    "take off or land"
                )
            for r in self.rooms:
                covers = zone.contains(r.box[0], r.box[1], 1e-6) and zone.contains(r.box[2], r.box[3], 1e-6)
                if covers and z.z_m[0] <= 0.0 and z.z_m[1] >= self.ceiling_m:
                    problems.append(
                        f"no_fly[{i}] '{z.id}': closes the whole room '{r.id}' floor to ceiling; leave the room "
                        "out of the plan instead"
                    )
        for i, c in enumerate(self.cameras):
            if self.room_of(c.at[0], c.at[1]) is None or not 0 < c.at[2] <= self.ceiling_m:
                problems.append(
                    f"cameras[{i}] '{c.id}': mount {list(c.at)} is not inside the space below the ceiling"
                )
        if problems:
            raise ValueError("; ".join(problems))
        return self


def _fmt_box(b: Box) -> str:
    return f"[{b.x0:.2f}, {b.y0:.2f}, {b.x1:.2f}, {b.y1:.2f}]"


def camera_vfov_deg(cam: CameraMount) -> float:
    """Vertical field of view (deg) from the horizontal one and the aspect ratio (square pixels)."""
    w, h = cam.resolution
    return math.degrees(2 * math.atan(math.tan(math.radians(cam.hfov_deg) / 2) * h / w))


def rooms_bounds(rooms: Sequence[Room]) -> Box:
    """The bounding box (m) of ``rooms`` (a scenario's or a floor plan's)."""
    rects = [r.rect for r in rooms]
    return Box(
        x0=min(r.x0 for r in rects),
        y0=min(r.y0 for r in rects),
        x1=max(r.x1 for r in rects),
        y1=max(r.y1 for r in rects),
    )


def room_containing(rooms: Sequence[Room], x: float, y: float) -> Room | None:
    """The first of ``rooms`` containing floor point (x, y) in metres, or None."""
    return next((r for r in rooms if r.rect.contains(x, y)), None)
