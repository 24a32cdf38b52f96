"""The simulated space: the simulated devices built on one world, handed to the assistant as a floor plan and
device handles.

The simulated drone is localised by the camera-localisation error model measured by ``flexifly bench
localization`` (median 2-D error a few cm inside the cameras' coverage, lost outside it), so missions run far faster
than if every control step rendered four camera frames; the close-up camera module renders with the ceiling
cameras' renderer. :class:`WorldChannel` is the simulator's side of :class:`~flexifly.assistant.space.SimChannel`:
it alone holds the world the devices read.
"""

from __future__ import annotations

import zlib
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from flexifly.assistant.space import Devices, DeviceSpace, SceneMarks, SimChannel, Space, StaticSensors
from flexifly.cameras.base import Calibration
from flexifly.cameras.base import LabelLayer as CameraLabels
from flexifly.cameras.render import CameraRenderer, DronePose
from flexifly.cameras.sim import SimCamera, SimScene
from flexifly.drone.base import CameraView, PadPose
from flexifly.drone.clock import SimClock
from flexifly.drone.params import SENSOR_PARTS
from flexifly.drone.sensors import UnitError
from flexifly.drone.sim import SimDrone
from flexifly.drone.station.base import SlotContent, rack_slots
from flexifly.drone.station.reference import SimReference
from flexifly.drone.station.sim import SimStation
from flexifly.errors import ConfigError
from flexifly.models.vision import LabelLayer
from flexifly.world.geometry import footprint_m
from flexifly.world.model import CameraMount
from flexifly.world.plan import FloorPlan
from flexifly.world.quantities import Quantity
from flexifly.world.render import render_plan
from flexifly.world.world import World

#: payload each actuator slot of a simulated rack is loaded with (the seed's deployment refilled snacks by hand)
DEFAULT_PAYLOADS = ("medicine", "snack", "poison")


def sim_label_names(layer: CameraLabels, world: World) -> dict[int, str]:
    """What a simulated model may call each label: furniture kind, object class, 'person waving' for waving people,
    'ground station'."""
    people = {p.id: p for p in world.scenario.people}
    names: dict[int, str] = {}
    for lid, info in layer.info.items():
        if info.kind == "person":
            person = people.get(info.id)
            names[lid] = "person waving" if person is not None and person.posture == "waving" else "person"
        elif info.kind == "station":  # its label's class is the pad type ("grooved"), not what one calls it
            names[lid] = "ground station"
        else:
            names[lid] = info.cls.replace("_", " ")
    return names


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


#: the grid's stream in the kit's unit seed (the drone's modules use their module ids there)
GRID_UNITS_STREAM = 0x6772_6964


class GridSensors:
    """Static sensors on the simulated world's fields: each a unit of the same part as the drone's module for the
    quantity, with that unit's fixed accuracy error (:class:`~flexifly.drone.sensors.UnitError`, the datasheet's
    accuracy and drift) drawn from the world's ``unit_seed`` (the kit: the same units in every trial of a benchmark
    run) and the grid position, and the part's repeatability as noise. Powered for long: no warm-up, no lag."""

    def __init__(self, world: World, quantity: Quantity, points_m: NDArray[np.float64], seed: int) -> None:
        self.world = world
        self.quantity = quantity
        self.points_m = points_m
        self.rng = np.random.default_rng(seed)
        part = next(p for parts in SENSOR_PARTS.values() for p in parts if p.quantity is quantity)
        self.noise = float(part.noise_sigma)
        channel = zlib.crc32(part.part.encode())
        self.units = [
            UnitError.draw(
                part.accuracy, np.random.default_rng([world.unit_seed, GRID_UNITS_STREAM, channel, k])
            )
            for k in range(len(points_m))
        ]

    def read(self, t_s: float) -> NDArray[np.float64]:
        """Each sensor's reading at ``t_s``: the true value, its unit's error, the part's noise."""
        v = self.world.sample(self.quantity, self.points_m, t_s)
        error = np.array([u.error(float(x), t_s / 3600.0) for u, x in zip(self.units, v, strict=True)])
        return v + error + self.rng.normal(0.0, self.noise, len(v))


