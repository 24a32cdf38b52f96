"""The candidate sets FlexiFly really flies in a space, for judging routes on realistic tasks.

The assistant (:mod:`flexifly.assistant.tasks`, a layer above this one, so not imported here) sends the mission
planner three kinds of point sets; this module rebuilds them from a scenario's floor plan with the same rules and
numbers, the shared ones defined here (``tests/test_mission_routes.py`` checks the sets match the assistant's own
functions):

- ``seats`` ("where is the warmest place to sit?"): every free seat of the floor plan (chairs, stools, sofas,
  armchairs; nobody sitting on it) not within 0.3 m of a no-fly zone, sensed 0.6 m above the seat (a seated person's head).
- ``surfaces`` (camera-module search for a lost object): one close-up viewpoint per footprint of the camera at 1.1 m
  above every surface at most 1.2 m high, tiles overlapping by 10 %, skipping tiles inside a no-fly volume.
- ``patrol`` (spill watch): the furniture of the kinds a spill is watched on (the planning lexicon's
  ``SPILL_SURFACES``, read from its vocabulary data and handed in by the caller: that vocabulary lives a layer
  above; at most 12), sensed 0.3 m above their tops, plus the ambient reference point: the free grid point
  farthest from them.

As in the assistant's ``fly``, targets within 0.2 m of a no-fly footprint are dropped. The start is the station at
the planner's cruise height; the no-fly rectangles are the scenario's footprints.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from enum import Enum

import numpy as np

from flexifly.drone.params import DEFAULT_PARAMS
from flexifly.errors import ScenarioError
from flexifly.mission.result import Target
from flexifly.mission.route import XYZ, Rect
from flexifly.world.catalog import FURNITURE_KINDS
from flexifly.world.plan import OCCUPIED_RADIUS_M, FloorPlan

# Numbers the assistant's task handlers (flexifly.assistant.tasks, a layer above) use too: defined once, here.
SEAT_HEAD_M = 0.6  # seats are sensed where a seated person's head is
SEARCH_HEIGHT_M = 1.1  # camera-module search height above a surface: a 1.1 x 0.8 m footprint, phone ~40 x 80 px (the assistant uses this one)
TILE_OVERLAP = 0.9  # search tiles step 90 % of the close-up footprint
MAX_SURFACE_TOP_M = 1.2  # taller furniture (shelves, fridges) is not searched
SPILL_ABOVE_SURFACE_M = 0.3  # air is sensed 0.3 m above a surface
MAX_PATROL_POINTS = 12  # a watch patrols at most this many places
FIXTURE_NO_FLY_MARGIN_M = 0.3  # floor-plan fixtures this close to a no-fly zone are left out
FLY_NO_FLY_MARGIN_M = 0.2  # targets this close to a no-fly footprint are dropped before planning
CRUISE_Z_M = 1.2  # plan_mission's default cruise height


class LayoutFamily(Enum):
    """What kind of task a candidate set comes from."""

    SEATS = "seats"
    SURFACES = "surfaces"
    PATROL = "patrol"


@dataclass(frozen=True)
class TaskLayout:
    """One realistic candidate set: ``points_m`` (x, y, z in m, world frame) where the drone senses or looks,
    ``start_m`` the station at cruise height, ``no_fly`` the scenario's no-fly footprints (x0, y0, x1, y1 m)."""

    scenario: str
    family: LayoutFamily
    start_m: XYZ
    points_m: tuple[XYZ, ...]
    no_fly: tuple[Rect, ...]

    @property
    def name(self) -> str:
        return f"{self.scenario}/{self.family.value}"


def _near_no_fly(sc: FloorPlan, x_m: float, y_m: float, margin_m: float) -> bool:
    return any(
        z.box[0] - margin_m <= x_m <= z.box[2] + margin_m
        and z.box[1] - margin_m <= y_m <= z.box[3] + margin_m
        for z in sc.no_fly
    )


