"""Plot a mission for people: the flown path over the floor with the targets, and readings over time (PNG)."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from flexifly.drone.base import PadPose
from flexifly.errors import MissingExtraError
from flexifly.mission.result import MissionResult, PointResult, PointStatus
from flexifly.world.quantities import UNITS

#: targets closer than this (m) share one marker and one label on the map
SAME_PLACE_M = 0.05
#: the worst status first: a place shows red if any of its legs failed, orange if one was skipped
_STATUS_RANK = {PointStatus.FAILED: 0, PointStatus.SKIPPED: 1, PointStatus.DONE: 2}
_STATUS_COLOUR = {
    PointStatus.DONE: "tab:green",
    PointStatus.FAILED: "tab:red",
    PointStatus.SKIPPED: "tab:orange",
}


@dataclass(frozen=True)
class PlaceLabel:
    """One marker on the map: a place (x, y in m) with every target and leg flown there."""

    x_m: float
    y_m: float
    text: str
    status: PointStatus


def place_labels(points: tuple[PointResult, ...]) -> list[PlaceLabel]:
    """Group the mission's points by place (within :data:`SAME_PLACE_M`), one label each, e.g. ``p0: humidity,
    temperature, light`` on one line per target id: what was measured there, or the leg's name (a drop), with
    ``skipped`` / ``failed`` added where it did not happen (legs flown over the same pin would otherwise print over
    each other)."""
    places: list[tuple[float, float, dict[str, list[str]], PointStatus]] = []
    for p in points:
        for i, (x, y, legs, status) in enumerate(places):
            if abs(x - p.target.x_m) <= SAME_PLACE_M and abs(y - p.target.y_m) <= SAME_PLACE_M:
                worst = min(status, p.status, key=_STATUS_RANK.__getitem__)
                places[i] = (x, y, legs, worst)
                break
        else:
            legs = {}
            places.append((p.target.x_m, p.target.y_m, legs, p.status))
        names = legs.setdefault(p.target.id, [])
        # what was measured there (one temperature & moisture leg reads two quantities), else the leg's name
        for tag in [r.quantity.value for r in p.readings] or [p.leg]:
            tag = tag if p.status is PointStatus.DONE else f"{tag} {p.status.value}"
            if tag not in names:
                names.append(tag)
    return [
        PlaceLabel(x, y, "\n".join(f"{tid}: {', '.join(tags)}" for tid, tags in legs.items()), status)
        for x, y, legs, status in places
    ]


@dataclass(frozen=True)
class SeriesLine:
    """One place's readings of one quantity for :func:`draw_readings`: samples (s, value) and the settled value."""

    name: str
    t_s: Sequence[float]
    values: Sequence[float]
    settled: float | None
    ruled_out: bool = False


def draw_readings(ax: Any, lines: Sequence[SeriesLine], ylabel: str, colour: Mapping[str, str]) -> None:
    """Readings over time on the matplotlib axes ``ax``: each line's samples, then a dashed tick at the value it
    settled to, named at its end (hollow where the race ruled the place out before it settled); ``colour`` by
    name. Shared by ``bench drone --out``'s mission plot and ``flexifly ask``'s picture."""
    for line in lines:
        c = colour.get(line.name, "tab:blue")
        ax.plot(line.t_s, line.values, ".-", ms=3, lw=0.8, color=c)
        t_end = line.t_s[-1]
        end = line.settled if line.settled is not None else line.values[-1]
        span = max(1.0, 0.15 * (t_end - line.t_s[0]))
        ax.plot([t_end, t_end + span], [end, end], "--", lw=1.2, color=c)
        ax.plot(t_end + span, end, "o", ms=4, color=c, mfc="none" if line.ruled_out else c)
        ax.annotate(line.name, (t_end + span, end), fontsize=7, xytext=(3, 2), textcoords="offset points")
    ax.set_ylabel(ylabel)
    ax.set_xlabel("time (s, simulated); dashed: settled value")


def plot_mission(
    result: MissionResult,
    path: Path,
    pad: PadPose | None = None,
    title: str = "",
    no_fly: Sequence[tuple[float, float, float, float]] = (),
) -> Path:
    """Write ``path`` (PNG): left the estimated path (x, y in m) with one labelled marker per place, the payload
    releases and the no-fly rectangles (x0, y0, x1, y1 in m); right one row per quantity with each point's series (one colour per target) and the value
    it settled to (a dashed tick; hollow where the race ruled the point out before it settled)."""
    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
        from matplotlib.patches import Rectangle
    except ImportError as exc:
        raise MissingExtraError("mission plots", "bench", "matplotlib") from exc
    quantities = []
    for p in result.points:
        for r in p.readings:
            if r.quantity not in quantities:
                quantities.append(r.quantity)
    ids = list(dict.fromkeys(p.target.id for p in result.points))
    cycle = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    colour = {tid: cycle[i % len(cycle)] for i, tid in enumerate(ids)}
    rows = max(len(quantities), 1)
    fig = plt.figure(figsize=(12, max(4.0, 2.4 * rows)))
    grid = fig.add_gridspec(rows, 2)
    ax = fig.add_subplot(grid[:, 0])
    if result.path:
        xs = [p[1] for p in result.path]
        ys = [p[2] for p in result.path]
        ax.plot(xs, ys, "-", color="0.5", lw=1, label="flown (estimated)")
    for i, (x0, y0, x1, y1) in enumerate(no_fly):
        ax.add_patch(
            Rectangle(
                (x0, y0),
                x1 - x0,
                y1 - y0,
                fc="0.85",
                ec="0.4",
                hatch="//",
                lw=0.8,
                label="no-fly" if i == 0 else None,
            )
        )
    shown: set[PointStatus] = set()
    for place in place_labels(result.points):
        label = None if place.status in shown else f"target ({place.status.value})"
        shown.add(place.status)
        ax.plot(place.x_m, place.y_m, "o", color=_STATUS_COLOUR[place.status], ms=7, label=label)
        ax.annotate(place.text, (place.x_m, place.y_m), fontsize=7, xytext=(5, 4), textcoords="offset points")
    drops = [p for p in result.points if p.drop is not None]
    for i, p in enumerate(drops):
        rel = p.drop.release if p.drop is not None else None
        if rel is None:
            continue
        ax.plot(
            rel.x_m,
            rel.y_m,
            "x",
            color="tab:purple",
            ms=8,
            mew=2,
            label="payload released" if i == 0 else None,
        )
    if pad is not None:
        ax.plot(pad.x_m, pad.y_m, "s", color="k", ms=9, label="station pad")
    ax.set_xlabel("x (m, east)")
    ax.set_ylabel("y (m, north)")
    ax.set_aspect("equal", adjustable="datalim")
    ax.legend(loc="best", fontsize=8)
    ax.set_title(title or f"mission: {result.status.value}, ends {result.final_state.value}")
    for row, q in enumerate(quantities):
        axq = fig.add_subplot(grid[row, 1])
        lines = [
            SeriesLine(p.target.id, tuple(r.series.t_s), tuple(r.series.values), r.value, r.ruled_out)
            for p in result.points
            for r in p.readings
            if r.quantity is q and len(r.series)
        ]
        draw_readings(axq, lines, f"{q.value} ({UNITS[q]})", colour)
    fig.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path
