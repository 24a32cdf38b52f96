"""Ground stations: the simulated funnel/conveyor/gripper, and the Marlin driver against an emulated board."""

from __future__ import annotations

import re
import socket
import threading
import time

import pytest
import serial

from flexifly.drone.base import DroneEventKind, MoveResult, PadPose
from flexifly.drone.modules import get_module
from flexifly.drone.sim import SimDrone
from flexifly.drone.station import STATIONS
from flexifly.drone.station.base import BatteryService, PadKind, PendingSwap, SlotContent, SwapFailure
from flexifly.drone.station.marlin import MarlinLink, MarlinStation, MarlinStationConfig, checksum
from flexifly.drone.station.sim import SimStation
from flexifly.errors import ConfigError, HardwareError
from flexifly.registry import Address

PAD = PadPose(0.5, 0.5, 0.3)


def _docked(kind: str = "grooved", seed: int = 0, slots=None) -> tuple[SimDrone, SimStation]:
    d = SimDrone(PAD, seed=seed)
    d.connect()
    st = SimStation(PAD, kind, slots=slots, seed=seed)
    assert st.dock(d).seated
    return d, st


def test_swap_detach_attach_verify_under_15_s() -> None:
    d, st = _docked()
    first = st.swap_module(d, "light")
    assert first.ok and first.attached == "light" and first.removed is None
    second = st.swap_module(d, "co2")
    assert second.ok and second.removed == "light" and d.module is not None and d.module.name == "co2"
    assert second.duration_s < 15.0
    assert any(s.module == "light" for s in st.rack())


def test_a_simulated_swap_asked_ahead_runs_when_collected() -> None:
    """The simulator's station does not work in the background: the swap runs, and its time passes, at result()."""
    d, st = _docked()
    pending = st.begin_swap(d, "light")
    assert d.module is None and d.clock.now_s() == 0.0
    res = pending.result()
    assert res.ok and d.module is not None and d.module.name == "light"
    assert d.clock.now_s() == pytest.approx(res.duration_s) and res.duration_s > 1.0
    assert pending.result() is res  # collected once, asked again: the same result, no second swap
    assert not pending.cancel()  # done: nothing to withdraw
    withdrawn = st.begin_swap(d, "co2")
    assert (
        withdrawn.cancel() and d.module.name == "light" and d.clock.now_s() == pytest.approx(res.duration_s)
    )

    def broken() -> None:
        raise HardwareError("conveyor jammed")

    with pytest.raises(HardwareError, match="jammed"):
        PendingSwap(broken, background=True).result()


def test_swap_failures_are_reported() -> None:
    d, st = _docked(slots=[SlotContent("light")])
    assert st.swap_module(d, "light").ok
    res = st.swap_module(d, "co2")
    assert not res.ok and res.failure is SwapFailure.EMPTY_SLOT
    res = st.swap_module(d, "light")  # already on
    assert res.ok and res.attempts == 0
    d2, st2 = _docked(slots=[SlotContent("co2")])
    st2.swap_module(d2, "co2")
    d2.take_off()
    assert st2.swap_module(d2, None).failure is SwapFailure.NOT_DOCKED


def test_not_seated_when_connector_misaligned() -> None:
    d = SimDrone(PAD, seed=0)
    assert not d.connector.attach(get_module("light"), 5.0, 2.5, None)
    assert d.module is None and d.carrier.module_identity() is None


def test_funnel_geometry_grooved_tolerates_more() -> None:
    results = {}
    for kind in (PadKind.PLAIN, PadKind.GROOVED):
        ok = 0
        for k in range(12):
            d = SimDrone(PAD, seed=10 + k)
            d.connect()
            st = SimStation(PAD, kind, seed=k)
            d.take_off()
            d.go_to(1.2, 1.0, 1.0)
            d.land_on_pad(PadPose(PAD.x_m + 0.07, PAD.y_m, PAD.z_m, 18.0))  # aim 7 cm and 18° off
            ok += st.dock(d).seated
        results[kind] = ok
    assert results[PadKind.GROOVED] > results[PadKind.PLAIN]


