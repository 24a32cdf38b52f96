"""Per-system behaviour, as strategies: each task module defines what its handler asks of a system (a small
protocol) and one strategy per way of answering it (the drone, the cameras alone, the static sensor grid); its row
in :mod:`.table` says which strategy each system under test gets (:class:`BySystem`), and the handler is given that
one. The static sensor network (:class:`SensorGrid`) is the sensor baseline's instrument.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Generic, TypeVar

import numpy as np

from flexifly.assistant.tasks.context import SYSTEMS
from flexifly.assistant.tasks.places import HasSpace
from flexifly.errors import ConfigError
from flexifly.world.quantities import Quantity

SENSOR_GRID = 3  # the sensor baseline's 3 x 3 static network (seed's preliminary study)
SENSOR_HEIGHT_M = 1.2

S = TypeVar("S")


@dataclass(frozen=True)
class BySystem(Generic[S]):
    """One task's strategy for each system under test."""

    flexifly: S
    camera: S
    arck: S
    sensor: S

    def of(self, system: str) -> S:
        """The strategy of ``system`` (ConfigError for an unknown one)."""
        if system not in SYSTEMS:
            raise ConfigError(f"unknown system '{system}'; known: {', '.join(SYSTEMS)}")
        strategy: S = getattr(self, system)
        return strategy


class SensorGrid:
    """The preliminary study's baseline: 9 static sensors on a 3 x 3 grid, values interpolated by inverse distance.

    Each sensor is a unit of the same part as the drone's module for the quantity, with its own fixed accuracy
    error and the part's repeatability as noise (the simulator's :class:`~flexifly.sim.space.GridSensors`).
    """

    def __init__(self, ctx: HasSpace, q: Quantity, seed: int) -> None:
        b = ctx.space.plan.bounds
        xs = np.linspace(b.x0, b.x1, SENSOR_GRID * 2 + 1)[1::2]
        ys = np.linspace(b.y0, b.y1, SENSOR_GRID * 2 + 1)[1::2]
        self.points = np.array([[x, y, SENSOR_HEIGHT_M] for x in xs for y in ys])
        if ctx.space.sim is None:
            raise ConfigError(
                "the static sensor baseline exists only in the simulator (its 3 x 3 sensor grid)"
            )
        self.sensors = ctx.space.sim.static_sensors(
            q, self.points, seed
        )  # the same parts as the drone's modules

    def read(self, t_s: float) -> np.ndarray:
        """One reading per grid sensor at simulated time ``t_s``."""
        return self.sensors.read(t_s)

    def at(self, xy: Sequence[tuple[float, float]], t_s: float) -> np.ndarray:
        values = self.read(t_s)
        out = []
        for x, y in xy:
            d = np.hypot(self.points[:, 0] - x, self.points[:, 1] - y) + 0.05
            w = 1.0 / d**2
            out.append(float((w * values).sum() / w.sum()))
        return np.array(out)
