"""The ground station interface: a funnel landing pad, a rack of module slots on a conveyor, a vertical gripper.

A mission lands the drone on :attr:`GroundStation.pad`, calls :meth:`dock` to learn whether the funnel seated it,
then :meth:`swap_module` (detach, move the conveyor, attach, verify the identity the carrier board reads) and
:meth:`service_battery`. Results are typed; failures are values with a :class:`SwapFailure` reason, not exceptions,
so the mission can retry and report. :meth:`begin_swap` asks for a swap ahead of a flight, so that a station that
works in the background fits the module while the caller does something else (the models look at the frames).
"""

from __future__ import annotations

import threading
from abc import ABC, abstractmethod
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from enum import StrEnum

from flexifly.drone.base import Drone, PadPose
from flexifly.drone.modules import CATALOGUE, ModuleKind, get_module
from flexifly.drone.station.reference import ReferenceSensors
from flexifly.errors import ConfigError, HardwareError


def serves(module: str | None, payload: str | None, held: str | None) -> bool:
    """Whether a ``module`` holding ``held`` answers a request for ``module`` with ``payload``: the named payload;
    asked for none, any module but an actuator with an empty hatch (it would fly to drop nothing)."""
    if payload is not None:
        return held == payload
    return module is None or held is not None or get_module(module).kind is not ModuleKind.ACTUATOR


def wanted(module: str, payload: str | None) -> str:
    """What a swap asked the rack for, in words: ``'actuator' with 'medicine'``, ``a loaded 'actuator'``."""
    if payload is not None:
        return f"'{module}' with '{payload}'"
    return f"a loaded '{module}'" if get_module(module).kind is ModuleKind.ACTUATOR else f"'{module}'"


class PadKind(StrEnum):
    PLAIN = "plain"
    GROOVED = "grooved"


@dataclass(frozen=True)
class SlotContent:
    """What sits in one rack slot: a module (catalogue name) and, for the actuator, its payload."""

    module: str | None = None
    payload: str | None = None


def slot_content(entry: str | None) -> SlotContent:
    """A rack slot from a floor plan's ``station.slots`` entry: ``None`` (empty), a module name, or
    ``actuator:PAYLOAD`` for an actuator loaded with PAYLOAD (e.g. ``actuator:medicine``)."""
    if entry is None:
        return SlotContent()
    name, sep, payload = (part.strip() for part in entry.partition(":"))
    spec = CATALOGUE.get(name)
    if spec is None:
        raise ConfigError(f"unknown module '{name}' in the rack; known: {', '.join(sorted(CATALOGUE))}")
    if not sep:
        return SlotContent(spec.name)
    if spec.kind is not ModuleKind.ACTUATOR or not payload:
        raise ConfigError(f"rack slot '{entry}': only an actuator holds a payload (actuator:medicine)")
    return SlotContent(spec.name, payload)


def rack_slots(entries: Sequence[str | None]) -> list[SlotContent]:
    """The rack a floor plan's ``station.slots`` entries describe, each checked by :func:`slot_content`; an error
    names the entry (``station.slots[1]: unknown module 'bogus' in the rack; known: ...``)."""
    rack = []
    for i, entry in enumerate(entries):
        try:
            rack.append(slot_content(entry))
        except ConfigError as exc:
            raise ConfigError(f"station.slots[{i}]: {exc}") from None
    return rack


@dataclass(frozen=True)
class DockResult:
    """After touchdown: did the funnel slide the drone into the docking position? Errors are at touchdown."""

    seated: bool
    offset_m: float
    yaw_error_deg: float
    reason: str = ""


class SwapFailure(StrEnum):
    NOT_DOCKED = "not_docked"  # the drone is not seated in the funnel (landed outside tolerance)
    NOT_SEATED = "not_seated"  # the new module did not seat on the connector (no identity after retries)
    EMPTY_SLOT = "empty_slot"  # no slot holds the requested module
    NO_FREE_SLOT = "no_free_slot"  # nowhere to put the module being removed
    WRONG_IDENTITY = "wrong_identity"  # the carrier board read another module's identity
    HARDWARE = "hardware"  # the station's controller reported an error


