"""The docked drone as a watch's sentinel: its sensor module reads the air at the station between patrols.

A source that starts in a room builds up the room's well-mixed air at a rate Q / V (the far field of the
near-field/far-field model the twin and occupational hygiene use: Nicas 1996; AIHA "Mathematical Models for
Estimating Occupational Exposure to Chemicals"), and that build-up reaches the rooms that share a door with it. The
build-up keeps rising for about the room's air-exchange time (an hour at one air change per hour, the order of
ASHRAE 62.1's ventilation rates), so a rise shows at the station whether the source started a moment or some
minutes ago. A watch therefore rests on the pad with its module on and flies to the watched places (where the
alert's own criterion is read) when the air at the pad rises, instead of patrolling them blind: places in the
station's room or in a room sharing a door with it are watched that way; the others are still patrolled.

What this cannot see: a source too weak to lift a whole room's air by the sentinel's margin (a small source next
to a watched place passes the alert margin there long before the room rises) is found only by the cameras' cues,
or not within the bound.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from flexifly.drone.base import CarrierBoard
from flexifly.world.model import Opening, Room
from flexifly.world.plan import FloorPlan
from flexifly.world.quantities import Quantity

#: seconds after the drone settles on the pad (the downwash has cleared, the element has followed the still air:
#: several of the sensors' ~3 s response times) before the sentinel's baseline window opens
SETTLE_S = 10.0
#: seconds of pad readings the baseline (their median) and its noise (their spread) are taken from
BASELINE_S = 20.0
#: seconds of the latest readings whose median is compared with the baseline (a lone noisy reading never alarms)
RECENT_S = 5.0
#: how often the docked watch looks at the sentinel's readings (s)
CHECK_S = 5.0
#: the rise that alarms, in the pad readings' own noise (robust sigma of the baseline window's reading-to-reading
#: changes): the median of RECENT_S of readings is this many single-reading sigmas above the baseline median only
#: by chance at odds of well under one in a million per check
NOISE_SIGMAS = 4.0
#: and never less than this share of the watch's alert margin (a sensor that reads its floor, 0 ppm, shows no
#: noise to scale by; a tenth of the 20 ppm alcohol margin is 2 ppm, of the 35 µg/m³ PM2.5 margin 3.5 µg/m³)
MARGIN_FRACTION = 0.1
#: walls meet when their lines are this close (m), as the floor plan's rooms are drawn
WALL_TOLERANCE_M = 0.05


def shares_air(a: Room, b: Room) -> bool:
    """Whether rooms ``a`` and ``b`` exchange air: the same room, or a door of one in the wall they share."""
    if a.id == b.id:
        return True
    return any(_door_between(a, b, d) for d in a.doors) or any(_door_between(b, a, d) for d in b.doors)


def _door_between(a: Room, b: Room, door: Opening) -> bool:
    """Whether ``door`` (on one of ``a``'s walls; its span in world coordinates along the wall) opens into ``b``:
    the wall lies on ``b``'s opposite wall and the door's span overlaps the stretch they share."""
    ax0, ay0, ax1, ay1 = a.box
    bx0, by0, bx1, by1 = b.box
    tol = WALL_TOLERANCE_M
    if door.wall in ("east", "west"):
        wall_x, other_x = (ax1, bx0) if door.wall == "east" else (ax0, bx1)
        lo, hi = max(ay0, by0), min(ay1, by1)
        span = (door.from_m, door.to_m)
        return abs(wall_x - other_x) < tol and min(hi, span[1]) > max(lo, span[0])
    wall_y, other_y = (ay1, by0) if door.wall == "north" else (ay0, by1)
    lo, hi = max(ax0, bx0), min(ax1, bx1)
    span = (door.from_m, door.to_m)
    return abs(wall_y - other_y) < tol and min(hi, span[1]) > max(lo, span[0])


def station_shares_air(plan: FloorPlan, x_m: float, y_m: float) -> bool:
    """Whether the air at floor point (x, y) m reaches the station's pad: its room and the station's share air."""
    if plan.station is None:
        return False
    here, pad = plan.room_of(x_m, y_m), plan.room_of(*plan.station.at)
    return here is not None and pad is not None and shares_air(here, pad)


@dataclass
class PadSentinel:
    """The docked drone's readings of ``q`` at the pad, against a baseline taken after each landing; ``margin`` is
    the watch's alert margin at a place (the quantity's unit)."""

    q: Quantity
    margin: float
    armed_s: float | None = None
    baseline: float | None = None
    noise: float | None = None
    #: readings in the baseline window
    count: int = 0

    def arm(self, now_s: float, settle_s: float = SETTLE_S) -> None:
        """Start afresh: the drone has just landed on the pad (``settle_s`` 0: it rests there already) with a warm
        module."""
        self.armed_s = now_s + settle_s
        self.baseline = self.noise = None

    def disarm(self) -> None:
        """The drone leaves the pad."""
        self.armed_s = None
        self.baseline = self.noise = None

    @property
    def armed(self) -> bool:
        return self.armed_s is not None

    @property
    def ready(self) -> bool:
        """Armed with its baseline taken: a rise would show."""
        return self.baseline is not None

    @property
    def baseline_t_s(self) -> float:
        """When the baseline window closed (drone clock, s)."""
        return (self.armed_s or 0.0) + BASELINE_S

    def baseline_error(self) -> float:
        """Standard error of the baseline median (the quantity's unit): 1.25 sigma / sqrt(n) for a median."""
        return 1.2533 * (self.noise or 0.0) / math.sqrt(max(self.count, 1))

    def alarm_margin(self) -> float:
        """The rise over the baseline that alarms (the quantity's unit)."""
        noise = self.noise or 0.0
        return max(NOISE_SIGMAS * noise, MARGIN_FRACTION * self.margin)

    def rise(self, carrier: CarrierBoard, now_s: float) -> float | None:
        """The pad's rise over its baseline (quantity's unit) when it alarms, else None (also while the baseline
        window is still open)."""
        if self.armed_s is None or now_s < self.armed_s + BASELINE_S:
            return None
        t, v = carrier.series(self.q, since_s=self.armed_s).arrays()
        if self.baseline is None:
            base = v[t < self.armed_s + BASELINE_S]
            if base.size < 3:
                return None
            self.baseline = float(np.median(base))
            self.count = int(base.size)
            # the reading-to-reading spread (a rise under way in the window is no noise): robust sigma of the
            # successive differences, over sqrt(2)
            d = np.diff(base)
            self.noise = 1.4826 * float(np.median(np.abs(d - np.median(d)))) / math.sqrt(2.0)
        recent = v[t >= now_s - RECENT_S]
        if recent.size == 0:
            return None
        up = float(np.median(recent)) - self.baseline
        return up if up >= self.alarm_margin() and math.isfinite(up) else None
