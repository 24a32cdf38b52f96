"""The world as renderable geometry: convex planar faces with colour, shading, texture and an instance label.

Everything in a scenario is an (oriented) box or a panel: furniture, objects, people (legs, torso, head, arms; a
waving person's arms are raised), the ground station, and the walls around each room with their windows and doors.
The renderer in :mod:`flexifly.cameras.render` draws these faces with a z-buffer.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from flexifly.cameras.base import LabelInfo
from flexifly.cameras.params import SceneLook
from flexifly.world.catalog import FURNITURE_KINDS, OBJECT_CLASSES
from flexifly.world.model import Person
from flexifly.world.world import World

#: Texture axes of a face: 0 = horizontal (x, y), 1 = normal along x (y, z), 2 = normal along y (x, z).
AXIS_TOP, AXIS_X, AXIS_Y = 0, 1, 2


@dataclass(frozen=True)
class Face:
    """A convex planar polygon ``poly`` (N, 3) in world metres with outward unit ``normal``."""

    poly: NDArray[np.float64]
    normal: NDArray[np.float64]
    bgr: tuple[float, float, float]
    label: int
    shade: float
    axis: int
    tex_amp: float
    emissive: bool = False


@dataclass(frozen=True)
class Solid:
    """An oriented box: footprint ``size`` (along its own x, y), height, base height, yaw about z (deg)."""

    center: tuple[float, float]
    size: tuple[float, float, float]
    base_m: float
    yaw_deg: float
    bgr: tuple[int, int, int]
    label: int
    tex_amp: float
    emissive: bool = False


def box_faces(s: Solid, look: SceneLook) -> list[Face]:
    """The five faces of a box a ceiling camera can see (top and four sides)."""
    w, d, h = s.size
    c, sn = math.cos(math.radians(s.yaw_deg)), math.sin(math.radians(s.yaw_deg))
    ex, ey = np.array([c, sn, 0.0]), np.array([-sn, c, 0.0])
    o = np.array([s.center[0], s.center[1], s.base_m])
    z0, z1 = np.array([0, 0, 0.0]), np.array([0, 0, h])

    def corner(i: float, j: float) -> NDArray[np.float64]:
        return o + ex * (i * w / 2) + ey * (j * d / 2)

    p = [corner(-1, -1), corner(1, -1), corner(1, 1), corner(-1, 1)]
    faces = [
        Face(
            np.array([q + z1 for q in p]),
            np.array([0, 0, 1.0]),
            s.bgr,
            s.label,
            look.shade_top,
            AXIS_TOP,
            s.tex_amp,
            s.emissive,
        )
    ]
    for k in range(4):
        a, b = p[k], p[(k + 1) % 4]
        edge = b - a
        # (b - a) x z, written out: np.cross cost more than the rest of the face
        n = np.array([edge[1], -edge[0], 0.0])
        n /= np.linalg.norm(n)
        along_x = abs(n[0]) >= abs(n[1])
        shade = look.shade_side_x if along_x else look.shade_side_y
        faces.append(
            Face(
                np.array([a + z0, b + z0, b + z1, a + z1]),
                n,
                s.bgr,
                s.label,
                shade,
                AXIS_X if along_x else AXIS_Y,
                s.tex_amp,
                s.emissive,
            )
        )
    return faces


def _person_solids(p: Person, label: int, look: SceneLook) -> list[Solid]:
    """A person as boxes in their own frame (forward = facing, lateral = left), posture from the scenario."""
    yaw = p.facing_deg
    fwd = np.array([math.cos(math.radians(yaw)), math.sin(math.radians(yaw))])
    left = np.array([-fwd[1], fwd[0]])
    at = np.array(p.at)

    def part(
        f: float, lat: float, size: tuple[float, float, float], base: float, bgr: tuple[int, int, int]
    ) -> Solid:
        c = at + fwd * f + left * lat
        return Solid((float(c[0]), float(c[1])), size, base, yaw, bgr, label, 0.05)

    skin, shirt, legs = look.person_skin_bgr, look.person_shirt_bgr, look.person_trousers_bgr
    if p.posture == "sitting":
        return [
            part(0.0, 0.0, (0.25, 0.42, 0.6), 0.47, shirt),
            part(0.0, 0.0, (0.2, 0.17, 0.23), 1.09, skin),
            part(0.24, 0.0, (0.42, 0.36, 0.15), 0.45, legs),
            part(0.42, 0.0, (0.12, 0.34, 0.45), 0.0, legs),
            part(0.16, 0.25, (0.32, 0.08, 0.08), 0.7, shirt),
            part(0.16, -0.25, (0.32, 0.08, 0.08), 0.7, shirt),
        ]
    solids = [
        part(0.0, 0.0, (0.2, 0.36, 0.85), 0.0, legs),
        part(0.0, 0.0, (0.25, 0.45, 0.6), 0.85, shirt),
        part(0.0, 0.0, (0.2, 0.17, 0.23), 1.47, skin),
    ]
    if p.posture == "waving":  # arms raised above the head: what a ceiling camera sees of a wave
        solids += [
            part(0.0, 0.3, (0.09, 0.09, 0.62), 1.38, shirt),
            part(0.0, -0.3, (0.09, 0.09, 0.62), 1.38, shirt),
            part(0.0, 0.3, (0.1, 0.1, 0.1), 2.0, skin),
            part(0.0, -0.3, (0.1, 0.1, 0.1), 2.0, skin),
        ]
    else:
        solids += [
            part(0.0, 0.27, (0.09, 0.09, 0.6), 0.85, shirt),
            part(0.0, -0.27, (0.09, 0.09, 0.6), 0.85, shirt),
        ]
    return solids


def _wall_faces(world: World, look: SceneLook) -> list[Face]:
    """Walls (label 0) just outside each room up to the ceiling, with windows and doors as panels on them."""
    sc = world.scenario
    th, top = look.wall_thickness_m, sc.ceiling_m
    faces: list[Face] = []
    for room in sc.rooms:
        x0, y0, x1, y1 = room.box
        walls = {
            "south": Solid(
                ((x0 + x1) / 2, y0 - th / 2), (x1 - x0 + 2 * th, th, top), 0.0, 0.0, look.wall_bgr, 0, 0.03
            ),
            "north": Solid(
                ((x0 + x1) / 2, y1 + th / 2), (x1 - x0 + 2 * th, th, top), 0.0, 0.0, look.wall_bgr, 0, 0.03
            ),
            "west": Solid((x0 - th / 2, (y0 + y1) / 2), (th, y1 - y0, top), 0.0, 0.0, look.wall_bgr, 0, 0.03),
            "east": Solid((x1 + th / 2, (y0 + y1) / 2), (th, y1 - y0, top), 0.0, 0.0, look.wall_bgr, 0, 0.03),
        }
        for s in walls.values():
            faces += box_faces(s, look)
        eps = 0.002
        for openings, bgr, emissive in (
            (room.windows, look.window_bgr, True),
            (room.doors, look.door_bgr, False),
        ):
            for o in openings:
                lo, hi = o.sill_m, min(o.head_m, top)
                if o.wall in ("south", "north"):
                    y = y0 + eps if o.wall == "south" else y1 - eps
                    n = np.array([0, 1.0 if o.wall == "south" else -1.0, 0])
                    poly = np.array([[o.from_m, y, lo], [o.to_m, y, lo], [o.to_m, y, hi], [o.from_m, y, hi]])
                    axis = AXIS_Y
                else:
                    x = x0 + eps if o.wall == "west" else x1 - eps
                    n = np.array([1.0 if o.wall == "west" else -1.0, 0, 0])
                    poly = np.array([[x, o.from_m, lo], [x, o.to_m, lo], [x, o.to_m, hi], [x, o.from_m, hi]])
                    axis = AXIS_X
                faces.append(Face(poly, n, bgr, 0, 1.0, axis, 0.0, emissive))
    return faces


def room_faces(world: World, look: SceneLook) -> tuple[list[Face], dict[int, LabelInfo]]:
    """The faces no trial stages: walls (label 0) with their windows and doors, then the furniture (labels 1..F).

    Together with the floor and ceiling they are the part of a view a renderer can cache per camera and floor plan.
    """
    info: dict[int, LabelInfo] = {}
    faces = _wall_faces(world, look)
    for f in world.scenario.furniture:
        r = f.rect
        lid = len(info) + 1
        info[lid] = LabelInfo("furniture", f.id, f.kind)
        solid = Solid(
            r.center,
            (r.x1 - r.x0, r.y1 - r.y0, f.top_m),
            0.0,
            0.0,
            FURNITURE_KINDS[f.kind].color_bgr,
            lid,
            0.08,
        )
        faces += box_faces(solid, look)
    return faces, info


def room_key(world: World) -> str:
    """What :func:`room_faces` depends on in the scenario (rooms with their openings, furniture, ceiling height).

    Not the blinds (an opening's ``shading``, drawn per trial): they change the daylight the fields let in, not the
    faces, so every trial of a floor plan shares one room layer per camera."""
    return world.scenario.model_dump_json(include={"rooms", "furniture", "ceiling_m"}, exclude=_NOT_FACES)


#: the parts of the rooms that :func:`room_faces` does not draw
_NOT_FACES = {"rooms": {"__all__": {"windows": {"__all__": {"shading"}}, "doors": {"__all__": {"shading"}}}}}


def staged_faces(
    world: World, t_s: float, look: SceneLook, first_label: int
) -> tuple[list[Face], dict[int, LabelInfo]]:
    """The faces of what exists at ``t_s`` beside the room: objects, people, the station (labels from
    ``first_label``, in that order, as :func:`scene_faces` numbers them)."""
    sc = world.scenario
    info: dict[int, LabelInfo] = {}
    solids: list[Solid] = []

    def new_label(kind: str, ident: str, cls: str) -> int:
        lid = first_label + len(info)
        info[lid] = LabelInfo(kind, ident, cls)
        return lid

    for o in world.objects_at(t_s):
        w, d, h = o.dims_m
        if o.state == "tipped":
            w, h = h, w
        solids.append(
            Solid(
                o.at,
                (w, d, h),
                world.object_base_m(o),
                o.yaw_deg,
                OBJECT_CLASSES[o.cls].color_bgr,
                new_label("object", o.id, o.cls),
                0.1,
                emissive=o.state == "on",
            )
        )
    for p in sc.people:
        solids += _person_solids(p, new_label("person", p.id, p.posture), look)
    if sc.station is not None:
        st = sc.station
        solids.append(
            Solid(
                st.at,
                (look.station_pad_m, look.station_pad_m, st.pad_height_m),
                0.0,
                0.0,
                look.station_bgr,
                new_label("station", st.id, st.pad),
                0.04,
            )
        )
    faces: list[Face] = []
    for s in solids:
        faces += box_faces(s, look)
    return faces, info


def scene_faces(world: World, t_s: float, look: SceneLook) -> tuple[list[Face], dict[int, LabelInfo]]:
    """All static faces at simulated time ``t_s`` (room first, then what is staged) and the label table."""
    faces, info = room_faces(world, look)
    more, more_info = staged_faces(world, t_s, look, len(info) + 1)
    return faces + more, {**info, **more_info}


def static_key(world: World, t_s: float, refresh_s: float) -> tuple[tuple[str, ...], int]:
    """What the static scene depends on: which objects exist and the lighting time bucket."""
    return tuple(o.id for o in world.objects_at(t_s)), math.floor(t_s / refresh_s)