class WorldChannel(SimChannel):
    """The simulator's channel on one world: label names, close-up labels, static sensors, the render key."""

    def __init__(self, world: World, scene: SimScene, closeups: CloseUps) -> None:
        self._world = world
        self._scene = scene
        self._closeups = closeups

    def label_names(self, layer: CameraLabels) -> dict[int, str]:
        return sim_label_names(layer, self._world)

    def closeup_labels(self, view: CameraView) -> LabelLayer | None:
        return self._closeups.labels_for(view)

    def static_sensors(self, quantity: Quantity, points_m: NDArray[np.float64], seed: int) -> StaticSensors:
        return GridSensors(self._world, quantity, points_m, seed)

    def shared_frame_s(self) -> float | None:
        if self._scene.drone_pose() is not None:
            return None  # the drone is in view: this frame is this system's own, not shared
        return round(float(self._scene.now()), 6)

    def plan_image(self, t_s: float, annotate: bool = True) -> NDArray[np.uint8]:
        return render_plan(self._world, t_s=t_s, annotate=annotate)

    def scene_marks(self, t_s: float) -> SceneMarks:
        w = self._world
        sc = w.scenario
        sources = []
        for s in sc.sources:  # an object's source is drawn at its object (named by it)
            if s.at is not None and not s.on_object:
                sources.append((s.kind, float(s.at[0]), float(s.at[1])))
        return SceneMarks(
            people=tuple((p.id, p.posture, float(p.at[0]), float(p.at[1])) for p in sc.people),
            sources=tuple(sources),
            objects=tuple((o.cls, float(o.at[0]), float(o.at[1])) for o in w.objects_at(t_s)),
            start_time=str(sc.start_time),
        )


@dataclass
class SimSpace:
    """Everything the assistant drives on the simulator: the floor plan, the simulated devices and the channel."""

    plan: FloorPlan
    cameras: list[SimCamera]
    drone: SimDrone
    station: SimStation
    pad: PadPose
    sim: WorldChannel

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
        reference = SimReference(
            world.fields,
            (pad.x_m, pad.y_m, pad.z_m - drone.params.downwash.sensor_below_m),  # the docked module's inlet
            drone.clock.now_s,
            unit_seed=world.unit_seed,  # the kit's reference units, like its modules
            seed=seed + 19,
        )
        station = SimStation(pad, st.pad, slots, seed=seed + 17, reference=reference)
        scene = SimScene(world, seed=seed, clock=drone.clock.now_s, drone_source=lambda: _drone_pose(drone))
        cameras = scene.cameras()
        channel = WorldChannel(world, scene, closeups)
        return cls(FloorPlan.from_scenario(sc), cameras, drone, station, pad, channel)

    @property
    def no_fly(self) -> list[tuple[float, float, float, float]]:
        """The floor plan's no-fly rectangles (x0, y0, x1, y1 m)."""
        return [z.box for z in self.plan.no_fly]

    @property
    def simulated(self) -> bool:
        return True

    def closeup_labels(self, view: CameraView) -> LabelLayer | None:
        """The simulator's label layer of a close-up (what simulated models read)."""
        return self.sim.closeup_labels(view)

    def close(self) -> None:
        """Nothing to release in the simulator."""


def build_space(world: World, devices: Devices | None, seed: int = 0, pace: float = 0.0) -> Space:
    """The simulator on ``world`` (no devices), else the devices on ``world``'s floor plan (the deployment's YAML,
    of which only the plan is read)."""
    if devices is None:
        return SimSpace.build(world, seed, pace=pace)
    return DeviceSpace.build(FloorPlan.from_scenario(world.scenario), devices)


def _drone_pose(drone: SimDrone) -> DronePose | None:
    p = drone.true_pose()
    return DronePose(p.x_m, p.y_m, p.z_m, p.yaw_deg) if drone.flying else None
