"""A deployment assembled from its parts: the built-in simulated space (default) or devices chosen by address.

:class:`Space` is what the assistant drives: the floor plan (``world.scenario``), ceiling cameras, drone, ground
station and its pad. :class:`SimSpace` builds all of them in the simulator: the simulated drone is localised by the
camera-localisation error model measured by ``flexifly bench localization`` (median 2-D error a few cm inside the
cameras' coverage, lost outside it), so missions run far faster than if every control step rendered four camera
frames; the close-up camera module renders with the ceiling cameras' renderer. :class:`DeviceSpace` opens real
ones (a Crazyflie by ``radio://``, a Marlin ground station by ``serial://``, OpenCV cameras by ``rtsp://``,
``/dev/videoN`` or ``file://``) and localises the drone with the ArUco localiser on those cameras; the floor plan
is the deployment's own scenario YAML (its fields are the simulator's and are never read on devices).
"""

from __future__ import annotations

import contextlib
import threading
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any, Protocol

import numpy as np
from numpy.typing import NDArray

from flexifly.cameras.base import Calibration, Camera, Frame, open_camera
from flexifly.cameras.base import LabelLayer as CameraLabels
from flexifly.cameras.render import CameraRenderer, DronePose
from flexifly.cameras.sim import SimCamera, SimScene
from flexifly.drone.base import CameraView, Drone, PadPose
from flexifly.drone.clock import SimClock
from flexifly.drone.sim import SimDrone
from flexifly.drone.station.base import GroundStation, SlotContent, rack_slots
from flexifly.drone.station.sim import SimStation
from flexifly.errors import ConfigError, FlexiFlyError
from flexifly.models.vision import LabelLayer
from flexifly.pixels import BoxPx
from flexifly.registry import Address
from flexifly.world.geometry import footprint_m
from flexifly.world.model import CameraMount
from flexifly.world.world import World

#: payload each actuator slot of a simulated rack is loaded with (the seed's deployment refilled snacks by hand)
DEFAULT_PAYLOADS = ("medicine", "snack", "poison")


class CloseUps:
    """Renders the camera module's downward view with the ceiling cameras' renderer, keeping each frame's labels
    so that simulated models can read them (real cameras have none)."""

    def __init__(self, world: World, seed: int = 0) -> None:
        self.world = world
        self.seed = seed
        self._labels: dict[tuple[float, float, float], LabelLayer] = {}
        self._frames = 0

    def __call__(self, view: CameraView) -> NDArray[np.uint8]:
        z = min(max(view.z_m, 0.2), self.world.scenario.ceiling_m - 0.01)
        mount = CameraMount(
            id="closeup",
            at=(view.x_m, view.y_m, z),
            yaw_deg=view.yaw_deg,
            pitch_deg=-90.0,
            hfov_deg=view.hfov_deg,
            resolution=(view.width_px, view.height_px),
        )
        renderer = CameraRenderer(
            self.world,
            Calibration.from_mount(mount),
            seed=self.seed * 31 + self._frames,
            texture_seed=self.seed,  # the ceiling cameras' texture of the same surfaces
        )
        image, labels, info, _ = renderer.render(view.t_s, None, None, self._frames, True)
        self._frames += 1
        from flexifly.assistant.perception import sim_label_names

        if labels is not None:
            layer = CameraLabels(labels, info)
            self._labels[(view.t_s, view.x_m, view.y_m)] = LabelLayer(
                labels, sim_label_names(layer, self.world)
            )
        return np.ascontiguousarray(image[:, :, ::-1])  # RGB

    def labels_for(self, view: CameraView) -> LabelLayer | None:
        """The label layer of the close-up rendered for ``view`` (by the true pose at that time), if any."""
        for (t, _, _), layer in self._labels.items():
            if abs(t - view.t_s) < 1e-6:
                return layer
        return None


class Space(Protocol):
    """What the assistant drives: the floor plan, ceiling cameras, drone, ground station and its pad (read-only
    members, so that a space may hold the simulated kinds of each)."""

    @property
    def world(self) -> World: ...
    @property
    def cameras(self) -> Sequence[Camera]: ...
    @property
    def drone(self) -> Drone: ...
    @property
    def station(self) -> GroundStation: ...
    @property
    def pad(self) -> PadPose: ...

    @property
    def no_fly(self) -> list[tuple[float, float, float, float]]: ...

    @property
    def simulated(self) -> bool: ...

    def closeup_labels(self, view: CameraView) -> LabelLayer | None: ...

    def close(self) -> None: ...


