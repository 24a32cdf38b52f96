"""A loaded world: the scenario plus its fields, with the geometric queries the simulator needs (simulator truth:
the assistant, mission and vision layers get a :class:`~flexifly.world.plan.FloorPlan` instead)."""

from __future__ import annotations

import math
from functools import cached_property
from pathlib import Path

import numpy as np
from numpy.typing import NDArray

from flexifly.world.fields import FieldModel
from flexifly.world.model import Furniture, Scenario, WorldObject
from flexifly.world.plan import OCCUPIED_RADIUS_M
from flexifly.world.quantities import Quantity
from flexifly.world.scenario import load_scenario


class World:
    """A space to simulate or to deploy in. ``fields`` is a :class:`~flexifly.world.quantities.FieldSampler`."""

    def __init__(self, scenario: Scenario, unit_seed: int = 0) -> None:
        """``unit_seed``: which physical sensor units the simulated kit has (the drone's modules and the static
        sensor grid): each unit's fixed accuracy error is drawn from it, so a benchmark run draws one kit for all
        its trials (``docs/world.md``, "Sensor units"). Simulator truth, like the fields."""
        self.scenario = scenario
        self.fields = FieldModel(scenario)
        self.unit_seed = unit_seed

    @classmethod
    def load(cls, name_or_path: str | Path, unit_seed: int = 0) -> World:
        """A built-in scenario by name (``office``, ``home``, ``lab``) or a YAML file."""
        return cls(load_scenario(name_or_path), unit_seed)

    @property
    def name(self) -> str:
        return self.scenario.name

    @cached_property
    def furniture_by_id(self) -> dict[str, Furniture]:
        return {f.id: f for f in self.scenario.furniture}

    @cached_property
    def objects_by_id(self) -> dict[str, WorldObject]:
        return {o.id: o for o in self.scenario.objects}

    def sample(self, quantity: Quantity, points_m: NDArray[np.float64], t_s: float) -> NDArray[np.float64]:
        """Shortcut for ``fields.sample``."""
        return self.fields.sample(quantity, points_m, t_s)

    def surface_height_m(self, x_m: float, y_m: float) -> float:
        """Height (m) of the highest furniture top under floor point (x, y); 0 on the floor."""
        tops = [f.top_m for f in self.scenario.furniture if f.rect.contains(x_m, y_m)]
        return max(tops, default=0.0)

    def object_base_m(self, obj: WorldObject) -> float:
        """Height (m) of the surface an object rests on."""
        if obj.on is not None and obj.on in self.furniture_by_id:
            return self.furniture_by_id[obj.on].top_m
        return 0.0

    def object_position_m(self, obj: WorldObject) -> tuple[float, float, float]:
        """Centre of an object's top face in the world frame (m)."""
        return (obj.at[0], obj.at[1], self.object_base_m(obj) + obj.dims_m[2])

    def objects_at(self, t_s: float) -> list[WorldObject]:
        """Objects that exist at simulated time ``t_s``."""
        return [o for o in self.scenario.objects if o.exists_at(t_s)]

    def seats(self) -> list[Furniture]:
        return [f for f in self.scenario.furniture if f.is_seat]

    def free_seats(self) -> list[Furniture]:
        """Seats nobody sits on (no sitting person within :data:`OCCUPIED_RADIUS_M` of the seat's centre): the
        answers to "where should I sit?"."""
        sitting = [p.at for p in self.scenario.people if p.posture == "sitting"]
        return [
            f
            for f in self.seats()
            if all(math.hypot(f.center[0] - x, f.center[1] - y) >= OCCUPIED_RADIUS_M for x, y in sitting)
        ]

    def seat_point_m(self, seat: Furniture) -> tuple[float, float, float]:
        """Where a seated person's head would be: 0.6 m above the seat (m)."""
        return (seat.center[0], seat.center[1], seat.top_m + 0.6)

    def in_no_fly(self, x_m: float, y_m: float, z_m: float) -> bool:
        return any(
            z.box[0] <= x_m <= z.box[2] and z.box[1] <= y_m <= z.box[3] and z.z_m[0] <= z_m <= z.z_m[1]
            for z in self.scenario.no_fly
        )
