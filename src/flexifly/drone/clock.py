"""Simulated time: one clock object that the simulation advances; nothing in the simulator reads the wall clock."""

from __future__ import annotations

from typing import Protocol

from flexifly.errors import ConfigError


class Clock(Protocol):
    """Seconds since the start of a run (simulated for ``sim://`` backends, monotonic for hardware)."""

    def now_s(self) -> float: ...


class SimClock:
    """A clock advanced explicitly by the simulation (shared by the drone, its sensors and the station)."""

    def __init__(self, t0_s: float = 0.0) -> None:
        self._t_s = float(t0_s)

    def now_s(self) -> float:
        return self._t_s

    def advance(self, dt_s: float) -> float:
        """Move time forward by ``dt_s`` seconds (>= 0) and return the new time."""
        if dt_s < 0.0:
            raise ConfigError(f"cannot move simulated time backwards (dt_s={dt_s})")
        self._t_s += dt_s
        return self._t_s
