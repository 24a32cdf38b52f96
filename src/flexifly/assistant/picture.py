"""``flexifly ask``'s mission picture (mission.png): the plan with what the mission did, a legend for every mark,
the readings over time and the whole answer, its text in a Unicode font (°C, ±, µg/m³).

Drawn with matplotlib (the ``plots`` extra; its bundled DejaVu font works offline): the floor plan's shapes come
from the picture handed in without text (the simulator's plan image with its objects and people, or the floor plan
alone on devices), what the simulator shows beyond the floor plan as :class:`~flexifly.assistant.space.SceneMarks`, the names are placed one by one where they overlap no
name or mark already placed (a name with no free spot is left out rather than printed over another), camera
footprints are clipped to the rooms, and the readings panel is :func:`flexifly.mission.plot.draw_readings`, the one
``bench drone --out`` draws. Without matplotlib the session falls back to the OpenCV picture (ASCII text).
"""

from __future__ import annotations

import io
import textwrap
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from flexifly.assistant.result import AskResult, CandidateEvidence
from flexifly.assistant.space import SceneMarks
from flexifly.assistant.tasks.words import item_name
from flexifly.mission.plot import SeriesLine, draw_readings
from flexifly.store.narrate import value_text
from flexifly.world.geometry import footprint_m
from flexifly.world.model import Furniture
from flexifly.world.plan import FloorPlan
from flexifly.world.quantities import UNITS, Quantity

DPI = 100
SCALE_PX_PER_M = 80.0
"""The plan's scale; at :data:`DPI` one plan pixel is one picture pixel."""
MARGIN_PX = 40
LEGEND_W_PX = 250
READINGS_W_PX = 520
FONT_PT = 7.0
"""Names on the plan; the caption and legend are a little larger."""

TRACK = "#ff8c00"
CANDIDATE = "#0078c8"
RULED_OUT = "0.55"
ANSWER = "#00b400"
CAMERA_COLOURS = ("#0078c8", "#dc8c00", "#960096", "#3c9600", "#c85a5a", "#007878")


def available() -> bool:
    """Whether matplotlib (the ``plots`` extra) is installed, so this picture can be drawn."""
    try:
        import matplotlib  # noqa: F401
    except ImportError:
        return False
    return True


@dataclass(frozen=True)
class Name:
    """A name to write on the plan beside (x, y) m; bold names (the answer's) never sit on their mark."""

    text: str
    x_m: float
    y_m: float
    colour: str = "0.1"
    size_pt: float = FONT_PT
    weight: str = "normal"
    gap_px: float = 0.0
    """the mark's radius: the name goes beside it, never on it (0: on the anchor first, e.g. in a table's box)"""


def _furniture_at(furniture: Sequence[Furniture], x_m: float, y_m: float) -> Furniture | None:
    inside = [f for f in furniture if f.rect.x0 <= x_m <= f.rect.x1 and f.rect.y0 <= y_m <= f.rect.y1]
    return min(inside, key=lambda f: (f.rect.x1 - f.rect.x0) * (f.rect.y1 - f.rect.y0)) if inside else None


def candidate_name(c: CandidateEvidence | Any, furniture: Sequence[Furniture]) -> str:
    """What the answer calls a checked place: the floor-plan item under it ("chair 6", "sofa"), else its label at
    its position ("counter at (6.4, 7.5) m"), so two chairs never share a name."""
    item = _furniture_at(furniture, c.x_m, c.y_m)
    if item is not None and item.kind == c.label:
        return item_name(item, furniture)
    return f"{c.label} at ({c.x_m:.1f}, {c.y_m:.1f}) m"


def _quantity(unit: str) -> str:
    for q in Quantity:
        if UNITS[q] == unit:
            return q.value.replace("_", " ")
    return "reading"


def mission_png(
    plan: FloorPlan, base_bgr: NDArray[np.uint8], marks: SceneMarks, t_s: float, result: AskResult
) -> bytes:
    """The picture as PNG bytes (see the module doc); ``base_bgr``: the plan's shapes without text at
    :data:`SCALE_PX_PER_M` with a :data:`MARGIN_PX` margin and no legend column."""
    import matplotlib.pyplot as plt

    fig, _ = mission_figure(plan, base_bgr, marks, t_s, result)
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=DPI)
    plt.close(fig)
    return buf.getvalue()


