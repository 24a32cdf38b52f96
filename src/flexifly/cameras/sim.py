"""Simulated ceiling cameras (``sim://camN``): render the world of a :class:`SimScene` from a scenario's mounts.

``sim://cam0`` names a mount of the scene's scenario; without a scene, ``sim://cam0?scenario=office&seed=0`` builds
one on the built-in scenario with no drone. Frames carry the instance-label layer (``Frame.labels``), which only
simulated models may read. The same seed, time and drone pose give the same pixels.
"""

from __future__ import annotations

import threading
from collections import OrderedDict
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field

from flexifly import diskcache
from flexifly.cameras.base import Calibration, Camera, Frame, LabelLayer, PoseLike
from flexifly.cameras.params import DEFAULT_SIM, CameraSimParams
from flexifly.cameras.render import CameraRenderer, DronePose, FloorMarkerLike
from flexifly.errors import BackendError, ConfigError
from flexifly.pixels import BoxPx
from flexifly.registry import Address
from flexifly.world.model import CameraMount
from flexifly.world.world import World

#: renderers of the most recently used worlds, shared by every scene on the same world object (the benchmark runs
#: four systems, each with its own session, on one generated world). A renderer's output is a pure function of its
#: inputs (world, mount, parameters, seed, markers; then time, pose, window and frame index), so sharing it only
#: saves the set-up and the static layer. Renderers refer to their world, so this is a small LRU (not a weak map,
#: whose values would keep their keys alive).
_RENDERERS: OrderedDict[int, tuple[World, dict[tuple, CameraRenderer]]] = OrderedDict()
_RENDERER_WORLDS = 2
_RENDERER_LOCK = threading.Lock()


def shared_renderer(
    world: World,
    mount: CameraMount,
    params: CameraSimParams,
    seed: int,
    floor_markers: Sequence[FloorMarkerLike] = (),
    texture_seed: int | None = None,
) -> CameraRenderer:
    """The renderer of ``mount`` on ``world`` with these parameters, built once per world (``seed``: its sensor
    noise; ``texture_seed``: the scene's surface texture, see :class:`CameraRenderer`)."""
    markers = tuple((m.id, m.x_m, m.y_m, m.size_m, m.yaw_deg) for m in floor_markers)
    key = (mount.model_dump_json(), params, seed, markers, texture_seed)
    with _RENDERER_LOCK:
        entry = _RENDERERS.get(id(world))
        if entry is None or entry[0] is not world:
            entry = (world, {})
            _RENDERERS[id(world)] = entry
            while len(_RENDERERS) > _RENDERER_WORLDS:
                _RENDERERS.popitem(last=False)
        _RENDERERS.move_to_end(id(world))
        renderer = entry[1].get(key)
        if renderer is None:
            renderer = CameraRenderer(
                world,
                Calibration.from_mount(mount),
                params,
                seed=seed,
                floor_markers=floor_markers,
                texture_seed=texture_seed,
                store=diskcache.store("rooms"),  # a ceiling camera: its room layer is kept between runs
            )
            entry[1][key] = renderer
    return renderer


@dataclass
class SimScene:
    """A simulation context the cameras render: the world, the simulated time and the drone's true pose.

    Set ``t_s`` and ``drone`` directly, or give ``clock`` (returns simulated seconds) and ``drone_source`` (returns a
    pose-like object with ``x_m``, ``y_m``, ``z_m``, ``yaw_deg`` or None) to follow a running simulation.
    """

    world: World
    t_s: float = 0.0
    drone: DronePose | None = None
    clock: Callable[[], float] | None = None
    drone_source: Callable[[], PoseLike | None] | None = None
    seed: int = 0
    params: CameraSimParams = field(default_factory=lambda: DEFAULT_SIM)
    floor_markers: Sequence[FloorMarkerLike] = ()

    def now(self) -> float:
        return float(self.clock()) if self.clock is not None else self.t_s

    def drone_pose(self) -> DronePose | None:
        if self.drone_source is not None:
            p = self.drone_source()
            return None if p is None else DronePose.of(p)
        return self.drone

    def mount(self, camera_id: str) -> CameraMount:
        for m in self.world.scenario.cameras:
            if m.id == camera_id:
                return m
        known = ", ".join(m.id for m in self.world.scenario.cameras) or "none"
        raise ConfigError(f"scenario '{self.world.name}' has no camera '{camera_id}'; cameras: {known}")

    def cameras(self) -> list[SimCamera]:
        """One simulated camera per mount of the scenario."""
        return [SimCamera(self, m) for m in self.world.scenario.cameras]


class SimCamera(Camera):
    """A simulated ceiling camera on one mount; ``read(roi)`` renders only the window asked for."""

    def __init__(self, scene: SimScene, mount: CameraMount, calibration: Calibration | None = None) -> None:
        self.scene = scene
        self.mount = mount
        self.id = mount.id
        self.calibration = calibration or Calibration.from_mount(mount)
        self._renderer: CameraRenderer | None = None
        self._frames = 0

    @property
    def renderer(self) -> CameraRenderer:
        if self._renderer is None:
            index = [m.id for m in self.scene.world.scenario.cameras].index(self.id)
            self._renderer = shared_renderer(
                self.scene.world,
                self.mount,
                self.scene.params,
                self.scene.seed * 1009 + index,
                self.scene.floor_markers,
                texture_seed=self.scene.seed,  # one texture per scene: a desk looks the same to every camera
            )
        return self._renderer

    def connect(self) -> None:
        _ = self.renderer

    def read(self, roi: BoxPx | None = None) -> Frame:
        """Render the scene's current time and drone pose."""
        return self.render(self.scene.now(), self.scene.drone_pose(), roi)

    def render(
        self, t_s: float, drone: DronePose | None, roi: BoxPx | None = None, with_labels: bool = True
    ) -> Frame:
        """A frame at simulated time ``t_s`` with the drone at ``drone`` (None: no drone in the air)."""
        if self._renderer is None:
            raise BackendError(f"camera '{self.id}' is not connected; call connect() first")
        image, labels, info, box = self.renderer.render(t_s, drone, roi, self._frames, with_labels)
        self._frames += 1
        layer = LabelLayer(labels, info) if labels is not None else None
        return Frame(
            image=image,
            t_s=t_s,
            camera_id=self.id,
            calibration=self.calibration,
            origin_px=box[:2],
            labels=layer,
        )

    def close(self) -> None:
        self._renderer = None


def create(
    address: Address,
    *,
    scene: SimScene | None = None,
    world: World | None = None,
    seed: int | None = None,
    calibration: Calibration | None = None,
) -> SimCamera:
    """``sim://camN`` on ``scene`` (or a new scene on ``world`` / the ``scenario=`` query, default the office)."""
    camera_id = address.netloc or address.path.strip("/")
    if not camera_id:
        raise ConfigError(f"simulated camera address needs a camera id, e.g. sim://cam0; got {address.raw!r}")
    if scene is None:
        w = world or World.load(address.query.get("scenario", "office"))
        try:
            s = int(address.query.get("seed", "0")) if seed is None else seed
        except ValueError:
            raise ConfigError(f"camera address {address.raw!r}: seed must be an integer") from None
        scene = SimScene(w, seed=s)
    return SimCamera(scene, scene.mount(camera_id), calibration)
