"""Fly a :class:`~flexifly.mission.plan.MissionPlan` and record what was measured, whatever happens.

Per stage: swap in the module (retried, then reported), wait out sensor warm-up on the pad, zero a sensing module
against the station's reference when the station has one (mission.calibrate; the readings of the mission come back
corrected), then fly its sorties.
Per sortie: check the battery can do it with the reserve (else service the battery at the station), take off,
visit each target at cruise height around no-fly zones, descend, sense until settled / take a close-up / drop the
payload, and return to land on the pad (landing retried when the funnel does not seat the drone). With ``park``
the drone stays hovering at the mission's last point (final state ``hovering``) so that the caller can answer
before the return; :meth:`MissionExecutor.return_home` then flies it back and lands it.

Faults: low battery -> return, service the battery and carry on with the remaining points; lost localisation ->
hold for ``hold_on_lost_s`` hoping for a fix, then land where it is and stop; an empty battery cuts the motors.
Every path ends in a :class:`~flexifly.mission.result.FinalState` with the points done so far kept.
"""

from __future__ import annotations

import math
from collections.abc import Callable, MutableMapping
from dataclasses import dataclass, field
from typing import NoReturn

from flexifly.drone.base import Drone, DroneEventKind, MoveResult
from flexifly.drone.modules import ModuleKind, get_module
from flexifly.drone.station.base import BatteryServiceResult, DockResult, GroundStation, SwapResult, serves
from flexifly.errors import HardwareError
from flexifly.mission.calibrate import calibrate, corrected
from flexifly.mission.obstacles import segment_clear
from flexifly.mission.plan import FlightModel, MissionPlan, Stage, sortie_energy_ok
from flexifly.mission.result import (
    Calibration,
    Fault,
    FaultKind,
    FinalState,
    LegKind,
    MissionResult,
    MissionStatus,
    PointResult,
    PointStatus,
    Target,
)
from flexifly.mission.route import FlightSpace
from flexifly.mission.settle import DEFAULT_TOLERANCES, Race, Tolerance, sense_until_settled
from flexifly.world.quantities import Quantity


@dataclass(frozen=True)
class ExecutorConfig:
    hold_on_lost_s: float = 5.0
    landing_attempts: int = 3
    swap_attempts: int = 2  # whole-swap retries after the station's own re-seating attempts
    #: the in-flight battery check keeps this share of the planner's reserve (of a full pack) for the way home
    in_flight_reserve: float = 0.5
    drop_height_m: float = 0.5  # release this far above the drop target's surface
    drop_settle_s: float = 2.0  # hover before release so the position estimate and the drone settle
    #: hover before a close-up: a move ends at rest with its acceleration ramped to zero, and 0.2 s after arrival
    #: the commanded acceleration is ~0.06 m/s² (0.4° of tilt, < 1 cm of footprint shift at 1 m; 3° and 5 cm
    #: at the moment of arrival), measured on the simulated drone, which tilts its camera with its thrust
    image_settle_s: float = 0.3
    min_takeoff_m: float = 0.5  # take off at least this far above the pad (m)
    max_dwell_s: float = 90.0
    max_sorties: int = 20
    tolerances: dict[Quantity, Tolerance] = field(default_factory=lambda: dict(DEFAULT_TOLERANCES))


class _Stop(Exception):
    """Internal: the mission cannot continue; the drone is in ``state``."""

    def __init__(self, state: FinalState) -> None:
        super().__init__(state.value)
        self.state = state


class _Done(Exception):
    """Internal: the caller's goal was reached; the drone is docked."""


class _ReturnHome(Exception):
    """Internal: low battery; go back to the pad."""