@dataclass
class SimSpace:
    """Everything the assistant drives on the simulator, built from one world and one seed."""

    world: World
    scene: SimScene
    cameras: list[SimCamera]
    drone: SimDrone
    station: SimStation
    closeups: CloseUps
    pad: PadPose

    @classmethod
    def build(cls, world: World, seed: int = 0, t0_s: float = 0.0, pace: float = 0.0) -> SimSpace:
        """Assemble the simulated devices on ``world``; simulated time starts at ``t0_s`` (it never runs back) and
        runs ``pace`` simulated seconds per wall-clock second (0: as fast as possible)."""
        sc = world.scenario
        if sc.station is None:
            raise ConfigError(
                f"scenario '{sc.name}' has no ground station; the drone needs one to start from"
            )
        if not sc.cameras:
            raise ConfigError(f"scenario '{sc.name}' has no cameras")
        st = sc.station
        pad = PadPose(st.at[0], st.at[1], st.pad_height_m, 0.0)
        payloads = iter(DEFAULT_PAYLOADS * 4)  # actuators the floor plan does not say the load of
        slots = [
            SlotContent(c.module, next(payloads)) if c.module == "actuator" and c.payload is None else c
            for c in rack_slots(st.slots)
        ]
        closeups = CloseUps(world, seed)
        coverage = []
        for cam in sc.cameras:
            fp = footprint_m(cam, 1.0)
            if np.isfinite(fp).all():
                coverage.append(
                    (
                        float(fp[:, 0].min()),
                        float(fp[:, 1].min()),
                        float(fp[:, 0].max()),
                        float(fp[:, 1].max()),
                    )
                )
        drone = SimDrone(
            pad,
            world.fields,
            clock=SimClock(t0_s, pace),
            coverage=coverage or None,
            renderer=closeups,
            seed=seed,
            unit_seed=world.unit_seed,  # the kit's sensor units (one kit for a benchmark run's trials)
        )
        station = SimStation(pad, st.pad, slots, seed=seed + 17)
        scene = SimScene(world, seed=seed, clock=drone.clock.now_s, drone_source=lambda: _drone_pose(drone))
        cameras = scene.cameras()
        return cls(world, scene, cameras, drone, station, closeups, pad)

    @property
    def no_fly(self) -> list[tuple[float, float, float, float]]:
        """The scenario's no-fly rectangles (x0, y0, x1, y1 m)."""
        return [z.box for z in self.world.scenario.no_fly]

    @property
    def simulated(self) -> bool:
        return True

    def closeup_labels(self, view: CameraView) -> LabelLayer | None:
        """The simulator's label layer of a close-up (what simulated models read)."""
        return self.closeups.labels_for(view)

    def close(self) -> None:
        """Nothing to release in the simulator."""


class SharedCamera(Camera):
    """A camera read by two threads (the drone's localiser at ~15 Hz and the assistant's snapshots): one read at a
    time, as OpenCV captures are not thread-safe."""

    def __init__(self, camera: Camera) -> None:
        self.inner = camera
        self.id = camera.id
        self._lock = threading.Lock()
        self._connected = False

    @property
    def calibration(self) -> Calibration:
        """The inner camera's (one calibration for both readers)."""
        return self.inner.calibration

    @calibration.setter
    def calibration(self, value: Calibration) -> None:
        self.inner.calibration = value

    def connect(self) -> None:
        """Connect once (the space opens its cameras; perception asks again)."""
        with self._lock:
            if not self._connected:
                self.inner.connect()
                self._connected = True

    def read(self, roi: BoxPx | None = None) -> Frame:
        with self._lock:
            return self.inner.read(roi)

    def close(self) -> None:
        with self._lock:
            self.inner.close()
            self._connected = False


