"""A deployment assembled from its parts: the built-in simulated space (default) with cameras, drone and station.

The simulated drone is localised by the camera-localisation error model measured by ``flexifly bench localization``
(median 2-D error a few cm inside the cameras' coverage, lost outside it), so missions run far faster than if every
control step rendered four camera frames; the close-up camera module renders with the ceiling cameras' renderer.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from flexifly.cameras.base import Calibration
from flexifly.cameras.base import LabelLayer as CameraLabels
from flexifly.cameras.render import CameraRenderer, DronePose
from flexifly.cameras.sim import SimCamera, SimScene
from flexifly.drone.base import CameraView, PadPose
from flexifly.drone.clock import SimClock
from flexifly.drone.sim import SimDrone
from flexifly.drone.station.base import SlotContent
from flexifly.drone.station.sim import SimStation
from flexifly.errors import ConfigError
from flexifly.models.vision import LabelLayer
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
            self.world, Calibration.from_mount(mount), seed=self.seed * 31 + self._frames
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
        payloads = iter(DEFAULT_PAYLOADS * 4)
        slots = [
            SlotContent(name, next(payloads) if name == "actuator" else None) if name else SlotContent()
            for name in st.slots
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
        )
        station = SimStation(pad, st.pad, slots, seed=seed + 17)
        scene = SimScene(world, seed=seed, clock=drone.clock.now_s, drone_source=lambda: _drone_pose(drone))
        cameras = scene.cameras()
        return cls(world, scene, cameras, drone, station, closeups, pad)

    @property
    def no_fly(self) -> list[tuple[float, float, float, float]]:
        """The scenario's no-fly rectangles (x0, y0, x1, y1 m)."""
        return [z.box for z in self.world.scenario.no_fly]


def _drone_pose(drone: SimDrone) -> DronePose | None:
    p = drone.true_pose()
    return DronePose(p.x_m, p.y_m, p.z_m, p.yaw_deg) if drone.flying else None
