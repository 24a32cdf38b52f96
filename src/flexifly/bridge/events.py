"""What the bridges publish, made from the store's events: readings, mission status, watches, alerts, drone state.

The store is the single source of truth (as for the web app's streams): :class:`EventTranslator` turns each stored
:class:`~flexifly.store.base.Event` into the typed updates below, and a :class:`Sink` (MQTT, a webhook) sends them on.
Places come from the reading's target (``label@x,y``, world metres) and the room from the floor plan's room boxes;
nothing here knows a particular space.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Sequence
from dataclasses import asdict, dataclass
from datetime import UTC, datetime
from typing import Any, ClassVar, Protocol

from flexifly.assistant.result import DroneState
from flexifly.errors import FlexiFlyError
from flexifly.store.base import Event, EventKind, MissionRecord, Store
from flexifly.store.narrate import option_line

#: a drone that is not flying and is this close to the station (m, horizontally) is docked; the grooved funnel pad
#: centres a drone that lands within a few centimetres, so 0.3 m separates "on the pad" from "landed elsewhere"
DOCKED_RADIUS_M = 0.3

Room = tuple[str, tuple[float, float, float, float]]
"""A room id and its box (x0, y0, x1, y1), world metres."""


def iso_time(wall_time: float) -> str:
    """Wall-clock seconds since the epoch as ISO 8601 UTC (what Home Assistant and webhooks expect)."""
    return datetime.fromtimestamp(wall_time, UTC).isoformat(timespec="milliseconds").replace("+00:00", "Z")


@dataclass(frozen=True)
class Reading:
    """One sensor reading where the drone took it: value in ``unit``, place and room, simulated and wall time."""

    mission_id: str
    quantity: str
    value: float
    unit: str
    place: str
    room: str | None
    x_m: float | None
    y_m: float | None
    sim_time_s: float
    time: str

    def payload(self) -> dict[str, Any]:
        return {**asdict(self), "value": _round(self.value)}


@dataclass(frozen=True)
class MissionUpdate:
    """A mission's status changed (running, needs_clarification, answered, failed, cancelled, interrupted)."""

    mission_id: str
    command: str
    status: str
    answer: str | None
    sim_time_s: float
    time: str
    question: dict[str, Any] | None = None
    """needs_clarification: ``{text, options: [{number, text}]}``, the options numbered as the CLI and the page
    number them; answer with ``{"answer": "<number>", "mission_id": ...}`` on the command topic."""

    def payload(self) -> dict[str, Any]:
        return asdict(self)


@dataclass(frozen=True)
class WatchUpdate:
    """A watch ("tell me if any chemicals spill") started (``running``) or ended."""

    mission_id: str
    command: str
    running: bool
    alerted: bool
    time: str

    def payload(self) -> dict[str, Any]:
        return asdict(self)


@dataclass(frozen=True)
class Alert:
    """A watch saw its event. ``id`` is unique (mission id and event seq), so a receiver can drop a repeat
    (MQTT QoS 1 and webhook retries deliver at least once). ``event_wall_time``: when the mission event was stored
    (s since the epoch), so a receiver can measure how late the alert reached it."""

    id: str
    mission_id: str
    command: str
    what: str
    text: str
    place: str | None
    room: str | None
    x_m: float | None
    y_m: float | None
    value: float | None
    unit: str
    ambient: float | None
    event_s: float | None
    sim_time_s: float
    time: str
    event_wall_time: float

    def payload(self) -> dict[str, Any]:
        d = asdict(self)
        for k in ("value", "ambient", "x_m", "y_m"):
            d[k] = _round(d[k])
        return d


def _question(q: Any) -> dict[str, Any] | None:
    """A stored question as the bridge publishes it: its text and numbered options (nothing internal)."""
    if not isinstance(q, dict) or not q.get("text"):
        return None
    options = [o for o in q.get("options") or [] if isinstance(o, dict)]
    return {
        "text": str(q["text"]),
        "options": [{"number": o.get("number"), "text": o.get("text")} for o in options],
        "lines": [option_line(o) for o in options],
    }


class Sink(Protocol):
    """Where the updates go (the MQTT bridge, the webhook notifier). Methods are called from the tail thread and
    must not block on the network: a sink queues and sends on its own thread."""

    name: str

    def on_drone(self, state: DroneState, docked: bool, sim_time_s: float) -> None: ...

    def on_reading(self, reading: Reading) -> None: ...

    def on_mission(self, update: MissionUpdate) -> None: ...

    def on_watch(self, update: WatchUpdate) -> None: ...

    def on_alert(self, alert: Alert) -> None: ...

    def status(self) -> dict[str, Any]: ...

    def stop(self) -> None: ...