def seat_points(plan: FloorPlan, taken_xy: Sequence[tuple[float, float]] = ()) -> list[XYZ]:
    """Sensing points above every free seat (m): nobody sits within OCCUPIED_RADIUS_M of it (``taken_xy``, where
    people sit, m)."""
    return [
        (f.center[0], f.center[1], f.top_m + SEAT_HEAD_M)
        for f in plan.seats()
        if all(math.hypot(f.center[0] - x, f.center[1] - y) >= OCCUPIED_RADIUS_M for x, y in taken_xy)
        and not _near_no_fly(plan, f.center[0], f.center[1], FIXTURE_NO_FLY_MARGIN_M)
    ]


@dataclass(frozen=True)
class SurfaceTile:
    """One close-up viewpoint over a surface: the ``target`` to image from (id "search:<furniture>:<i><j>", m)
    and the floor area of the surface it stands for (m²)."""

    target: Target
    area_m2: float


def surface_tile_views(plan: FloorPlan, kinds: Sequence[str] = ()) -> list[SurfaceTile]:
    """Close-up viewpoints covering every searchable surface (only those of ``kinds`` when given), in floor-plan
    order, one per close-up footprint (stepped TILE_OVERLAP of it), none inside a no-fly zone."""
    cam = DEFAULT_PARAMS.camera
    fw = 2 * SEARCH_HEIGHT_M * math.tan(math.radians(cam.hfov_deg) / 2)
    fh = 2 * SEARCH_HEIGHT_M * math.tan(math.radians(cam.vfov_deg) / 2)
    tiles: list[SurfaceTile] = []
    for f in plan.furniture:
        if (
            not FURNITURE_KINDS[f.kind].surface
            or f.top_m > MAX_SURFACE_TOP_M
            or (kinds and f.kind not in kinds)
        ):
            continue
        r = f.rect
        nx = max(1, math.ceil((r.x1 - r.x0) / (TILE_OVERLAP * fw)))
        ny = max(1, math.ceil((r.y1 - r.y0) / (TILE_OVERLAP * fh)))
        area = (r.x1 - r.x0) * (r.y1 - r.y0) / (nx * ny)
        for i in range(nx):
            for j in range(ny):
                x = r.x0 + (i + 0.5) * (r.x1 - r.x0) / nx
                y = r.y0 + (j + 0.5) * (r.y1 - r.y0) / ny
                z = f.top_m + SEARCH_HEIGHT_M
                if not plan.in_no_fly(x, y, z):
                    tiles.append(SurfaceTile(Target(f"search:{f.id}:{i}{j}", x, y, z), area))
    return tiles


def surface_tiles(plan: FloorPlan) -> list[XYZ]:
    """The points (m) of :func:`surface_tile_views` over every searchable surface."""
    return [t.target.xyz() for t in surface_tile_views(plan)]


#: an ambient reference this far from every watched place: a source's near field falls as e^(-r/L)/r
#: (world/fields.py), so at 3 m it adds about a tenth of its excess at the 0.3-0.5 m sensing point
REFERENCE_CLEARANCE_M = 3.0
#: ... and this far from the pad, so a low reference (0.3 m over the floor for a puddle) is never on the station
PAD_CLEARANCE_M = 0.8


def reference_point(
    plan: FloorPlan,
    places: Sequence[XYZ],
    z_m: float,
    pad_xy: tuple[float, float] | None = None,
    other_room: bool = False,
) -> XYZ:
    """The ambient reference of a patrol or state check (m): the free 7 x 6 grid point at least
    :data:`REFERENCE_CLEARANCE_M` from every watched place (and :data:`PAD_CLEARANCE_M` from the pad) that adds the
    least flying to the trip from the pad (``pad_xy``; default the scenario's station) to the places; without one
    that far, the point farthest from them.

    With ``other_room``, only points in a room holding none of the places count (when the floor plan has one): a
    source warms or fills its whole room's air as well as its near field (the far field, ``Q / (V λ)``: a 1.2 kW hob
    raises a 47 m³ kitchen's air by ~13 °C at steady state, world/fields.py), so a reference in the same room
    hides the source, while a room through a door sees about a seventh of that build-up."""
    b = plan.bounds
    if pad_xy is None and plan.station is not None:
        pad_xy = (plan.station.at[0], plan.station.at[1])
    grid = [
        (float(x), float(y))
        for x in np.linspace(b.x0 + 0.8, b.x1 - 0.8, 7)
        for y in np.linspace(b.y0 + 0.8, b.y1 - 0.8, 6)
    ]
    if other_room:
        sc = plan
        theirs = {id(r) for p in places if (r := sc.room_of(p[0], p[1])) is not None}
        elsewhere = [(x, y) for x, y in grid if (r := sc.room_of(x, y)) is not None and id(r) not in theirs]
        if any(_free_reference(plan, x, y, z_m, pad_xy) for x, y in elsewhere):
            return _best_reference(plan, places, z_m, pad_xy, elsewhere, clearance_m=0.0)
    return _best_reference(plan, places, z_m, pad_xy, grid)


