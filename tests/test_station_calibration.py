"""Issue 23: the station's reference thermometer-hygrometer and light sensor, and a module zeroed against it when it
is picked up. The reference units carry their own datasheet errors (SHT45 ±0.1 °C / ±1.0 % RH, OPT3001 ±10 %),
fixed per kit; the zeroing is measured against the units' true errors (the test is the referee); a real station's
reference is read over the carrier board's wire protocol from the address ``?reference=tcp://...``."""

from __future__ import annotations

import re
import socket
import threading

import numpy as np
import pytest

from flexifly.drone.base import PadPose
from flexifly.drone.carrier_net import CarrierServer
from flexifly.drone.modules import get_module
from flexifly.drone.sensors import Reading, Series
from flexifly.drone.sim import SimDrone
from flexifly.drone.station import STATIONS
from flexifly.drone.station.base import SlotContent
from flexifly.drone.station.reference import REFERENCE_PARTS, BoardReference, SimReference
from flexifly.drone.station.sim import SimStation
from flexifly.errors import HardwareError
from flexifly.mission.calibrate import WINDOW_S, calibrate
from flexifly.mission.executor import MissionExecutor
from flexifly.mission.plan import plan_mission
from flexifly.mission.result import Leg, LegKind, Target
from flexifly.world.quantities import Quantity

PAD = PadPose(1.0, 1.0, 0.3, 0.0)
T, H, L = Quantity.TEMPERATURE, Quantity.HUMIDITY, Quantity.LIGHT
AIR = {T: 22.0, H: 45.0, L: 400.0}


class Uniform:
    """The same air everywhere and always (the test's own field)."""

    def sample(self, quantity: Quantity, points_m: np.ndarray, t_s: float) -> np.ndarray:
        return np.full(len(points_m), AIR.get(quantity, 0.0), dtype=float)


def _reference(drone: SimDrone, unit_seed: int) -> SimReference:
    return SimReference(Uniform(), (PAD.x_m, PAD.y_m, PAD.z_m - 0.05), drone.clock.now_s, unit_seed, seed=3)


def _unit_error(sensor: object, true: float) -> float:
    """A simulated unit's fixed error at ``true`` (simulator truth, read by the test only)."""
    return float(sensor._unit.error(true, 0.0))  # type: ignore[attr-defined]


def test_the_reference_units_stay_within_their_datasheet_and_differ_between_kits() -> None:
    errors = {T: [], H: [], L: []}
    for kit in range(60):
        drone = SimDrone(PAD, Uniform())
        ref = _reference(drone, kit)
        drone.wait(10.0)
        for q in errors:
            errors[q].append(float(np.mean(ref.recent(q, 10.0).values)) - AIR[q])
        again = _reference(SimDrone(PAD, Uniform()), kit)  # the same kit: the same units
        assert _unit_error(again._sensors[T], 22.0) == _unit_error(ref._sensors[T], 22.0)
    bounds = {T: 0.1, H: 1.0, L: 0.10 * AIR[L]}
    for q, e in errors.items():
        e_arr = np.asarray(e)
        # within the typical band (plus the mean of ten readings' noise), and not all the same unit
        assert np.abs(e_arr).max() <= bounds[q] * 1.05 + 0.05, q
        assert e_arr.std() > 0.2 * bounds[q], q


