"""The simulated drone (``sim://``): point-mass dynamics, a cascaded controller on the *estimated* position,
disturbances, ground effect near surfaces, and battery drain from the module table.

Mechanisms (parameters in :mod:`flexifly.drone.params`):

- Controller: desired velocity = kp_pos * (target - estimate), clipped to the indoor speed limits; commanded
  acceleration = kp_vel * (desired - measured velocity), clipped to ``max_accel``.
- Estimator: IMU-propagated position, pulled towards each camera fix with time constant ``fusion_tau_s``
  (a complementary filter standing in for the Crazyflie's Kalman filter fed with ``extpos``). Without fixes it dead
  reckons with a drifting IMU velocity bias; after ``lost_after_s`` a ``LOST_LOCALISATION`` event fires.
- Disturbances: an OU gust acceleration; near a surface, ground-effect thrust gain (Cheeseman-Bennett) and lateral
  and yaw recirculation turbulence that grows as the drone nears the pad (the seed's cause of landing misalignment).
- Power: the seed's drone power for the attached module scaled by (thrust / hover thrust)^1.5 (momentum theory),
  reduced by the ground-effect gain, plus the module's own power; the battery sags under that load.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence

import numpy as np

from flexifly.drone.base import (
    CloseUpRenderer,
    Drone,
    DroneEvent,
    DroneEventKind,
    LandingReport,
    Localizer,
    MoveResult,
    PadPose,
    Pose,
    TruthSource,
    wrap_deg,
)
from flexifly.drone.battery import Battery, BatteryState
from flexifly.drone.clock import SimClock
from flexifly.drone.localization import Rect, SimCameraLocalizer
from flexifly.drone.modules import DRONE_MASS_G, DRONE_ONLY, ModuleSpec, module_by_id
from flexifly.drone.params import DEFAULT_PARAMS, GRAVITY_M_S2, SimParams
from flexifly.drone.sim_carrier import MagneticConnector, SimCarrier
from flexifly.errors import ConfigError, HardwareError
from flexifly.registry import Address
from flexifly.world.quantities import FieldSampler

LocalizerSpec = Localizer | Callable[[TruthSource], Localizer] | None

_INTERRUPTS = (DroneEventKind.LOST_LOCALISATION, DroneEventKind.LOW_BATTERY, DroneEventKind.BATTERY_DEPLETED)


class SimDrone(Drone):
    """A simulated drone sitting on ``start`` (a pad pose) at the beginning.

    ``fields`` feeds the sensors; ``localizer`` is a :class:`Localizer` or a function building one from the truth
    source (default: :class:`SimCameraLocalizer` over ``coverage``); ``surfaces`` are pads (besides the floor at
    ``floor_z_m``) that give ground effect and a place to touch down.
    """

    def __init__(
        self,
        start: PadPose,
        fields: FieldSampler | None = None,
        *,
        clock: SimClock | None = None,
        localizer: LocalizerSpec = None,
        coverage: Sequence[Rect] | None = None,
        surfaces: Sequence[PadPose] = (),
        pad_radius_m: float = 0.12,
        floor_z_m: float = 0.0,
        renderer: CloseUpRenderer | None = None,
        params: SimParams = DEFAULT_PARAMS,
        battery_soc: float = 1.0,
        seed: int = 0,
    ) -> None:
        self.clock = clock if clock is not None else SimClock()
        self.params = params
        self.rng = np.random.default_rng(seed)
        self.floor_z_m = floor_z_m
        self.pad_radius_m = pad_radius_m
        self.surfaces = (start, *surfaces)
        self._p = np.array([start.x_m, start.y_m, start.z_m], dtype=float)
        self._v = np.zeros(3)
        self._yaw = start.yaw_deg
        self._yaw_rate = 0.0
        self._flying = False
        self._connected = False
        self._gust = np.zeros(3)
        self._ge_turb = np.zeros(2)
        self._ge_yaw = 0.0
        self._imu_bias = np.zeros(2)
        self._target = self._p.copy()
        self._target_yaw = self._yaw
        self._events: list[DroneEvent] = []
        self._lost = False
        self._low_sent = False
        self.battery_pack = Battery(params.battery, battery_soc)
        self._battery_state = self.battery_pack.state()
        self._v_filt = self._battery_state.voltage_v
        self.connector = MagneticConnector()
        self.touchdown_truth: Pose | None = Pose(start.x_m, start.y_m, start.z_m, start.yaw_deg)
        self._touchdown_velocity = np.zeros(3)
        self._energy_used_j = 0.0
        self.path_true: list[tuple[float, float, float, float]] = []  # (t, x, y, z) every 0.2 s
        self.path_est: list[tuple[float, float, float, float]] = []
        self._next_path_t = 0.0
        if localizer is None:
            self.localizer: Localizer = SimCameraLocalizer(
                self.true_pose, coverage, params.localization, seed + 1
            )
        elif callable(localizer) and not hasattr(localizer, "estimate"):
            self.localizer = localizer(self.true_pose)
        else:
            self.localizer = localizer  # type: ignore[assignment]
        self._est = self._p.copy()
        self._est_yaw = self._yaw
        self._last_fix_t = self.clock.now_s()
        self._next_fix_t = self.clock.now_s()
        self._carrier = SimCarrier(
            self.connector,
            self.clock,
            params,
            self.rng,
            self.true_pose,
            self.pose,
            lambda: (float(self._v[0]), float(self._v[1]), float(self._v[2])),
            fields,
            renderer,
            floor_z_m,
        )
        self._fix()

    # -- truth (simulation only) ----------------------------------------------------------------------------------
    def true_pose(self) -> Pose:
        return Pose(float(self._p[0]), float(self._p[1]), float(self._p[2]), self._yaw, self.clock.now_s())

    def true_velocity(self) -> tuple[float, float, float]:
        return (float(self._v[0]), float(self._v[1]), float(self._v[2]))

    # -- Drone interface --------------------------------------------------------------------------------------------
    def connect(self) -> None:
        self._connected = True

    def disconnect(self) -> None:
        if self._flying:
            self.land_here()
        self._connected = False

    def pose(self) -> Pose:
        return Pose(
            float(self._est[0]),
            float(self._est[1]),
            float(self._est[2]),
            self._est_yaw,
            self.clock.now_s(),
            localised=not self._lost,
        )

    def battery(self) -> BatteryState:
        return self._battery_state

    @property
    def flying(self) -> bool:
        return self._flying

    @property
    def carrier(self) -> SimCarrier:
        return self._carrier

    @property
    def module(self) -> ModuleSpec | None:
        ident = self._carrier.module_identity()
        return module_by_id(ident) if ident is not None else None

    def events(self) -> list[DroneEvent]:
        out, self._events = self._events, []
        return out

    def flight_power_w(self) -> float:
        spec = self.module or DRONE_ONLY
        return spec.drone_power_w + spec.module_power_w

    def usable_energy_j(self, power_w: float) -> float:
        return self.battery_pack.usable_energy_j(power_w)

    def energy_used_j(self) -> float:
        return self._energy_used_j

    def wait(self, duration_s: float) -> None:
        if self._flying:
            raise HardwareError("wait() is for the ground; use hover() in flight")
        self._run(duration_s, lambda: False)

    def take_off(self, height_m: float | None = None) -> MoveResult:
        self._require_connected()
        if self._flying:
            raise HardwareError("already flying")
        if self._battery_state.depleted:
            raise HardwareError("battery depleted; cannot take off")
        h = self.params.dynamics.takeoff_height_m if height_m is None else height_m
        if h <= 0.05:
            raise ConfigError(f"take-off height must be above 0.05 m, got {h}")
        self._flying = True
        self.touchdown_truth = None
        self._target = np.array([self._est[0], self._est[1], self._surface_z(self._p[0], self._p[1]) + h])
        self._target_yaw = self._est_yaw
        return self._move(timeout_s=h / self.params.dynamics.max_speed_z_m_s * 3 + 5.0)

    def go_to(self, x_m: float, y_m: float, z_m: float, yaw_deg: float = 0.0) -> MoveResult:
        self._require_flying()
        if not all(math.isfinite(v) for v in (x_m, y_m, z_m, yaw_deg)):
            raise ConfigError(f"go_to needs finite coordinates, got {(x_m, y_m, z_m, yaw_deg)}")
        self._target = np.array([x_m, y_m, z_m], dtype=float)
        self._target_yaw = yaw_deg
        d = self.params.dynamics
        dist = float(np.linalg.norm(self._target[:2] - self._est[:2]))
        dz = abs(z_m - float(self._est[2]))
        timeout = 2.0 * (dist / d.max_speed_xy_m_s + dz / d.max_speed_z_m_s) + 8.0
        return self._move(timeout_s=timeout)

    def hover(self, duration_s: float) -> MoveResult:
        self._require_flying()
        t0 = self.clock.now_s()
        stop = self._run(duration_s, lambda: False, interruptible=True)
        return MoveResult(stop is None, self.pose(), self.clock.now_s() - t0, stop)

    def land_on_pad(self, pad: PadPose) -> LandingReport:
        """Fly to the approach point above ``pad``, settle, descend slowly until touchdown, stop the motors."""
        self._require_flying()
        d = self.params.dynamics
        approach = self.go_to(pad.x_m, pad.y_m, pad.z_m + d.landing_approach_height_m, pad.yaw_deg)
        if not approach.arrived:
            return LandingReport(False, approach.duration_s, self.pose(), approach.interrupted_by)
        t0 = self.clock.now_s()
        stop = self._run(d.landing_settle_s, lambda: False, interruptible=True)
        if stop is not None:
            return LandingReport(False, self.clock.now_s() - t0, self.pose(), stop)
        stop = self._descend()
        if stop is not None:
            return LandingReport(False, self.clock.now_s() - t0, self.pose(), stop)
        self._run(d.motor_stop_s, lambda: False)
        return LandingReport(True, self.clock.now_s() - t0, self.pose())

    def land_here(self) -> MoveResult:
        self._require_flying()
        t0 = self.clock.now_s()
        self._descend(interruptible=False)
        self._run(self.params.dynamics.motor_stop_s, lambda: False)
        return MoveResult(True, self.pose(), self.clock.now_s() - t0)

    # -- simulation ------------------------------------------------------------------------------------------------
    def _require_connected(self) -> None:
        if not self._connected:
            raise HardwareError("drone not connected (call connect())")

    def _require_flying(self) -> None:
        self._require_connected()
        if not self._flying:
            raise HardwareError("drone is not flying (call take_off())")

    def _surface_z(self, x: float, y: float) -> float:
        z = self.floor_z_m
        for s in self.surfaces:
            if math.hypot(x - s.x_m, y - s.y_m) <= self.pad_radius_m:
                z = max(z, s.z_m)
        return z

    def _descend(self, interruptible: bool = True) -> DroneEventKind | None:
        """Lower the set-point at the landing speed until the drone touches whatever surface is below it."""
        d = self.params.dynamics
        self._target = self._target.copy()
        rate = d.landing_descent_speed_m_s * d.step_s

        def lower() -> bool:
            floor = self._surface_z(self._p[0], self._p[1]) - 0.5
            self._target[2] = max(floor, self._target[2] - rate)
            return not self._flying

        stop = self._run(120.0, lower, interruptible=interruptible)
        return None if not self._flying else stop

    def _move(self, timeout_s: float) -> MoveResult:
        d = self.params.dynamics
        t0 = self.clock.now_s()

        def arrived() -> bool:
            err = float(np.linalg.norm(self._target - self._est))
            yaw_err = abs(wrap_deg(self._target_yaw - self._est_yaw))
            speed = float(np.linalg.norm(self._v))
            return err < d.arrive_tolerance_m and speed < d.arrive_speed_m_s and yaw_err < 3.0

        stop = self._run(timeout_s, arrived, interruptible=True)
        done = stop is None and arrived()
        return MoveResult(done, self.pose(), self.clock.now_s() - t0, stop)

    def _run(
        self, duration_s: float, until: Callable[[], bool], interruptible: bool = False
    ) -> DroneEventKind | None:
        """Step the simulation for up to ``duration_s``; stop when ``until()`` or an interrupting event occurs."""
        dt = self.params.dynamics.step_s
        t_end = self.clock.now_s() + duration_s - 1e-9
        while self.clock.now_s() < t_end:
            fired = self._step(dt)
            if interruptible:
                for kind in fired:
                    if kind in _INTERRUPTS:
                        return kind
            if until():
                return None
        return None

    def _fix(self) -> None:
        t = self.clock.now_s()
        if t + 1e-9 < self._next_fix_t:
            return
        self._next_fix_t = t + 1.0 / self.params.localization.rate_hz
        est = self.localizer.estimate(t)
        if est is None:
            return
        if self._lost:
            self._lost = False
            self._events.append(DroneEvent(DroneEventKind.LOCALISATION_REGAINED, t))
        dt_fix = t - self._last_fix_t
        self._last_fix_t = t
        a = 1.0 - math.exp(-max(dt_fix, 1e-3) / self.params.dynamics.fusion_tau_s)
        if not self._flying:
            a = max(a, 0.5)
        meas = np.array([est.x_m, est.y_m, est.z_m])
        self._est += a * (meas - self._est)
        self._est_yaw = wrap_deg(self._est_yaw + a * wrap_deg(est.yaw_deg - self._est_yaw))

    def _ou(self, x: np.ndarray | float, sigma: float, tau: float, dt: float) -> np.ndarray | float:
        a = math.exp(-dt / tau)
        noise = self.rng.normal(0.0, 1.0, np.shape(x)) if np.ndim(x) else float(self.rng.normal())
        return a * x + sigma * math.sqrt(1.0 - a * a) * noise

    def _step(self, dt: float) -> list[DroneEventKind]:
        p = self.params
        d, ge = p.dynamics, p.ground_effect
        spec = self.module or DRONE_ONLY
        mass_ratio = DRONE_MASS_G / spec.total_mass_g
        fired: list[DroneEventKind] = []
        # IMU: velocity with noise and a slowly walking bias (matters only when camera fixes stop).
        self._imu_bias = self._ou(self._imu_bias, d.imu_bias_sigma_m_s, d.imu_bias_tau_s, dt)
        v_imu = self._v.copy()
        v_imu[:2] += self._imu_bias + self.rng.normal(0.0, d.imu_velocity_noise_m_s, 2)
        power_w = spec.module_power_w
        if self._flying:
            h = max(float(self._p[2]) - self._surface_z(self._p[0], self._p[1]), 0.0)
            # Controller on the estimate.
            err = self._target - self._est
            v_des = d.kp_pos_1_s * err
            sxy = math.hypot(v_des[0], v_des[1])
            if sxy > d.max_speed_xy_m_s:
                v_des[:2] *= d.max_speed_xy_m_s / sxy
            v_des[2] = min(max(v_des[2], -d.max_speed_z_m_s), d.max_speed_z_m_s)
            a_cmd = d.kp_vel_1_s * (v_des - v_imu)
            na = math.hypot(a_cmd[0], a_cmd[1])
            if na > d.max_accel_m_s2:
                a_cmd[:2] *= d.max_accel_m_s2 / na
            a_cmd[2] = min(max(a_cmd[2], -d.max_descent_accel_m_s2), d.max_accel_m_s2)
            # Disturbances.
            self._gust = self._ou(self._gust, d.gust_sigma_m_s2 * mass_ratio, d.gust_tau_s, dt)
            turb_sigma = ge.turbulence_sigma_m_s2 * math.exp(-h / ge.turbulence_decay_m) * mass_ratio
            self._ge_turb = self._ou(self._ge_turb, turb_sigma, ge.turbulence_tau_s, dt)
            z_eff = max(h, ge.min_height_m)
            k_ge = 1.0 / (1.0 - min((ge.rotor_radius_m / (4.0 * z_eff)) ** 2, 0.5))
            accel = a_cmd + self._gust
            accel[:2] += self._ge_turb
            accel[2] = (a_cmd[2] + GRAVITY_M_S2) * k_ge - GRAVITY_M_S2 + self._gust[2] * 0.3
            thrust_ratio = (
                math.sqrt(a_cmd[0] ** 2 + a_cmd[1] ** 2 + (a_cmd[2] + GRAVITY_M_S2) ** 2) / GRAVITY_M_S2
            )
            power_w += spec.drone_power_w * (thrust_ratio / k_ge) ** 1.5
            self._v += accel * dt
            self._p += self._v * dt
            # Yaw.
            yaw_sigma = ge.yaw_turbulence_sigma_deg_s * math.exp(-h / ge.turbulence_decay_m)
            self._ge_yaw = float(self._ou(self._ge_yaw, yaw_sigma, ge.turbulence_tau_s, dt))
            yaw_rate = d.kp_yaw_1_s * wrap_deg(self._target_yaw - self._est_yaw)
            yaw_rate = min(max(yaw_rate, -d.yaw_rate_max_deg_s), d.yaw_rate_max_deg_s) + self._ge_yaw
            self._yaw = wrap_deg(self._yaw + yaw_rate * dt)
            self._est_yaw = wrap_deg(self._est_yaw + yaw_rate * dt)
            self._est += v_imu * dt
            # Touchdown.
            surface = self._surface_z(self._p[0], self._p[1])
            if self._p[2] <= surface:
                self._p[2] = surface
                self._flying = False
                self.touchdown_truth = Pose(
                    float(self._p[0]), float(self._p[1]), surface, self._yaw, self.clock.now_s()
                )
                self._touchdown_velocity = self._v.copy()
                self._v[:] = 0.0
                self._events.append(DroneEvent(DroneEventKind.TOUCHDOWN, self.clock.now_s()))
                fired.append(DroneEventKind.TOUCHDOWN)
        if self._flying or power_w > 0:
            self._battery_state = self.battery_pack.draw(power_w, dt)
        if not self._flying:
            self.battery_pack.rest()
            self._battery_state = self.battery_pack.state()
        self._energy_used_j += power_w * dt
        self.clock.advance(dt)
        t = self.clock.now_s()
        self._fix()
        if not self._lost and t - self._last_fix_t > d.lost_after_s:
            self._lost = True
            self._events.append(DroneEvent(DroneEventKind.LOST_LOCALISATION, t, "no camera fix"))
            fired.append(DroneEventKind.LOST_LOCALISATION)
        # Low-battery warning on the voltage low-passed over ~2 s (a climb's brief sag is not a low battery).
        k = dt / (2.0 + dt)
        self._v_filt += (self._battery_state.voltage_v - self._v_filt) * k
        low_v = p.battery.cells * p.battery.low_cell_v
        if self._flying and self._v_filt < low_v and not self._low_sent:
            self._low_sent = True
            self._events.append(
                DroneEvent(DroneEventKind.LOW_BATTERY, t, f"{self._battery_state.voltage_v:.2f} V")
            )
            fired.append(DroneEventKind.LOW_BATTERY)
        if self._flying and self._battery_state.depleted:
            # Motors cut out: the drone falls to whatever is below it.
            self._flying = False
            self._p[2] = self._surface_z(self._p[0], self._p[1])
            self._v[:] = 0.0
            self.touchdown_truth = self.true_pose()
            self._events.append(DroneEvent(DroneEventKind.BATTERY_DEPLETED, t))
            fired.append(DroneEventKind.BATTERY_DEPLETED)
        self._carrier.step(self._flying)
        if t >= self._next_path_t:
            self._next_path_t = t + 0.2
            self.path_true.append((t, float(self._p[0]), float(self._p[1]), float(self._p[2])))
            self.path_est.append((t, float(self._est[0]), float(self._est[1]), float(self._est[2])))
        return fired

    @property
    def touchdown_velocity(self) -> tuple[float, float, float]:
        v = self._touchdown_velocity
        return (float(v[0]), float(v[1]), float(v[2]))

    def replace_battery(self, battery: Battery) -> Battery:
        """Put ``battery`` in (station battery swap, on the ground only); returns the old pack."""
        if self._flying:
            raise HardwareError("cannot swap the battery in flight")
        old, self.battery_pack = self.battery_pack, battery
        self._battery_state = battery.state()
        self._v_filt = self._battery_state.voltage_v
        self._low_sent = False
        return old


def from_address(address: Address, **kwargs: object) -> SimDrone:
    """Registry factory for ``sim://`` (keyword arguments go to :class:`SimDrone`; ``start`` is required)."""
    if "start" not in kwargs:
        raise ConfigError("sim:// drone needs start=PadPose(...) (the station pad it starts on)")
    if "seed" in address.query and "seed" not in kwargs:
        kwargs["seed"] = int(address.query["seed"])
    return SimDrone(**kwargs)  # type: ignore[arg-type]
