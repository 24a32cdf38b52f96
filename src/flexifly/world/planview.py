"""Top-down drawing of a floor plan: rooms with their windows and doors, no-fly zones, furniture, the ground
station and the ceiling cameras' footprints, with no truth (no objects, people or fields: :mod:`.render` adds
those for the simulator's picture).

Deterministic: the same plan gives the same pixels (OpenCV drawing, no randomness).
"""

from __future__ import annotations

from dataclasses import dataclass

import cv2
import numpy as np
from numpy.typing import NDArray

from flexifly.world.catalog import FURNITURE_KINDS
from flexifly.world.geometry import footprint_m
from flexifly.world.model import Opening, Room
from flexifly.world.plan import FloorPlan

_FONT = cv2.FONT_HERSHEY_SIMPLEX
_CAM_COLORS = [(200, 120, 0), (0, 140, 220), (150, 0, 150), (0, 150, 60), (90, 90, 200), (120, 120, 0)]
MARGIN_PX = 40
LEGEND_W_PX = 230


@dataclass(frozen=True)
class PlanView:
    """Mapping between world metres and plan pixels: ``px = margin + (x - x0) * scale`` (y flipped: north up)."""

    x0_m: float
    y1_m: float
    scale_px_per_m: float
    margin_px: int

    def px(self, x_m: float, y_m: float) -> tuple[int, int]:
        return (
            round(self.margin_px + (x_m - self.x0_m) * self.scale_px_per_m),
            round(self.margin_px + (self.y1_m - y_m) * self.scale_px_per_m),
        )

    def pts(self, xy_m: NDArray[np.float64]) -> NDArray[np.int32]:
        return np.array([self.px(float(x), float(y)) for x, y in xy_m], dtype=np.int32)


def plan_canvas(
    plan: FloorPlan, scale_px_per_m: float = 80.0, legend: bool = True
) -> tuple[NDArray[np.uint8], PlanView]:
    """A white BGR image sized for ``plan`` (a margin around it and, with ``legend``, a legend column on the
    right) and its view."""
    b = plan.bounds
    view = PlanView(b.x0, b.y1, scale_px_per_m, MARGIN_PX)
    w_px = round((b.x1 - b.x0) * scale_px_per_m) + 2 * MARGIN_PX + (LEGEND_W_PX if legend else 0)
    h_px = round((b.y1 - b.y0) * scale_px_per_m) + 2 * MARGIN_PX
    return np.full((h_px, w_px, 3), 255, np.uint8), view


def draw_room_floors(img: NDArray[np.uint8], view: PlanView, plan: FloorPlan) -> None:
    """The rooms' floors in light grey."""
    for room in plan.rooms:
        cv2.rectangle(
            img, view.px(room.box[0], room.box[3]), view.px(room.box[2], room.box[1]), (236, 236, 236), -1
        )


def draw_no_fly(img: NDArray[np.uint8], view: PlanView, plan: FloorPlan) -> None:
    """The no-fly zones, hatched red."""
    for zone in plan.no_fly:
        _hatch(img, view.px(zone.box[0], zone.box[3]), view.px(zone.box[2], zone.box[1]))


def draw_furniture(img: NDArray[np.uint8], view: PlanView, plan: FloorPlan, annotate: bool = True) -> None:
    """Each piece of furniture in its kind's colour, with its id (``annotate`` False: no text)."""
    for f in plan.furniture:
        r = f.rect
        color = FURNITURE_KINDS[f.kind].color_bgr
        p0, p1 = view.px(r.x0, r.y1), view.px(r.x1, r.y0)
        overlay = img.copy()
        cv2.rectangle(overlay, p0, p1, color, -1)
        cv2.addWeighted(overlay, 0.55, img, 0.45, 0, dst=img)
        cv2.rectangle(img, p0, p1, (60, 60, 60), 1)
        if annotate:
            cv2.putText(img, f.id, (p0[0] + 2, p0[1] + 11), _FONT, 0.32, (20, 20, 20), 1, cv2.LINE_AA)


def draw_station(
    img: NDArray[np.uint8], view: PlanView, plan: FloorPlan, scale_px_per_m: float, annotate: bool = True
) -> None:
    """The ground station's pad, a green square (with its name unless ``annotate`` is False)."""
    if plan.station is not None:
        st = plan.station
        half = 0.3
        cv2.rectangle(
            img,
            view.px(st.at[0] - half, st.at[1] + half),
            view.px(st.at[0] + half, st.at[1] - half),
            (0, 90, 0),
            2,
        )
        cv2.circle(img, view.px(*st.at), int(0.18 * scale_px_per_m), (0, 90, 0), 1, cv2.LINE_AA)
        if not annotate:
            return
        label = f"station ({st.pad})"
        cv2.putText(
            img,
            label,
            view.px(st.at[0] - half, st.at[1] - half - 0.18),
            _FONT,
            0.35,
            (0, 90, 0),
            1,
            cv2.LINE_AA,
        )


