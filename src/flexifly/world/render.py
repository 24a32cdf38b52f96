"""Top-down plan of a scenario: rooms, furniture, objects, people, station, cameras' footprints and a field heat map.

Deterministic: the same world and time give the same pixels (OpenCV drawing, no randomness, PNG encoding fixed).
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import cv2
import numpy as np
from numpy.typing import NDArray

from flexifly.errors import ConfigError
from flexifly.world.catalog import FURNITURE_KINDS, OBJECT_CLASSES
from flexifly.world.geometry import footprint_m
from flexifly.world.model import Opening, Room
from flexifly.world.quantities import UNITS, Quantity
from flexifly.world.world import World

_ASCII_UNITS = {"°C": "degC", "% RH": "%RH", "lux": "lux", "µg/m³": "ug/m3", "ppm": "ppm"}
_FONT = cv2.FONT_HERSHEY_SIMPLEX
_CAM_COLORS = [(200, 120, 0), (0, 140, 220), (150, 0, 150), (0, 150, 60), (90, 90, 200), (120, 120, 0)]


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
    b = sc.bounds
    margin = 40
    legend_w = 230 if annotate else 0
    view = PlanView(b.x0, b.y1, scale_px_per_m, margin)
    w_px = round((b.x1 - b.x0) * scale_px_per_m) + 2 * margin + legend_w
    h_px = round((b.y1 - b.y0) * scale_px_per_m) + 2 * margin
    img = np.full((h_px, w_px, 3), 255, np.uint8)

    for room in sc.rooms:
        cv2.rectangle(
            img, view.px(room.box[0], room.box[3]), view.px(room.box[2], room.box[1]), (236, 236, 236), -1
        )
    if field is not None:
        _draw_field(img, world, view, field, field_height_m, t_s, w_px - legend_w + 10)
    for zone in sc.no_fly:
        _hatch(img, view.px(zone.box[0], zone.box[3]), view.px(zone.box[2], zone.box[1]))
    for f in sc.furniture:
        r = f.rect
        color = FURNITURE_KINDS[f.kind].color_bgr
        p0, p1 = view.px(r.x0, r.y1), view.px(r.x1, r.y0)
        overlay = img.copy()
        cv2.rectangle(overlay, p0, p1, color, -1)
        cv2.addWeighted(overlay, 0.55, img, 0.45, 0, dst=img)
        cv2.rectangle(img, p0, p1, (60, 60, 60), 1)
        if annotate:
            cv2.putText(img, f.id, (p0[0] + 2, p0[1] + 11), _FONT, 0.32, (20, 20, 20), 1, cv2.LINE_AA)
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
    if sc.station is not None:
        st = sc.station
        half = 0.3
        cv2.rectangle(
            img,
            view.px(st.at[0] - half, st.at[1] + half),
            view.px(st.at[0] + half, st.at[1] - half),
            (0, 90, 0),
            2,
        )
        cv2.circle(img, view.px(*st.at), int(0.18 * scale_px_per_m), (0, 90, 0), 1, cv2.LINE_AA)
        if annotate:
            cv2.putText(
                img,
                f"station ({st.pad})",
                view.px(st.at[0] - half, st.at[1] - half - 0.18),
                _FONT,
                0.35,
                (0, 90, 0),
                1,
                cv2.LINE_AA,
            )
    for i, cam in enumerate(sc.cameras if annotate else ()):
        color = _CAM_COLORS[i % len(_CAM_COLORS)]
        poly = footprint_m(cam, 0.0)
        if np.isfinite(poly).all():
            cv2.polylines(img, [view.pts(poly)], True, color, 1, cv2.LINE_AA)
        c = view.px(cam.at[0], cam.at[1])
        cv2.drawMarker(img, c, color, cv2.MARKER_TRIANGLE_UP, 14, 2, cv2.LINE_AA)
        cv2.putText(img, cam.id, (c[0] + 8, c[1] - 6), _FONT, 0.38, color, 1, cv2.LINE_AA)
    for room in sc.rooms:
        _draw_walls(img, view, room)
    if annotate:
        _legend(img, world, w_px - legend_w + 10, field, t_s)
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


def _draw_walls(img: NDArray[np.uint8], view: PlanView, room: Room) -> None:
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
