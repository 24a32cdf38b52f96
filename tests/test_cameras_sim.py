"""Simulated ceiling cameras: determinism, speed, labels, lighting, people, drone markers and motion blur."""

from __future__ import annotations

import cv2
import numpy as np
import pytest

from flexifly.cameras.base import open_camera
from flexifly.cameras.localize import detect_markers, make_detector
from flexifly.cameras.render import DronePose
from flexifly.cameras.sim import SimScene
from flexifly.errors import ConfigError
from flexifly.world.model import Ambient, Person
from flexifly.world.world import World


@pytest.fixture(scope="module")
def office() -> World:
    return World.load("office")


def test_render_deterministic_and_labelled(office: World) -> None:
    pose = DronePose(2.6, 2.1, 1.0, 30.0)
    a = SimScene(office, drone=pose, seed=3).cameras()[0]
    b = SimScene(office, drone=pose, seed=3).cameras()[0]
    a.connect()
    b.connect()
    fa, fb = a.read(), b.read()
    assert fa.image.shape == (720, 1280, 3) and fa.image.dtype == np.uint8
    assert np.array_equal(fa.image, fb.image)
    # speed (static layer from scratch vs cached, frame with the drone): `flexifly bench render-speed`
    kinds = {fa.labels.info[i].kind for i in np.unique(fa.labels.labels) if i}
    assert {"furniture", "object", "drone"} <= kinds
    assert set(detect_markers(make_detector(), fa.image)) == {0, 1, 2, 3}


def test_address_and_roi(office: World) -> None:
    cam = open_camera("sim://cam1?seed=2", world=office)
    cam.connect()
    crop = cam.read((100, 50, 300, 250))
    assert crop.image.shape == (200, 200, 3) and crop.origin_px == (100, 50)
    with pytest.raises(ConfigError, match="cameras: cam0"):
        open_camera("sim://cam9", world=office)


def test_brightness_follows_light_field(office: World) -> None:
    dim_sc = office.scenario.model_copy(
        update={"ambient": Ambient(light_lux=100.0, daylight_lux=0.0, sun_lux=0.0)}
    )
    bright_sc = office.scenario.model_copy(
        update={"ambient": Ambient(light_lux=350.0, daylight_lux=0.0, sun_lux=0.0)}
    )
    dim = SimScene(World(dim_sc)).cameras()[3]
    bright = SimScene(World(bright_sc)).cameras()[3]
    dim.connect()
    bright.connect()
    ratio = bright.read().image.mean() / dim.read().image.mean()
    assert 2.0 < ratio < 4.0  # pixel value proportional to illuminance below saturation


def test_waving_person_shows_raised_arms(office: World) -> None:
    def person_pixels_far(posture: str) -> int:
        sc = office.scenario.model_copy(update={"people": [Person(id="p", at=(7.5, 2.0), posture=posture)]})
        cam = SimScene(World(sc)).cameras()[1]
        cam.connect()
        f = cam.read()
        lid = next(k for k, v in f.labels.info.items() if v.kind == "person")
        return int((f.labels.labels == lid).sum())

    assert person_pixels_far("waving") > 1.15 * person_pixels_far("standing")


def test_motion_blur_smears_the_drone(office: World) -> None:
    def marker_edge_energy(v: float) -> float:
        mx, my, _ = office.scenario.cameras[
            1
        ].at  # right under the camera: the drone is in the central window
        cam = SimScene(office, drone=DronePose(mx, my, 1.0, 0.0, v, 0.0)).cameras()[1]
        cam.connect()
        g = cv2.cvtColor(cam.read((560, 280, 720, 440)).image, cv2.COLOR_BGR2GRAY).astype(np.float32)
        return float(np.abs(np.diff(g, axis=1)).mean())

    assert marker_edge_energy(4.0) < 0.8 * marker_edge_energy(0.0)


def _floor_texture(scene: SimScene, cam: int, pts: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Noise-free grey of the lit static layer at floor points ``pts`` in camera ``cam`` and where it sees floor."""
    r = scene.cameras()[cam].renderer
    st = r.static(0.0)
    uv, front = r.cal.project(pts)
    w, h = r.cal.size
    u, v = np.round(uv[:, 0]).astype(int), np.round(uv[:, 1]).astype(int)
    ok = front & (u >= 0) & (u < w) & (v >= 0) & (v < h)
    u, v = np.clip(u, 0, w - 1), np.clip(v, 0, h - 1)
    return st.color[v, u].mean(axis=1), ok & (
        st.labels[v, u] == st.labels[v[ok][0], u[ok][0]] if ok.any() else ok
    )


def test_one_texture_per_scene(office: World) -> None:
    """The floor seen by two overlapping ceiling cameras shows the same fine texture in both (it belongs to the
    scene; only the sensor noise is the camera's): their noise-free pixels there, less a 9 cm running mean (the
    light), correlate at 0.70-0.96 over the office's overlaps (0.43-0.70 when each camera drew its own texture:
    the floor tiles alone are shared)."""
    scene = SimScene(office, seed=4)
    n = len(office.scenario.cameras)
    xs, ys = np.meshgrid(np.arange(0.0, 10.0, 0.013), np.arange(0.0, 8.0, 0.013))
    pts = np.column_stack([xs.ravel(), ys.ravel(), np.zeros(xs.size)])
    seen = [_floor_texture(scene, c, pts) for c in range(n)]
    corr = []
    for a in range(n):
        for b in range(a + 1, n):
            both = seen[a][1] & seen[b][1]
            if both.sum() > 2000:
                ga, gb = seen[a][0][both], seen[b][0][both]
                fine_a = ga - np.convolve(ga, np.ones(7) / 7, "same")
                fine_b = gb - np.convolve(gb, np.ones(7) / 7, "same")
                corr.append(np.corrcoef(fine_a[10:-10], fine_b[10:-10])[0, 1])
    assert len(corr) >= 5
    assert np.mean(corr) > 0.7 and min(corr) > 0.6
