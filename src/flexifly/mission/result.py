"""Typed mission inputs and results: targets, legs, what was measured, faults, and how the mission ended."""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from enum import StrEnum

import numpy as np

from flexifly.drone.base import CloseUpImage, DropReport, Pose
from flexifly.drone.sensors import Series
from flexifly.drone.station.base import BatteryServiceResult, SwapResult
from flexifly.drone.station.reference import reference_accuracy
from flexifly.errors import ConfigError
from flexifly.world.points import FloorPoint
from flexifly.world.quantities import Quantity


@dataclass(frozen=True)
class Target(FloorPoint):
    """A point to visit: a :class:`~flexifly.world.points.FloorPoint` (its ``label`` is the target's id) and
    ``z_m``, the height to sense / image / drop from (m, up positive).

    ``find_probability``: in a search (flown until its goal is reached), the probability that it ends here; a
    stage whose targets carry any is flown in the order of least expected time to find
    (:func:`~flexifly.mission.route.search_order`) instead of the shortest tour."""

    z_m: float = 1.0
    find_probability: float = 0.0

    def __post_init__(self) -> None:
        if not all(math.isfinite(v) for v in (self.x_m, self.y_m, self.z_m)):
            raise ConfigError(
                f"target '{self.id}': coordinates must be finite, got {(self.x_m, self.y_m, self.z_m)}"
            )
        if self.z_m < 0.0:
            raise ConfigError(
                f"target '{self.id}': z_m = {self.z_m} m is below the floor (z = 0, up positive)"
            )
        if not (0.0 <= self.find_probability <= 1.0):  # also rejects NaN
            raise ConfigError(
                f"target '{self.id}': find_probability must be in [0, 1], got {self.find_probability}"
            )

    @property
    def id(self) -> str:
        """The target's name in mission records and routes: its floor point's label."""
        return self.label

    def xyz(self) -> tuple[float, float, float]:
        return (self.x_m, self.y_m, self.z_m)


class LegKind(StrEnum):
    SENSE = "sense"
    IMAGE = "image"
    DROP = "drop"


class Objective(StrEnum):
    """What a sensing leg is for, when it is for one target: the largest or the smallest settled value."""

    MAXIMUM = "maximum"
    MINIMUM = "minimum"


@dataclass(frozen=True)
class Leg:
    """One part of a task: sense ``quantities`` at, image, or drop ``payload`` at ``targets``.

    ``after`` names legs that must be flown before this one (e.g. a drop chosen from a sensing leg's answer).
    ``objective``: the leg asks only which target has the largest (smallest) settled value of its one quantity; a
    point that plainly cannot be that target is sensed only until that is plain (``SettledReading.ruled_out``).
    """

    name: str
    kind: LegKind
    targets: tuple[Target, ...]
    quantities: tuple[Quantity, ...] = ()
    payload: str | None = None
    after: tuple[str, ...] = ()
    objective: Objective | None = None

    def __post_init__(self) -> None:
        if not self.targets:
            raise ConfigError(f"leg '{self.name}' has no targets")
        if self.kind is LegKind.SENSE and not self.quantities:
            raise ConfigError(f"sensing leg '{self.name}' names no quantities")
        if self.kind is LegKind.DROP and len(self.targets) != 1:
            raise ConfigError(
                f"drop leg '{self.name}' needs exactly one target (the hatch holds one payload)"
            )
        if self.objective is not None and (self.kind is not LegKind.SENSE or len(self.quantities) != 1):
            raise ConfigError(f"leg '{self.name}': an objective needs a sensing leg of exactly one quantity")


class PointStatus(StrEnum):
    DONE = "done"
    SKIPPED = "skipped"
    FAILED = "failed"


@dataclass(frozen=True)
class SettledReading:
    """The value a sensor settles to at a point (``value`` in ``unit``) and the series it came from.

    ``value`` is the asymptote of a first-order response fitted to the series (with the part's tau); ``settled``
    says the fit's uncertainty fell below the quantity's tolerance before the dwell limit. ``plausible`` is the
    range the settled value lies in allowing for the fit's noise and an uncertain tau
    (:func:`~flexifly.mission.settle.plausible_range`); ``ruled_out``: sensing stopped before it settled because
    that range lay wholly beyond the best reading of a leg with an objective (it cannot be the leg's answer).
    """

    quantity: Quantity
    value: float
    unit: str
    uncertainty: float
    settled: bool
    dwell_s: float
    series: Series
    plausible: tuple[float, float] = (-math.inf, math.inf)
    ruled_out: bool = False


@dataclass(frozen=True)
class PointResult:
    target: Target
    leg: str
    kind: LegKind
    module: str | None
    status: PointStatus
    arrived: Pose | None = None
    readings: tuple[SettledReading, ...] = ()
    image: CloseUpImage | None = None
    drop: DropReport | None = None
    note: str = ""