def room_at(rooms: Sequence[Room], x_m: float | None, y_m: float | None) -> str | None:
    """The id of the room whose box holds (x, y) (world metres), or None."""
    if x_m is None or y_m is None:
        return None
    for rid, (x0, y0, x1, y1) in rooms:
        if x0 <= x_m <= x1 and y0 <= y_m <= y1:
            return rid
    return None


def parse_target(target: str) -> tuple[str, float | None, float | None]:
    """A reading target ``label@x,y`` (world metres) as (label, x, y); a bare id (``ambient``) has no position."""
    label, _, where = target.partition("@")
    xs, _, ys = where.partition(",")
    try:
        return label, float(xs), float(ys)
    except ValueError:
        return target, None, None


def _round(v: float | None) -> float | None:
    """Three significant decimals are past every sensor's resolution; keeps payloads readable."""
    if v is None or not math.isfinite(v):
        return None
    return round(v, 3)


def _num(v: Any) -> float | None:
    return float(v) if isinstance(v, int | float) and not isinstance(v, bool) else None


def is_watch(plan_report: dict[str, Any]) -> bool:
    """Whether a plan (``TaskPlan.report()``) has a surveillance leg."""
    legs = plan_report.get("legs") or []
    return any(isinstance(leg, dict) and leg.get("task_class") == "surveillance" for leg in legs)


