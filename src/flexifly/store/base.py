"""Persistence of commands, plans, missions, readings, images and events.

A mission row is created when a command arrives and updated as it runs; every step also appends an :class:`Event`,
so a reader (the web app, a restart) can replay what happened. Stores are chosen by address (``sqlite:///path``).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from enum import StrEnum
from typing import Any, Protocol

from flexifly.errors import FlexiFlyError
from flexifly.registry import Registry


class MissionStatus(StrEnum):
    """Where a mission stands. ``interrupted`` marks one that was running when its process stopped."""

    PENDING = "pending"
    RUNNING = "running"
    NEEDS_CLARIFICATION = "needs_clarification"
    ANSWERED = "answered"
    FAILED = "failed"
    CANCELLED = "cancelled"
    INTERRUPTED = "interrupted"


FINAL = frozenset(
    {MissionStatus.ANSWERED, MissionStatus.FAILED, MissionStatus.CANCELLED, MissionStatus.INTERRUPTED}
)

_LIVE_NEXT = frozenset(MissionStatus) - {MissionStatus.PENDING}
LIFE: dict[MissionStatus, frozenset[MissionStatus]] = {
    MissionStatus.PENDING: _LIVE_NEXT,
    MissionStatus.RUNNING: _LIVE_NEXT,
    MissionStatus.NEEDS_CLARIFICATION: frozenset({MissionStatus.RUNNING, MissionStatus.CANCELLED}),
    **{s: frozenset() for s in FINAL},
}
"""A mission's life, the one state machine: which status may follow which (besides staying the same). A final
status is final: nothing overwrites ``cancelled`` or ``interrupted`` (a CLI mission marked interrupted by a server,
then stored ``answered``, was issue 24). A question waits for an answer (``running`` again) or a cancel; nothing else
leaves it. Stores check every status change against this table atomically (:class:`MissionTransitionError`)."""


class MissionTransitionError(FlexiFlyError):
    """A status change the mission's life does not allow (it has moved on meanwhile), or a mission another live
    process owns."""


def can_move(old: MissionStatus, new: MissionStatus) -> bool:
    """Whether ``new`` may follow ``old`` (staying the same is always allowed: a plan or result update)."""
    return new is old or new in LIFE[old]


class EventKind(StrEnum):
    """What an event reports."""

    COMMAND = "command"
    PLAN = "plan"
    QUESTION = "question"
    PERCEPTION = "perception"
    MISSION_PLANNED = "mission_planned"
    DRONE = "drone"
    SWAP = "swap"
    READING = "reading"
    IMAGE = "image"
    ANSWER = "answer"
    ERROR = "error"
    STATUS = "status"
    WAITING = "waiting"  # a model call still in flight (model, waited_s of limit_s, attempt of attempts)


@dataclass(frozen=True)
class Event:
    """One thing that happened in a mission. ``data`` is JSON-able; ``sim_time_s`` is simulated (or mission) time."""

    mission_id: str
    kind: EventKind
    data: dict[str, Any] = field(default_factory=dict)
    sim_time_s: float = 0.0
    seq: int = 0
    wall_time: float = 0.0


@dataclass(frozen=True)
class MissionRecord:
    """A stored mission: the command, its status, and the JSON documents of its plan and result."""

    id: str
    command: str
    status: MissionStatus
    created: float
    updated: float
    plan: dict[str, Any] | None = None
    result: dict[str, Any] | None = None
    config: dict[str, Any] | None = None


class Store(Protocol):
    """What the assistant and the web app need from persistence."""

    def create_mission(self, command: str, config: dict[str, Any] | None = None) -> MissionRecord: ...

    def update_mission(
        self,
        mission_id: str,
        status: MissionStatus | None = None,
        plan: dict[str, Any] | None = None,
        result: dict[str, Any] | None = None,
    ) -> MissionRecord: ...

    def get_mission(self, mission_id: str) -> MissionRecord: ...

    def list_missions(self, limit: int = 50, offset: int = 0) -> list[MissionRecord]: ...

    def add_event(self, event: Event) -> Event: ...

    def events(self, mission_id: str | None = None, after_seq: int = 0, limit: int = 1000) -> list[Event]: ...

    def add_image(self, mission_id: str, name: str, png: bytes) -> str: ...

    def get_image(self, image_id: str) -> bytes: ...

    def mark_interrupted(self) -> list[str]: ...

    def close(self) -> None: ...


STORES: Registry[Store] = Registry("store", {"sqlite": "flexifly.store.sqlite:SqliteStore.from_address"})


def open_store(address: str) -> Store:
    """The store named by ``address`` (``sqlite:///flexifly.db``, ``sqlite:///:memory:``)."""
    return STORES.create(address)
