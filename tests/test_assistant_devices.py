"""The assistant on devices chosen by address: a Crazyflie (cflib's UDP link to an emulated firmware), a Marlin
ground station (G-code over a TCP serial bridge to an emulated board) and ceiling cameras (image folders the test
renders, read through OpenCV), with the ArUco localiser on those cameras streaming the drone's position.

What is checked: the deployment opens every device (the drone connects only once the cameras' fixes have settled
its estimator), questions about the system are answered from the real drivers' state, the simulator-only baseline
is refused, and closing the session disarms the drone.
"""

from __future__ import annotations

import time
from pathlib import Path

import cv2
import pytest

pytest.importorskip("cflib")
pytest.importorskip("serial")

from flexifly.assistant.session import DeploymentConfig
from flexifly.cameras.render import DronePose
from flexifly.cameras.sim import SimScene
from flexifly.errors import ConfigError
from flexifly.sim.session import open_session
from flexifly.world.world import World
from test_drone_crazyflie import EmulatedCrazyflie
from test_drone_station import EmulatedMarlin


def record_cameras(world: World, pad: tuple[float, float, float], folder: Path) -> list[str]:
    """Frames of every ceiling camera with the drone standing on its pad, saved as PNG (a recording)."""
    scene = SimScene(world, t_s=0.0, drone=DronePose(pad[0], pad[1], pad[2], 0.0), seed=1)
    addresses = []
    for cam in scene.cameras():
        cam.connect()
        out = folder / cam.id
        out.mkdir(parents=True)
        for i in range(3):
            cv2.imwrite(str(out / f"{i:03d}.png"), cam.read().image)
        cam.close()
        addresses.append(f"file://{out}?id={cam.id}&loop=1&fps=15")
    return addresses


def test_a_session_on_devices_answers_about_them_and_disarms_on_close(tmp_path: Path) -> None:
    world = World.load("office")
    st = world.scenario.station
    pad = (st.at[0], st.at[1], st.pad_height_m)
    cameras = record_cameras(world, pad, tmp_path)
    emu = EmulatedCrazyflie(start=pad, vbat_v=15.6)
    emu.var_growth_m2_s = (
        0.01  # a settled filter's process noise: 15 Hz camera fixes keep it well under (10 cm)²
    )
    board = EmulatedMarlin(drone=None, slots=list(st.slots), corrupt_line=None)  # type: ignore[arg-type]
    config = DeploymentConfig(
        drone=emu.uri,
        ground_station=f"serial://127.0.0.1:{board.port}",
        cameras=tuple(cameras),
        vlm="ollama://127.0.0.1:9/llava",  # real models are required on devices; none is called here
        detector="hf:///models/owlv2-base",
    )
    try:
        session = open_session("office", config=config)
        try:
            assert not session.space.simulated
            assert emu.params["stabilizer.estimator"] == 2 and len(emu.extpos) > 5  # fixes from the cameras
            x, y, _z, *_ = emu.extpos[-1]
            assert abs(x - pad[0]) < 0.1 and abs(y - pad[1]) < 0.1  # the ArUco localiser found it on the pad
            assert board.log[:2] == ["G28", "G90"]  # the station homed
            state = session.state()
            assert state.drone.battery_v == pytest.approx(15.6, abs=1e-3) and not state.drone.flying
            assert state.station_slots == list(st.slots)
            battery = session.ask("how much battery is left?")
            assert battery.status == "answered" and "(15.60 V)" in battery.answer
            modules = session.ask("what sensors do you have?").answer
            assert "temperature & moisture" in modules and "light" in modules
            assert "docked on the ground station" in session.ask("where is the drone?").answer
            refused = session.ask("where is the warmest place to sit?", system="sensor")
            assert refused.status == "failed" and "only in the simulator" in refused.answer
        finally:
            session.close()
        deadline = time.monotonic() + 2.0
        while (not emu.arming or emu.arming[-1]) and time.monotonic() < deadline:
            time.sleep(0.02)
        assert emu.arming and emu.arming[-1] is False  # disarmed on close
        assert not session.space.station.link.port.is_open  # the station's serial port is released
    finally:
        emu.close()


def test_devices_need_a_pose_for_every_camera(tmp_path: Path) -> None:
    config = DeploymentConfig(
        drone="udp://127.0.0.1:9",
        ground_station="serial://127.0.0.1:9",
        cameras=("file:///nowhere",),  # neither ?id= of a floor-plan mount nor ?calib=
        vlm="ollama://127.0.0.1:9/llava",
        detector="hf:///models/owlv2-base",
    )
    with pytest.raises(ConfigError, match=r"add \?id=<one of cam"):
        open_session("office", config=config)
