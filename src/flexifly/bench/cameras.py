"""``flexifly bench localization``: fly the simulated drone through the office's camera network and score the
ArUco localiser against the true path.

The path is a tour of straight legs between waypoints (the seed's navigation: a straight line to the next point),
each flown with a minimum-jerk profile from rest to rest at up to ~0.6 m/s. It crosses every camera's view, the
overlap between neighbouring cameras, the edges of the views and the band between camera rows, at heights from 0.5
to 1.6 m, and repeats until the flight lasts ``duration_s``. Frames are rendered at the cameras' 15 fps; only the
localiser's detection, pose solving, fusion and tracking are timed (``rate_hz``), never the rendering.
"""

from __future__ import annotations

import math
import time
from pathlib import Path
from typing import Any, cast

import numpy as np
from numpy.typing import NDArray

from flexifly.cameras.base import Camera, Frame
from flexifly.cameras.localize import ArucoLocalizer
from flexifly.cameras.render import DronePose
from flexifly.cameras.sim import SimCamera, SimScene
from flexifly.pixels import BoxPx
from flexifly.progress import track
from flexifly.world.world import World

#: (x, y, z) m: a tour of the office at several heights (clearance over furniture is enforced per leg)
TOUR: list[tuple[float, float, float]] = [
    (6.4, 1.5, 0.6),
    (4.9, 1.6, 0.8),
    (2.5, 1.7, 1.0),
    (0.6, 1.6, 0.7),
    (0.7, 2.3, 1.2),
    (2.5, 2.2, 1.6),
    (5.0, 2.4, 1.4),
    (7.5, 2.2, 1.2),
    (9.3, 1.8, 0.9),
    (9.0, 4.8, 0.5),
    (7.5, 4.4, 0.6),
    (5.0, 4.6, 0.5),
    (2.5, 4.7, 0.6),
    (0.6, 5.3, 0.8),
    (2.5, 5.5, 1.3),
    (4.6, 5.6, 1.0),
    (6.6, 5.0, 1.5),
    (7.5, 6.0, 1.2),
    (9.3, 6.4, 0.9),
    (7.0, 7.0, 1.6),
    (4.0, 7.3, 1.1),
    (1.4, 7.0, 1.3),
    (2.6, 4.2, 0.5),
    (5.2, 3.9, 0.5),
    (6.6, 2.0, 0.8),
]
CLEARANCE_M = 0.35
SPEED_MPS = 0.6


def _legs(world: World) -> list[tuple[NDArray[np.float64], NDArray[np.float64], float, float, float]]:
    """Straight legs (start, end, duration s, start yaw, end yaw deg) with each waypoint lifted above furniture."""
    pts = []
    for i, (x, y, z) in enumerate(TOUR):
        a, b = np.array(TOUR[i - 1][:2]), np.array([x, y])
        ground = max(world.surface_height_m(*(a + (b - a) * s)) for s in np.linspace(0, 1, 25))
        nxt = np.array(TOUR[(i + 1) % len(TOUR)][:2])
        ground2 = max(world.surface_height_m(*(b + (nxt - b) * s)) for s in np.linspace(0, 1, 25))
        pts.append(np.array([x, y, max(z, ground + CLEARANCE_M, ground2 + CLEARANCE_M)]))
    legs = []
    for i in range(len(pts)):
        a, b = pts[i], pts[(i + 1) % len(pts)]
        dist = float(np.linalg.norm(b - a))
        dur = max(1.875 * dist / SPEED_MPS, 1.0)  # min-jerk peak speed is 1.875 x the mean
        legs.append((a, b, dur, (i * 47.0) % 360 - 180, ((i + 1) * 47.0) % 360 - 180))
    return legs


def tour_pose(legs: list[Any], t_s: float) -> DronePose:
    """The true pose and velocity at ``t_s`` along the repeated tour."""
    total = sum(leg[2] for leg in legs)
    t = t_s % total
    for a, b, dur, y0, y1 in legs:
        if t <= dur:
            tau = t / dur
            s = 10 * tau**3 - 15 * tau**4 + 6 * tau**5
            ds = (30 * tau**2 - 60 * tau**3 + 30 * tau**4) / dur
            p = a + (b - a) * s
            v = (b - a) * ds
            dy = (y1 - y0 + 180) % 360 - 180
            return DronePose(
                float(p[0]), float(p[1]), float(p[2]), y0 + dy * s, float(v[0]), float(v[1]), float(v[2])
            )
        t -= dur
    a = legs[-1][1]
    return DronePose(float(a[0]), float(a[1]), float(a[2]))