def test_battery_swap_and_charge() -> None:
    d, st = _docked()
    d.battery_pack._charge_ah *= 0.3
    res = st.service_battery(d)
    assert res.method is BatteryService.SWAP and res.soc_after > 0.95
    d2, st2 = _docked(slots=None)
    st2 = SimStation(PAD, "plain", spare_batteries=0)
    st2.dock(d2)
    d2.battery_pack._charge_ah *= 0.5
    res = st2.service_battery(d2, 0.9)
    assert res.method is BatteryService.CHARGE and res.soc_after >= 0.9 - 1e-6 and res.duration_s > 1000
    assert d2.battery_pack.soc == pytest.approx(res.soc_after)
    with pytest.raises(ConfigError):
        SimStation(PAD, "bumpy")


def test_a_charged_pack_warns_of_low_battery_again() -> None:
    """The warning is latched per pack: after charging in place (no spares) it fires again on the next flight
    (it did not, and the next flight ran until the motors cut)."""
    d = SimDrone(PAD, seed=0)
    d.connect()
    st = SimStation(PAD, "grooved", spare_batteries=0, seed=0)

    def fly_until_warned() -> DroneEventKind | None:
        d.take_off(0.7)
        while d.flying:
            res = d.hover(2.0)
            if res.interrupted_by in (DroneEventKind.LOW_BATTERY, DroneEventKind.BATTERY_DEPLETED):
                return res.interrupted_by
        return None

    assert fly_until_warned() is DroneEventKind.LOW_BATTERY
    d.land_on_pad(PAD)
    assert st.dock(d).seated
    assert st.service_battery(d).method is BatteryService.CHARGE
    assert fly_until_warned() is DroneEventKind.LOW_BATTERY
    with pytest.raises(HardwareError):
        d.charge_battery(10.0)  # still flying


# -- Marlin ------------------------------------------------------------------------------------------------------


class EmulatedMarlin:
    """A Marlin board on a TCP socket: numbered lines, checksums, one injected corruption, busy keep-alives.

    It also plays the physics the board drives: raising the closed gripper under the drone presses the module in
    that slot onto the simulated drone's connector; lowering it pulls the drone's module into the slot.
    """

    def __init__(self, drone: SimDrone, slots: list[str | None], corrupt_line: int | None = 3) -> None:
        self.drone = drone
        self.slots = slots
        self.corrupt_line = corrupt_line
        self.z = 0.0
        self.e = 0.0
        self.jaws_closed = False
        self.jaws_stuck = False  # a jammed servo: M280 no longer moves the jaws
        self.log: list[str] = []
        self.srv = socket.socket()
        self.srv.bind(("127.0.0.1", 0))
        self.srv.listen(1)
        self.port = self.srv.getsockname()[1]
        self.thread = threading.Thread(target=self._serve, daemon=True)
        self.thread.start()

    def _serve(self) -> None:
        conn, _ = self.srv.accept()
        f = conn.makefile("rwb", buffering=0)
        f.write(b"start\necho: Marlin 2.1.2\n")
        expected = 1
        for raw in f:
            line = raw.decode().strip()
            m = re.fullmatch(r"N(\d+) (.*)\*(\d+)", line)
            if m is None:  # unnumbered (M110)
                f.write(b"ok\n")
                expected = 1
                continue
            n, cmd, cs = int(m.group(1)), m.group(2), int(m.group(3))
            if n == self.corrupt_line:
                self.corrupt_line = None
                cs ^= 1
            if cs != checksum(f"N{n} {cmd}") or n != expected:
                f.write(
                    f"Error:checksum mismatch, Last Line: {expected - 1}\nResend: {expected}\nok\n".encode()
                )
                continue
            expected += 1
            self.log.append(cmd)
            f.write(self._run(cmd).encode())
        conn.close()

    def _slot(self) -> int:
        return round(self.e / 60.0)

    def _run(self, cmd: str) -> str:
        word, *args = cmd.split()
        vals = {a[0]: float(a[1:]) for a in args if len(a) > 1}
        if word == "M400":
            return "echo:busy: processing\nok\n"
        if word == "M114":
            return f"X:0.00 Y:0.00 Z:{self.z:.2f} E:{self.e:.2f} Count X:0 Y:0 Z:0\nok\n"
        if word == "M280" and not self.jaws_stuck:
            self.jaws_closed = vals.get("S", 90) < 45
        if word == "G28":
            self.z = self.e = 0.0
        if word in ("G0", "G1"):
            if "E" in vals:
                self.e += vals["E"]
            if "Z" in vals:
                up = vals["Z"] > self.z
                self.z = vals["Z"]
                slot = self._slot()
                c = self.drone.connector
                if up and self.jaws_closed and self.slots[slot] is not None and c.module is None:
                    c.attach(get_module(self.slots[slot]), 0.5, 2.5, None)
                    self.slots[slot] = None
                elif not up and self.jaws_closed and c.module is not None and self.slots[slot] is None:
                    self.slots[slot] = c.detach()[0].name
        if word == "M999":
            return "Error:Printer halted. kill() called!\nok\n"
        return "ok\n"