class FaultKind(StrEnum):
    SWAP_FAILED = "swap_failed"
    LANDING_FAILED = "landing_failed"
    LOST_LOCALISATION = "lost_localisation"
    LOW_BATTERY = "low_battery"
    BATTERY_BUDGET = (
        "battery_budget"  # went home before a point it could not reach and return from with the reserve
    )
    BATTERY_DEPLETED = "battery_depleted"
    INFEASIBLE = "infeasible"
    CANCELLED = "cancelled"
    STATION_FAILED = "station_failed"  # the ground station raised (a link timeout, a stuck axis)
    HARDWARE_FAILED = "hardware_failed"  # the drone or its carrier board raised on the pad (a link, a sensor)


@dataclass(frozen=True)
class Fault:
    kind: FaultKind
    t_s: float
    detail: str


class MissionStatus(StrEnum):
    COMPLETED = "completed"  # every point done
    PARTIAL = "partial"  # some points done, the drone back in a known state
    ABORTED = "aborted"  # stopped by a fault before finishing
    FAILED = "failed"  # flown to its end with no point done (every module swap failed, say)
    GOAL_REACHED = "goal_reached"  # stopped early: the caller's goal was met (the object was found)


class FinalState(StrEnum):
    DOCKED = "docked"  # on the pad, seated in the funnel
    ON_PAD_UNSEATED = "on_pad_unseated"  # on the pad but the funnel did not seat it
    LANDED_AWAY = "landed_away"  # safe landing away from the pad (lost localisation)
    DOWN = "down"  # motors cut by an empty battery
    HOVERING = "hovering"  # parked at its last point, the return still to fly (MissionExecutor.return_home)


@dataclass(frozen=True)
class Calibration:
    """One quantity of a module zeroed against the reference: ``corrected = (reading - offset) / gain``.

    ``offset`` (in the quantity's unit) and ``gain`` (a ratio) are what the module read minus (over) what the
    reference read in the same ``duration_s`` seconds at ``reference_value``; ``uncertainty`` is the calibration's
    standard error from the readings' spread (same unit as the value for an offset, a fraction for a gain:
    ``relative``)."""

    quantity: Quantity
    module: str
    reference_part: str
    reference_value: float
    offset: float
    gain: float
    uncertainty: float
    duration_s: float
    t_s: float
    relative: bool = False

    def correct(self, value: float) -> float:
        """A reading of this module in this sortie, corrected."""
        return (value - self.offset) / self.gain

    def accuracy(self, value: float) -> float:
        """± accuracy (the quantity's unit) of a corrected reading at ``value``: the reference's stated accuracy
        plus twice the calibration's standard error (to the scale of the reference's typical band)."""
        noise = 2.0 * self.uncertainty * (abs(value) if self.relative else 1.0)
        return reference_accuracy(self.quantity, value) + noise


@dataclass(frozen=True)
class MissionResult:
    """Everything a mission did, including partial measurements when it stopped early."""

    status: MissionStatus
    final_state: FinalState
    points: tuple[PointResult, ...]
    faults: tuple[Fault, ...]
    swaps: tuple[SwapResult, ...]
    battery_services: tuple[BatteryServiceResult, ...]
    sorties: int
    duration_s: float
    energy_j: float
    path: tuple[tuple[float, float, float, float], ...] = field(default=())  # (t_s, x_m, y_m, z_m) estimated
    #: the modules zeroed against the station's reference on the pad (mission.calibrate), and why any could not be
    calibrations: tuple[Calibration, ...] = field(default=())
    calibration_notes: tuple[str, ...] = field(default=())

    def done(self) -> tuple[PointResult, ...]:
        return tuple(p for p in self.points if p.status is PointStatus.DONE)


#: a stored track keeps its shape to within this (m): under a pixel of the 80 px/m plan picture
TRACK_TOLERANCE_M = 0.01


def simplify_track(
    points_m: list[tuple[float, float]], tolerance_m: float = TRACK_TOLERANCE_M
) -> list[tuple[float, float]]:
    """The fewest of ``points_m`` (x, y in metres, in order) that keep every dropped point within ``tolerance_m`` of
    the polyline through them (Ramer-Douglas-Peucker with point-to-segment distances, so hovering back and forth
    is kept); the ends always stay. A long watch's track (five points a second) shrinks to its corners."""
    n = len(points_m)
    if n < 3:
        return list(points_m)
    p = np.asarray(points_m, dtype=np.float64).reshape(n, 2)
    keep = np.zeros(n, dtype=bool)
    keep[[0, -1]] = True
    stack = [(0, n - 1)]
    while stack:
        a, b = stack.pop()
        if b - a < 2:
            continue
        d = p[b] - p[a]
        rel = p[a + 1 : b] - p[a]
        ll = float(d @ d)
        t = np.zeros(len(rel)) if ll == 0.0 else np.clip(rel @ d / ll, 0.0, 1.0)
        dist = np.hypot(rel[:, 0] - t * d[0], rel[:, 1] - t * d[1])
        i = int(np.argmax(dist))
        if dist[i] > tolerance_m:
            far = a + 1 + i
            keep[far] = True
            stack += [(a, far), (far, b)]
    return [points_m[i] for i in np.flatnonzero(keep)]