@dataclass(frozen=True)
class Devices:
    """Where a deployment's devices are (addresses): ``drone`` ``radio://``/``udp://``, ``ground_station``
    ``serial://``, ``cameras`` (each with ``?id=`` naming a camera mount of the floor plan, or ``?calib=`` a
    calibration file from ``flexifly cameras calibrate``), ``carrier`` the Pi board (``tcp://HOST:PORT``) or None
    for a drone without one."""

    drone: str
    ground_station: str
    cameras: tuple[str, ...]
    carrier: str | None = None


@dataclass
class DeviceSpace:
    """Real devices (or any non-simulated backends) on a floor plan; :meth:`close` lands and releases them."""

    world: World
    cameras: list[Any]
    drone: Drone
    station: GroundStation
    pad: PadPose

    @classmethod
    def build(cls, world: World, devices: Devices) -> DeviceSpace:
        """Open the cameras, the ground station and the drone (connecting it: the cameras must see its plate)."""
        from flexifly.cameras.localize import ArucoLocalizer
        from flexifly.drone import DRONES
        from flexifly.drone.station import STATIONS

        sc = world.scenario
        if sc.station is None:
            raise ConfigError(f"the floor plan '{sc.name}' has no ground station: say where its pad is")
        if not devices.cameras:
            raise ConfigError("a deployment on devices needs its ceiling cameras (cameras: [address, ...])")
        st = sc.station
        pad = PadPose(st.at[0], st.at[1], st.pad_height_m, 0.0)
        cameras = [SharedCamera(_open_camera(address, world)) for address in devices.cameras]
        opened: list[Any] = []
        try:
            for cam in cameras:
                cam.connect()
                opened.append(cam)
            slots = rack_slots(st.slots)  # "actuator:medicine": what the hatch holds
            station = STATIONS.create(devices.ground_station, pad=pad, pad_kind=st.pad, slots=slots)
            opened.append(station)
            kwargs: dict[str, Any] = {"localizer": ArucoLocalizer(cameras)}
            if devices.carrier:
                kwargs["carrier"] = devices.carrier
            drone = DRONES.create(devices.drone, **kwargs)
            drone.connect()
        except BaseException:
            for part in reversed(opened):
                _close_quietly(part)
            raise
        return cls(world, cameras, drone, station, pad)

    @property
    def no_fly(self) -> list[tuple[float, float, float, float]]:
        return [z.box for z in self.world.scenario.no_fly]

    @property
    def simulated(self) -> bool:
        return False

    def closeup_labels(self, view: CameraView) -> LabelLayer | None:
        """Real close-ups carry no label layer."""
        return None

    def close(self) -> None:
        """Land and disarm the drone (its driver's disconnect), then release the station and the cameras."""
        for part in (self.drone, self.station, *self.cameras):
            _close_quietly(part)


def _close_quietly(part: Any) -> None:
    """Release one device; a failure to release is not worth losing the others (each driver lands first)."""
    for name in ("disconnect", "close"):
        method = getattr(part, name, None)
        if callable(method):
            with contextlib.suppress(FlexiFlyError, OSError):
                method()
            return


def _open_camera(address: str, world: World) -> Camera:
    """A camera by address, calibrated by its ``?calib=`` file or the floor plan's mount its ``?id=`` names."""
    a = Address.parse(address)
    cid = a.query.get("id")
    if "calib" in a.query:
        return open_camera(a, camera_id=cid)
    mounts = {m.id: m for m in world.scenario.cameras}
    if cid is None or cid not in mounts:
        raise ConfigError(
            f"camera '{address}': add ?id=<one of {', '.join(sorted(mounts)) or 'the floor plan mounts'}> or "
            "?calib=<file from flexifly cameras calibrate>, so its pose on the floor plan is known"
        )
    return open_camera(a, camera_id=cid, calibration=Calibration.from_mount(mounts[cid]))


def build_space(world: World, devices: Devices | None, seed: int = 0, pace: float = 0.0) -> Space:
    """The simulator on ``world`` (no devices), else the devices on ``world``'s floor plan."""
    if devices is None:
        return SimSpace.build(world, seed, pace=pace)
    return DeviceSpace.build(world, devices)


def _drone_pose(drone: SimDrone) -> DronePose | None:
    p = drone.true_pose()
    return DronePose(p.x_m, p.y_m, p.z_m, p.yaw_deg) if drone.flying else None
