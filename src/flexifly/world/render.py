"""Top-down plan of a simulated scenario: its floor plan (:mod:`.planview`) with the objects, people and sources
where they are, and a field heat map (simulator truth: the picture the person watching a simulation sees).

Deterministic: the same world and time give the same pixels (OpenCV drawing, no randomness, PNG encoding fixed).
"""

from __future__ import annotations

from pathlib import Path

import cv2
import numpy as np
from numpy.typing import NDArray

from flexifly.errors import ConfigError
from flexifly.world.catalog import OBJECT_CLASSES
from flexifly.world.plan import FloorPlan
from flexifly.world.planview import (
    _FONT,
    LEGEND_W_PX,
    PlanView,
    draw_cameras,
    draw_furniture,
    draw_no_fly,
    draw_room_floors,
    draw_station,
    draw_walls,
    plan_canvas,
)
from flexifly.world.quantities import UNITS, Quantity
from flexifly.world.world import World

_ASCII_UNITS = {"°C": "degC", "% RH": "%RH", "lux": "lux", "µg/m³": "ug/m3", "ppm": "ppm"}


def render_plan(
    world: World,
    t_s: float = 0.0,
    field: Quantity | None = None,
    field_height_m: float = 1.0,
    scale_px_per_m: float = 80.0,
    annotate: bool = True,
) -> NDArray[np.uint8]:
    """BGR image of the plan at simulated time ``t_s``; with ``field``, that quantity at ``field_height_m`` as colour.

    ``annotate`` False: the shapes alone, no text, no cameras and no legend column (``flexifly ask``'s picture
    writes its names, cameras and legend itself, in a Unicode font)."""
    sc = world.scenario
    plan = FloorPlan.from_scenario(sc)
    img, view = plan_canvas(plan, scale_px_per_m, legend=annotate)
    w_px = img.shape[1]

    draw_room_floors(img, view, plan)
    if field is not None:
        _draw_field(img, world, view, field, field_height_m, t_s, w_px - LEGEND_W_PX + 10)
    draw_no_fly(img, view, plan)
    draw_furniture(img, view, plan, annotate)
    for o in world.objects_at(t_s):
        w, d, _ = o.dims_m
        x, y = o.at
        p0, p1 = view.px(x - w / 2, y + d / 2), view.px(x + w / 2, y - d / 2)
        p0 = (min(p0[0], p1[0] - 3), min(p0[1], p1[1] - 3))
        cv2.rectangle(img, p0, p1, OBJECT_CLASSES[o.cls].color_bgr, -1)
        cv2.rectangle(img, p0, p1, (0, 0, 0), 1)
        if annotate:
            cv2.putText(img, o.cls, (p1[0] + 2, p1[1]), _FONT, 0.3, (0, 0, 0), 1, cv2.LINE_AA)
    for s in sc.sources:
        pos = world.objects_by_id[s.on_object].at if s.on_object else s.at
        assert pos is not None, "a source has exactly one of 'at' and 'on_object' (the model validates it)"
        c = view.px(*pos)
        cv2.drawMarker(img, c, (0, 0, 220), cv2.MARKER_STAR, 12, 1, cv2.LINE_AA)
        if annotate:
            cv2.putText(img, s.kind, (c[0] + 6, c[1] + 12), _FONT, 0.3, (0, 0, 200), 1, cv2.LINE_AA)
    for p in sc.people:
        c = view.px(*p.at)
        rad = int(0.22 * scale_px_per_m)
        cv2.circle(img, c, rad, (40, 120, 230), -1, cv2.LINE_AA)
        cv2.circle(img, c, rad, (0, 0, 0), 1, cv2.LINE_AA)
        if p.posture == "waving":
            cv2.line(img, (c[0] - rad, c[1]), (c[0] - 2 * rad, c[1] - rad), (0, 0, 0), 2, cv2.LINE_AA)
            cv2.line(img, (c[0] + rad, c[1]), (c[0] + 2 * rad, c[1] - rad), (0, 0, 0), 2, cv2.LINE_AA)
        if annotate:
            cv2.putText(
                img,
                f"{p.id} ({p.posture})",
                (c[0] + rad + 2, c[1] + 4),
                _FONT,
                0.33,
                (0, 0, 0),
                1,
                cv2.LINE_AA,
            )
    draw_station(img, view, plan, scale_px_per_m, annotate)
    if annotate:
        draw_cameras(img, view, plan)
    draw_walls(img, view, plan)
    if annotate:
        _legend(img, world, w_px - LEGEND_W_PX + 10, field, t_s)
    return img


