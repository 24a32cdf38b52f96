"""Calling a model server: address options checked at load, transient failures retried with back-off inside a total
deadline, and every failure one line (issue 24).

A server that is restarting, overloaded (HTTP 5xx, 429) or briefly unreachable is tried again after ``backoff_s``,
then twice that, ..., at most ``attempts`` times, and never past ``deadline_s`` from the first try: a call costs at
most about ``deadline_s + timeout_s``. A refusal (4xx) or a reply that is not the server's format is not retried
here (the callers re-ask once for a reply that does not fit their schema). Retries go to the ``flexifly.models``
log; a call still waiting is reported every few seconds to the listener of :func:`waiting_reports` (the assistant
turns it into a ``waiting`` event: ``flexifly ask``'s progress and the web timeline). Every failure is a
:class:`ModelCallError` saying why (:class:`Failure`), so that an answer can say what could not be seen.
"""

from __future__ import annotations

import logging
import math
import threading
import time
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from contextvars import ContextVar
from dataclasses import dataclass
from enum import StrEnum
from typing import TypeVar

from flexifly.errors import BackendError, ConfigError
from flexifly.registry import Address

T = TypeVar("T")
log = logging.getLogger("flexifly.models")
MAX_TIMEOUT_S = 3600.0
"""Longest per-request timeout or deadline accepted, s: an hour is already far beyond a useful answer."""


class Failure(StrEnum):
    """Why a model call failed, in the words a degraded answer uses."""

    TIMEOUT = "timeout"
    SERVER_ERROR = "server error"  # HTTP 5xx or 429
    UNREACHABLE = "unreachable"  # connection refused or reset
    REFUSED = "refused"  # HTTP 4xx
    MALFORMED = "malformed reply"  # not the server's reply format, or not the schema asked for


class ModelCallError(BackendError):
    """A model call that failed; ``failure`` says why (what an answer says it could not see, and why)."""

    def __init__(self, message: str, failure: Failure) -> None:
        super().__init__(message)
        self.failure = failure


class TransientBackendError(ModelCallError):
    """A failure worth trying again: HTTP 5xx or 429, a connection refused or reset, a timeout."""

    def __init__(self, message: str, failure: Failure = Failure.UNREACHABLE) -> None:
        super().__init__(message, failure)


def transport_failure(exc: BaseException) -> Failure:
    """A transport error's :class:`Failure`: a timeout (httpx's, openai's, the socket's) or unreachable."""
    timed_out = isinstance(exc, TimeoutError) or "Timeout" in type(exc).__name__
    return Failure.TIMEOUT if timed_out else Failure.UNREACHABLE


@dataclass(frozen=True)
class Waiting:
    """A model call still in flight: ``waited_s`` of this try's ``limit_s`` (its timeout), try ``attempt`` of
    ``attempts``."""

    model: str
    waited_s: float
    limit_s: float
    attempt: int
    attempts: int

    def data(self) -> dict[str, object]:
        """JSON-able, for a progress event."""
        return {
            "model": self.model,
            "waited_s": round(self.waited_s, 1),
            "limit_s": round(self.limit_s, 1),
            "attempt": self.attempt,
            "attempts": self.attempts,
        }


_WAITING: ContextVar[Callable[[Waiting], None] | None] = ContextVar("flexifly_waiting", default=None)


@contextmanager
def waiting_reports(listener: Callable[[Waiting], None]) -> Iterator[None]:
    """While inside, every model call made in this thread (or context) that is still waiting after its policy's
    ``progress_s``, twice that, ... calls ``listener`` (from a helper thread) with a :class:`Waiting`."""
    token = _WAITING.set(listener)
    try:
        yield
    finally:
        _WAITING.reset(token)


class _Ticker:
    """Reports a call in flight every ``every_s`` until stopped (the call returned or gave up)."""

    def __init__(self, what: str, policy: CallPolicy) -> None:
        self.what, self.policy = what, policy
        self.attempt, self.try_start, self.limit_s = 1, time.monotonic(), policy.timeout_s
        self._done = threading.Event()
        self._thread: threading.Thread | None = None
        wanted = _WAITING.get()
        if wanted is not None:
            self._listener, self._every_s = wanted, policy.progress_s
            self._thread = threading.Thread(target=self._run, name="flexifly-model-wait", daemon=True)
            self._thread.start()

    def next_try(self, attempt: int, limit_s: float) -> None:
        self.attempt, self.try_start, self.limit_s = attempt, time.monotonic(), limit_s

    def _run(self) -> None:
        while not self._done.wait(self._every_s):
            w = Waiting(
                self.what, time.monotonic() - self.try_start, self.limit_s, self.attempt, self.policy.attempts
            )
            try:
                self._listener(w)
            except Exception:  # a listener's failure must not hide the call's own outcome
                log.exception("waiting listener failed")

    def stop(self) -> None:
        self._done.set()
        if self._thread is not None:
            self._thread.join(1.0)


