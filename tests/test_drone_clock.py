"""The simulated clock: never backwards; a paced clock lets a person watch (sim time never outruns wall x pace)."""

from __future__ import annotations

import time

import pytest

from flexifly.drone.clock import SimClock
from flexifly.errors import ConfigError


def test_unpaced_clock_is_pure_and_refuses_to_go_back() -> None:
    c = SimClock(5.0)
    t0 = time.monotonic()
    for _ in range(10_000):
        c.advance(0.01)
    assert c.now_s() == pytest.approx(105.0)
    assert time.monotonic() - t0 < 5.0  # 100 simulated seconds did not wait for the wall clock
    with pytest.raises(ConfigError, match="backwards"):
        c.advance(-0.1)
    with pytest.raises(ConfigError, match="pace"):
        SimClock(0.0, pace=-1.0)


def test_paced_clock_keeps_simulated_time_behind_the_wall_clock() -> None:
    c = SimClock(0.0, pace=20.0)
    t0 = time.monotonic()
    for _ in range(100):
        c.advance(0.02)  # 2 simulated seconds at 20 per second: at least 0.1 s of wall time
    assert time.monotonic() - t0 >= 0.095
    assert c.now_s() == pytest.approx(2.0)