def save_png(img: NDArray[np.uint8], path: Path) -> None:
    """Write ``img`` as PNG, creating folders; errors name the path."""
    path.parent.mkdir(parents=True, exist_ok=True)
    ok, buf = cv2.imencode(".png", img, [cv2.IMWRITE_PNG_COMPRESSION, 6])
    if not ok:
        raise ConfigError(f"cannot encode a PNG for {path}")
    try:
        path.write_bytes(buf.tobytes())
    except OSError as exc:
        raise ConfigError(f"cannot write {path}: {exc.strerror}") from None


def _draw_field(
    img: NDArray[np.uint8], world: World, view: PlanView, q: Quantity, z_m: float, t_s: float, legend_x: int
) -> None:
    sc = world.scenario
    b = sc.bounds
    step = 2  # px per sample
    h_px, _ = img.shape[:2]
    xs_px = np.arange(view.px(b.x0, 0)[0], view.px(b.x1, 0)[0], step)
    ys_px = np.arange(view.px(0, b.y1)[1], view.px(0, b.y0)[1], step)
    gx, gy = np.meshgrid(xs_px + step / 2, ys_px + step / 2)
    x_m = b.x0 + (gx - view.margin_px) / view.scale_px_per_m
    y_m = view.y1_m - (gy - view.margin_px) / view.scale_px_per_m
    pts = np.column_stack([x_m.ravel(), y_m.ravel(), np.full(x_m.size, z_m)])
    inside = world.fields.rooms_of(pts) >= 0
    values = np.full(len(pts), np.nan)
    values[inside] = world.fields.sample(q, pts[inside], t_s)
    lo, hi = np.nanpercentile(values, 1), np.nanpercentile(values, 99.5)
    if q is Quantity.LIGHT:  # light spans decades: show it on a log scale
        values, lo, hi = np.log10(np.maximum(values, 1.0)), np.log10(max(lo, 1.0)), np.log10(max(hi, 10.0))
    hi = max(hi, lo + 1e-6)
    norm = np.clip((values - lo) / (hi - lo), 0, 1)
    colors = cv2.applyColorMap(
        (np.nan_to_num(norm) * 255).astype(np.uint8).reshape(-1, 1), cv2.COLORMAP_INFERNO
    )
    colors = colors.reshape(len(ys_px), len(xs_px), 3)
    tile = np.repeat(np.repeat(colors, step, axis=0), step, axis=1)
    mask = np.repeat(np.repeat(inside.reshape(len(ys_px), len(xs_px)), step, axis=0), step, axis=1)
    y0, x0 = int(ys_px[0]), int(xs_px[0])
    region = img[y0 : y0 + tile.shape[0], x0 : x0 + tile.shape[1]]
    region[mask[: region.shape[0], : region.shape[1]]] = (
        0.75 * tile[: region.shape[0], : region.shape[1]][mask[: region.shape[0], : region.shape[1]]]
        + 0.25 * region[mask[: region.shape[0], : region.shape[1]]]
    ).astype(np.uint8)
    # colour bar
    bar_top, bar_h = h_px - 200, 150
    for i in range(bar_h):
        c = cv2.applyColorMap(np.array([[int(255 * (1 - i / bar_h))]], np.uint8), cv2.COLORMAP_INFERNO)[0, 0]
        cv2.line(img, (legend_x, bar_top + i), (legend_x + 18, bar_top + i), tuple(int(v) for v in c), 1)
    unit = _ASCII_UNITS.get(UNITS[q], UNITS[q])

    def fmt(v: float) -> str:
        return f"{10**v:.0f}" if q is Quantity.LIGHT else f"{v:.1f}"

    cv2.putText(
        img, f"{q.value} at z={z_m:.1f} m", (legend_x, bar_top - 22), _FONT, 0.4, (0, 0, 0), 1, cv2.LINE_AA
    )
    cv2.putText(
        img, f"{fmt(hi)} {unit}", (legend_x + 24, bar_top + 8), _FONT, 0.38, (0, 0, 0), 1, cv2.LINE_AA
    )
    cv2.putText(
        img, f"{fmt(lo)} {unit}", (legend_x + 24, bar_top + bar_h), _FONT, 0.38, (0, 0, 0), 1, cv2.LINE_AA
    )


def _legend(img: NDArray[np.uint8], world: World, x: int, field: Quantity | None, t_s: float) -> None:
    sc = world.scenario
    lines = [
        f"scenario: {sc.name}",
        f"t = {t_s:.0f} s (start {sc.start_time})",
        f"{len(sc.furniture)} furniture, {len(world.objects_at(t_s))} objects",
        f"{len(sc.people)} people, {len(sc.sources)} sources",
        f"{len(sc.cameras)} cameras (footprints at floor)",
        "",
        "blue wall = window, gap = door",
        "red star = source, hatched = no-fly",
        "green square = ground station",
    ]
    for i, line in enumerate(lines):
        cv2.putText(img, line, (x, 50 + 18 * i), _FONT, 0.4, (0, 0, 0), 1, cv2.LINE_AA)