def localization(
    seed: int = 0,
    quick: bool = False,
    out: Path | None = None,
    duration_s: float | None = None,
    ideal: bool = False,
) -> dict[str, Any]:
    """Fly the tour for >= 10 simulated minutes (1 in ``quick``) and report accuracy, drift, loss and rate.

    By default the localiser works as a deployment would: each camera's calibration is the one an installer makes
    (ChArUco intrinsics, pose from taped floor markers: :func:`~flexifly.cameras.simcalib.calibrated_cameras`) and
    the drone's plate is as built (:class:`~flexifly.cameras.params.MarkerTolerance`), while the localiser believes
    the drawing. ``ideal``: the exact mounts and the drawn plate (the benchmark before issue 21)."""
    world = World.load("office")
    calibration: list[dict[str, Any]] = []
    if ideal:
        scene = SimScene(world, seed=seed)
        cams = scene.cameras()
    else:
        from dataclasses import replace

        from flexifly.cameras.params import DEFAULT_MARKER_TOLERANCE, DEFAULT_SIM
        from flexifly.cameras.simcalib import calibrated_cameras, calibrated_sim_cameras

        reports = calibrated_cameras(world, seed)
        calibration = [r.to_dict() for r in reports]
        built = DEFAULT_MARKER_TOLERANCE.built(DEFAULT_SIM.drone, np.random.default_rng([seed, 77]))
        scene = SimScene(world, seed=seed, params=replace(DEFAULT_SIM, drone=built))
        cams = calibrated_sim_cameras(scene, {r.camera_id: r.calibration for r in reports})
    for c in cams:
        c.connect()
    loc = ArucoLocalizer(cams)  # the drawn plate (MarkerLayout.from_look of the default look)
    legs = _legs(world)
    fps = scene.params.sensor.frame_rate_hz
    dur = duration_s if duration_s is not None else (60.0 if quick else 600.0)
    n = int(dur * fps)
    times, e2, ez, lost = [], [], [], 0
    for k in track(range(n), "bench localization: frames"):
        t = k / fps
        truth = tour_pose(legs, t)

        def read(cam: Camera, roi: BoxPx | None, t: float = t, truth: DronePose = truth) -> Frame:
            # the localiser reads the scene's own cameras: render the true pose at t without the label layer
            return cast(SimCamera, cam).render(t, truth, roi, with_labels=False)

        est = loc.step(t, read=read)
        if est is None:
            lost += 1
            continue
        times.append(t)
        e2.append(math.hypot(est.x_m - truth.x_m, est.y_m - truth.y_m))
        ez.append(abs(est.z_m - truth.z_m))
    e2a, eza = np.array(e2), np.array(ez)
    drift = float(np.polyfit(np.array(times) / 60.0, e2a, 1)[0]) if len(e2a) > 10 else float("nan")
    st = loc.stats
    result = {
        "median_error_2d_m": float(np.median(e2a)) if len(e2a) else None,
        "p95_error_2d_m": float(np.percentile(e2a, 95)) if len(e2a) else None,
        "median_error_z_m": float(np.median(eza)) if len(eza) else None,
        "rate_hz": st.updates / st.process_s if st.process_s > 0 else None,
        "cameras": len(cams),
        "frame_size": list(cams[0].calibration.size),
        "duration_s": dur,
        "drift_m_per_min": drift,
        "lost_fraction": lost / n,
        "steps": n,
        "updates": st.updates,
        "steps_per_s": n / st.process_s if st.process_s > 0 else None,
        "roi_searches": st.roi_searches,
        "full_frame_searches": st.full_frame_searches,
        "views_per_camera": dict(st.per_camera_views),
        "seed": seed,
        "calibration": "exact mounts, drawn plate"
        if ideal
        else "installer's (ChArUco + floor markers), built plate",
        "cameras_calibrated": calibration,
        "seed_paper": {"median_error_2d_m": 0.0329, "drift": "none"},
        "measured_at": time.strftime("%Y-%m-%d"),
    }
    if out is not None:
        import json

        out.mkdir(parents=True, exist_ok=True)
        (out / "localization.json").write_text(json.dumps(result, indent=2))
    return result