def _marlin(drone: SimDrone, slots: list[str | None]) -> tuple[EmulatedMarlin, MarlinStation]:
    board = EmulatedMarlin(drone, slots)
    port = serial.serial_for_url(f"socket://127.0.0.1:{board.port}", timeout=0.1)
    link = MarlinLink(port, reply_timeout_s=5.0)
    link.drain_banner()  # the banner may also arrive late, inside the first reply; send() skips it either way
    config = MarlinStationConfig(pad=PAD, slots=tuple(SlotContent(s) for s in slots))
    return board, MarlinStation(link, config)


def test_marlin_swap_over_gcode_with_resend() -> None:
    drone = SimDrone(PAD, seed=1)
    board, station = _marlin(drone, ["light", None, "co2"])
    res = station.swap_module(drone, "light")
    assert res.ok and res.attached == "light", res
    res = station.swap_module(drone, "co2")
    assert res.ok and res.removed == "light" and drone.module.name == "co2"
    assert board.slots == ["light", None, None]  # back into the first free slot
    assert board.log[:4] == ["G28", "G90", "M302 P1", "M83"]
    assert any(c.startswith("G1 E") for c in board.log) and "M400" in board.log
    assert station.link.position()["E"] == pytest.approx(120.0)
    res = station.swap_module(drone, "pm25")
    assert res.failure is SwapFailure.EMPTY_SLOT
    with pytest.raises(HardwareError, match="halted"):
        station.link.send("M999")


def test_marlin_tells_the_carrier_what_the_hatch_holds_and_keeps_it_when_the_actuator_goes_back() -> None:
    """The hatch cannot sense its payload: the station, which loaded it, records it on the carrier at the swap
    (a drop then releases it), and an actuator put back keeps what it still holds in the rack's record."""
    drone = SimDrone(PAD, seed=1)
    board = EmulatedMarlin(drone, ["actuator", None, "light"])
    port = serial.serial_for_url(f"socket://127.0.0.1:{board.port}", timeout=0.1)
    link = MarlinLink(port, reply_timeout_s=5.0)
    link.drain_banner()
    slots = (SlotContent("actuator", "medicine"), SlotContent(), SlotContent("light"))
    station = MarlinStation(link, MarlinStationConfig(pad=PAD, slots=slots))
    res = station.swap_module(drone, "actuator", "medicine")
    assert res.ok and drone.carrier.payload == "medicine"
    assert (
        station.swap_module(drone, "actuator", "medicine").attempts == 0
    )  # already on, loaded: nothing to do
    res = station.swap_module(drone, "light")
    assert res.ok and station.rack()[0] == SlotContent("actuator", "medicine")  # back in the first free slot
    res = station.swap_module(drone, "actuator")  # any loaded actuator
    assert res.ok and drone.carrier.payload == "medicine"
    res = station.swap_module(drone, "actuator", "snack")
    assert not res.ok and "no rack slot holds 'actuator' with 'snack'" in res.detail
    # jammed jaws cannot pull the module off: the station sees it still attached, and the rack is unchanged
    board.jaws_stuck = True
    rack = station.rack()
    res = station.swap_module(drone, "light")
    assert not res.ok and res.failure is SwapFailure.HARDWARE and "'actuator' still attached" in res.detail
    assert station.rack() == rack and drone.carrier.payload == "medicine"


