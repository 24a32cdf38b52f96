"""``flexifly cameras list|snapshot|calibrate``: the ceiling camera network."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import typer

from flexifly.cli.output import emit, log
from flexifly.errors import ConfigError

app = typer.Typer(
    help="Ceiling cameras: list them, take a stitched snapshot, calibrate their poses.", no_args_is_help=True
)


def _parse_xyz(text: str) -> tuple[float, float, float, float]:
    try:
        vals = [float(v) for v in text.split(",")]
    except ValueError:
        raise ConfigError(f"--drone must be 'x,y,z[,yaw_deg]' in metres, got {text!r}") from None
    if len(vals) not in (3, 4):
        raise ConfigError(f"--drone must be 'x,y,z[,yaw_deg]' in metres, got {text!r}")
    return (vals[0], vals[1], vals[2], vals[3] if len(vals) == 4 else 0.0)


@app.command("list")
def list_cameras(
    scenario: str = typer.Argument("office", help="built-in scenario name or YAML file"),
    as_json: bool = typer.Option(False, "--json", help="print one JSON document"),
) -> None:
    """The scenario's camera mounts, their addresses and floor footprints (m)."""
    from flexifly.cameras.base import CAMERAS, Calibration
    from flexifly.world.world import World

    world = World.load(scenario)
    rows = []
    for m in world.scenario.cameras:
        cal = Calibration.from_mount(m)
        rows.append(
            {
                "id": m.id,
                "address": f"sim://{m.id}",
                "at_m": list(m.at),
                "yaw_deg": m.yaw_deg,
                "pitch_deg": m.pitch_deg,
                "hfov_deg": m.hfov_deg,
                "resolution": list(m.resolution),
                "footprint_floor_m": cal.footprint_m(0.0).round(3).tolist(),
            }
        )
    doc = {"scenario": world.name, "cameras": rows, "schemes": CAMERAS.schemes}
    emit(
        doc,
        as_json,
        lambda d: "\n".join(
            f"{r['id']}  {r['address']}  at {r['at_m']}  {r['resolution'][0]}x"
            f"{r['resolution'][1]}  hfov {r['hfov_deg']}"
            for r in d["cameras"]
        ),
    )


@app.command("snapshot")
def snapshot(
    scenario: str = typer.Argument("office", help="built-in scenario name or YAML file"),
    out: Path = typer.Option(Path("mosaic.png"), "--out", help="PNG to write"),
    t_s: float = typer.Option(0.0, "--t", help="simulated time (s)"),
    drone: str = typer.Option(
        "5.0,2.0,1.0,30", "--drone", help="true drone pose x,y,z[,yaw_deg] (m, deg); '' for none"
    ),
    px_per_m: float = typer.Option(100.0, "--px-per-m", help="mosaic resolution"),
    seed: int = typer.Option(0, "--seed", min=0),
    as_json: bool = typer.Option(False, "--json", help="print one JSON document"),
) -> None:
    """Render every camera, stitch the floor map, draw footprints and the drone's estimated and true positions."""
    import cv2
    import numpy as np

    from flexifly.cameras.localize import ArucoLocalizer
    from flexifly.cameras.render import DronePose
    from flexifly.cameras.sim import SimScene
    from flexifly.cameras.stitch import SurfacePlan, stitch
    from flexifly.world.world import World

    world = World.load(scenario)
    pose = DronePose(*_parse_xyz(drone)) if drone else None
    scene = SimScene(world, t_s=t_s, drone=pose, seed=seed)
    cams = scene.cameras()
    for c in cams:
        c.connect()
    frames = [c.read() for c in cams]
    b = world.scenario.bounds
    fm = stitch(frames, (b.x0, b.y0, b.x1, b.y1), px_per_m, plan=SurfacePlan.from_scenario(world.scenario))
    est = ArucoLocalizer(cams).process(frames, t_s) if pose is not None else None
    img = fm.image.copy()
    colors = [(200, 120, 0), (0, 140, 220), (150, 0, 150), (0, 150, 60), (90, 90, 200), (120, 120, 0)]
    for i, f in enumerate(frames):
        poly = np.array([fm.floor_to_px(x, y) for x, y in f.calibration.footprint_m(0.0)], np.int32)
        cv2.polylines(img, [poly], True, colors[i % len(colors)], 2, cv2.LINE_AA)
        cu, cv = fm.floor_to_px(*f.calibration.t[:2])
        cv2.putText(
            img,
            f.camera_id,
            (int(cu) + 6, int(cv)),
            cv2.FONT_HERSHEY_SIMPLEX,
            0.6,
            colors[i % len(colors)],
            2,
        )
    if pose is not None:
        tp = fm.world_to_px(pose.x_m, pose.y_m, pose.z_m)
        if tp is not None:
            cv2.drawMarker(img, (int(tp[0]), int(tp[1])), (0, 200, 0), cv2.MARKER_CROSS, 24, 2)
    if est is not None:
        ep = fm.world_to_px(est.x_m, est.y_m, est.z_m)
        if ep is not None:
            cv2.circle(img, (int(ep[0]), int(ep[1])), 10, (0, 0, 255), 2, cv2.LINE_AA)
    out.parent.mkdir(parents=True, exist_ok=True)
    if not cv2.imwrite(str(out), img):
        raise ConfigError(f"cannot write {out}")
    doc: dict[str, Any] = {
        "out": str(out),
        "size_px": list(fm.size_px),
        "px_per_m": px_per_m,
        "cameras": list(fm.camera_ids),
        "drone_true": None if pose is None else [pose.x_m, pose.y_m, pose.z_m],
        "drone_estimate": None
        if est is None
        else {"xyz_m": list(est.xyz()), "yaw_deg": est.yaw_deg, "cameras": list(est.cameras)},
    }
    log(f"wrote {out} ({fm.size_px[0]} x {fm.size_px[1]} px)")
    emit(doc, as_json, _snapshot_text)


