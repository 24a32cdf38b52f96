"""Simulated ground station (``sim://``): funnel geometry, conveyor and gripper timing, magnetic seating.

- Funnel: the drone slides to the bottom when its touchdown offset (plus the skid from its lateral speed) is within
  the pad's capture radius and its yaw error within the capture angle (:data:`~flexifly.drone.params.PLAIN_FUNNEL`,
  :data:`~flexifly.drone.params.GROOVED_FUNNEL`); it then sits within a small residual error.
- Swap: conveyor moves at its feed rate between slots one pitch apart, the gripper strokes at the Z feed rate, the
  jaw servo takes its time; the magnets seat a module when the pins are within the connector's capture distance of
  their sockets (residual dock error + slot placement + yaw residual at the pin radius); otherwise the gripper
  backs off and tries again (``attach_retries``). The carrier board's identity read verifies each swap.
- Battery: a charged spare from the rack is exchanged (``battery_swap_s``); spares charge at 1C while they wait.
- Reference: ``reference`` (a :class:`~flexifly.drone.station.reference.SimReference` beside the pad, built by the
  simulated space on its world's fields) or none.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

import numpy as np

from flexifly.drone.base import Drone, PadPose, wrap_deg
from flexifly.drone.battery import Battery
from flexifly.drone.modules import CATALOGUE, get_module, module_by_id
from flexifly.drone.params import DEFAULT_PARAMS, GROOVED_FUNNEL, PLAIN_FUNNEL, FunnelParams, SimParams
from flexifly.drone.sim import SimDrone
from flexifly.drone.station.base import (
    BatteryService,
    BatteryServiceResult,
    DockResult,
    GroundStation,
    PadKind,
    SlotContent,
    SwapFailure,
    SwapResult,
    serves,
    wanted,
)
from flexifly.drone.station.reference import ReferenceSensors
from flexifly.errors import ConfigError, HardwareError
from flexifly.registry import Address

FUNNELS: dict[PadKind, FunnelParams] = {PadKind.PLAIN: PLAIN_FUNNEL, PadKind.GROOVED: GROOVED_FUNNEL}


def default_rack() -> tuple[SlotContent, ...]:
    """One slot per catalogue module (the actuator loaded with a snack) and two free slots."""
    slots = [SlotContent(name, "snack" if name == "actuator" else None) for name in CATALOGUE]
    return (*slots, SlotContent(), SlotContent())


class SimStation(GroundStation):
    """A simulated station whose pad sits at ``pad``; works with :class:`~flexifly.drone.sim.SimDrone`."""

    def __init__(
        self,
        pad: PadPose,
        pad_kind: PadKind | str = PadKind.GROOVED,
        slots: Sequence[SlotContent] | None = None,
        spare_batteries: int = 2,
        params: SimParams = DEFAULT_PARAMS,
        seed: int = 0,
        reference: ReferenceSensors | None = None,
    ) -> None:
        self.reference = reference
        try:
            self.pad_kind = PadKind(pad_kind)
        except ValueError as exc:
            raise ConfigError(
                f"pad kind must be one of {[k.value for k in PadKind]}, got '{pad_kind}'"
            ) from exc
        self.pad = pad
        self.funnel = FUNNELS[self.pad_kind]
        self.params = params
        self.rng = np.random.default_rng(seed)
        self._slots = list(slots if slots is not None else default_rack())
        for s in self._slots:
            if s.module is not None:
                get_module(s.module)
        self._conveyor_slot = 0
        self._spares = [Battery(params.battery) for _ in range(spare_batteries)]
        self._spares_t_s: float | None = None
        self._residual: tuple[float, float, float] | None = None  # (dx_mm, dy_mm, yaw_deg) after docking

    def rack(self) -> tuple[SlotContent, ...]:
        return tuple(self._slots)

    @staticmethod
    def _sim(drone: Drone) -> SimDrone:
        if not isinstance(drone, SimDrone):
            raise ConfigError("the simulated station works with the simulated drone (sim://)")
        return drone

    # -- docking ---------------------------------------------------------------------------------------------------
    def dock(self, drone: Drone) -> DockResult:
        sim = self._sim(drone)
        self._residual = None
        td = sim.touchdown_truth
        if sim.flying or td is None:
            return DockResult(False, math.nan, math.nan, "the drone has not landed")
        dx, dy = td.x_m - self.pad.x_m, td.y_m - self.pad.y_m
        offset = math.hypot(dx, dy)
        yaw_err = wrap_deg(td.yaw_deg - self.pad.yaw_deg)
        vx, vy, _ = sim.touchdown_velocity
        effective = math.hypot(dx + vx * self.funnel.skid_s, dy + vy * self.funnel.skid_s)
        if abs(td.z_m - self.pad.z_m) > 0.02 or effective > self.funnel.capture_radius_m:
            return DockResult(False, offset, yaw_err, f"touchdown {offset * 100:.1f} cm off the pad centre")
        if abs(yaw_err) > self.funnel.capture_yaw_deg:
            return DockResult(
                False, offset, yaw_err, f"yaw error {yaw_err:.1f}° beyond the funnel's correction"
            )
        r = self.funnel.residual_m * 1000.0 * math.sqrt(self.rng.uniform())
        a = self.rng.uniform(0, 2 * math.pi)
        yaw_res = self.rng.uniform(-self.funnel.residual_yaw_deg, self.funnel.residual_yaw_deg)
        self._residual = (r * math.cos(a), r * math.sin(a), yaw_res)
        return DockResult(True, offset, yaw_err)

    # -- mechanics -------------------------------------------------------------------------------------------------
    def _move_conveyor(self, sim: SimDrone, slot: int) -> float:
        m = self.params.station
        t = abs(slot - self._conveyor_slot) * m.slot_pitch_mm / (m.conveyor_feed_mm_min / 60.0)
        self._conveyor_slot = slot
        sim.wait(t)
        return t

    def _stroke(self, sim: SimDrone) -> float:
        m = self.params.station
        t = m.gripper_stroke_mm / (m.gripper_feed_mm_min / 60.0)
        sim.wait(t)
        return t

    def _servo(self, sim: SimDrone) -> None:
        sim.wait(self.params.station.servo_s)

    def _misalignment_mm(self) -> float:
        m = self.params.station
        rx, ry, yaw = self._residual or (0.0, 0.0, 0.0)
        sx, sy = self.rng.normal(0.0, m.slot_placement_sigma_mm, 2)
        return math.hypot(rx + sx, ry + sy) + m.connector_pin_radius_mm * abs(math.sin(math.radians(yaw)))

    def swap_module(self, drone: Drone, module: str | None, payload: str | None = None) -> SwapResult:
        sim = self._sim(drone)
        t0 = sim.clock.now_s()
        m = self.params.station

        def result(
            ok: bool,
            attempts: int,
            failure: SwapFailure | None = None,
            detail: str = "",
            removed: str | None = None,
        ) -> SwapResult:
            attached = sim.module.name if sim.module is not None else None
            return SwapResult(
                ok, module, attached, removed, sim.clock.now_s() - t0, attempts, failure, detail
            )

        if module is not None:
            get_module(module)
        if sim.flying or self._residual is None:
            return result(False, 0, SwapFailure.NOT_DOCKED, "dock() did not report the drone seated")
        current = sim.connector.module
        same = current is not None and module == current.name and sim.connector.seated
        if same and serves(module, payload, sim.connector.payload):
            return result(True, 0)
        target = None
        if module is not None:
            target = next(
                (
                    i
                    for i, s in enumerate(self._slots)
                    if s.module == module and serves(module, payload, s.payload)
                ),
                None,
            )
            if target is None:
                return result(
                    False, 0, SwapFailure.EMPTY_SLOT, f"no rack slot holds {wanted(module, payload)}"
                )
        removed = None
        if current is not None:
            free = next((i for i, s in enumerate(self._slots) if s.module is None), None)
            if free is None:
                return result(False, 0, SwapFailure.NO_FREE_SLOT, "the rack has no free slot")
            self._move_conveyor(sim, free)
            self._stroke(sim)
            self._servo(sim)
            spec, old_payload = sim.connector.detach()
            removed = spec.name if spec else None
            self._stroke(sim)
            self._servo(sim)
            self._slots[free] = SlotContent(removed, old_payload)
        if module is None or target is None:
            return result(True, 0, removed=removed)
        self._move_conveyor(sim, target)
        spec = get_module(module)
        slot = self._slots[target]
        self._slots[target] = SlotContent()
        self._servo(sim)
        attempts = 0
        while True:
            attempts += 1
            self._stroke(sim)
            seated = sim.connector.attach(spec, self._misalignment_mm(), m.connector_capture_mm, slot.payload)
            sim.wait(m.identity_read_s)
            ident = sim.carrier.module_identity()
            if seated and ident is not None:
                break
            # Not seated: take it back down and try again.
            sim.connector.detach()
            self._stroke(sim)
            if attempts > m.attach_retries:
                self._slots[target] = slot
                self._servo(sim)
                return result(
                    False, attempts, SwapFailure.NOT_SEATED, "no identity read after retries", removed
                )
        self._servo(sim)
        self._stroke(sim)
        seen = module_by_id(ident)
        if seen is None or seen.name != module:
            return result(
                False, attempts, SwapFailure.WRONG_IDENTITY, f"carrier read id {ident:#06x}", removed
            )
        return result(True, attempts, removed=removed)

    # -- battery ---------------------------------------------------------------------------------------------------
    def _charge_spares(self, now_s: float) -> None:
        if self._spares_t_s is not None:
            for b in self._spares:
                b.charge(now_s - self._spares_t_s)
        self._spares_t_s = now_s

    def service_battery(self, drone: Drone, min_soc: float = 0.95) -> BatteryServiceResult:
        sim = self._sim(drone)
        if sim.flying:
            raise HardwareError("the drone must be on the pad for battery service")
        if not 0.0 < min_soc <= 1.0:
            raise ConfigError(f"min_soc must be in (0, 1], got {min_soc}")
        t0 = sim.clock.now_s()
        self._charge_spares(t0)
        if sim.battery_pack.soc >= min_soc:
            return BatteryServiceResult(BatteryService.NONE, 0.0, sim.battery_pack.soc)
        best = max(self._spares, key=lambda b: b.soc, default=None)
        if best is not None and best.soc >= min_soc:
            sim.wait(self.params.station.battery_swap_s)
            self._spares.remove(best)
            self._spares.append(sim.replace_battery(best))
            self._charge_spares(sim.clock.now_s())
            return BatteryServiceResult(BatteryService.SWAP, sim.clock.now_s() - t0, best.soc)
        pack = sim.battery_pack
        # the module draws from the pack while it charges: charge again for what it drew (it ended at 94.6 %)
        for _ in range(10):
            need_s = (min_soc - pack.soc) * 3600.0 / pack.params.charge_rate_c
            if need_s <= 1e-3:
                break
            sim.wait(need_s)
            sim.charge_battery(need_s)
        self._charge_spares(sim.clock.now_s())
        return BatteryServiceResult(BatteryService.CHARGE, sim.clock.now_s() - t0, pack.soc)

    def battery_service_estimate_s(self, drone: Drone, min_soc: float = 0.95) -> float:
        sim = self._sim(drone)
        self._charge_spares(sim.clock.now_s())
        pack = sim.battery_pack
        if pack.soc >= min_soc:
            return 0.0
        if any(b.soc >= min_soc for b in self._spares):
            return self.params.station.battery_swap_s
        return (min_soc - pack.soc) * 3600.0 / pack.params.charge_rate_c


def from_address(address: Address, **kwargs: Any) -> SimStation:
    """Registry factory for ``sim://?pad=grooved`` (keywords go to :class:`SimStation`; ``pad`` is required)."""
    if "pad" not in kwargs:
        raise ConfigError("sim:// ground station needs pad=PadPose(...)")
    if "pad" in address.query and "pad_kind" not in kwargs:
        kwargs["pad_kind"] = address.query["pad"]
    return SimStation(**kwargs)