def mission_figure(
    plan: FloorPlan, base_bgr: NDArray[np.uint8], marks: SceneMarks, t_s: float, result: AskResult
) -> tuple[Any, _Placer]:
    """The matplotlib figure and the placer that wrote its names (what was placed where, what was left out)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.lines import Line2D
    from matplotlib.patches import Patch
    from matplotlib.path import Path as MplPath

    sc = plan
    b = sc.bounds
    base_rgb = base_bgr[:, :, ::-1]
    h_px, w_px = base_rgb.shape[:2]
    cands = [c for leg in result.legs for c in leg.candidates]
    series = [c for c in cands if c.series]
    width_px = w_px + LEGEND_W_PX + (READINGS_W_PX if series else 0)
    chars = int(width_px / 6.4)
    caption = textwrap.wrap(result.answer, chars) or [""]
    cap_px = 16 * len(caption) + 16
    height_px = h_px + cap_px
    fig = plt.figure(figsize=(width_px / DPI, height_px / DPI), dpi=DPI)
    ax = fig.add_axes((0.0, cap_px / height_px, w_px / width_px, h_px / height_px))
    pad_m = MARGIN_PX / SCALE_PX_PER_M
    ax.imshow(
        base_rgb, extent=(b.x0 - pad_m, b.x1 + pad_m, b.y0 - pad_m, b.y1 + pad_m), interpolation="nearest"
    )
    ax.set_xlim(b.x0 - pad_m, b.x1 + pad_m)
    ax.set_ylim(b.y0 - pad_m, b.y1 + pad_m)
    ax.set_axis_off()

    # cameras: the floor footprint clipped to the rooms (a camera sees nothing through a wall)
    verts: list[tuple[float, float]] = []
    codes: list[np.uint8] = []
    for room in sc.rooms:
        x0, y0, x1, y1 = room.box
        verts += [(x0, y0), (x1, y0), (x1, y1), (x0, y1), (x0, y0)]
        codes += [MplPath.MOVETO, MplPath.LINETO, MplPath.LINETO, MplPath.LINETO, MplPath.CLOSEPOLY]
    keep_off: list[tuple[float, float, float]] = []  # (x, y, radius in px) that names keep off
    names: list[Name] = []
    for i, cam in enumerate(sc.cameras):
        colour = CAMERA_COLOURS[i % len(CAMERA_COLOURS)]
        poly = footprint_m(cam, 0.0)
        if np.isfinite(poly).all():
            (line,) = ax.plot([*poly[:, 0], poly[0, 0]], [*poly[:, 1], poly[0, 1]], "-", lw=0.8, color=colour)
            line.set_clip_path(MplPath(verts, codes), ax.transData)
        ax.plot(cam.at[0], cam.at[1], "^", ms=8, mfc="none", mec=colour, mew=1.6)
        keep_off.append((cam.at[0], cam.at[1], 8))
        names.append(Name(cam.id, cam.at[0], cam.at[1], colour, gap_px=7))

    # what the mission did
    if len(result.route_m) > 1:
        xy = np.array(result.route_m)
        ax.plot(xy[:, 0], xy[:, 1], "-", lw=2, color=TRACK, alpha=0.9)
    value_names: list[Name] = []

    def is_answer(x_m: float, y_m: float) -> bool:
        return any(abs(x_m - a.x_m) < 0.05 and abs(y_m - a.y_m) < 0.05 for a in result.locations)

    for c in cands:
        ring = RULED_OUT if c.ruled_out else CANDIDATE
        ax.plot(c.x_m, c.y_m, "o", ms=12, mfc="none", mec=ring, mew=2)
        keep_off.append((c.x_m, c.y_m, 10))
        named = candidate_name(c, sc.furniture)
        text = (
            named
            if c.value is None
            else f"{named}: {'~' if c.ruled_out else ''}{value_text(c.value, c.unit)}"
        )
        if is_answer(c.x_m, c.y_m):  # the answer's place: its name and reading once, in the answer's colour
            value_names.insert(0, Name(text, c.x_m, c.y_m, "#007800", FONT_PT + 2, "bold", 16))
        else:
            value_names.append(Name(text, c.x_m, c.y_m, "#005a96" if not c.ruled_out else "0.4", gap_px=9))
    for loc in result.locations:
        ax.plot(loc.x_m, loc.y_m, "o", ms=22, mfc="none", mec=ANSWER, mew=3)
        keep_off.append((loc.x_m, loc.y_m, 16))
    for who, posture, x_m, y_m in marks.people:
        keep_off.append((x_m, y_m, 0.22 * SCALE_PX_PER_M))
        names.append(Name(f"{who} ({posture})", x_m, y_m, gap_px=0.22 * SCALE_PX_PER_M))
    if sc.station is not None:
        keep_off.append((sc.station.at[0], sc.station.at[1], 0.3 * SCALE_PX_PER_M))
        names.append(
            Name(f"station ({sc.station.pad})", *sc.station.at, "#005a00", gap_px=0.3 * SCALE_PX_PER_M)
        )
    answer_names = [
        Name(candidate_name(loc, sc.furniture), loc.x_m, loc.y_m, "#007800", FONT_PT + 2, "bold", 16)
        for loc in result.locations
        if not any(
            is_answer(c.x_m, c.y_m) and abs(c.x_m - loc.x_m) < 0.05 and abs(c.y_m - loc.y_m) < 0.05
            for c in cands
        )
    ]
    said = {n.text.split(":")[0] for n in [*answer_names, *value_names]}  # checked places are named once
    furniture_names = [
        Name(item_name(f, sc.furniture), (f.rect.x0 + f.rect.x1) / 2, (f.rect.y0 + f.rect.y1) / 2, "0.15")
        for f in sc.furniture
        if item_name(f, sc.furniture) not in said
    ]
    placer = _Placer(fig, ax, keep_off)
    for name in [*answer_names, *value_names, *names, *furniture_names]:
        placer.place(name)
    for kind, x_m, y_m in marks.sources:  # the kind beside the star, where there is room
        placer.place(Name(kind, x_m, y_m, "#b40000", FONT_PT - 0.5, gap_px=6))
    for cls, x_m, y_m in marks.objects:  # the objects last: a crowded desk keeps its own name first
        placer.place(Name(cls.replace("_", " "), x_m, y_m, "0.3", FONT_PT - 1, gap_px=5))

    # the legend: every mark on the plan, then what the picture shows
    handles = [
        Line2D([], [], color=TRACK, lw=2, label="drone track (estimated)"),
        Line2D([], [], ls="", marker="o", ms=9, mfc="none", mec=CANDIDATE, mew=2, label="place checked"),
        Line2D(
            [],
            [],
            ls="",
            marker="o",
            ms=9,
            mfc="none",
            mec=RULED_OUT,
            mew=2,
            label="left before settling (~)",
        ),
        Line2D([], [], ls="", marker="o", ms=13, mfc="none", mec=ANSWER, mew=3, label="the answer"),
        Line2D([], [], ls="", marker="^", ms=8, mfc="none", mec="0.3", mew=1.6, label="ceiling camera"),
        Line2D([], [], color="0.3", lw=0.8, label="camera's view of the floor"),
        Patch(fc="#c8b49b", ec="0.25", label="furniture"),
        Patch(fc="0.8", ec="k", label="object"),
        Line2D([], [], ls="", marker="o", ms=9, mfc="#e67828", mec="k", label="person"),
        Line2D([], [], ls="", marker="*", ms=9, color="#dc0000", label="source (its kind beside it)"),
        Patch(fc="white", ec="#dc7878", hatch="///", label="no-fly zone"),
        Line2D([], [], ls="", marker="s", ms=10, mfc="none", mec="#005a00", mew=2, label="ground station"),
        Line2D([], [], color="#50b4e6", lw=3, label="window (a gap: door)"),
    ]
    leg_ax = fig.add_axes((w_px / width_px, cap_px / height_px, LEGEND_W_PX / width_px, h_px / height_px))
    leg_ax.set_axis_off()
    start = f" (start {marks.start_time})" if marks.start_time else ""
    people = len(marks.people) if marks.people else len(sc.people)
    info = (
        f"{sc.name}, t = {t_s:.0f} s{start}\n{len(sc.cameras)} cameras, "
        f"{people} {'person' if people == 1 else 'people'}"
    )
    leg_ax.legend(handles=handles, loc="upper left", fontsize=8, frameon=False, title=info, title_fontsize=8)
    if series:
        _readings(
            fig,
            series,
            sc.furniture,
            (w_px + LEGEND_W_PX, cap_px, READINGS_W_PX, h_px),
            (width_px, height_px),
        )
    for i, words in enumerate(caption):
        fig.text(8 / width_px, (cap_px - 8 - 16 * (i + 1) + 4) / height_px, words, fontsize=9, va="bottom")
    return fig, placer


def _readings(
    fig: Any,
    series: Sequence[CandidateEvidence],
    furniture: Sequence[Furniture],
    box_px: tuple[float, float, float, float],
    size_px: tuple[float, float],
) -> None:
    """One readings-over-time panel per unit, right of the legend (``box_px``: x, y, w, h from the bottom left)."""
    import matplotlib.pyplot as plt

    units = list(dict.fromkeys(c.unit for c in series))
    x, y, w, h = box_px
    W, H = size_px
    cycle = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    row_h = min((h - 40) / len(units), 360.0)
    for k, unit in enumerate(units):
        lines = [
            SeriesLine(
                candidate_name(c, furniture),
                tuple(p.t_s for p in c.series),
                tuple(p.value for p in c.series),
                c.value,
                c.ruled_out,
            )
            for c in series
            if c.unit == unit
        ]
        colour = {line.name: cycle[i % len(cycle)] for i, line in enumerate(lines)}
        top = y + h - 20 - k * row_h
        ax = fig.add_axes(((x + 60) / W, (top - row_h + 45) / H, (w - 150) / W, (row_h - 70) / H))
        draw_readings(ax, lines, f"{_quantity(unit)} ({unit})", colour)
        ax.tick_params(labelsize=7)
        ax.set_title("readings over time", fontsize=8)


class _Placer:
    """Writes names where they overlap no name or mark already there: beside the anchor at eight spots, nearer
    first; a name with no free spot is left out (``skipped``) instead of being printed over another."""

    def __init__(self, fig: Any, ax: Any, marks: Sequence[tuple[float, float, float]]) -> None:
        self.fig, self.ax = fig, ax
        self.renderer = fig.canvas.get_renderer()
        self.taken: list[tuple[float, float, float, float]] = []
        for x, y, r in marks:
            px, py = ax.transData.transform((x, y))
            self.taken.append((px - r, py - r, px + r, py + r))
        self.skipped: list[str] = []
        self.placed: list[tuple[str, tuple[float, float, float, float]]] = []

    def place(self, name: Name) -> bool:
        g = name.gap_px + 2
        spots = [(0.0, 0.0, "center", "center")] if name.gap_px == 0 else []
        spots += [
            (d * dx, d * dy, ha, va)
            for d in (1.0, 1.8)
            for dx, dy, ha, va in (
                (g, -2, "left", "top"),
                (g, 2, "left", "bottom"),
                (-g, -2, "right", "top"),
                (-g, 2, "right", "bottom"),
                (0, g, "center", "bottom"),
                (0, -g, "center", "top"),
            )
        ]
        if name.gap_px == 0:
            spots += [(0.0, 8.0, "center", "center"), (0.0, -8.0, "center", "center")]
        text = self.ax.annotate(
            name.text,
            (name.x_m, name.y_m),
            xytext=(0, 0),
            textcoords="offset pixels",
            fontsize=name.size_pt,
            color=name.colour,
            weight=name.weight,
            annotation_clip=False,
            bbox={"boxstyle": "square,pad=0.1", "fc": "white", "ec": "none", "alpha": 0.7},
        )
        for dx, dy, ha, va in spots:
            text.set_position((dx, dy))
            text.set_ha(ha)
            text.set_va(va)
            bb = text.get_window_extent(self.renderer)
            box = (bb.x0 - 1, bb.y0 - 1, bb.x1 + 1, bb.y1 + 1)
            if self._free(box) and self._inside(box):
                self.taken.append(box)
                self.placed.append((name.text, box))
                return True
        text.remove()
        self.skipped.append(name.text)
        return False

    def _free(self, b: tuple[float, float, float, float]) -> bool:
        return not any(t[0] < b[2] and b[0] < t[2] and t[1] < b[3] and b[1] < t[3] for t in self.taken)

    def _inside(self, b: tuple[float, float, float, float]) -> bool:
        a = self.ax.get_window_extent(self.renderer)
        return a.x0 <= b[0] and b[2] <= a.x1 and a.y0 <= b[1] and b[3] <= a.y1