def _free_reference(
    plan: FloorPlan, x: float, y: float, z_m: float, pad_xy: tuple[float, float] | None
) -> bool:
    """Whether (x, y) can hold a reference reading at ``z_m``: over the floor, outside no-fly zones, off the pad."""
    if plan.surface_height_m(x, y) > 0 or plan.in_no_fly(x, y, z_m):
        return False
    return pad_xy is None or math.dist(pad_xy, (x, y)) >= PAD_CLEARANCE_M


def _best_reference(
    plan: FloorPlan,
    places: Sequence[XYZ],
    z_m: float,
    pad_xy: tuple[float, float] | None,
    grid: Sequence[tuple[float, float]],
    clearance_m: float = REFERENCE_CLEARANCE_M,
) -> XYZ:
    """:func:`reference_point`'s choice among the ``grid`` floor points (m), those ``clearance_m`` from every place
    first (none needed in another room: walls keep a source's near field in its own room, world/fields.py)."""
    b = plan.bounds
    best, best_key = None, (1, 0.0)
    for x, y in grid:
        if not _free_reference(plan, x, y, z_m, pad_xy):
            continue
        d = min((math.hypot(x - p[0], y - p[1]) for p in places), default=10.0)
        key = (1, -d)
        if d >= clearance_m and pad_xy is not None:
            key = (
                0,
                min(
                    math.dist(pad_xy, (x, y)) + math.dist((x, y), p[:2]) - math.dist(pad_xy, p[:2])
                    for p in places
                ),
            )
        if best is None or key < best_key:
            best, best_key = (float(x), float(y)), key
    if best is None:
        best = (b.center[0], b.center[1])
    return (best[0], best[1], z_m)


def patrol_points(plan: FloorPlan, surfaces: Sequence[str]) -> list[XYZ]:
    """A spill patrol's sensing points (m): the furniture of the watched ``surfaces`` kinds (the planning lexicon's
    ``SPILL_SURFACES``), then the ambient reference."""
    sc = plan
    places = [
        (f.center[0], f.center[1], f.top_m + SPILL_ABOVE_SURFACE_M)
        for f in sc.furniture
        if f.kind in surfaces and not _near_no_fly(sc, f.center[0], f.center[1], FIXTURE_NO_FLY_MARGIN_M)
    ][:MAX_PATROL_POINTS]
    if not places:
        return []
    return [*places, reference_point(plan, places, places[0][2])]


def plan_layouts(
    plan: FloorPlan,
    spill_surfaces: Sequence[str],
    taken_xy: Sequence[tuple[float, float]] = (),
    cruise_z_m: float = CRUISE_Z_M,
) -> list[TaskLayout]:
    """The seats, surfaces and patrol candidate sets of one floor plan; ``spill_surfaces`` the furniture kinds a
    spill is watched on (:func:`patrol_points`), ``taken_xy`` where people sit (m; their seats are not
    candidates)."""
    if plan.station is None:
        raise ScenarioError(f"scenario '{plan.name}' has no ground station; routes start and end there")
    start = (plan.station.at[0], plan.station.at[1], cruise_z_m)
    no_fly = tuple(z.box for z in plan.no_fly)
    out = []
    for family, points in (
        (LayoutFamily.SEATS, seat_points(plan, taken_xy)),
        (LayoutFamily.SURFACES, surface_tiles(plan)),
        (LayoutFamily.PATROL, patrol_points(plan, spill_surfaces)),
    ):
        kept = tuple(p for p in points if not _near_no_fly(plan, p[0], p[1], FLY_NO_FLY_MARGIN_M))
        out.append(TaskLayout(plan.name, family, start, kept, no_fly))
    return out
