"""Camera interface: calibration geometry and the real-camera path on recordings the tests write."""

from __future__ import annotations

import cv2
import numpy as np
import pytest

from flexifly.cameras.base import Calibration, open_camera
from flexifly.errors import BackendError, HardwareError, UnknownBackendError
from flexifly.world.model import CameraMount


def test_calibration_round_trip_and_opencv_convention() -> None:
    mount = CameraMount(id="c", at=(1.0, 2.0, 2.9), yaw_deg=20, pitch_deg=-70, hfov_deg=100)
    cal = Calibration.from_mount(mount)
    pts = np.array([[1.5, 3.0, 0.0], [0.2, 2.5, 0.75], [2.0, 4.0, 0.3]])
    uv, front = cal.project(pts)
    assert front.all()
    rvec, tvec = cal.rvec_tvec
    uv_cv, _ = cv2.projectPoints(pts, rvec, tvec, cal.K, cal.dist)
    np.testing.assert_allclose(uv, uv_cv.reshape(-1, 2), atol=1e-6)
    back = cal.pixel_to_plane(uv[:1], 0.0)
    np.testing.assert_allclose(back[0], pts[0], atol=1e-9)
    again = Calibration.from_extrinsics(cal.K, cal.dist, rvec, tvec, cal.size)
    np.testing.assert_allclose(again.R, cal.R, atol=1e-9)
    np.testing.assert_allclose(again.t, cal.t, atol=1e-9)
    yaw, pitch = cal.yaw_pitch_deg()
    assert yaw == pytest.approx(20) and pitch == pytest.approx(-70)
    assert Calibration.from_dict(cal.to_dict()).size == cal.size


def _frames(n: int) -> list[np.ndarray]:
    out = []
    for i in range(n):
        img = np.full((120, 160, 3), 40, np.uint8)
        cv2.rectangle(img, (10 + 10 * i, 30), (50 + 10 * i, 70), (255, 255, 255), -1)
        out.append(img)
    return out


def test_file_recording_video(tmp_path) -> None:
    path = tmp_path / "rec.avi"
    writer = cv2.VideoWriter(str(path), cv2.VideoWriter_fourcc(*"MJPG"), 10.0, (160, 120))
    assert writer.isOpened()
    for f in _frames(5):
        writer.write(f)
    writer.release()
    cam = open_camera(f"file://{path}?id=door")
    with cam:
        first = cam.read()
        assert first.image.shape == (120, 160, 3) and first.image.dtype == np.uint8
        assert first.camera_id == "door" and first.calibration.source == "nominal"
        crop = cam.read((20, 30, 70, 80))
        assert crop.image.shape == (50, 50, 3) and crop.origin_px == (20, 30)
        assert crop.t_s > first.t_s
        for _ in range(3):
            cam.read()
        with pytest.raises(BackendError, match="end of the recording"):
            cam.read()


def test_image_folder_recording(tmp_path) -> None:
    for i, f in enumerate(_frames(3)):
        cv2.imwrite(str(tmp_path / f"{i:03d}.png"), f)
    (tmp_path / "003.png").write_bytes(b"not a png")
    cam = open_camera(f"file://{tmp_path}?fps=5")
    cam.connect()
    frames = [cam.read() for _ in range(3)]
    assert [f.t_s for f in frames] == pytest.approx([0.0, 0.2, 0.4])
    assert int(frames[2].image[50, 45, 0]) == 255
    with pytest.raises(BackendError, match="failed to decode"):
        cam.read()


def test_bad_addresses() -> None:
    with pytest.raises(HardwareError, match="cannot open"):
        open_camera("file:///nonexistent/rec.mp4").connect()
    with pytest.raises(UnknownBackendError, match="known"):
        open_camera("ftp://x/y")
    with pytest.raises(BackendError, match="not connected"):
        open_camera("file:///nonexistent/rec.mp4").read()