def test_a_module_picked_up_is_zeroed_to_its_units_error_against_the_reference() -> None:
    """The offset found on the pad is the module unit's error less the reference unit's (plus the little heat
    the carrier put into the module meanwhile), for temperature and humidity; the light module's gain likewise."""
    for kit in range(6):
        drone = SimDrone(PAD, Uniform(), seed=kit, unit_seed=kit)
        ref = _reference(drone, kit)
        drone.connector.attach(get_module("temp_moisture"), 0.0, 1.0, None)
        drone.wait(1.0)
        cals, notes = calibrate(drone, ref, "temp_moisture", "SHT3x", (T, H))
        assert not notes and {c.quantity for c in cals} == {T, H}
        sensors = drone._carrier._sensors  # simulator truth
        heat = drone._carrier.self_heating_k
        for c in cals:
            true = AIR[c.quantity]
            expected = _unit_error(sensors[c.quantity], true) - _unit_error(ref._sensors[c.quantity], true)
            if c.quantity is T:
                expected += heat / 2  # the heat rose from ~0 over the window
                assert c.offset == pytest.approx(expected, abs=0.03), kit
            else:
                assert c.offset == pytest.approx(expected, abs=0.2), kit
            assert c.gain == 1.0 and not c.relative and c.duration_s == WINDOW_S
            # what is left is the reference's accuracy, not the module's ±0.2 °C / ±2 % RH
            assert c.accuracy(true) == pytest.approx(
                REFERENCE_PARTS[c.quantity].accuracy.offset_abs, abs=0.05
            )
        light = SimDrone(PAD, Uniform(), seed=kit, unit_seed=kit)
        lref = _reference(light, kit)
        light.connector.attach(get_module("light"), 0.0, 1.0, None)
        light.wait(1.0)
        (lc,), _ = calibrate(light, lref, "light", "BH1750", (L,))
        g_mod = 1.0 + _unit_error(light._carrier._sensors[L], 400.0) / 400.0
        g_ref = 1.0 + _unit_error(lref._sensors[L], 400.0) / 400.0
        assert lc.relative and lc.gain == pytest.approx(g_mod / g_ref, rel=0.01), kit


def test_a_station_too_dark_for_a_light_gain_says_so_and_calibrates_nothing() -> None:
    dark = {**AIR, L: 5.0}

    class Dark(Uniform):
        def sample(self, quantity: Quantity, points_m: np.ndarray, t_s: float) -> np.ndarray:
            return np.full(len(points_m), dark[quantity], dtype=float)

    drone = SimDrone(PAD, Dark())
    ref = SimReference(Dark(), (PAD.x_m, PAD.y_m, PAD.z_m - 0.05), drone.clock.now_s)
    drone.connector.attach(get_module("light"), 0.0, 1.0, None)
    cals, notes = calibrate(drone, ref, "light", "BH1750", (L,))
    assert cals == [] and len(notes) == 1 and "too dark" in notes[0]


def _mission(station: SimStation, drone: SimDrone, known: dict | None = None):
    leg = Leg("air", LegKind.SENSE, (Target("p", 2.0, 2.0, 1.0),), (T, H))
    plan = plan_mission([leg], PAD, drone.module.name if drone.module else None)
    return MissionExecutor(drone, station, calibrations=known).run(plan)


def test_a_mission_comes_back_with_corrected_readings_and_its_calibration() -> None:
    """The same kit and the same flight, with and without the station's reference: with it, the readings carry the
    calibration (the unit's offset removed), and a second mission with the module still on is not zeroed again."""
    kit = 5
    results = {}
    for with_ref in (False, True):
        drone = SimDrone(PAD, Uniform(), seed=1, unit_seed=kit)
        drone.connect()
        station = SimStation(PAD, slots=None, seed=1)
        if with_ref:
            station.reference = _reference(drone, kit)
        assert station.dock(drone).seated
        known: dict = {}
        res = _mission(station, drone, known)
        assert res.status.value == "completed", res.faults
        results[with_ref] = (res, known, drone, station)
    plain, (cal_res, known, drone, station) = results[False][0], results[True]
    assert plain.calibrations == () and {c.quantity for c in cal_res.calibrations} == {T, H}
    by_q = {c.quantity: c for c in cal_res.calibrations}
    for q in (T, H):
        raw = next(r for r in plain.points[0].readings if r.quantity is q).value
        fixed = next(r for r in cal_res.points[0].readings if r.quantity is q).value
        # the same offset came off (the two flights differ only by their noise and the 5 s on the pad)
        assert raw - fixed == pytest.approx(by_q[q].offset, abs=0.15 if q is T else 0.6)
    again = _mission(station, drone, known)
    assert again.calibrations == cal_res.calibrations  # kept: the module stayed on


