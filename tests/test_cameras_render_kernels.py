"""The renderer's compiled per-pixel passes (relight and sensor noise) give the numpy bands' numbers exactly."""

from __future__ import annotations

import numpy as np
import pytest

from flexifly.cameras import render
from flexifly.cameras.base import Calibration
from flexifly.cameras.render import CameraRenderer
from flexifly.world.generator import make_trial
from flexifly.world.world import World

pytest.importorskip("numba")
if not render.HAVE_NUMBA:
    pytest.skip("numba kernels are turned off (FLEXIFLY_NUMBA=0)", allow_module_level=True)


@pytest.fixture(scope="module")
def world() -> World:
    return make_trial("sit_light", 2, "office").world


def _renderer(world: World, cam: int) -> CameraRenderer:
    return CameraRenderer(world, Calibration.from_mount(world.scenario.cameras[cam]), seed=11)


@pytest.mark.parametrize("cam", [0, 4])
def test_relight_kernel_equals_numpy_bands(world: World, cam: int, monkeypatch: pytest.MonkeyPatch) -> None:
    """Colour, signal and noise sigma of a relit static layer, at a sunny and a dark hour, are bit-identical."""
    for t_s in (0.0, 5 * 3600.0):
        compiled = _renderer(world, cam)
        a = compiled.static(t_s)
        with monkeypatch.context() as m:
            m.setattr(render, "HAVE_NUMBA", False)
            plain = _renderer(world, cam)
            b = plain.static(t_s)
        assert np.array_equal(a.color, b.color)
        assert compiled._basis is not None and plain._basis is not None
        assert np.array_equal(compiled._basis[1], plain._basis[1])  # signal, clipped to 0..255 DN
        assert np.array_equal(compiled._basis[2], plain._basis[2])  # noise sigma, DN
        assert float(a.color.max()) > 0.0


def test_noise_kernel_equals_numpy_bands(world: World, monkeypatch: pytest.MonkeyPatch) -> None:
    """Whole frames (compiled) and their windows (non-contiguous: numpy) agree with numpy frames pixel for pixel,
    for frames whose bank draws are negated and frames whose are not."""
    r = _renderer(world, 1)
    frames = [r.render(60.0, None, None, k)[0] for k in range(6)]
    roi = (100, 50, 700, 420)
    windows = [r.render(60.0, None, roi, k)[0] for k in range(3)]
    with monkeypatch.context() as m:
        m.setattr(render, "HAVE_NUMBA", False)
        plain = _renderer(world, 1)
        for k, img in enumerate(frames):
            assert np.array_equal(img, plain.render(60.0, None, None, k)[0])
        for k, img in enumerate(windows):
            assert np.array_equal(img, plain.render(60.0, None, roi, k)[0])
    negated = [
        render._noise_window(np.random.default_rng([11, k, 0, 0]), (720, 1280, 3))[1] for k in range(6)
    ]
    assert any(negated) and not all(negated)  # both signs were exercised


def test_noise_kernel_clips_and_truncates(monkeypatch: pytest.MonkeyPatch) -> None:
    """Quantisation at the ends: below 0 -> 0, above 255 -> 255, and x.9 truncates to x, as astype(uint8)."""
    sig = np.array([[[0.0, 255.0, 100.4]]], np.float32)
    sigma = np.array([[[5.0, 5.0, 1.0]]], np.float32)
    draws = np.array([[[-3.0, 3.0, 0.0]]], np.float32)
    compiled = np.empty((1, 1, 3), np.uint8)
    plain = np.empty((1, 1, 3), np.uint8)
    render._add_noise(sig, sigma, draws, False, compiled)
    monkeypatch.setattr(render, "HAVE_NUMBA", False)
    render._add_noise(sig, sigma, draws, False, plain)
    assert compiled.tolist() == plain.tolist() == [[[0, 255, 100]]]


def test_room_surfaces_kernel_equals_numpy(world: World, monkeypatch: pytest.MonkeyPatch) -> None:
    """A trial's surfaces drawn on the cached room layer (albedo, gain, floor, emissive and label per pixel) are the
    same from the compiled pass as from the numpy lookups."""
    render.clear_caches()
    warmup = _renderer(world, 2)
    warmup.static(0.0)
    _renderer(world, 2).static(0.0)  # the second request builds and keeps the room layer
    compiled = _renderer(world, 2)
    compiled.static(0.0)
    with monkeypatch.context() as m:
        m.setattr(render, "HAVE_NUMBA", False)
        plain = _renderer(world, 2)
        plain.static(0.0)
    a, b = compiled._surfaces, plain._surfaces
    assert a is not None and b is not None
    for name in ("inv_depth", "on_floor", "albedo", "gain", "emissive", "labels"):
        assert getattr(a, name).tobytes() == getattr(b, name).tobytes(), name
    assert a.labels.max() > 0 and a.on_floor.any() and not a.on_floor.all()