class MissionExecutor:
    """Runs plans on one drone and one station."""

    # the run's flight state, set by run() and the steps it calls
    _returning: (
        bool  # flying home (a low battery, the end of a sortie): another warning does not turn it back
    )
    _low_battery_return: bool  # the last sortie came home on a low-battery warning
    _airborne: bool  # the drone is flying (a touch-down on the way is a fault)

    def __init__(
        self,
        drone: Drone,
        station: GroundStation,
        config: ExecutorConfig | None = None,
        model: FlightModel | None = None,
        on_point: Callable[[PointResult], None] | None = None,
        cancelled: Callable[[], bool] | None = None,
        goal_reached: Callable[[], bool] | None = None,
        park: bool = False,
        calibrations: MutableMapping[str, tuple[Calibration, ...]] | None = None,
    ) -> None:
        """``on_point`` hears each point as it is done; ``cancelled`` is polled before each point (the drone then
        returns, lands and the mission ends as cancelled with what it measured); ``goal_reached`` likewise, polled
        after each point, ends the mission early as GOAL_REACHED (a search that found its object flies no further).
        ``park``: after the last point (or the goal) the drone hovers there instead of returning; the caller must
        then call :meth:`return_home` (a low battery or a cancellation still returns at once). ``calibrations``
        keeps each module's calibration against the station's reference across missions while it stays attached
        (module name -> its calibrations; a swap that fits the module again drops its entry)."""
        self.drone = drone
        self.station = station
        self.config = config or ExecutorConfig()
        self.model = model or FlightModel()
        self._on_point = on_point
        self._cancelled = cancelled or (lambda: False)
        self._goal_reached = goal_reached or (lambda: False)
        self._park = park
        self._known = calibrations if calibrations is not None else {}
        self._parked = False
        #: the last point flown to and arrived at (x, y, z m): the drone is there to within the arrival tolerance
        self._at: tuple[float, float, float] | None = None

    # -- bookkeeping -----------------------------------------------------------------------------------------------
    def _fault(self, kind: FaultKind, detail: str) -> None:
        self._faults.append(Fault(kind, self.drone.clock.now_s(), detail))

    def _trace(self) -> None:
        p = self.drone.pose()
        self._path.append((p.t_s, p.x_m, p.y_m, p.z_m))

    # -- motion with fault handling --------------------------------------------------------------------------------
    def _check(self, res: MoveResult) -> None:
        if self._motors_cut(res):
            self._cut_out()
        if not self.drone.flying and self._airborne:  # set down on a surface on the way (the pad, a table)
            self._airborne = False
            raise HardwareError("the drone touched down before reaching its target")
        if res.interrupted_by is DroneEventKind.LOST_LOCALISATION:
            self._hold()
        elif res.interrupted_by is DroneEventKind.LOW_BATTERY:
            self._fault(FaultKind.LOW_BATTERY, f"{self.drone.battery().voltage_v:.2f} V under load")
            if not self._returning:
                raise _ReturnHome

    def _motors_cut(self, res: MoveResult) -> bool:
        return res.interrupted_by is DroneEventKind.BATTERY_DEPLETED or (
            not self.drone.flying and self._airborne and self.drone.battery().depleted
        )

    def _cut_out(self, when: str = "") -> NoReturn:
        """The battery cut the motors (``when``: " while holding", ...): the drone is down where it fell."""
        self._fault(FaultKind.BATTERY_DEPLETED, f"motors cut by the battery{when}")
        self._airborne = False
        raise _Stop(FinalState.DOWN)

    def _hold(self) -> None:
        """Hover in place waiting for localisation; land safely where it is if it does not come back, or at once
        if the battery runs low meanwhile (it cannot find its way home); a cut-out while holding is reported as
        one (the drone is down, not landed)."""
        self._fault(FaultKind.LOST_LOCALISATION, "holding position")
        waited = 0.0
        while waited < self.config.hold_on_lost_s:
            res = self.drone.hover(0.5)
            waited += 0.5
            if self._motors_cut(res):
                self._cut_out(" while holding")
            low = res.interrupted_by is DroneEventKind.LOW_BATTERY
            if self.drone.pose().localised:
                if low:  # found again as the battery ran low: home, as for any low battery (the warning fires once)
                    self._fault(FaultKind.LOW_BATTERY, f"{self.drone.battery().voltage_v:.2f} V under load")
                    if not self._returning:
                        raise _ReturnHome
                return
            if low:
                self._fault(
                    FaultKind.LOW_BATTERY, "battery low while holding without localisation: landing here"
                )
                break
        res = self.drone.land_here()
        self._trace()
        if self._motors_cut(res):
            self._cut_out(" while landing")
        self._airborne = False
        raise _Stop(FinalState.LANDED_AWAY)

    def _go(self, x: float, y: float, z: float, yaw: float = 0.0) -> None:
        self._at = None
        for _ in range(3):
            res = self.drone.go_to(x, y, z, yaw)
            self._trace()
            self._check(res)
            if res.arrived:
                self._at = (x, y, z)
                return
        raise HardwareError(f"could not reach ({x:.2f}, {y:.2f}, {z:.2f}) m")

    def _travel(self, target: Target, z: float) -> None:
        """To ``z`` above the target: straight when that is safe, else at cruise height around no-fly zones.

        Straight (through the no-fly corners, at the present height) when neither end is below the cruise height
        (the cruise height is the safe altitude); straight when the segment clears the plan's known obstacles;
        otherwise climb to the cruise height, cross, and descend."""
        here = self.drone.pose()
        cruise = self._plan.cruise_z_m
        # from the point it arrived at, if it is still there: its planned height, not the estimate's +-3 cm
        a = (here.x_m, here.y_m, here.z_m)
        if self._at is not None and math.dist(self._at, a) <= 0.1:
            a = (here.x_m, here.y_m, self._at[2])
        _, corners = self._space.path(a[:2], (target.x_m, target.y_m))
        if min(here.z_m, z) >= cruise - 0.02:
            for cx, cy in corners:
                self._go(cx, cy, here.z_m)
            self._go(target.x_m, target.y_m, z)
            return
        obstacles = self._plan.obstacles
        if not corners and obstacles is not None and segment_clear(a, (target.x_m, target.y_m, z), obstacles):
            self._go(target.x_m, target.y_m, z)
            return
        if abs(here.z_m - cruise) > 0.05:
            self._go(here.x_m, here.y_m, cruise)
        _, corners = self._space.path((here.x_m, here.y_m), (target.x_m, target.y_m))
        for cx, cy in corners:
            self._go(cx, cy, cruise)
        self._go(target.x_m, target.y_m, cruise)
        if abs(z - cruise) > 0.02:
            self._go(target.x_m, target.y_m, z)

    def _return_and_land(self) -> None:
        if not self.drone.flying:  # it came down during the sortie (touched a surface): docked or landed away
            self._airborne = False
            if self._dock().seated:
                return
            self._fault(FaultKind.LANDING_FAILED, "the drone came down away from the pad")
            raise _Stop(FinalState.LANDED_AWAY)
        self._returning = True
        try:
            self._land_at_station()
        finally:
            self._returning = False

    def _safe_return(self) -> None:
        """:meth:`_return_and_land`; when the way back cannot be flown (a hop that never arrives), land where the
        drone is rather than leave it hovering."""
        try:
            self._return_and_land()
        except HardwareError as exc:
            self._fault(FaultKind.LANDING_FAILED, f"could not fly back to the station: {exc}")
            if self.drone.flying:
                self.drone.land_here()
                self._trace()
            self._airborne = False
            raise _Stop(FinalState.LANDED_AWAY) from exc

    def _dock(self) -> DockResult:
        """:meth:`GroundStation.dock`; the station raising ends the mission on the pad, not confirmed seated."""
        try:
            dock = self.station.dock(self.drone)
        except HardwareError as exc:
            self._seated = False
            self._station_failed("checking the funnel", exc)
        self._seated = dock.seated
        return dock

    def _station_failed(self, doing: str, exc: HardwareError) -> NoReturn:
        """The station raised while ``doing``: the mission ends where the drone is (:meth:`_set_down`)."""
        self._fault(FaultKind.STATION_FAILED, f"{doing}: {exc}")
        raise _Stop(self._set_down()) from exc

    def _set_down(self) -> FinalState:
        """After a hardware fault: a flying drone lands where it is; one on the pad stays there (docked if the
        funnel last said it sat seated)."""
        if self.drone.flying:
            res = self.drone.land_here()
            self._trace()
            cut = self._motors_cut(res)
            self._airborne = self._seated = False
            return FinalState.DOWN if cut else FinalState.LANDED_AWAY
        self._airborne = False
        return FinalState.DOCKED if self._seated else FinalState.ON_PAD_UNSEATED

    def _land_at_station(self) -> None:
        pad = self.station.pad
        self._travel(Target("pad", pad.x_m, pad.y_m), self._plan.cruise_z_m)
        for attempt in range(1, self.config.landing_attempts + 1):
            report = self.drone.land_on_pad(pad)
            self._trace()
            if not report.touched_down:
                self._check(MoveResult(False, report.touchdown, report.duration_s, report.interrupted_by))
                continue
            self._airborne = False
            dock = self._dock()
            if dock.seated:
                return
            self._fault(FaultKind.LANDING_FAILED, f"attempt {attempt}: {dock.reason}")
            if attempt == self.config.landing_attempts:
                raise _Stop(FinalState.ON_PAD_UNSEATED)
            self.drone.take_off()
            self._airborne, self._seated = True, False
            self._go(pad.x_m, pad.y_m, pad.z_m + 1.0, pad.yaw_deg)

    def _takeoff_height(self, stage: Stage, first: Target) -> float:
        """How far above the pad to take off (m): straight up to the cruise height (the safe altitude, where the
        first hop then starts), unless the straight climb from ``min_takeoff_m`` to the sortie's first point is
        known to clear every obstacle; then only that far, and the first hop climbs or descends on the way."""
        pad = self.station.pad
        cruise = max(self._plan.cruise_z_m - pad.z_m, self.config.min_takeoff_m)
        low = pad.z_m + self.config.min_takeoff_m
        z = self._point_z(stage, first)
        obstacles = self._plan.obstacles
        if obstacles is None or self._space.path((pad.x_m, pad.y_m), (first.x_m, first.y_m))[1]:
            return cruise
        if segment_clear((pad.x_m, pad.y_m, low), (first.x_m, first.y_m, z), obstacles):
            return self.config.min_takeoff_m
        return cruise

    # -- actions at a point ----------------------------------------------------------------------------------------
    def _point_z(self, stage: Stage, target: Target) -> float:
        """The height the drone acts at over ``target`` (m): a drop's release height above it, else the target's."""
        return target.z_m + (self.config.drop_height_m if stage.kind is LegKind.DROP else 0.0)

    def _act(self, stage: Stage, target: Target, leg_name: str) -> PointResult:
        kind = stage.kind
        module = stage.module
        if kind is LegKind.DROP:
            self._travel(target, self._point_z(stage, target))
            self._check(self.drone.hover(self.config.drop_settle_s))
            arrived = self.drone.pose()
            drop = self.drone.carrier.drop_payload()
            self._check(self.drone.hover(0.5))
            return PointResult(target, leg_name, kind, module, PointStatus.DONE, arrived, drop=drop)
        self._travel(target, target.z_m)
        arrived = self.drone.pose()
        if kind is LegKind.IMAGE:
            self._check(self.drone.hover(self.config.image_settle_s))
            image = self.drone.carrier.capture()
            return PointResult(target, leg_name, kind, module, PointStatus.DONE, arrived, image=image)
        races = self._races(stage, target)
        readings, interrupt = sense_until_settled(
            self.drone, stage.quantities(), self.config.tolerances, self.config.max_dwell_s, races=races
        )
        self._trace()
        status = PointStatus.DONE if interrupt is None else PointStatus.FAILED
        point = PointResult(target, leg_name, kind, module, status, arrived, readings=readings)
        if interrupt is not None:
            try:
                self._check(MoveResult(False, self.drone.pose(), 0.0, interrupt))
            except (_ReturnHome, _Stop):
                self._points.append(point)  # keep the partial series
                raise
            # Localisation came back during the hold: sense again from here.
            readings, _ = sense_until_settled(
                self.drone, stage.quantities(), self.config.tolerances, self.config.max_dwell_s, races=races
            )
            point = PointResult(target, leg_name, kind, module, PointStatus.DONE, arrived, readings=readings)
        return point

    def _races(self, stage: Stage, target: Target) -> list[Race]:
        """A race per quantity sensed at ``target`` whose every leg there has one objective, against the points of
        those legs settled so far (in any sortie of this mission)."""
        races = []
        for q in stage.quantities():
            legs = [
                lg for lg in stage.legs if q in lg.quantities and any(t.id == target.id for t in lg.targets)
            ]
            objectives = {lg.objective for lg in legs if lg.objective is not None}
            if len(objectives) != 1 or len(legs) != sum(lg.objective is not None for lg in legs):
                continue
            names = {lg.name for lg in legs}
            settled = [
                r
                for pt in self._points
                if pt.leg in names and pt.status is PointStatus.DONE
                for r in pt.readings
                if r.quantity is q and r.settled
            ]
            race = Race.against(q, objectives.pop(), settled)
            if race is not None:
                races.append(race)
        return races

    # -- stages ----------------------------------------------------------------------------------------------------
    def _calibrate(self, stage: Stage) -> None:
        """Zero the stage's sensing module against the station's reference, once per module picked up."""
        reference = self.station.reference
        module = self.drone.module
        if reference is None or module is None or module.name in self._calibrated:
            return
        self._calibrated.add(module.name)
        known = self._known.get(module.name)
        if known is None and not self.drone.flying:
            cals, notes = calibrate(self.drone, reference, module.name, module.part, stage.quantities())
            known = self._known[module.name] = tuple(cals)
            self._calibration_notes.extend(notes)
        self._calibrations.extend(known or ())

    def _swap(self, stage: Stage) -> bool:
        current = self.drone.module
        # the module fits (a drop's hatch must hold something: the last drop may have emptied it)
        if (
            current is not None
            and current.name == stage.module
            and stage.payload is None
            and serves(stage.module, None, self.drone.carrier.payload)
        ):
            return True
        last: SwapResult | None = None
        for _ in range(self.config.swap_attempts + 1):
            try:
                last = self.station.swap_module(self.drone, stage.module, stage.payload)
            except HardwareError as exc:
                self._station_failed(f"swapping to {stage.module}", exc)
            self._swaps.append(last)
            if last.ok:
                if last.attempts:  # a module was fitted: its calibration is redone on the pad
                    self._known.pop(stage.module, None)
                return True
            if last.failure is not None and last.failure.value in (
                "empty_slot",
                "no_free_slot",
                "not_docked",
            ):
                break
        detail = f"{stage.module}: {last.failure if last else '?'} {last.detail if last else ''}".strip()
        self._fault(FaultKind.SWAP_FAILED, detail)
        return False

    def _leg_of(self, stage: Stage, target: Target) -> str:
        for leg in stage.legs:
            if any(t.id == target.id for t in leg.targets):
                return leg.name
        return stage.legs[0].name

    def _may_park(self, last_sortie: bool, remaining: list[Target]) -> bool:
        """Whether the sortie just flown may end hovering where it is (see ``park``)."""
        return (
            self._park
            and self._airborne
            and self.drone.flying
            and not self._low_battery_return
            and not self._cancelled()
            and (self._goal_reached() or (last_sortie and not remaining))
        )

    def _leg_energy_j(self, stage: Stage, target: Target, power_w: float) -> float:
        """Planned energy (J) to fly from where the drone is to ``target``, act there, fly back and land (the
        planner's model: cruise speed, arrival and dwell, landing)."""
        here = self.drone.pose()
        pad = self.station.pad
        out_m, _ = self._space.path((here.x_m, here.y_m), (target.x_m, target.y_m))
        back_m, _ = self._space.path((target.x_m, target.y_m), (pad.x_m, pad.y_m))
        z = self._point_z(stage, target)
        cruise = self._plan.cruise_z_m
        vertical_m = abs(here.z_m - cruise) + 2 * abs(z - cruise) + abs(cruise - pad.z_m)
        module = get_module(stage.module)
        t_s = self.model.travel_s(out_m + back_m + vertical_m, 1, module, stage.quantities() or None)
        return (t_s + self.model.landing_s) * power_w

    def _budget(self, stage: Stage, target: Target, power_w: float) -> tuple[bool, str]:
        """Whether going to ``target`` from here, acting there and flying home keeps ``in_flight_reserve`` of
        the planner's reserve of a full pack (and why not, for the fault).

        Half the planner's: the planner's covers its estimates over a whole sortie, this one only the way home
        from a measured state, so a pack charged to 95 % still flies a sortie planned for a full one."""
        if not math.isfinite(stage.full_energy_j):
            return True, ""
        reserve_j = self.config.in_flight_reserve * self.model.reserve_fraction * stage.full_energy_j
        need = self._leg_energy_j(stage, target, power_w)
        left = self.drone.usable_energy_j(power_w)
        why = (
            f"'{target.id}' needs {need / 1000:.1f} kJ with the way home, {left / 1000:.1f} kJ left,"
            f" {reserve_j / 1000:.1f} kJ kept in reserve"
        )
        return left - need >= reserve_j, why

    def _check_budget(self, stage: Stage, target: Target, power_w: float) -> None:
        """Never fly a leg that cannot return with a reserve (:meth:`_budget`): go home now instead; the battery
        is serviced and the rest flown in a new sortie."""
        fits, why = self._budget(stage, target, power_w)
        if not fits:
            self._fault(FaultKind.BATTERY_BUDGET, f"returning first: {why}")
            raise _ReturnHome

    def _fly_stage(self, stage: Stage, last_stage: bool = True) -> None:
        spec = get_module(stage.module)
        power = spec.drone_power_w + spec.module_power_w
        if spec.kind is ModuleKind.SENSOR:
            ready = max(self.drone.carrier.ready_at_s(q) for q in stage.quantities())
            if ready > self.drone.clock.now_s():
                self.drone.wait(ready - self.drone.clock.now_s())
            self._calibrate(stage)
        for n, sortie in enumerate(stage.sorties):
            last_sortie = last_stage and n == len(stage.sorties) - 1
            remaining = list(sortie.targets)
            while remaining:
                if self._sorties >= self.config.max_sorties:
                    self._fault(FaultKind.INFEASIBLE, "sortie limit reached")
                    raise _Stop(FinalState.DOCKED)
                need = sortie.energy_j * len(remaining) / max(len(sortie.targets), 1)
                enough = sortie_energy_ok(
                    need, self.drone.usable_energy_j(power), self.model.reserve_fraction
                )
                # the first leg is checked on the pad too: no take-off only to come straight back
                if self._low_battery_return or not enough or not self._budget(stage, remaining[0], power)[0]:
                    self._low_battery_return = False
                    try:
                        service: BatteryServiceResult = self.station.service_battery(self.drone)
                    except HardwareError as exc:
                        self._station_failed("servicing the battery", exc)
                    self._services.append(service)
                self._sorties += 1
                try:
                    height = self._takeoff_height(stage, remaining[0])
                    res = self.drone.take_off(height)
                    self._airborne, self._seated = True, False
                    self._check(res)
                    pad = self.station.pad
                    self._at = (pad.x_m, pad.y_m, pad.z_m + height) if res.arrived else None
                    while remaining and not self._cancelled() and not self._goal_reached():
                        target = remaining[0]
                        self._check_budget(stage, target, power)
                        point = self._act(stage, target, self._leg_of(stage, target))
                        self._points.append(point)  # as read: a race compares raw readings
                        if self._on_point is not None:
                            self._on_point(corrected(point, self._calibrations))
                        remaining.pop(0)
                except _ReturnHome:
                    self._low_battery_return = True
                except HardwareError as exc:
                    target = remaining.pop(0)
                    self._points.append(
                        PointResult(
                            target,
                            self._leg_of(stage, target),
                            stage.kind,
                            stage.module,
                            PointStatus.FAILED,
                            note=str(exc),
                        )
                    )
                if self._may_park(last_sortie, remaining):
                    self._parked = True
                    if self._goal_reached():
                        raise _Done
                    return
                self._safe_return()
                if self._goal_reached():
                    raise _Done
                if self._cancelled():
                    self._fault(
                        FaultKind.CANCELLED, "stopped on request (cancelled, or its goal was reached)"
                    )
                    raise _Stop(FinalState.DOCKED)

    def run(self, plan: MissionPlan) -> MissionResult:
        """Fly ``plan``; never raises for flight faults (they are in the result)."""
        self._plan = plan
        self._space = FlightSpace(plan.no_fly)
        self._faults: list[Fault] = []
        self._points: list[PointResult] = []
        self._swaps: list[SwapResult] = []
        self._services: list[BatteryServiceResult] = []
        self._calibrations: list[Calibration] = []
        self._calibration_notes: list[str] = []
        self._calibrated: set[str] = set()
        self._path: list[tuple[float, float, float, float]] = []
        self._sorties = 0
        self._returning = False
        self._low_battery_return = False
        self._airborne = self.drone.flying
        self._seated = False  # what the funnel last said (a mission may start in the air)
        self._parked = False
        self._t0 = self.drone.clock.now_s()
        self._e0 = self.drone.energy_used_j()
        self.drone.connect()
        self._trace()
        final = FinalState.DOCKED
        stopped = goal = False
        try:
            if not self.drone.flying and not self._dock().seated:
                self._fault(FaultKind.LANDING_FAILED, "the drone does not sit in the funnel at the start")
                raise _Stop(FinalState.ON_PAD_UNSEATED)
            for i, stage in enumerate(plan.stages):
                if not self._swap(stage):
                    for leg in stage.legs:
                        for t in leg.targets:
                            self._points.append(
                                PointResult(
                                    t,
                                    leg.name,
                                    leg.kind,
                                    stage.module,
                                    PointStatus.SKIPPED,
                                    note="module swap failed",
                                )
                            )
                    continue
                self._fly_stage(stage, last_stage=i == len(plan.stages) - 1)
        except _Stop as stop:
            final, stopped = stop.state, True
        except _Done:
            goal = True
        except (
            HardwareError
        ) as exc:  # the drone's or its carrier's own error (a link, a sensor): end where it is
            self._fault(FaultKind.HARDWARE_FAILED, str(exc))
            final, stopped = self._set_down(), True
        if self._parked:
            final = FinalState.HOVERING
        done_ids = {(p.leg, p.target.id) for p in self._points}
        for stage in plan.stages:
            for leg in stage.legs:
                for t in leg.targets:
                    if (leg.name, t.id) not in done_ids and not any(
                        p.target.id == t.id and p.leg in {lg.name for lg in stage.legs} for p in self._points
                    ):
                        self._points.append(
                            PointResult(
                                t,
                                leg.name,
                                leg.kind,
                                stage.module,
                                PointStatus.SKIPPED,
                                note="not needed: goal reached" if goal else "not reached",
                            )
                        )
        self._stopped, self._goal, self._final = stopped, goal, final
        return self._result()

    def return_home(self) -> MissionResult:
        """Fly a parked mission's drone back to the pad and land it; the whole mission's result (return included).

        A mission that is not parked is left as it is (its result is returned again)."""
        if self._parked:
            self._parked = False
            self._final = FinalState.DOCKED
            try:
                self._safe_return()
            except _Stop as stop:
                self._final, self._stopped = stop.state, True
        return self._result()

    def _result(self) -> MissionResult:
        # a point interrupted (e.g. by a low battery) and redone later counts once, as done
        wanted = {(p.leg, p.target.id) for p in self._points}
        done = {(p.leg, p.target.id) for p in self._points if p.status is PointStatus.DONE}
        if self._goal:
            status = MissionStatus.GOAL_REACHED
        elif done == wanted and not self._stopped:
            status = MissionStatus.COMPLETED
        elif self._stopped:
            status = MissionStatus.ABORTED
        elif not done:
            status = MissionStatus.FAILED
        else:
            status = MissionStatus.PARTIAL
        return MissionResult(
            status=status,
            final_state=self._final,
            points=tuple(corrected(p, self._calibrations) for p in self._points),
            faults=tuple(self._faults),
            swaps=tuple(self._swaps),
            battery_services=tuple(self._services),
            sorties=self._sorties,
            duration_s=self.drone.clock.now_s() - self._t0,
            energy_j=self.drone.energy_used_j() - self._e0,
            path=tuple(self._path),
            calibrations=tuple(self._calibrations),
            calibration_notes=tuple(self._calibration_notes),
        )
