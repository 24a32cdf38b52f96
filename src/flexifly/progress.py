"""Progress of long runs, for people: a benchmark counts its steps here; the command line decides how they show.

A benchmark wraps its main loop in :func:`track` (or counts with :func:`meter`); nothing is shown unless a caller
installed a display with :func:`showing` (``flexifly bench`` does: a rich progress bar on stderr when stderr is a
terminal and ``--json`` is not given). Library and test callers see nothing, and the benchmark never knows how or
whether its progress is drawn.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable, Iterator, Sized
from contextlib import AbstractContextManager, contextmanager
from contextvars import ContextVar
from typing import Protocol, TypeVar

T = TypeVar("T")


class Meter(Protocol):
    """One counted task: ``advance`` after each finished step."""

    def advance(self, steps: int = 1) -> None: ...


#: opens a meter for ``total`` steps described by ``label`` (e.g. "trials"); closing it ends the task
Display = Callable[[int, str], AbstractContextManager[Meter]]


class _Silent:
    def advance(self, steps: int = 1) -> None:
        """Nothing is shown."""


_DISPLAY: ContextVar[Display | None] = ContextVar("flexifly_progress_display", default=None)


@contextmanager
def showing(display: Display) -> Iterator[None]:
    """Show the progress of what runs inside the block with ``display``."""
    token = _DISPLAY.set(display)
    try:
        yield
    finally:
        _DISPLAY.reset(token)


@contextmanager
def meter(total: int, label: str) -> Iterator[Meter]:
    """A meter for ``total`` steps of ``label`` on the installed display (silent when none is)."""
    display = _DISPLAY.get()
    if display is None:
        yield _Silent()
        return
    with display(max(int(total), 0), label) as m:
        yield m


def track(items: Iterable[T], label: str, total: int | None = None) -> Iterator[T]:
    """``items``, one step of ``label`` counted as each is consumed (``total`` defaults to ``len(items)``)."""
    if total is None:
        total = len(items) if isinstance(items, Sized) else 0
    with meter(total, label) as m:
        for item in items:
            yield item
            m.advance()
