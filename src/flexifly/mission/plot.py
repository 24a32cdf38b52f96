"""Plot a mission for people: the flown path over the floor with the targets, and readings over time (PNG)."""

from __future__ import annotations

from pathlib import Path

from flexifly.drone.base import PadPose
from flexifly.errors import MissingExtraError
from flexifly.mission.result import MissionResult, PointStatus
from flexifly.world.quantities import UNITS


def plot_mission(result: MissionResult, path: Path, pad: PadPose | None = None, title: str = "") -> Path:
    """Write ``path`` (PNG): left the estimated path (x, y in m) with targets, right the readings (one row each)."""
    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError as exc:
        raise MissingExtraError("mission plots", "bench", "matplotlib") from exc
    quantities = []
    for p in result.points:
        for r in p.readings:
            if r.quantity not in quantities:
                quantities.append(r.quantity)
    rows = max(len(quantities), 1)
    fig = plt.figure(figsize=(12, max(4.0, 2.4 * rows)))
    grid = fig.add_gridspec(rows, 2)
    ax = fig.add_subplot(grid[:, 0])
    if result.path:
        xs = [p[1] for p in result.path]
        ys = [p[2] for p in result.path]
        ax.plot(xs, ys, "-", color="0.5", lw=1, label="flown (estimated)")
    colours = {
        PointStatus.DONE: "tab:green",
        PointStatus.FAILED: "tab:red",
        PointStatus.SKIPPED: "tab:orange",
    }
    for p in result.points:
        ax.plot(p.target.x_m, p.target.y_m, "o", color=colours[p.status], ms=7)
        ax.annotate(
            f"{p.target.id} ({p.leg})",
            (p.target.x_m, p.target.y_m),
            fontsize=7,
            xytext=(4, 4),
            textcoords="offset points",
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
        for p in result.points:
            for r in p.readings:
                if r.quantity is q and len(r.series):
                    axq.plot(r.series.t_s, r.series.values, ".-", ms=3, lw=0.8)
                    axq.annotate(p.target.id, (r.series.t_s[-1], r.series.values[-1]), fontsize=7)
        axq.set_ylabel(f"{q.value} ({UNITS[q]})")
        axq.set_xlabel("time (s, simulated)")
    fig.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path
