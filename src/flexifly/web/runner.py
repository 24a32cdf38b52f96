"""Runs one mission at a time in a worker thread, so HTTP requests return at once while the drone flies.

There is one drone, so there is one mission at a time: a second submission while one runs is refused with
:class:`BusyError` (the API answers 409 with the running mission's id) rather than queued, because a queued command
may no longer make sense by the time the drone is free, and the person can resubmit. The runner learns the mission id
from the first event the session emits (the session creates the mission row), which is what the API returns.
Everything the mission does is in the store; the runner keeps only the thread and the id of the running mission.
"""

from __future__ import annotations

import logging
import threading
from dataclasses import dataclass, field

from flexifly.assistant.result import AskResult
from flexifly.errors import FlexiFlyError
from flexifly.store.base import FINAL, Event, EventKind, MissionStatus, Store
from flexifly.web.protocol import AssistantSession

log = logging.getLogger("flexifly.web")


class BusyError(FlexiFlyError):
    """A mission is already running; ``mission_id`` names it."""

    def __init__(self, mission_id: str | None) -> None:
        super().__init__(f"the drone is busy with mission '{mission_id}'; wait for it or cancel it")
        self.mission_id = mission_id


class SubmitError(FlexiFlyError):
    """The session refused the command before it created a mission (bad command, unknown system, ...)."""


@dataclass
class _Job:
    command: str
    answers: list[str]
    system: str
    mission_id: str | None
    started: threading.Event = field(default_factory=threading.Event)
    done: threading.Event = field(default_factory=threading.Event)
    result: AskResult | None = None
    error: str | None = None


class MissionRunner:
    """One worker thread at a time running :meth:`AssistantSession.ask`; thread-safe."""

    def __init__(self, session: AssistantSession, store: Store) -> None:
        self._session = session
        self._store = store
        self._lock = threading.Lock()
        self._job: _Job | None = None
        self._thread: threading.Thread | None = None

    @property
    def busy_mission(self) -> str | None:
        """The id of the mission being run, or None when idle."""
        with self._lock:
            return self._job.mission_id if self._job is not None else None

    def is_busy(self) -> bool:
        with self._lock:
            return self._job is not None

    def submit(
        self,
        command: str,
        system: str = "flexifly",
        answers: list[str] | None = None,
        mission_id: str | None = None,
        wait_s: float = 15.0,
    ) -> str:
        """Start ``command`` (or continue ``mission_id`` with ``answers``); returns the mission id.

        Waits up to ``wait_s`` seconds for the session to create the mission. Raises :class:`BusyError` when a
        mission runs and :class:`SubmitError` when the session rejects the command before creating one.
        """
        job = _Job(command, list(answers or []), system, mission_id)
        with self._lock:
            if self._job is not None:
                raise BusyError(self._job.mission_id)
            self._job = job
            self._thread = threading.Thread(
                target=self._run, args=(job,), name="flexifly-mission", daemon=True
            )
            self._thread.start()
        job.started.wait(wait_s)
        if job.mission_id is None:
            if job.error is not None:
                raise SubmitError(job.error)
            raise SubmitError(f"the assistant did not start the command within {wait_s:.0f} s")
        return job.mission_id

    def wait_idle(self, timeout_s: float = 60.0) -> bool:
        """Block until no mission runs (tests, shutdown); True when idle."""
        with self._lock:
            thread = self._thread
        if thread is not None:
            thread.join(timeout_s)
        return not self.is_busy()

    def _on_event(self, job: _Job, event: Event) -> None:
        if job.mission_id is None and event.mission_id:
            with self._lock:
                job.mission_id = event.mission_id
            job.started.set()

    def _run(self, job: _Job) -> None:
        try:
            result = self._session.ask(
                job.command,
                answers=job.answers,
                system=job.system,
                mission_id=job.mission_id,
                on_event=lambda ev: self._on_event(job, ev),
            )
            job.result = result
            if job.mission_id is None and result.mission_id:
                job.mission_id = result.mission_id
            if job.mission_id is not None:
                self._settle(job.mission_id, result)
        except FlexiFlyError as exc:
            job.error = str(exc)
            self._fail(job, str(exc))
        except (
            Exception
        ) as exc:  # a bug in a layer below must not kill the server or leave the mission 'running'
            log.exception("mission failed")
            job.error = f"internal error: {type(exc).__name__}: {exc}"
            self._fail(job, job.error)
        finally:
            with self._lock:
                self._job = None
            job.started.set()
            job.done.set()

    def _settle(self, mission_id: str, result: AskResult) -> None:
        """Make sure the stored mission ends in the state the result says (the session normally did it)."""
        rec = self._store.get_mission(mission_id)
        status = MissionStatus(result.status)
        if rec.status != status or rec.result is None:
            self._store.update_mission(mission_id, status=status, result=result.model_dump(mode="json"))

    def _fail(self, job: _Job, message: str) -> None:
        if job.mission_id is None:
            return
        rec = self._store.get_mission(job.mission_id)
        if rec.status not in FINAL:
            self._store.add_event(Event(job.mission_id, EventKind.ERROR, {"error": message}))
            self._store.update_mission(job.mission_id, status=MissionStatus.FAILED)
