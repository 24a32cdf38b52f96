"""Per-system behaviour, as strategies: each task module defines what its handler asks of a system (a small
protocol) and one strategy per way of answering it (the drone, the cameras alone, the static sensor grid); its row
in :mod:`.table` says which strategy each system under test gets (:class:`BySystem`), and the handler is given that
one. The static sensor network (:class:`SensorGrid`) is the sensor baseline's instrument.
"""

from __future__ import annotations

import zlib
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Generic, TypeVar

import numpy as np

from flexifly.assistant.tasks.context import SYSTEMS
from flexifly.assistant.tasks.places import HasSpace
from flexifly.drone.params import SENSOR_PARTS
from flexifly.drone.sensors import UnitError
from flexifly.errors import ConfigError
from flexifly.world.quantities import Quantity

SENSOR_GRID = 3  # the sensor baseline's 3 x 3 static network (seed's preliminary study)
SENSOR_HEIGHT_M = 1.2
#: the grid's stream in the kit's unit seed (the drone's modules use their module ids there)
GRID_UNITS_STREAM = 0x6772_6964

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

    Each sensor is a unit of the same part as the drone's module for the quantity, with that unit's fixed accuracy
    error (:class:`~flexifly.drone.sensors.UnitError`, the datasheet's accuracy and drift) drawn from the world's
    ``unit_seed`` (the kit: the same units in every trial of a benchmark run) and the grid position, and the part's
    repeatability as noise. Its sensors have been powered for long: no warm-up, no lag.
    """

    def __init__(self, ctx: HasSpace, q: Quantity, seed: int) -> None:
        b = ctx.space.world.scenario.bounds
        xs = np.linspace(b.x0, b.x1, SENSOR_GRID * 2 + 1)[1::2]
        ys = np.linspace(b.y0, b.y1, SENSOR_GRID * 2 + 1)[1::2]
        self.points = np.array([[x, y, SENSOR_HEIGHT_M] for x in xs for y in ys])
        self.world = ctx.space.world
        self.q = q
        self.rng = np.random.default_rng(seed)
        part = next(p for parts in SENSOR_PARTS.values() for p in parts if p.quantity is q)
        self.noise = float(part.noise_sigma)  # the same parts as the drone's modules
        channel = zlib.crc32(part.part.encode())
        self.units = [
            UnitError.draw(
                part.accuracy, np.random.default_rng([self.world.unit_seed, GRID_UNITS_STREAM, channel, k])
            )
            for k in range(len(self.points))
        ]

    def read(self, t_s: float) -> np.ndarray:
        """Each sensor's reading at ``t_s``: the true value, its unit's error, the part's noise."""
        v = self.world.sample(self.q, self.points, t_s)
        error = np.array([u.error(float(x), t_s / 3600.0) for u, x in zip(self.units, v, strict=True)])
        return v + error + self.rng.normal(0.0, self.noise, len(v))

    def at(self, xy: Sequence[tuple[float, float]], t_s: float) -> np.ndarray:
        values = self.read(t_s)
        out = []
        for x, y in xy:
            d = np.hypot(self.points[:, 0] - x, self.points[:, 1] - y) + 0.05
            w = 1.0 / d**2
            out.append(float((w * values).sum() / w.sum()))
        return np.array(out)
