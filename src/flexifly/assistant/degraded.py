"""Degraded answers: a vision model that fails mid-command costs what it could not look at, not the whole command.

A call to a model server that fails for good (after :mod:`flexifly.models.wire`'s retries: a timeout, HTTP 5xx, a
server that is unreachable, a refusal, a reply that is not the format) is written down as an
:class:`~flexifly.assistant.result.Unseen` (which model, what it was asked about, why), and the pipeline goes on as
if the model had not seen the target there: a VLM answer of "not present" (:class:`Unanswered`, so the crop can be
named afterwards), no detector boxes. Sensor readings do not depend on the models, so sensing legs still answer;
a find that could not confirm says so. After ``DOWN_AFTER`` failures in a row a model is taken to be down for the
rest of the command and not asked again (each call could otherwise wait its whole deadline), and what it would have
been asked is written down as ``not asked``. Failures of the simulated models are bugs, not outages: they propagate.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass, field

import numpy as np

from flexifly.assistant.result import LegOutcome, ModelRole, Unseen
from flexifly.models.types import Detections, VlmAnswer
from flexifly.models.vision import Detector, LabelLayer, VisionLanguageModel
from flexifly.models.wire import ModelCallError

#: failures in a row after which a model is not asked again during the command (3: one failure may be a slow
#: crop, three after their retries mean the server is gone or overloaded)
DOWN_AFTER = 3
NOT_ASKED = "not asked"
ROLE_VLM: ModelRole = "vision-language model"
ROLE_DETECTOR: ModelRole = "detector"


class Unanswered(VlmAnswer):
    """Stands for a VLM answer that failed: "not present", and ``unseen`` the index of its :class:`Unseen`."""

    unseen: int = -1


@dataclass
class Blindness:
    """What the models of one command could not look at (``log``), and where the drone's camera is (``at``: the
    place of the close-up being asked about, set from the drone's events; None between flights)."""

    log: list[Unseen] = field(default_factory=list)
    at: str | None = None
    _streak: dict[str, int] = field(default_factory=dict)

    def what(self) -> str:
        """What an out-of-pipeline call is about: the close-up at the drone's place, else a camera image."""
        return f"the close-up at {self.at}" if self.at else "a camera image"

    def down(self, model: str) -> bool:
        return self._streak.get(model, 0) >= DOWN_AFTER

    def note(self, model: str, role: ModelRole, target: str, exc: ModelCallError | None) -> int:
        """Write down one call that failed (``exc``) or was not made (None: the model is down); its index."""
        if exc is not None:
            self._streak[model] = self._streak.get(model, 0) + 1
        why = exc.failure.value if exc is not None else NOT_ASKED
        detail = str(exc) if exc is not None else f"{model} had failed {DOWN_AFTER} times in a row"
        self.log.append(
            Unseen(model=model, role=role, what=self.what(), target=target, why=why, detail=detail)
        )
        return len(self.log) - 1

    def answered(self, model: str) -> None:
        self._streak[model] = 0

    def name(self, index: int, what: str) -> None:
        """Say what the call ``index`` was about (the survey knows the crop once the pipeline returns)."""
        self.log[index] = self.log[index].model_copy(update={"what": what})


class TolerantVlm:
    """A :class:`VisionLanguageModel` whose failures become :class:`Unanswered` entries in ``blind``."""

    def __init__(self, inner: VisionLanguageModel, blind: Blindness) -> None:
        self.inner = inner
        self.blind = blind
        self.name = inner.name

    def ask(
        self, image: np.ndarray, question: str, target: str, labels: LabelLayer | None = None
    ) -> VlmAnswer:
        if self.blind.down(self.name):
            return Unanswered(present=False, unseen=self.blind.note(self.name, ROLE_VLM, target, None))
        try:
            answer = self.inner.ask(image, question, target, labels)
        except ModelCallError as exc:
            return Unanswered(present=False, unseen=self.blind.note(self.name, ROLE_VLM, target, exc))
        self.blind.answered(self.name)
        return answer


class TolerantDetector:
    """A :class:`Detector` whose failures give no boxes and an entry in ``blind``; ``failed`` lists the numbers
    (0-based, in call order) of the calls that failed."""

    def __init__(self, inner: Detector, blind: Blindness) -> None:
        self.inner = inner
        self.blind = blind
        self.name = inner.name
        self.calls = 0
        self.failed: dict[int, int] = {}  # call number -> index in blind.log

    def detect(
        self, image: np.ndarray, phrases: Sequence[str], labels: LabelLayer | None = None
    ) -> Detections:
        call, self.calls = self.calls, self.calls + 1
        target = ", ".join(phrases)
        if self.blind.down(self.name):
            self.failed[call] = self.blind.note(self.name, ROLE_DETECTOR, target, None)
            return Detections.empty()
        try:
            dets = self.inner.detect(image, phrases, labels)
        except ModelCallError as exc:
            self.failed[call] = self.blind.note(self.name, ROLE_DETECTOR, target, exc)
            return Detections.empty()
        self.blind.answered(self.name)
        return dets


def gaps_words(unseen: Sequence[Unseen]) -> str:
    """What could not be seen and why, grouped per model and reason ("the vision-language model at ... failed 2
    times (timeout) about ceiling-camera crop 3 of 12 (cam2, floor ...); the close-up at (3.9, 3.5) m")."""
    groups: dict[tuple[str, str, str], list[str]] = {}
    for u in unseen:
        groups.setdefault((u.role, u.model, u.why), []).append(u.what)
    parts = []
    for (role, model, why), whats in groups.items():
        shown = list(dict.fromkeys(whats))
        listed = "; ".join(shown[:3]) + (f"; and {len(shown) - 3} more" if len(shown) > 3 else "")
        n = len(whats)
        if why == NOT_ASKED:
            head = f"was not asked {n} question{'s' if n != 1 else ''} (it had failed {DOWN_AFTER} times in a row)"
        else:
            head = f"failed {n} time{'s' if n != 1 else ''} ({why})"
        parts.append(f"the {role} at {model} {head} about {listed}")
    return "; ".join(parts)


def degrade(outcomes: Sequence[LegOutcome], unseen: Sequence[Unseen], what: Callable[[int], str]) -> None:
    """Say in the summaries of one handler's ``outcomes`` what its model calls could not see (``unseen``): a find
    without a confirmed place says it could not confirm (``what(index)`` names its target), any other leg (its
    readings still answer) gets the sentence on its last outcome."""
    if not unseen or not outcomes:
        return
    gaps = gaps_words(unseen)
    for o in outcomes:
        if o.task_class == "id" and o.modality == "camera" and not o.locations:
            o.summary += f" I could not confirm that: {gaps}, so your {what(o.index)} may be where the model could not look."
            return
    outcomes[-1].summary += f" Not everything could be seen: {gaps}."
