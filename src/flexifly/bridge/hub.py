"""The bridges' one reader of the store: :class:`Bridge` tails the events (as the web app's streams do) and feeds
every :class:`~flexifly.bridge.events.Sink`; ``create_app(..., integrations=[bridge])`` starts and stops it with the
server and shows each sink's state on ``/api/state``.

Tailing the store rather than hooking the session means the bridges see exactly what the page sees, including
missions the CLI runs against the same database, and a slow broker or webhook can never hold up a mission.
"""

from __future__ import annotations

import logging
import threading
import time
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any, Protocol

from flexifly.assistant.result import DroneState
from flexifly.bridge.events import EventTranslator, Room, Sink, docked
from flexifly.errors import FlexiFlyError
from flexifly.store.base import EventKind, Store
from flexifly.web.protocol import AssistantSession

log = logging.getLogger("flexifly.bridge")

#: events after which the drone's state is published at once (it moved, changed module or ended a mission)
_STATE_KINDS = frozenset(
    {EventKind.DRONE, EventKind.SWAP, EventKind.STATUS, EventKind.ANSWER, EventKind.ERROR}
)


class CommandApi(Protocol):
    """What a bridge that takes commands needs from the HTTP API's handlers (``flexifly.web.app._Api``): the same
    token check and the same submit/answer/cancel, so MQTT commands follow the HTTP rules exactly (one mission at a
    time, 409-style ``busy``). Errors are ``flexifly.web.app.ApiError`` (status, code, detail, mission_id)."""

    def check_token(self, authorization: str | None, client_host: str | None) -> None: ...

    def submit(
        self, command: str, system: str, answers: list[str] | None = None, mission_id: str | None = None
    ) -> str: ...

    def answer(self, mission_id: str, answer: str) -> str: ...

    def cancel(self, mission_id: str) -> Any: ...


@dataclass(frozen=True)
class BridgeContext:
    """What a sink may use once the server runs."""

    session: AssistantSession
    store: Store
    api: CommandApi


class StartableSink(Sink, Protocol):
    def start(self, ctx: BridgeContext) -> None: ...


def floor_of(session: AssistantSession) -> tuple[list[Room], tuple[float, float] | None]:
    """The rooms (id, box in world metres) and the station's position from the session's floor plan."""
    scenario = getattr(getattr(session, "space", None), "plan", None)
    if scenario is None:
        return [], None
    rooms: list[Room] = [(r.id, (r.box[0], r.box[1], r.box[2], r.box[3])) for r in scenario.rooms]
    station = getattr(scenario, "station", None)
    return rooms, ((float(station.at[0]), float(station.at[1])) if station is not None else None)


class Bridge:
    """Tails the store on one thread and hands each event's updates to the sinks; publishes the drone's state when
    an event says it changed, every ``flying_period_s`` while it flies and every ``idle_period_s`` otherwise."""

    name = "bridge"

    def __init__(
        self,
        sinks: Sequence[StartableSink],
        poll_s: float = 0.2,
        flying_period_s: float = 1.0,
        idle_period_s: float = 30.0,
    ) -> None:
        self.sinks = list(sinks)
        self.poll_s = poll_s
        self.flying_period_s = flying_period_s
        self.idle_period_s = idle_period_s
        self._stop = threading.Event()
        self._thread: threading.Thread | None = None
        self._ctx: BridgeContext | None = None
        self._after = 0
        self._last_state: tuple[Any, ...] | None = None
        self._last_state_t = 0.0
        self._flying = False
        self._rooms: list[Room] = []
        self._station: tuple[float, float] | None = None

    def start(self, session: AssistantSession, store: Store, api: CommandApi) -> None:
        """Start every sink and the tail thread (from the server's start-up); events from now on are published."""
        self._ctx = BridgeContext(session, store, api)
        self._rooms, self._station = floor_of(session)
        last = getattr(store, "last_seq", None)
        self._after = int(last()) if last is not None else 0
        self._translate = EventTranslator(store, lambda: self._rooms)
        for s in self.sinks:
            s.start(self._ctx)
        self._publish_state(force=True)
        self._thread = threading.Thread(target=self._run, name="flexifly-bridge", daemon=True)
        self._thread.start()

    def stop(self) -> None:
        """Publish what is left in the store, then stop the sinks (each sends what it queued, briefly)."""
        self._stop.set()
        if self._thread is not None:
            self._thread.join(10.0)
        if self._ctx is not None:
            self._drain()
            self._publish_state(force=True)
        for s in self.sinks:
            s.stop()

    def status(self) -> dict[str, Any]:
        """Each sink's state by its name (shown on ``/api/state`` under ``integrations``)."""
        return {s.name: s.status() for s in self.sinks}

    # -- the tail ------------------------------------------------------------------------------------------------
    def _run(self) -> None:
        while not self._stop.is_set():
            try:
                moved = self._drain()
                period = self.flying_period_s if self._flying else self.idle_period_s
                if moved or time.monotonic() - self._last_state_t >= period:
                    self._publish_state(force=False)
            except Exception:  # a bug in one update must not stop the bridge: it goes on with the next events
                log.exception("bridge: could not publish an update")
            self._stop.wait(self.poll_s)

    def _drain(self) -> bool:
        """Hand every new event to the sinks; True when one of them changes the drone's state."""
        if self._ctx is None:
            return False
        moved = False
        while True:
            batch = self._ctx.store.events(None, self._after, 200)
            for e in batch:
                self._after = e.seq
                self._translate(e, self.sinks)
                moved = moved or e.kind in _STATE_KINDS
            if len(batch) < 200:
                return moved

    def _publish_state(self, force: bool) -> None:
        if self._ctx is None:
            return
        try:
            s = self._ctx.session.state()
        except FlexiFlyError as exc:  # a device that does not answer now: said on the next try
            log.warning("bridge: cannot read the drone's state: %s", exc)
            return
        self._last_state_t = time.monotonic()
        drone: DroneState = s.drone
        self._flying = drone.flying
        key = (
            round(drone.x_m or 0.0, 2),
            round(drone.y_m or 0.0, 2),
            round(drone.z_m or 0.0, 2),
            drone.flying,
            round(drone.battery_pct, 0),
            drone.module,
        )
        if not force and key == self._last_state:
            return
        self._last_state = key
        at_pad = docked(drone, self._station)
        for sink in self.sinks:
            sink.on_drone(drone, at_pad, float(s.sim_time_s))