def seconds(address: Address, key: str, default: float, allow_zero: bool = False) -> float:
    """The ``key`` option of ``address`` in seconds: a finite number in (0, ``MAX_TIMEOUT_S``] (0 too with
    ``allow_zero``), else a :class:`ConfigError` when the address is loaded (``timeout=nan`` and ``timeout=-5`` used
    to be accepted)."""
    raw = address.query.get(key)
    if raw is None:
        return default
    try:
        value = float(raw)
    except ValueError:
        raise ConfigError(f"{address.raw}: {key} must be a number of seconds, got {raw!r}") from None
    if not (math.isfinite(value) and (value > 0 or (allow_zero and value == 0)) and value <= MAX_TIMEOUT_S):
        low = "[0" if allow_zero else "(0"
        raise ConfigError(
            f"{address.raw}: {key} must be a number of seconds in {low}, {MAX_TIMEOUT_S:g}], got {raw!r}"
        )
    return value


@dataclass(frozen=True)
class CallPolicy:
    """How long and how often to try one model call."""

    timeout_s: float = 60.0
    """Per request, s (the HTTP client's timeout)."""
    deadline_s: float = 120.0
    """From the first try: no new try starts after this, s."""
    attempts: int = 3
    backoff_s: float = 0.5
    """Wait before the second try, s; doubled each time."""
    progress_s: float = 5.0
    """How often a call still waiting is reported (:func:`waiting_reports`), s: often enough that a person sees the
    command is alive, seldom enough not to flood a timeline (a 60 s timeout gives 12 lines)."""

    @classmethod
    def from_address(cls, address: Address, timeout_default: float = 60.0) -> CallPolicy:
        """``?timeout=60&deadline=120&attempts=3&backoff=0.5&progress=5`` (all optional, checked here)."""
        timeout = seconds(address, "timeout", timeout_default)
        deadline = seconds(address, "deadline", max(2 * timeout, 120.0))
        backoff = seconds(address, "backoff", 0.5, allow_zero=True)
        progress = seconds(address, "progress", 5.0)
        raw = address.query.get("attempts", "3")
        if not raw.isdigit() or not 1 <= int(raw) <= 10:
            raise ConfigError(f"{address.raw}: attempts must be an integer 1-10, got {raw!r}")
        return cls(
            timeout_s=timeout, deadline_s=deadline, attempts=int(raw), backoff_s=backoff, progress_s=progress
        )


def call_with_retries(
    call: Callable[[float], T], what: str, policy: CallPolicy, sleep: Callable[[float], None] = time.sleep
) -> T:
    """``call(timeout_s)``, tried again after a :class:`TransientBackendError` as ``policy`` allows.

    The timeout passed to each try is cut to what is left of the deadline (at least 1 s). The last failure is
    raised, saying how many tries were made."""
    start = time.monotonic()
    wait = policy.backoff_s
    ticker = _Ticker(what, policy)
    try:
        for attempt in range(1, policy.attempts + 1):
            left = policy.deadline_s - (time.monotonic() - start)
            timeout_s = max(1.0, min(policy.timeout_s, left))
            ticker.next_try(attempt, timeout_s)
            try:
                return call(timeout_s)
            except TransientBackendError as exc:
                left = policy.deadline_s - (time.monotonic() - start)
                if attempt == policy.attempts or left <= wait:
                    tries = f"{attempt} tr{'y' if attempt == 1 else 'ies'}"
                    raise ModelCallError(
                        f"{exc} (gave up after {tries} in {time.monotonic() - start:.1f} s)", exc.failure
                    ) from None
                log.warning(
                    "%s: %s; trying again in %.1f s (try %d of %d)",
                    what,
                    exc,
                    wait,
                    attempt + 1,
                    policy.attempts,
                )
                sleep(wait)
                wait *= 2
    finally:
        ticker.stop()
    raise BackendError(f"{what}: no try was made")  # attempts < 1 cannot pass from_address


def brief(exc: BaseException, limit: int = 160) -> str:
    """``Type: message`` on one line, at most ``limit`` characters (a validation error spans many lines)."""
    text = " ".join(f"{type(exc).__name__}: {exc}".split())
    return text if len(text) <= limit else text[: limit - 3] + "..."


def http_status_error(status: int, message: str) -> BackendError:
    """The error for an HTTP answer: 5xx and 429 are transient, other statuses are refusals."""
    text = " ".join(message.split())
    text = text if len(text) <= 300 else text[:297] + "..."
    if status >= 500 or status == 429:
        return TransientBackendError(text, Failure.SERVER_ERROR)
    return ModelCallError(text, Failure.REFUSED)
