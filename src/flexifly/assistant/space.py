"""What the assistant drives: a floor plan and device handles, never the simulated world.

:class:`Space` is the assistant's view of a deployment: the floor plan (:class:`~flexifly.world.plan.FloorPlan`:
rooms, furniture and fixed appliances, cameras, station, no-fly zones), the ceiling cameras, the drone, the ground
station and its pad, and on the simulator a :class:`SimChannel` (the label layers simulated models read, the sensor
baseline's static sensors, the simulator's own picture of the space). :class:`DeviceSpace` opens real devices (a
Crazyflie by ``radio://``, a Marlin ground station by ``serial://``, OpenCV cameras by ``rtsp://``, ``/dev/videoN``
or ``file://``) on the deployment's floor plan and localises the drone with the ArUco localiser on those cameras.
The simulated space is built where the simulator is wired up (:mod:`flexifly.sim.space`, used by the CLI, the
benchmarks and the web service): the simulated devices read the world behind their interfaces, the assistant gets
the plan and the handles (the information barrier, docs/architecture.md).
"""

from __future__ import annotations

import contextlib
import threading
from abc import ABC, abstractmethod
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any, Protocol

import numpy as np
from numpy.typing import NDArray

from flexifly.cameras.base import Calibration, Camera, Frame, open_camera
from flexifly.cameras.base import LabelLayer as CameraLabels
from flexifly.drone.base import CameraView, Drone, PadPose
from flexifly.drone.station.base import GroundStation, rack_slots
from flexifly.errors import ConfigError, FlexiFlyError
from flexifly.models.vision import LabelLayer
from flexifly.pixels import BoxPx
from flexifly.registry import Address
from flexifly.world.plan import FloorPlan
from flexifly.world.quantities import Quantity


class StaticSensors(Protocol):
    """A static sensor network's readings of one quantity at its fixed points (the sensor baseline's grid)."""

    def read(self, t_s: float) -> NDArray[np.float64]:
        """One reading per sensor point at simulated time ``t_s`` (the quantity's unit)."""
        ...


@dataclass(frozen=True)
class SceneMarks:
    """What the simulator's picture shows beyond the floor plan, for the person watching a simulation (a
    deployment has none): people (name, posture, x, y), sources (kind, x, y) and objects (class, x, y) in metres,
    world frame, and the scene's start time ("14:00")."""

    people: tuple[tuple[str, str, float, float], ...] = ()
    sources: tuple[tuple[str, float, float], ...] = ()
    objects: tuple[tuple[str, float, float], ...] = ()
    start_time: str | None = None


class SimChannel(ABC):
    """What only the simulator has, behind one interface: the label layer simulated models read (real cameras have
    none), the sensor baseline's static sensors, the shared-render key of the simulated cameras and the simulator's
    picture of the space. The assistant hands these to models and baselines; it never reads the world through them."""

    @abstractmethod
    def label_names(self, layer: CameraLabels) -> dict[int, str]:
        """What a simulated model may call each label of a camera label layer."""

    @abstractmethod
    def closeup_labels(self, view: CameraView) -> LabelLayer | None:
        """The label layer of the close-up the drone's camera module took at ``view`` (simulated models read it)."""

    @abstractmethod
    def static_sensors(self, quantity: Quantity, points_m: NDArray[np.float64], seed: int) -> StaticSensors:
        """Static sensors of ``quantity`` at ``points_m`` (n x 3, m), with the drone modules' parts' noise."""

    @abstractmethod
    def shared_frame_s(self) -> float | None:
        """The simulated time (s) of the ceiling cameras' frames when several systems may share their render (the
        drone is out of view), else None."""

    @abstractmethod
    def plan_image(self, t_s: float, annotate: bool = True) -> NDArray[np.uint8]:
        """The simulator's top-down picture of the space at ``t_s`` (BGR; for the person watching a simulation);
        ``annotate`` False: the shapes alone (no text, cameras or legend column)."""

    @abstractmethod
    def scene_marks(self, t_s: float) -> SceneMarks:
        """What :meth:`plan_image` shows beyond the floor plan at ``t_s``, for a picture that writes its own names."""


class Space(Protocol):
    """What the assistant drives: the floor plan, ceiling cameras, drone, ground station and its pad (read-only
    members, so that a space may hold the simulated kinds of each); ``sim`` the simulator's channel (None on
    devices)."""

    @property
    def plan(self) -> FloorPlan: ...
    @property
    def cameras(self) -> Sequence[Camera]: ...
    @property
    def drone(self) -> Drone: ...
    @property
    def station(self) -> GroundStation: ...
    @property
    def pad(self) -> PadPose: ...
    @property
    def sim(self) -> SimChannel | None: ...

    @property
    def no_fly(self) -> list[tuple[float, float, float, float]]: ...

    @property
    def simulated(self) -> bool: ...

    def closeup_labels(self, view: CameraView) -> LabelLayer | None: ...

    def close(self) -> None: ...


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

    plan: FloorPlan
    cameras: list[Any]
    drone: Drone
    station: GroundStation
    pad: PadPose

    @classmethod
    def build(cls, plan: FloorPlan, devices: Devices) -> DeviceSpace:
        """Open the cameras, the ground station and the drone (connecting it: the cameras must see its plate)."""
        from flexifly.cameras.localize import ArucoLocalizer
        from flexifly.drone import DRONES
        from flexifly.drone.station import STATIONS

        if plan.station is None:
            raise ConfigError(f"the floor plan '{plan.name}' has no ground station: say where its pad is")
        if not devices.cameras:
            raise ConfigError("a deployment on devices needs its ceiling cameras (cameras: [address, ...])")
        st = plan.station
        pad = PadPose(st.at[0], st.at[1], st.pad_height_m, 0.0)
        cameras = [SharedCamera(_open_camera(address, plan)) for address in devices.cameras]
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
        return cls(plan, cameras, drone, station, pad)

    @property
    def sim(self) -> SimChannel | None:
        """Devices have no simulator channel."""
        return None

    @property
    def no_fly(self) -> list[tuple[float, float, float, float]]:
        return [z.box for z in self.plan.no_fly]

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


def _open_camera(address: str, plan: FloorPlan) -> Camera:
    """A camera by address, calibrated by its ``?calib=`` file or the floor plan's mount its ``?id=`` names."""
    a = Address.parse(address)
    cid = a.query.get("id")
    if "calib" in a.query:
        return open_camera(a, camera_id=cid)
    mounts = {m.id: m for m in plan.cameras}
    if cid is None or cid not in mounts:
        raise ConfigError(
            f"camera '{address}': add ?id=<one of {', '.join(sorted(mounts)) or 'the floor plan mounts'}> or "
            "?calib=<file from flexifly cameras calibrate>, so its pose on the floor plan is known"
        )
    return open_camera(a, camera_id=cid, calibration=Calibration.from_mount(mounts[cid]))
