"""Simulated magnetic connector and carrier board: what is attached, its sensors, camera and payload hatch."""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np

from flexifly.drone.base import CameraView, CloseUpImage, CloseUpRenderer, DropReport, Pose
from flexifly.drone.clock import Clock
from flexifly.drone.modules import ModuleKind, ModuleSpec
from flexifly.drone.params import GRAVITY_M_S2, SENSOR_PARTS, SimParams
from flexifly.drone.sensors import Reading, Series, SimSensor
from flexifly.errors import HardwareError
from flexifly.world.quantities import FieldSampler, Quantity


class MagneticConnector:
    """The drone's magnetic pogo connector: holds at most one module; seated only if the pins aligned."""

    def __init__(self) -> None:
        self.module: ModuleSpec | None = None
        self.seated = False
        self.payload: str | None = None

    def attach(
        self, module: ModuleSpec, misalignment_mm: float, capture_mm: float, payload: str | None
    ) -> bool:
        """Bring ``module`` up to the connector: the magnets pull it in when ``misalignment_mm <= capture_mm``."""
        if self.module is not None:
            raise HardwareError(f"connector already holds '{self.module.name}'")
        self.module = module
        self.payload = payload if module.kind is ModuleKind.ACTUATOR else None
        self.seated = misalignment_mm <= capture_mm
        return self.seated

    def detach(self) -> tuple[ModuleSpec | None, str | None]:
        module, payload = self.module, self.payload
        self.module, self.payload, self.seated = None, None, False
        return module, payload