def draw_cameras(img: NDArray[np.uint8], view: PlanView, plan: FloorPlan) -> None:
    """Each ceiling camera's mount and its footprint on the floor."""
    for i, cam in enumerate(plan.cameras):
        color = _CAM_COLORS[i % len(_CAM_COLORS)]
        poly = footprint_m(cam, 0.0)
        if np.isfinite(poly).all():
            cv2.polylines(img, [view.pts(poly)], True, color, 1, cv2.LINE_AA)
        c = view.px(cam.at[0], cam.at[1])
        cv2.drawMarker(img, c, color, cv2.MARKER_TRIANGLE_UP, 14, 2, cv2.LINE_AA)
        cv2.putText(img, cam.id, (c[0] + 8, c[1] - 6), _FONT, 0.38, color, 1, cv2.LINE_AA)


def draw_walls(img: NDArray[np.uint8], view: PlanView, plan: FloorPlan) -> None:
    """The rooms' walls, windows (blue) and doors (gaps)."""
    for room in plan.rooms:
        _room_walls(img, view, room)


def render_floor_plan(
    plan: FloorPlan, t_s: float = 0.0, scale_px_per_m: float = 80.0, annotate: bool = True
) -> NDArray[np.uint8]:
    """BGR image of the floor plan alone (what a deployment knows of its space) at ``t_s`` s (named in the
    legend), on the same canvas and scale as :func:`flexifly.world.render.render_plan`; ``annotate`` False: the
    shapes alone (no text, cameras or legend column: ``flexifly ask``'s picture writes those in a Unicode font)."""
    img, view = plan_canvas(plan, scale_px_per_m, legend=annotate)
    draw_room_floors(img, view, plan)
    draw_no_fly(img, view, plan)
    draw_furniture(img, view, plan, annotate)
    draw_station(img, view, plan, scale_px_per_m, annotate)
    if annotate:
        draw_cameras(img, view, plan)
    draw_walls(img, view, plan)
    if not annotate:
        return img
    x = img.shape[1] - LEGEND_W_PX + 10
    lines = [
        f"floor plan: {plan.name}",
        f"t = {t_s:.0f} s",
        f"{len(plan.furniture)} furniture",
        f"{len(plan.cameras)} cameras (footprints at floor)",
        "",
        "blue wall = window, gap = door",
        "hatched = no-fly",
        "green square = ground station",
    ]
    for i, line in enumerate(lines):
        cv2.putText(img, line, (x, 50 + 18 * i), _FONT, 0.4, (0, 0, 0), 1, cv2.LINE_AA)
    return img


def _room_walls(img: NDArray[np.uint8], view: PlanView, room: Room) -> None:
    x0, y0, x1, y1 = room.box
    walls = {
        "south": ((x0, y0), (x1, y0)),
        "north": ((x0, y1), (x1, y1)),
        "west": ((x0, y0), (x0, y1)),
        "east": ((x1, y0), (x1, y1)),
    }
    for a, b in walls.values():
        cv2.line(img, view.px(*a), view.px(*b), (30, 30, 30), 3)

    def seg(o: Opening, color: tuple[int, int, int], thick: int) -> None:
        (ax, ay), _ = walls[o.wall]
        if o.wall in ("north", "south"):
            p, q = (o.from_m, ay), (o.to_m, ay)
        else:
            p, q = (ax, o.from_m), (ax, o.to_m)
        cv2.line(img, view.px(*p), view.px(*q), color, thick)

    for win in room.windows:
        seg(win, (235, 190, 90), 5)
    for door in room.doors:
        seg(door, (255, 255, 255), 5)


def _hatch(img: NDArray[np.uint8], p0: tuple[int, int], p1: tuple[int, int]) -> None:
    x0, y0 = p0
    x1, y1 = p1
    cv2.rectangle(img, p0, p1, (0, 0, 180), 1)
    for k in range(x0 - (y1 - y0), x1, 8):
        a = (max(k, x0), y0 + max(0, x0 - k))
        b = (min(k + (y1 - y0), x1), y0 + min(y1 - y0, x1 - k))
        if a[0] < b[0]:
            cv2.line(img, a, b, (120, 120, 220), 1)
