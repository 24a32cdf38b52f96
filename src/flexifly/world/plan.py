"""The floor plan: what an installer writes down about a space, and all the system under test is told of it.

A :class:`FloorPlan` holds the rooms (with their windows and doors), the furniture and the fixed appliances (a stove,
a sink, a counter: furniture kinds of :mod:`flexifly.world.catalog`), the ground station and its rack, the ceiling
cameras' mounts, the no-fly zones and the names of the people who live or work there. It holds no truth: no
movable object (a phone, a kettle, a heater), no person's position or posture, no heat or smoke source, no event,
no ambient or field value. The assistant, mission and vision layers receive a floor plan and the devices' streams
(camera frames, sensor readings, model answers), never a :class:`~flexifly.world.world.World`; an import contract
(pyproject.toml) and ``tests/test_information_barrier.py`` enforce it.

:meth:`FloorPlan.from_scenario` takes the plan's part of a scenario YAML (the simulator's and a deployment's file
are the same format); only the code that builds the simulator (``flexifly.sim``) ever holds the whole scenario.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

from flexifly.world.model import (
    Box,
    CameraMount,
    Furniture,
    NoFlyZone,
    Room,
    Scenario,
    Station,
    room_containing,
    rooms_bounds,
)

#: a seat is taken when a sitting person is this close to its centre (m): a chair is 0.5 x 0.5 m and a seated
#: body's centre lies within ~0.3 m of it; the cameras locate people to ~0.15 m
OCCUPIED_RADIUS_M = 0.5


@dataclass(frozen=True)
class FloorPlan:
    """A space as its installer describes it; positions in metres, world frame (x east, y north, z up)."""

    name: str
    ceiling_m: float
    rooms: tuple[Room, ...]
    furniture: tuple[Furniture, ...] = ()
    station: Station | None = None
    cameras: tuple[CameraMount, ...] = ()
    no_fly: tuple[NoFlyZone, ...] = ()
    people: tuple[str, ...] = ()
    """The names of the people of the space ("Anna's desk"), never where they are."""

    @classmethod
    def from_scenario(cls, scenario: Scenario) -> FloorPlan:
        """The installer's part of ``scenario``: its objects, people's positions, sources, events and ambient stay
        behind."""
        return cls(
            name=scenario.name,
            ceiling_m=scenario.ceiling_m,
            rooms=tuple(scenario.rooms),
            furniture=tuple(scenario.furniture),
            station=scenario.station,
            cameras=tuple(scenario.cameras),
            no_fly=tuple(scenario.no_fly),
            people=tuple(p.id for p in scenario.people),
        )

    @cached_property
    def bounds(self) -> Box:
        """The rooms' bounding box (m)."""
        return rooms_bounds(self.rooms)

    def room_of(self, x: float, y: float) -> Room | None:
        """The room containing floor point (x, y) in metres, or None."""
        return room_containing(self.rooms, x, y)

    @cached_property
    def furniture_by_id(self) -> dict[str, Furniture]:
        return {f.id: f for f in self.furniture}

    def surface_height_m(self, x_m: float, y_m: float) -> float:
        """Height (m) of the highest furniture top under floor point (x, y); 0 on the floor."""
        tops = [f.top_m for f in self.furniture if f.rect.contains(x_m, y_m)]
        return max(tops, default=0.0)

    def seats(self) -> list[Furniture]:
        """Every seat of the plan (which are taken is the cameras' to see)."""
        return [f for f in self.furniture if f.is_seat]

    def in_no_fly(self, x_m: float, y_m: float, z_m: float) -> bool:
        """Whether (x, y, z) m lies inside a no-fly zone."""
        return any(
            z.box[0] <= x_m <= z.box[2] and z.box[1] <= y_m <= z.box[3] and z.z_m[0] <= z_m <= z.z_m[1]
            for z in self.no_fly
        )
