"""Ground station on a Marlin board (the seed's Ender-3 chassis) over a serial line: ``serial://...``.

Addresses: ``serial:///dev/ttyUSB0?baud=115200`` (a local port) or ``serial://HOST:PORT`` (a TCP serial bridge such
as ser2net, opened as pyserial ``socket://HOST:PORT``).

Axes: the conveyor belt runs on the extruder stepper (``M302 P1`` allows cold extrusion, ``M83`` relative E), the
gripper rides the Z axis, the gripper jaws are a servo (``M280``), the battery charger relay is a pin (``M42``).
The station's reference thermometer-hygrometer and light sensor (drone.station.reference) are not on the Marlin
board: they sit on the station's own Raspberry Pi, served over the carrier board's wire protocol, and the address
names it: ``serial:///dev/ttyUSB0?reference=tcp://station-pi:7071``.
Host protocol: numbered lines with an XOR checksum (``N<n> <cmd>*<cs>``); wait for ``ok``; ``echo:busy`` is a
keep-alive; ``Resend: <n>`` re-sends from line n; ``Error:`` without a resend is a fault (:class:`HardwareError`).
"""

from __future__ import annotations

import re
import time
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any, Protocol

from flexifly.drone.base import Drone, PadPose
from flexifly.drone.modules import ModuleKind, get_module
from flexifly.drone.station.base import (
    BatteryService,
    BatteryServiceResult,
    DockResult,
    GroundStation,
    PadKind,
    PendingSwap,
    SlotContent,
    SwapFailure,
    SwapResult,
    serves,
    wanted,
)
from flexifly.drone.station.reference import BoardReference, ReferenceSensors
from flexifly.errors import ConfigError, HardwareError, MissingExtraError
from flexifly.registry import Address


class SerialPort(Protocol):
    """The part of a pyserial ``Serial`` the driver uses."""

    def write(self, data: bytes) -> int | None: ...

    def readline(self) -> bytes: ...

    def reset_input_buffer(self) -> None: ...

    def close(self) -> None: ...


def checksum(line: str) -> int:
    """Marlin's line checksum: XOR of every byte of ``N<n> <cmd>``."""
    cs = 0
    for b in line.encode("ascii"):
        cs ^= b
    return cs


_POS = re.compile(r"([XYZE]):(-?\d+(?:\.\d+)?)")


class MarlinLink:
    """Numbered, checksummed G-code lines; each :meth:`send` returns the reply lines before ``ok``."""

    def __init__(self, port: SerialPort, reply_timeout_s: float = 30.0, max_resends: int = 5) -> None:
        self.port = port
        self.reply_timeout_s = reply_timeout_s
        self.max_resends = max_resends
        self._n = 0
        self._history: dict[int, str] = {}

    def drain_banner(self, quiet_s: float = 0.5, wait_s: float = 3.0) -> list[str]:
        """Read the start-up banner: wait up to ``wait_s`` for its first line (a board resets when the port opens),
        then read until the board has been quiet for ``quiet_s`` (its banner lines come with gaps)."""
        lines: list[str] = []
        start = last = time.monotonic()
        while True:
            raw = self.port.readline()
            now = time.monotonic()
            if raw:
                lines.append(raw.decode("ascii", "replace").strip())
                last = now
            elif (lines and now - last >= quiet_s) or (not lines and now - start >= wait_s):
                return lines

    def reset_numbering(self) -> None:
        self._n = 0
        self._history.clear()
        self._write_raw("M110 N0")
        self._await_ok("M110 N0")

    def _write_raw(self, text: str) -> None:
        self.port.write((text + "\n").encode("ascii"))

    def _frame(self, n: int, cmd: str) -> str:
        body = f"N{n} {cmd}"
        return f"{body}*{checksum(body)}"

    def send(self, cmd: str) -> list[str]:
        """Send one G-code command and wait for its ``ok``; handles busy, resend and errors."""
        cmd = cmd.strip()
        if not cmd or "\n" in cmd:
            raise ConfigError(f"one G-code command per line, got {cmd!r}")
        self._n += 1
        self._history[self._n] = cmd
        self._write_raw(self._frame(self._n, cmd))
        return self._await_ok(cmd)

    def _await_ok(self, cmd: str) -> list[str]:
        replies: list[str] = []
        error: str | None = None
        resends = 0
        deadline = time.monotonic() + self.reply_timeout_s
        while True:
            raw = self.port.readline()
            if not raw:
                if time.monotonic() > deadline:
                    raise HardwareError(f"Marlin did not answer '{cmd}' within {self.reply_timeout_s:.0f} s")
                continue
            line = raw.decode("ascii", "replace").strip()
            if line.startswith("echo:busy"):
                deadline = time.monotonic() + self.reply_timeout_s
                continue
            if line.startswith(("Resend:", "rs ")):
                n = int(re.findall(r"\d+", line)[0])
                resends += 1
                if resends > self.max_resends or n not in self._history:
                    raise HardwareError(f"Marlin asked to resend line {n} too often or unknown ({line})")
                # Marlin answers "ok" for the rejected line; then expects line n again.
                self._consume_ok()
                for k in range(n, self._n + 1):
                    self._write_raw(self._frame(k, self._history[k]))
                error = None
                continue
            if line.startswith("Error:"):
                error = line
                continue
            if line.startswith("ok"):
                if error is not None:
                    raise HardwareError(f"Marlin error on '{cmd}': {error}")
                if len(line) > 2:
                    replies.append(line[2:].strip())
                return replies
            replies.append(line)

    def _consume_ok(self) -> None:
        deadline = time.monotonic() + self.reply_timeout_s
        while time.monotonic() < deadline:
            raw = self.port.readline()
            if raw and raw.decode("ascii", "replace").strip().startswith("ok"):
                return
        raise HardwareError("Marlin did not acknowledge a resend request")

    def position(self) -> dict[str, float]:
        """Axis positions from ``M114`` (mm)."""
        for line in self.send("M114"):
            found = dict(_POS.findall(line.split("Count")[0]))
            if found:
                return {k: float(v) for k, v in found.items()}
        raise HardwareError("M114 gave no position")