class EventTranslator:
    """Stored events -> updates for the sinks. Keeps what one event needs from earlier ones of its mission (the
    drone's last position, whether it is a watch); reads the mission record for status and result."""

    def __init__(self, store: Store, rooms: Callable[[], Sequence[Room]]) -> None:
        self._store = store
        self._rooms = rooms
        self._where: dict[str, tuple[float, float]] = {}
        self._watches: dict[str, str] = {}  # mission id -> command, while the watch runs
        self._seen: set[str] = set()  # mission ids already announced as running

    def __call__(self, event: Event, sinks: Sequence[Sink]) -> None:
        handler = self._HANDLERS.get(event.kind)
        if handler is not None:
            handler(self, event, sinks)

    # -- per kind ------------------------------------------------------------------------------------------------
    def _drone(self, e: Event, sinks: Sequence[Sink]) -> None:
        x, y = _num(e.data.get("x_m")), _num(e.data.get("y_m"))
        if x is not None and y is not None:
            self._where[e.mission_id] = (x, y)

    def _reading(self, e: Event, sinks: Sequence[Sink]) -> None:
        value = _num(e.data.get("value"))
        quantity = e.data.get("quantity")
        if value is None or not isinstance(quantity, str):
            return
        target = str(e.data.get("target") or e.data.get("label") or "")
        place, x, y = parse_target(target)
        if x is None or y is None:
            x, y = self._where.get(e.mission_id, (None, None))
        reading = Reading(
            mission_id=e.mission_id,
            quantity=quantity,
            value=value,
            unit=str(e.data.get("unit", "")),
            place=place,
            room=room_at(self._rooms(), x, y),
            x_m=x,
            y_m=y,
            sim_time_s=e.sim_time_s,
            time=iso_time(e.wall_time or time.time()),
        )
        for s in sinks:
            s.on_reading(reading)

    def _plan(self, e: Event, sinks: Sequence[Sink]) -> None:
        if is_watch(e.data) and e.mission_id not in self._watches:
            rec = self._record(e.mission_id)
            command = rec.command if rec else str(e.data.get("command", ""))
            self._watches[e.mission_id] = command
            update = WatchUpdate(e.mission_id, command, True, False, iso_time(e.wall_time or time.time()))
            for s in sinks:
                s.on_watch(update)

    def _status(self, e: Event, sinks: Sequence[Sink]) -> None:
        """COMMAND, QUESTION, ANSWER, STATUS, ERROR: the mission's status as the store has it now; an answered watch
        with an event is an alert; a watch that ended is reported so."""
        rec = self._record(e.mission_id)
        if rec is None:
            return
        if e.kind is EventKind.COMMAND:
            self._seen.add(e.mission_id)
        answer = e.data.get("answer") if e.kind in (EventKind.ANSWER, EventKind.STATUS) else None
        if e.kind is EventKind.ERROR:
            answer = e.data.get("error")
        status = str(e.data.get("status") or rec.status.value)
        if e.kind in (EventKind.COMMAND, EventKind.QUESTION, EventKind.ERROR):
            status = rec.status.value
        update = MissionUpdate(
            rec.id,
            rec.command,
            status,
            str(answer) if answer is not None else None,
            e.sim_time_s,
            iso_time(e.wall_time or time.time()),
            _question(e.data if e.kind is EventKind.QUESTION else (rec.result or {}).get("question"))
            if status == "needs_clarification"
            else None,
        )
        for s in sinks:
            s.on_mission(update)
        alerted = False
        if e.kind is EventKind.ANSWER:  # the result is stored before its answer event (also an early answer)
            for alert in self._alerts(e, rec):
                alerted = True
                for s in sinks:
                    s.on_alert(alert)
        final = e.kind in (EventKind.STATUS, EventKind.ERROR) or (
            e.kind is EventKind.ANSWER and not e.data.get("returning")
        )
        if final or alerted:
            self._end_watch(e, alerted, sinks)

    # -- helpers -------------------------------------------------------------------------------------------------
    def _end_watch(self, e: Event, alerted: bool, sinks: Sequence[Sink]) -> None:
        command = self._watches.pop(e.mission_id, None)
        if command is None:
            return
        update = WatchUpdate(e.mission_id, command, False, alerted, iso_time(e.wall_time or time.time()))
        for s in sinks:
            s.on_watch(update)

    def _record(self, mission_id: str) -> MissionRecord | None:
        try:
            return self._store.get_mission(mission_id)
        except FlexiFlyError:  # a mission another process deleted: nothing to report
            return None

    def _alerts(self, e: Event, rec: MissionRecord) -> list[Alert]:
        """The surveillance legs of the stored result that saw their event (``event_s`` set)."""
        result = rec.result or {}
        out: list[Alert] = []
        plan_legs = ((result.get("plan") or {}).get("legs")) or []
        for leg in result.get("legs") or []:
            if not isinstance(leg, dict) or leg.get("task_class") != "surveillance":
                continue
            if leg.get("event_s") is None:
                continue
            index = int(leg.get("index", 0))
            planned = (
                plan_legs[index] if index < len(plan_legs) and isinstance(plan_legs[index], dict) else {}
            )
            what = str(planned.get("event") or leg.get("modality") or "event")
            cand = next((c for c in leg.get("candidates") or [] if isinstance(c, dict)), {})
            loc = next((c for c in leg.get("locations") or [] if isinstance(c, dict)), {})
            x, y = _num(loc.get("x_m", cand.get("x_m"))), _num(loc.get("y_m", cand.get("y_m")))
            out.append(
                Alert(
                    id=f"{rec.id}-{e.seq}-{index}",
                    mission_id=rec.id,
                    command=rec.command,
                    what=what,
                    text=str(leg.get("summary", "")),
                    place=loc.get("label") or cand.get("label"),
                    room=room_at(self._rooms(), x, y),
                    x_m=x,
                    y_m=y,
                    value=_num(cand.get("value")),
                    unit=str(cand.get("unit") or leg.get("unit") or ""),
                    ambient=_num(leg.get("ambient")),
                    event_s=_num(leg.get("event_s")),
                    sim_time_s=e.sim_time_s,
                    time=iso_time(e.wall_time or time.time()),
                    event_wall_time=e.wall_time,
                )
            )
        return out

    _HANDLERS: ClassVar[dict[EventKind, Callable[[EventTranslator, Event, Sequence[Sink]], None]]] = {
        EventKind.DRONE: _drone,
        EventKind.READING: _reading,
        EventKind.PLAN: _plan,
        EventKind.COMMAND: _status,
        EventKind.QUESTION: _status,
        EventKind.ANSWER: _status,
        EventKind.STATUS: _status,
        EventKind.ERROR: _status,
    }


def docked(state: DroneState, station_xy: tuple[float, float] | None) -> bool:
    """Not flying and on the station's pad (within :data:`DOCKED_RADIUS_M`)."""
    if state.flying or station_xy is None or state.x_m is None or state.y_m is None:
        return False
    return math.hypot(state.x_m - station_xy[0], state.y_m - station_xy[1]) <= DOCKED_RADIUS_M