def test_marlin_swap_asked_ahead_runs_in_the_background() -> None:
    """The G-code exchange starts at begin_swap: the module is on before anyone asks for the result."""
    drone = SimDrone(PAD, seed=1)
    board, station = _marlin(drone, ["light", None, "co2"])
    pending = station.begin_swap(drone, "light")
    deadline = time.monotonic() + 20.0
    while drone.module is None and time.monotonic() < deadline:
        time.sleep(0.01)
    assert drone.module is not None and drone.module.name == "light"
    assert not pending.cancel()  # under way on its thread: it cannot be withdrawn, only collected
    res = pending.result()
    assert res.ok and res.attached == "light" and board.slots == [None, None, "co2"]


class ChargingDrone(SimDrone):
    """The charger the board's relay switches: while pin 4 is high the pack charges at ``rate_c`` (0: broken)."""

    def __init__(self, board_log: list[str], rate_c: float, **kw) -> None:  # type: ignore[no-untyped-def]
        super().__init__(PAD, **kw)
        self.board_log, self.rate_c = board_log, rate_c

    def wait(self, duration_s: float) -> MoveResult:  # type: ignore[override]
        res = super().wait(duration_s)
        relay = [c for c in self.board_log if c.startswith("M42 P4 ")]
        if relay and relay[-1].endswith("S255") and self.rate_c > 0:
            self.charge_battery(duration_s * self.rate_c)
        return res


@pytest.mark.parametrize("rate_c", [1.0, 0.0, 0.3])
def test_marlin_charging_switches_the_relay_and_gives_up_on_a_charger_that_does_not_charge(
    rate_c: float,
) -> None:
    """M42 closes the charger relay and opens it again; a pack that stops charging (a dead charger) or charges
    far too slowly ends the wait with a named error instead of waiting forever (it did)."""
    log: list[str] = []
    drone = ChargingDrone(log, rate_c, seed=1, battery_soc=0.4)
    board, station = _marlin(drone, ["light", None])
    board.log = log
    t0 = drone.clock.now_s()
    if rate_c == 1.0:
        res = station.service_battery(drone, 0.9)
        assert res.method is BatteryService.CHARGE and res.soc_after >= 0.9
        assert 0.5 * 3600 * 0.9 < res.duration_s < 0.5 * 3600 * 1.2  # half the capacity at 1C
    else:
        with pytest.raises(HardwareError, match="not charging" if rate_c == 0 else "too slow"):
            station.service_battery(drone, 0.9)
        assert drone.clock.now_s() - t0 < 1.5 * 1800 + 400
    assert log[-1] == "M42 P4 S0"  # the relay is open again
    assert log.count("M42 P4 S255") == 1


def test_serial_address_errors() -> None:
    with pytest.raises(HardwareError, match="cannot open"):
        STATIONS.create("serial://127.0.0.1:1", pad=PAD, reset_wait_s=0)
    with pytest.raises(ConfigError):
        STATIONS.create("sim://?pad=grooved")
    st = STATIONS.create("sim://?pad=plain", pad=PAD)
    assert isinstance(st, SimStation) and st.pad_kind is PadKind.PLAIN
    assert Address.parse("serial:///dev/ttyUSB0?baud=115200").query["baud"] == "115200"
    for bad in ("abc", "-9600", "0"):  # "abc" was a ValueError traceback
        with pytest.raises(ConfigError, match="baud must be a positive whole number"):
            STATIONS.create(f"serial:///dev/ttyUSB0?baud={bad}", pad=PAD, reset_wait_s=0)