@dataclass(frozen=True)
class MarlinStationConfig:
    """Geometry of the Ender-3 station (mm, mm/min, servo degrees, pin numbers)."""

    pad: PadPose
    pad_kind: PadKind = PadKind.GROOVED
    slots: tuple[SlotContent, ...] = ()
    slot_pitch_mm: float = 60.0  # conveyor travel (E axis) between neighbouring slots
    conveyor_feed_mm_min: float = 6000.0
    charge_rate_c: float = 1.0  # the charger's rate in C (capacity per hour): a full charge in about an hour
    charge_stall_s: float = (
        300.0  # no rise in charge for this long with the relay closed: the charger is not working
    )
    charge_slack: float = (
        1.5  # give up after this many times the expected charging time (plus the stall window)
    )
    gripper_down_z_mm: float = 5.0
    gripper_up_z_mm: float = 45.0  # module pressed onto the drone's connector
    gripper_feed_mm_min: float = 1500.0
    jaw_servo: int = 0
    jaw_open_deg: int = 90
    jaw_closed_deg: int = 20
    charger_pin: int = 4
    attach_retries: int = 2
    identity_wait_s: float = 0.3


class MarlinStation(GroundStation):
    """Drives the station's conveyor, gripper and charger through a :class:`MarlinLink`."""

    def __init__(
        self, link: MarlinLink, config: MarlinStationConfig, reference: ReferenceSensors | None = None
    ) -> None:
        self.reference = reference
        self.link = link
        self.config = config
        self.pad = config.pad
        self.pad_kind = config.pad_kind
        self._slots = list(config.slots)
        self._conveyor_slot = 0
        self._homed = False

    def home(self) -> None:
        """Home the axes and set up the conveyor (cold extrusion, relative E) and open jaws."""
        c = self.config
        self.link.reset_numbering()
        for cmd in ("G28", "G90", "M302 P1", "M83", f"M280 P{c.jaw_servo} S{c.jaw_open_deg}", "M400"):
            self.link.send(cmd)
        self._conveyor_slot = 0
        self._homed = True

    def close(self) -> None:
        """Close the serial port (the board keeps its position; the next session homes again)."""
        self.link.port.close()

    def rack(self) -> tuple[SlotContent, ...]:
        return tuple(self._slots)

    def dock(self, drone: Drone) -> DockResult:
        """The Marlin board cannot see the drone: seated means landed; the swap's identity check confirms it."""
        if drone.flying:
            return DockResult(False, float("nan"), float("nan"), "the drone has not landed")
        return DockResult(True, float("nan"), float("nan"))

    def _conveyor_to(self, slot: int) -> None:
        c = self.config
        delta = (slot - self._conveyor_slot) * c.slot_pitch_mm
        if delta:
            self.link.send(f"G1 E{delta:.2f} F{c.conveyor_feed_mm_min:.0f}")
            self.link.send("M400")
        self._conveyor_slot = slot

    def _gripper(self, up: bool) -> None:
        c = self.config
        z = c.gripper_up_z_mm if up else c.gripper_down_z_mm
        self.link.send(f"G1 Z{z:.2f} F{c.gripper_feed_mm_min:.0f}")
        self.link.send("M400")

    def _jaws(self, closed: bool) -> None:
        c = self.config
        self.link.send(f"M280 P{c.jaw_servo} S{c.jaw_closed_deg if closed else c.jaw_open_deg}")

    def swap_module(self, drone: Drone, module: str | None, payload: str | None = None) -> SwapResult:
        if not self._homed:
            self.home()
        t0 = drone.clock.now_s()
        attempts = 0

        def result(
            ok: bool, failure: SwapFailure | None = None, detail: str = "", removed: str | None = None
        ) -> SwapResult:
            attached = drone.module.name if drone.module is not None else None
            return SwapResult(
                ok, module, attached, removed, drone.clock.now_s() - t0, attempts, failure, detail
            )

        if drone.flying:
            return result(False, SwapFailure.NOT_DOCKED, "the drone has not landed")
        spec = get_module(module) if module is not None else None
        current = drone.module
        if (
            current is not None
            and spec is not None
            and current.name == spec.name
            and serves(spec.name, payload, drone.carrier.payload)
        ):
            return result(True)
        target = None
        if spec is not None:
            target = next(
                (
                    i
                    for i, s in enumerate(self._slots)
                    if s.module == spec.name and serves(spec.name, payload, s.payload)
                ),
                None,
            )
            if target is None:
                return result(
                    False, SwapFailure.EMPTY_SLOT, f"no rack slot holds {wanted(spec.name, payload)}"
                )
        removed = None
        try:
            if current is not None:
                free = next((i for i, s in enumerate(self._slots) if s.module is None), None)
                if free is None:
                    return result(False, SwapFailure.NO_FREE_SLOT, "the rack has no free slot")
                # an actuator goes back with what its hatch still holds (the carrier's record of it)
                held = drone.carrier.payload if current.kind is ModuleKind.ACTUATOR else None
                self._conveyor_to(free)
                self._gripper(up=True)
                self._jaws(closed=True)
                self._gripper(up=False)  # pulls the module off the magnets
                self._jaws(closed=False)
                # read the connector again: it must be empty (and the carrier forgets the old hatch's payload)
                left = drone.module
                if left is not None:
                    return result(
                        False, SwapFailure.HARDWARE, f"'{left.name}' still attached after the detach"
                    )
                removed = current.name
                self._slots[free] = SlotContent(current.name, held)
            if spec is None or target is None:
                return result(True, removed=removed)
            slot = self._slots[target]
            self._conveyor_to(target)
            self._jaws(closed=True)
            while True:
                attempts += 1
                self._gripper(up=True)
                drone.wait(self.config.identity_wait_s)
                seen = drone.module
                if seen is not None:
                    # the module has left its slot; the hatch cannot sense its payload: tell the carrier now,
                    # before the gripper's last moves (an error there must not leave a stale record)
                    self._slots[target] = SlotContent()
                    if (
                        seen.name == spec.name
                        and spec.kind is ModuleKind.ACTUATOR
                        and slot.payload is not None
                    ):
                        drone.carrier.load_payload(slot.payload)
                    break
                self._gripper(up=False)
                if attempts > self.config.attach_retries:
                    self._jaws(closed=False)
                    return result(False, SwapFailure.NOT_SEATED, "no identity read after retries", removed)
            self._jaws(closed=False)
            self._gripper(up=False)
        except HardwareError as exc:
            return result(False, SwapFailure.HARDWARE, str(exc), removed)
        if seen.name != spec.name:
            return result(False, SwapFailure.WRONG_IDENTITY, f"carrier board reads '{seen.name}'", removed)
        return result(True, removed=removed)

    def begin_swap(self, drone: Drone, module: str | None, payload: str | None = None) -> PendingSwap:
        """The swap on a thread from now: the G-code exchange and the identity check need nothing from the caller,
        which may meanwhile run the models (not fly the drone, nor talk to this station)."""
        return PendingSwap(lambda: self.swap_module(drone, module, payload), background=True)

    def service_battery(self, drone: Drone, min_soc: float = 0.95) -> BatteryServiceResult:
        """Close the charger relay (``M42``) and wait until the drone reports ``min_soc``; the relay is opened
        again whatever happens. Raises :class:`HardwareError` when the charge stops rising for
        ``charge_stall_s`` (a charger or contact fault) or takes ``charge_slack`` times longer than expected."""
        t0 = drone.clock.now_s()
        soc = drone.battery().soc
        if soc >= min_soc:
            return BatteryServiceResult(BatteryService.NONE, 0.0, soc)
        c = self.config
        expected_s = self.battery_service_estimate_s(drone, min_soc)
        deadline = t0 + c.charge_slack * expected_s + c.charge_stall_s
        best, best_t = soc, t0
        self.link.send(f"M42 P{c.charger_pin} S255")
        try:
            while soc < min_soc:
                drone.wait(10.0)
                now, soc = drone.clock.now_s(), drone.battery().soc
                if soc > best + 0.005:
                    best, best_t = soc, now
                if now - best_t >= c.charge_stall_s:
                    raise HardwareError(
                        f"the battery is not charging: {soc:.0%} after {now - t0:.0f} s with the charger relay"
                        f" (pin {c.charger_pin}) closed; check the pad's contacts and the charger"
                    )
                if now >= deadline:
                    raise HardwareError(
                        f"charging too slow: {soc:.0%} after {now - t0:.0f} s (expected {min_soc:.0%} in about"
                        f" {expected_s:.0f} s at {c.charge_rate_c:g}C)"
                    )
        finally:
            self.link.send(f"M42 P{c.charger_pin} S0")
        return BatteryServiceResult(BatteryService.CHARGE, drone.clock.now_s() - t0, soc)

    def battery_service_estimate_s(self, drone: Drone, min_soc: float = 0.95) -> float:
        """Charging in place at the pack's :attr:`MarlinStationConfig.charge_rate_c` (Crazyflie: about 1C)."""
        soc = drone.battery().soc
        return 0.0 if soc >= min_soc else (min_soc - soc) * 3600.0 / self.config.charge_rate_c