@app.command("calibrate")
def calibrate(
    scenario: str = typer.Argument("office", help="built-in scenario (simulated cameras) or YAML file"),
    markers: Path | None = typer.Option(
        None, "--markers", help="JSON list of {id, x_m, y_m, size_m, yaw_deg}"
    ),
    camera: list[str] = typer.Option(
        [], "--camera", help="real camera address(es); default the scenario's sim://"
    ),
    out: Path | None = typer.Option(None, "--out", help="write the calibrations as JSON"),
    as_json: bool = typer.Option(False, "--json", help="print one JSON document"),
) -> None:
    """Recover each camera's pose from ArUco markers laid on the floor at known positions."""
    import numpy as np

    from flexifly.cameras.base import Calibration, Camera, open_camera
    from flexifly.cameras.calibrate import FloorMarker, floor_marker_layout, solve_camera_pose
    from flexifly.cameras.sim import SimScene
    from flexifly.world.world import World

    world = World.load(scenario)
    if markers is not None:
        try:
            floor = [FloorMarker(**m) for m in json.loads(markers.read_text(encoding="utf-8"))]
        except (OSError, json.JSONDecodeError, TypeError) as exc:
            raise ConfigError(
                f"--markers {markers}: expected a JSON list of {{id, x_m, y_m, size_m}}: {exc}"
            ) from None
    else:
        floor = floor_marker_layout(world)
    cams: list[Camera] = (
        [open_camera(a) for a in camera] if camera else list(SimScene(world, floor_markers=floor).cameras())
    )
    results: dict[str, Any] = {}
    for cam in cams:
        with cam:
            frame = cam.read()
        try:
            r = solve_camera_pose(frame, floor)
        except ConfigError as exc:
            results[cam.id] = {"ok": False, "error": str(exc)}
            continue
        entry: dict[str, Any] = {
            "ok": True,
            "markers": list(r.marker_ids),
            "reproj_px": r.reproj_px,
            "position_m": r.calibration.t.tolist(),
            "calibration": r.calibration.to_dict(),
        }
        mount = next((m for m in world.scenario.cameras if m.id == cam.id), None)
        if mount is not None and not camera:
            ref = Calibration.from_mount(mount)
            entry["position_error_m"] = float(np.linalg.norm(r.calibration.t - ref.t))
            cosang = (np.trace(r.calibration.R.T @ ref.R) - 1) / 2
            entry["rotation_error_deg"] = float(np.degrees(np.arccos(np.clip(cosang, -1, 1))))
        results[cam.id] = entry
    if out is not None:
        out.write_text(
            json.dumps({"cameras": {k: v["calibration"] for k, v in results.items() if v["ok"]}}, indent=2)
        )
        log(f"wrote {out}")
    doc = {"scenario": world.name, "floor_markers": len(floor), "cameras": results}
    emit(
        doc,
        as_json,
        lambda d: "\n".join(
            f"{k}: "
            + (
                f"{len(v['markers'])} markers, reprojection {v['reproj_px']:.2f} px"
                if v["ok"]
                else v["error"]
            )
            for k, v in d["cameras"].items()
        ),
    )


def _snapshot_text(d: dict[str, Any]) -> str:
    """``mosaic.png: drone at (2.41, 3.05, 0.80) m, yaw 12° (cam0, cam2)``: positions to the cm, yaw to the degree."""
    est = d["drone_estimate"]
    if est is None:
        return f"{d['out']}: no drone estimate (no camera saw its markers)"
    x, y, z = est["xyz_m"]
    return (
        f"{d['out']}: drone at ({x:.2f}, {y:.2f}, {z:.2f}) m, yaw {est['yaw_deg']:.0f}° "
        f"(from {', '.join(est['cameras'])})"
    )