# -- the real station: Marlin board + the reference board on the station's Pi, each at the wire -----------------


class QuietMarlin:
    """A Marlin board on a TCP socket that answers every numbered line ``ok`` (and M114 with a position)."""

    def __init__(self) -> None:
        self.srv = socket.socket()
        self.srv.bind(("127.0.0.1", 0))
        self.srv.listen(1)
        self.port = self.srv.getsockname()[1]
        threading.Thread(target=self._serve, daemon=True).start()

    def _serve(self) -> None:
        conn, _ = self.srv.accept()
        f = conn.makefile("rwb", buffering=0)
        f.write(b"start\n")
        for raw in f:
            line = raw.decode().strip()
            m = re.fullmatch(r"N\d+ (.*)\*\d+", line)
            cmd = m.group(1) if m else line
            f.write(b"X:0.00 Y:0.00 Z:0.00 E:0.00 Count X:0\nok\n" if cmd == "M114" else b"ok\n")
        conn.close()


class ReferenceBoard:
    """The station Pi's board: its SHT45 and OPT3001 (simulated units on uniform air) on its own clock, which
    runs with the drone's from another origin (the Pi's uptime)."""

    def __init__(self, unit_seed: int, drone: SimDrone) -> None:
        self.now_s = lambda: drone.clock.now_s() + 1000.0
        self.ref = SimReference(Uniform(), (0.0, 0.0, 0.0), self.now_s, unit_seed, seed=9)

    def latest(self, quantity: Quantity) -> Reading | None:
        s = self.ref.recent(quantity, 1.0)
        return Reading(quantity, s.values[-1], s.unit, s.t_s[-1], s.part) if len(s) else None

    def series(self, quantity: Quantity, since_s: float | None = None) -> Series:
        return self.ref.recent(quantity, self.now_s() - (since_s if since_s is not None else 0.0))

    def __getattr__(self, name: str) -> object:  # no module, camera or hatch on this board
        raise HardwareError(f"the reference board has no {name}")


def test_the_real_station_reads_its_reference_over_the_carrier_wire_and_zeroes_a_module() -> None:
    drone = SimDrone(PAD, Uniform(), seed=2, unit_seed=4)
    board = ReferenceBoard(4, drone)
    server = CarrierServer(board, "127.0.0.1", 0)  # type: ignore[arg-type]
    server.serve_in_thread()
    marlin = QuietMarlin()
    try:
        station = STATIONS.create(
            f"serial://127.0.0.1:{marlin.port}?reference=tcp://127.0.0.1:{server.port}",
            pad=PAD,
            slots=(SlotContent("temp_moisture"),),
            reset_wait_s=0.0,
        )
        assert isinstance(station.reference, BoardReference)
        drone.wait(30.0)  # the Pi has been reading for a while
        series = station.reference.recent(T, 5.0)
        assert series.part == "SHT45" and 20 <= len(series) <= 21  # 4 Hz
        assert series.t_s[-1] - series.t_s[0] <= 5.0 + 1e-9 and series.t_s[-1] > 1000.0  # the Pi's clock
        assert series.values == board.ref.recent(T, 5.0).values  # what the Pi read, unchanged by the wire
        with pytest.raises(HardwareError, match="does not read"):
            station.reference.recent(Quantity.CO2, 5.0)
        # a module on the drone zeroed against the remote reference
        drone.connector.attach(get_module("temp_moisture"), 0.0, 1.0, None)
        drone.wait(1.0)
        (c,), notes = calibrate(drone, station.reference, "temp_moisture", "SHT3x", (T,))
        expected = _unit_error(drone._carrier._sensors[T], 22.0) - _unit_error(board.ref._sensors[T], 22.0)
        assert not notes and c.reference_part == "SHT45"
        assert c.offset == pytest.approx(expected + drone._carrier.self_heating_k / 2, abs=0.03)
    finally:
        server.shutdown()
        server.server_close()
