"""What stands in the room below the cruise height: furniture and people as boxes, and when a straight flight
between two points clears them.

The executor flies between points at the planner's cruise height (climb, cross, descend) unless the straight
segment is known to be clear. A segment is clear of an obstacle when, wherever it passes over the obstacle's
footprint grown by ``MARGIN_XY_M``, it is at least ``CLEARANCE_Z_M`` above the obstacle's top. Moves are flown as
straight lines (the Crazyflie's go_to and the simulated drone plan one straight rest-to-rest profile), so the height
over the footprint is the one interpolated along the segment, lowest where the segment enters or leaves the
footprint; between the ends of a climbing or descending segment the drone may lag its reference, so there the
height counts ``TRACKING_Z_M`` lower. A level segment is at its ends' height all along.

An end that is itself over an obstacle (within the margin) and above its top, closer than the clearance (the seats
of a sofa are sensed 0.6 m above the cushion, ~0.2 m above the backrest), lowers that obstacle's bar to its own
height: the segment is never lower over the obstacle than the drone already hovers at that end, so two seats of
one sofa are flown straight rather than by climbing to the cruise height and back.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

from flexifly.errors import ConfigError
from flexifly.world.plan import FloorPlan

#: horizontal margin around an obstacle's footprint (m): the no-fly inflation the planner uses (0.3 m), which
#: covers the drone's half-span (~0.12 m), the seed's localisation error (median 3.3 cm) and tracking overshoot
MARGIN_XY_M = 0.3
#: vertical clearance above an obstacle's top (m): the drone's downwash and a 3-sigma height error (3 x 3 cm)
#: plus a margin (design estimate)
CLEARANCE_Z_M = 0.3
#: how far a climbing or descending drone may sit below its straight reference (m): the simulated drone's
#: measured tracking error stays within 8 cm (tests/test_drone_trajectory.py), rounded up
TRACKING_Z_M = 0.1
#: people as boxes (design estimates from adult anthropometry: 95th-percentile stature ~1.86 m, seated head
#: ~1.35 m; a raised arm reaches ~2.2 m) on a 0.6 x 0.6 m footprint
PERSON_TOP_M = {"standing": 1.9, "sitting": 1.4, "waving": 2.2}
PERSON_SIDE_M = 0.6


@dataclass(frozen=True)
class Obstacle:
    """A box standing on the floor: footprint ``x0, y0, x1, y1`` (m, world frame), top at ``top_m`` (m)."""

    x0: float
    y0: float
    x1: float
    y1: float
    top_m: float
    what: str = ""

    def __post_init__(self) -> None:
        if not (self.x0 < self.x1 and self.y0 < self.y1):
            raise ConfigError(f"obstacle footprint must have x0 < x1 and y0 < y1; got {self}")


def plan_obstacles(plan: FloorPlan, people: Sequence[tuple[float, float, str]] = ()) -> tuple[Obstacle, ...]:
    """The furniture of ``plan`` as obstacles, and ``people`` (x m, y m, posture) where someone saw them: the floor
    plan does not say where anyone is."""
    out = [
        Obstacle(f.rect.x0, f.rect.y0, f.rect.x1, f.rect.y1, f.top_m, f"furniture {f.id}")
        for f in plan.furniture
    ]
    h = PERSON_SIDE_M / 2
    for i, (x, y, posture) in enumerate(people):
        out.append(Obstacle(x - h, y - h, x + h, y + h, PERSON_TOP_M.get(posture, 2.2), f"person {i}"))
    return tuple(out)


def _overlap(
    a: tuple[float, float], b: tuple[float, float], r: tuple[float, float, float, float]
) -> tuple[float, float] | None:
    """Where segment a-b is inside the closed rectangle r, as fractions (u0, u1) of the way from a to b; None if
    it misses r (Liang-Barsky clipping)."""
    x0, y0, x1, y1 = r
    dx, dy = b[0] - a[0], b[1] - a[1]
    t0, t1 = 0.0, 1.0
    for p, q in ((-dx, a[0] - x0), (dx, x1 - a[0]), (-dy, a[1] - y0), (dy, y1 - a[1])):
        if p == 0.0:
            if q < 0.0:
                return None
            continue
        t = q / p
        if p < 0:
            t0 = max(t0, t)
        else:
            t1 = min(t1, t)
        if t0 > t1:
            return None
    return t0, t1


def segment_clear(
    a: tuple[float, float, float],
    b: tuple[float, float, float],
    obstacles: Sequence[Obstacle],
    margin_xy_m: float = MARGIN_XY_M,
    clearance_z_m: float = CLEARANCE_Z_M,
    tracking_z_m: float = TRACKING_Z_M,
) -> bool:
    """Whether the straight flight a -> b (x, y, z in m) clears every obstacle (see the module docstring)."""
    low = min(a[2], b[2])
    climb = b[2] - a[2]
    for o in obstacles:
        bar = o.top_m + clearance_z_m
        if low >= bar:
            continue
        grown = (o.x0 - margin_xy_m, o.y0 - margin_xy_m, o.x1 + margin_xy_m, o.y1 + margin_xy_m)
        for end in (a, b):  # an end hovering over this obstacle, above its top, already accepts that height
            if end[2] > o.top_m and grown[0] <= end[0] <= grown[2] and grown[1] <= end[1] <= grown[3]:
                bar = min(bar, end[2])
        if low >= bar:
            continue
        span = _overlap(a[:2], b[:2], grown)
        if span is None:
            continue
        if climb == 0.0:
            return False
        # the height where the segment enters and leaves the footprint; lower by the tracking lag between the ends
        for u in span:
            z = a[2] + u * climb - (tracking_z_m if 0.0 < u < 1.0 else 0.0)
            if z < bar:
                return False
    return True
