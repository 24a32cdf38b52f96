"""How commands report: one JSON document on stdout with ``--json``, readable text otherwise; logs to stderr."""

from __future__ import annotations

import json
import math
import sys
from collections.abc import Callable, Iterator
from contextlib import AbstractContextManager, contextmanager, nullcontext
from enum import Enum
from pathlib import Path
from typing import Any

import numpy as np
from pydantic import BaseModel


def to_jsonable(value: Any) -> Any:
    """Convert pydantic models, dataclasses, numpy values, paths and enums into plain JSON values."""
    if isinstance(value, BaseModel):
        return to_jsonable(value.model_dump(mode="json"))
    if hasattr(value, "__dataclass_fields__"):
        return {k: to_jsonable(getattr(value, k)) for k in value.__dataclass_fields__}
    if isinstance(value, dict):
        return {str(k): to_jsonable(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [to_jsonable(v) for v in value]
    if isinstance(value, np.ndarray):
        return to_jsonable(value.tolist())
    if isinstance(value, np.generic):
        return to_jsonable(value.item())
    if isinstance(value, float) and not math.isfinite(value):
        return None
    if isinstance(value, Enum):
        return value.value
    if isinstance(value, Path):
        return str(value)
    return value


def emit(document: Any, as_json: bool, text: Callable[[Any], str] | str | None = None) -> None:
    """Print ``document`` as exactly one JSON document (``as_json``) or as human text."""
    if as_json:
        sys.stdout.write(json.dumps(to_jsonable(document), indent=2, ensure_ascii=False) + "\n")
        return
    if text is None:
        sys.stdout.write(json.dumps(to_jsonable(document), indent=2, ensure_ascii=False) + "\n")
    elif callable(text):
        sys.stdout.write(text(document).rstrip("\n") + "\n")
    else:
        sys.stdout.write(text.rstrip("\n") + "\n")


def log(message: str) -> None:
    """Progress for people: always on stderr, so ``--json`` output stays one document."""
    sys.stderr.write(message.rstrip("\n") + "\n")


class BarDisplay:
    """A :data:`flexifly.progress.Display` drawing rich progress bars on stderr, one line per open meter (one live
    display for all of them: a benchmark that runs another inside it adds a line)."""

    def __init__(self) -> None:
        from rich.console import Console
        from rich.progress import (
            BarColumn,
            MofNCompleteColumn,
            Progress,
            TextColumn,
            TimeElapsedColumn,
            TimeRemainingColumn,
        )

        self._bars = Progress(
            TextColumn("{task.description}"),
            BarColumn(),
            MofNCompleteColumn(),
            TimeElapsedColumn(),
            TextColumn("left"),
            TimeRemainingColumn(),
            console=Console(stderr=True),
            transient=False,
        )
        self._open = 0

    @contextmanager
    def __call__(self, total: int, label: str) -> Iterator[_BarMeter]:
        if self._open == 0:
            self._bars.start()
        self._open += 1
        task = self._bars.add_task(label, total=total or None)
        try:
            yield _BarMeter(self._bars, task)
        finally:
            self._open -= 1
            if self._open == 0:
                self._bars.stop()


class _BarMeter:
    def __init__(self, bars: Any, task: Any) -> None:
        self._bars, self._task = bars, task

    def advance(self, steps: int = 1) -> None:
        self._bars.advance(self._task, steps)


def progress_bars(as_json: bool) -> AbstractContextManager[None]:
    """Show long runs' progress as bars on stderr, only for a person: stderr a terminal and no ``--json``."""
    from flexifly import progress

    if as_json or not sys.stderr.isatty():
        return nullcontext()
    try:
        return progress.showing(BarDisplay())
    except ImportError:  # typer without rich (typer-slim): no bars
        return nullcontext()