@dataclass(frozen=True)
class SwapResult:
    """Outcome of a module swap; ``attached`` is what the carrier board identifies afterwards."""

    ok: bool
    requested: str | None
    attached: str | None
    removed: str | None
    duration_s: float
    attempts: int
    failure: SwapFailure | None = None
    detail: str = ""


class BatteryService(StrEnum):
    SWAP = "swap"
    CHARGE = "charge"
    NONE = "none"


@dataclass(frozen=True)
class BatteryServiceResult:
    method: BatteryService
    duration_s: float
    soc_after: float


def _withdrawn() -> SwapResult:
    raise HardwareError("the swap was withdrawn before it started")


class PendingSwap:
    """A module swap asked for ahead of time. In the background (``background=True``) it runs on its own thread from
    now; otherwise :meth:`result` runs it. :meth:`result` returns its :class:`SwapResult` (raising what it raised)."""

    def __init__(self, run: Callable[[], SwapResult], background: bool = False) -> None:
        self._run = run
        self._outcome: SwapResult | BaseException | None = None
        self._thread: threading.Thread | None = None
        if background:
            self._thread = threading.Thread(target=self._work, name="station-swap", daemon=True)
            self._thread.start()

    def _work(self) -> None:
        try:
            self._outcome = self._run()
        except BaseException as exc:  # handed to the caller of result()
            self._outcome = exc

    def cancel(self) -> bool:
        """Withdraw a swap that has not started (True: nothing was done); one already under way (on its thread, or
        collected) cannot be withdrawn (False) and is still collected with :meth:`result`."""
        if self._thread is not None or self._outcome is not None:
            return False
        self._run = _withdrawn
        return True

    def result(self) -> SwapResult:
        if self._thread is not None:
            self._thread.join()
        elif self._outcome is None:
            self._work()
        if isinstance(self._outcome, SwapResult):
            return self._outcome
        # what the swap raised (_work always sets one or the other)
        raise self._outcome if self._outcome is not None else HardwareError("the swap left no outcome")


class GroundStation(ABC):
    """A docking and reconfiguration station with one landing pad; ``reference`` is its reference thermometer-
    hygrometer and light sensor beside the pad (None: it has none), against which a module is zeroed when it is
    picked up (:mod:`flexifly.mission.calibrate`)."""

    pad: PadPose
    pad_kind: PadKind
    reference: ReferenceSensors | None = None

    @abstractmethod
    def dock(self, drone: Drone) -> DockResult:
        """Check how the drone sits after :meth:`Drone.land_on_pad` (seated in the funnel or not)."""

    @abstractmethod
    def rack(self) -> tuple[SlotContent, ...]:
        """The slots' contents, in conveyor order."""

    @abstractmethod
    def swap_module(self, drone: Drone, module: str | None, payload: str | None = None) -> SwapResult:
        """Replace the drone's module by ``module`` (None: only remove); ``payload`` picks an actuator slot."""

    def begin_swap(self, drone: Drone, module: str | None, payload: str | None = None) -> PendingSwap:
        """:meth:`swap_module`, asked for now and collected with :meth:`PendingSwap.result`. This station swaps
        when the result is asked for; a station that can work in the background overrides this to start at once."""
        return PendingSwap(lambda: self.swap_module(drone, module, payload))

    @abstractmethod
    def service_battery(self, drone: Drone, min_soc: float = 0.95) -> BatteryServiceResult:
        """Give the drone a battery with at least ``min_soc`` (swap a charged spare, else charge in place)."""

    @abstractmethod
    def battery_service_estimate_s(self, drone: Drone, min_soc: float = 0.95) -> float:
        """Seconds :meth:`service_battery` would take now (0 when the battery already has ``min_soc``), so a
        planner can tell a quick swap from an hour of charging before it commits to another sortie."""