class SimCarrier:
    """Carrier board of the simulated drone; :meth:`step` is called by the drone every simulation step."""

    def __init__(
        self,
        connector: MagneticConnector,
        clock: Clock,
        params: SimParams,
        rng: np.random.Generator,
        truth: Callable[[], Pose],
        estimate: Callable[[], Pose],
        velocity: Callable[[], tuple[float, float, float]],
        fields: FieldSampler | None = None,
        renderer: CloseUpRenderer | None = None,
        floor_z_m: float = 0.0,
        thrust_accel: Callable[[], tuple[float, float, float]] | None = None,
    ) -> None:
        self.connector = connector
        self.clock = clock
        self.params = params
        self.rng = rng
        self._truth = truth
        self._estimate = estimate
        self._velocity = velocity
        self.fields = fields
        self.renderer = renderer
        self.floor_z_m = floor_z_m
        self._thrust_accel = thrust_accel
        self._sensors: dict[Quantity, SimSensor] = {}
        self._readings: dict[Quantity, list[Reading]] = {}
        self._module_seen: ModuleSpec | None = None
        self._air: dict[Quantity, float] = {}
        self._air_t_s = -1e9
        self._prev_t_s = -1e9  # the previous step's time
        self._next_read_s = -1e9  # earliest time any sensor has a reading due
        dw = params.downwash
        self._ring = tuple(
            (dw.ring_radius_m * math.cos(k * math.pi / 2.0), dw.ring_radius_m * math.sin(k * math.pi / 2.0))
            for k in range(4)
        )
        self.drops_true_xy: list[tuple[float, float]] = []  # where each payload really landed (sim only)

    # -- module lifecycle -------------------------------------------------------------------------------------
    def _sync_module(self) -> None:
        current = self.connector.module if self.connector.seated else None
        if current is self._module_seen:
            return
        self._module_seen = current
        self._sensors.clear()
        self._readings.clear()
        self._air.clear()
        self._next_read_s = -1e9
        if current is None or not current.part:
            return
        now = self.clock.now_s()
        for part in SENSOR_PARTS.get(current.part, ()):
            mq3 = self.params.mq3 if part.part == "MQ-3" else None
            self._sensors[part.quantity] = SimSensor(part, self.rng, now, mq3)
            self._readings[part.quantity] = []

    def attached(self) -> ModuleSpec | None:
        """The module the carrier board sees (seated on the connector), or None."""
        self._sync_module()
        return self._module_seen

    def module_identity(self) -> int | None:
        self._sync_module()
        return self._module_seen.module_id if self._module_seen is not None else None

    # -- sensing ----------------------------------------------------------------------------------------------
    def step(self, motors_on: bool) -> None:
        """Expose the sensors to the air at the module (stirred by the downwash while the motors run).

        Called every simulation step, but work is done only when something can change: the air is sampled every
        ``air_sample_s`` and a sensor's element is brought forward when it has a reading due. Between those
        times the air at the module is held constant, so one first-order update over the whole interval equals
        the per-step updates it replaces (the element is first brought to the previous step with the old air,
        exactly where per-step exposure would have left it).
        """
        self._sync_module()
        if not self._sensors or self.fields is None:
            return
        t = self.clock.now_s()
        dw = self.params.downwash
        air_due = t - self._air_t_s >= dw.air_sample_s or not self._air
        if not air_due and t + 1e-9 < self._next_read_s:
            self._prev_t_s = t
            return
        if air_due:
            for q, sensor in self._sensors.items():
                if (
                    q in self._air
                    and sensor.last_exposed_s is not None
                    and sensor.last_exposed_s < self._prev_t_s
                ):
                    sensor.advance(self._prev_t_s, self._air[q])
            self._sample_air(self.fields, t, motors_on)
        for q, sensor in self._sensors.items():
            reading = sensor.expose(t, self._air[q])
            if reading is not None:
                self._readings[q].append(reading)
        self._prev_t_s = t
        self._next_read_s = min(s.next_read_s for s in self._sensors.values())

    def _sample_air(self, fields: FieldSampler, t: float, motors_on: bool) -> None:
        """The air at the module now: the field below the drone, mixed with the ring the downwash pulls in."""
        self._air_t_s = t
        dw = self.params.downwash
        p = self._truth()
        z = p.z_m - dw.sensor_below_m
        pts = [(p.x_m, p.y_m, z)]
        if motors_on:
            pts.extend((p.x_m + dx, p.y_m + dy, z) for dx, dy in self._ring)
        points = np.asarray(pts, dtype=float)
        for q in self._sensors:
            vals = np.asarray(fields.sample(q, points, t), dtype=float)
            air = float(vals[0])
            if motors_on:
                air = (1.0 - dw.mix_fraction) * air + dw.mix_fraction * float(vals[1:].mean())
            self._air[q] = air

    def _sensor(self, quantity: Quantity) -> SimSensor:
        self._sync_module()
        sensor = self._sensors.get(quantity)
        if sensor is None:
            have = self._module_seen.name if self._module_seen else "no module"
            raise HardwareError(f"the attached module ({have}) does not measure {quantity}")
        return sensor

    def latest(self, quantity: Quantity) -> Reading | None:
        self._sensor(quantity)
        readings = self._readings[quantity]
        return readings[-1] if readings else None

    def series(self, quantity: Quantity, since_s: float | None = None) -> Series:
        sensor = self._sensor(quantity)
        readings = self._readings[quantity]
        if since_s is not None:
            readings = [r for r in readings if r.t_s >= since_s]
        return Series.from_readings(quantity, sensor.part.part, readings)

    def response_time_s(self, quantity: Quantity) -> float:
        return self._sensor(quantity).part.tau_s

    def ready_at_s(self, quantity: Quantity) -> float:
        s = self._sensor(quantity)
        return s.powered_at_s + s.part.warmup_s

    def sensor_period_s(self, quantity: Quantity) -> float:
        return self._sensor(quantity).part.period_s

    # -- camera and hatch ---------------------------------------------------------------------------------------
    def _require(self, kind: ModuleKind) -> ModuleSpec:
        self._sync_module()
        if self._module_seen is None or self._module_seen.kind is not kind:
            have = self._module_seen.name if self._module_seen else "no module"
            raise HardwareError(f"this needs a {kind} module; attached: {have}")
        return self._module_seen

    def capture(self) -> CloseUpImage:
        self._require(ModuleKind.CAMERA)
        if self.renderer is None:
            raise HardwareError("the simulated camera module has no renderer (pass renderer= to the drone)")
        c = self.params.camera
        t = self.clock.now_s()
        true, est = self._truth(), self._estimate()

        def view(p: Pose) -> CameraView:
            return CameraView(
                p.x_m, p.y_m, p.z_m, p.yaw_deg, c.hfov_deg, c.vfov_deg, c.width_px, c.height_px, t
            )

        seen = view(self._tilted(true))
        image = np.asarray(self.renderer(seen), dtype=np.uint8)
        if image.shape != (c.height_px, c.width_px, 3):
            raise HardwareError(
                f"renderer returned shape {image.shape}, expected {(c.height_px, c.width_px, 3)}"
            )
        return CloseUpImage(image=image, view=view(est), seen=seen)

    def _tilted(self, true: Pose) -> Pose:
        """Where a nadir camera at ``true`` effectively looks from when the drone is tilted: the body (and the
        camera fixed under it) leans along its thrust, so the optical axis points away from the acceleration and
        the footprint slides by height x tan(tilt) (small-angle: the view is shifted, not made oblique)."""
        if self._thrust_accel is None:
            return true
        ax, ay, az = self._thrust_accel()
        h = max(true.z_m - self.floor_z_m, 0.0)
        k = h / max(GRAVITY_M_S2 + az, 1.0)
        return Pose(true.x_m - k * ax, true.y_m - k * ay, true.z_m, true.yaw_deg, true.t_s)

    @property
    def payload(self) -> str | None:
        return self.connector.payload if self.connector.seated else None

    def load_payload(self, payload: str) -> None:
        """Put ``payload`` in the hatch (what a station that cannot hand it over with the module records)."""
        self._require(ModuleKind.ACTUATOR)
        self.connector.payload = payload

    def drop_payload(self) -> DropReport:
        """Open the hatch: the payload falls from the true position, carried by the drone's velocity and drift."""
        self._require(ModuleKind.ACTUATOR)
        if self.connector.payload is None:
            raise HardwareError("the payload hatch is empty")
        payload = self.connector.payload
        self.connector.payload = None
        true = self._truth()
        vx, vy, _ = self._velocity()
        h = max(true.z_m - self.floor_z_m, 0.0)
        t_fall = math.sqrt(2.0 * h / GRAVITY_M_S2)
        sigma = self.params.drop.drift_sigma_per_m_fall * h
        x = true.x_m + vx * t_fall + self.rng.normal(0.0, sigma)
        y = true.y_m + vy * t_fall + self.rng.normal(0.0, sigma)
        self.drops_true_xy.append((x, y))
        return DropReport(t_s=self.clock.now_s(), payload=payload, release=self._estimate())
