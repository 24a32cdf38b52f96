"""Wall-clock time for hardware backends (the real drone and carrier board), the counterpart of ``SimClock``."""

from __future__ import annotations

import time


class MonotonicClock:
    """Seconds since this clock was made, from ``time.monotonic`` (never jumps with NTP or DST changes).

    One instance is shared by the Crazyflie backend and the carrier board so poses and readings share a time base.
    """

    def __init__(self) -> None:
        self._t0 = time.monotonic()

    def now_s(self) -> float:
        return time.monotonic() - self._t0

    def sleep(self, duration_s: float) -> None:
        """Block for ``duration_s`` seconds (no-op for values <= 0)."""
        if duration_s > 0:
            time.sleep(duration_s)