def open_port(address: Address, timeout_s: float = 0.2) -> SerialPort:
    """Open the serial port an address names (pyserial is imported only here)."""
    try:
        import serial
    except ImportError as exc:
        raise MissingExtraError("the Marlin ground station", "station", "pyserial") from exc
    raw_baud = address.query.get("baud", "115200")
    try:
        baud = int(raw_baud)
    except ValueError:
        baud = 0
    if baud <= 0:
        raise ConfigError(
            f"serial address '{address.raw}': baud must be a positive whole number, got '{raw_baud}'"
        )
    url = f"socket://{address.netloc}" if address.netloc else address.path
    if not url:
        raise ConfigError(f"serial address names no port: '{address.raw}'")
    try:
        return serial.serial_for_url(url, baudrate=baud, timeout=timeout_s)
    except (serial.SerialException, ValueError, OSError) as exc:
        raise HardwareError(f"cannot open ground-station port '{url}': {exc}") from exc


def from_address(
    address: Address,
    *,
    pad: PadPose,
    pad_kind: PadKind | str = PadKind.GROOVED,
    slots: Sequence[SlotContent] = (),
    reset_wait_s: float = 2.0,
    **config: Any,
) -> MarlinStation:
    """Registry factory for ``serial://``: open the port, wait out the board's reset, drain the banner, home;
    ``?reference=tcp://HOST:PORT`` names the board that serves the station's reference sensors."""
    reference = None
    if "reference" in address.query:
        from flexifly.drone.carrier_net import from_address as carrier_at

        reference = BoardReference(carrier_at(Address.parse(address.query["reference"])))
    port = open_port(address)
    if reset_wait_s > 0:
        time.sleep(reset_wait_s)  # the board resets when the port opens
    link = MarlinLink(port)
    link.drain_banner()
    station = MarlinStation(
        link,
        MarlinStationConfig(pad=pad, pad_kind=PadKind(pad_kind), slots=tuple(slots), **config),
        reference,
    )
    station.home()
    return station
