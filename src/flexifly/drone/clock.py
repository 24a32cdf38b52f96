"""Simulated time: one clock object that the simulation advances; nothing in the simulator reads the wall clock
(except a paced clock, which only waits so that a person can watch a simulated flight)."""

from __future__ import annotations

import time
from typing import Protocol

from flexifly.errors import ConfigError


class Clock(Protocol):
    """Seconds since the start of a run (simulated for ``sim://`` backends, monotonic for hardware)."""

    def now_s(self) -> float: ...


class SimClock:
    """A clock advanced explicitly by the simulation (shared by the drone, its sensors and the station)."""

    def __init__(self, t0_s: float = 0.0, pace: float = 0.0) -> None:
        """``pace``: simulated seconds per wall-clock second (0: as fast as the computer runs; 1: real time)."""
        if pace < 0.0:
            raise ConfigError(f"clock pace must be >= 0 simulated seconds per second, got {pace}")
        self._t_s = float(t0_s)
        self.pace = float(pace)
        self._wall0 = time.monotonic()
        self._sim0 = self._t_s

    def now_s(self) -> float:
        return self._t_s

    def advance(self, dt_s: float) -> float:
        """Move time forward by ``dt_s`` seconds (>= 0) and return the new time."""
        if dt_s < 0.0:
            raise ConfigError(f"cannot move simulated time backwards (dt_s={dt_s})")
        self._t_s += dt_s
        if self.pace > 0.0:
            ahead_s = self._wall0 + (self._t_s - self._sim0) / self.pace - time.monotonic()
            if ahead_s > 0.005:
                time.sleep(ahead_s)
            elif ahead_s < -1.0:  # fell behind (a slow step): do not rush to catch up
                self._wall0, self._sim0 = time.monotonic(), self._t_s
        return self._t_s
