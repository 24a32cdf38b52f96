"""Canonical results of vision models: detector boxes and vision-language answers.

One type per concept, with one adapter per backend (``Detections.from_grounding_dino``, ``from_owlv2``, ...), the way
roboflow/supervision does it. Boxes are ``(x0, y0, x1, y1)`` float pixels of the image the model was given, x right,
y down.
"""

from __future__ import annotations

from collections.abc import Iterator, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from pydantic import BaseModel, ConfigDict, Field

from flexifly.errors import ConfigError


@dataclass(frozen=True)
class Detection:
    """One detected object: ``box`` ``(x0, y0, x1, y1)`` px, ``score`` in [0, 1], ``label`` the phrase it matched."""

    box: tuple[float, float, float, float]
    score: float
    label: str


@dataclass(frozen=True)
class Detections:
    """N detections as arrays: ``boxes`` (N, 4) float px, ``scores`` (N,) in [0, 1], ``labels`` N phrases."""

    boxes: np.ndarray
    scores: np.ndarray
    labels: tuple[str, ...]

    def __post_init__(self) -> None:
        n = len(self.labels)
        if self.boxes.shape != (n, 4) or self.scores.shape != (n,):
            raise ConfigError(
                f"detections disagree: boxes {self.boxes.shape}, scores {self.scores.shape}, {n} labels"
            )

    @classmethod
    def empty(cls) -> Detections:
        return cls(np.zeros((0, 4)), np.zeros(0), ())

    @classmethod
    def from_list(cls, items: Sequence[Detection]) -> Detections:
        return cls(
            np.array([d.box for d in items], dtype=np.float64).reshape(len(items), 4),
            np.array([d.score for d in items], dtype=np.float64).reshape(len(items)),
            tuple(d.label for d in items),
        )

    @classmethod
    def from_grounding_dino(cls, result: dict[str, Any]) -> Detections:
        """From one entry of ``GroundingDinoProcessor.post_process_grounded_object_detection`` (``text_labels``)."""
        labels = result["text_labels"] if "text_labels" in result else result.get("labels", [])
        return cls(
            np.asarray(_to_numpy(result["boxes"]), dtype=np.float64).reshape(-1, 4),
            np.asarray(_to_numpy(result["scores"]), dtype=np.float64).reshape(-1),
            tuple(str(x) for x in labels),
        )

    @classmethod
    def from_owlv2(cls, result: dict[str, Any], phrases: Sequence[str]) -> Detections:
        """From one entry of ``Owlv2Processor.post_process_object_detection``; label indices map into ``phrases``."""
        idx = np.asarray(_to_numpy(result["labels"]), dtype=np.int64).reshape(-1)
        return cls(
            np.asarray(_to_numpy(result["boxes"]), dtype=np.float64).reshape(-1, 4),
            np.asarray(_to_numpy(result["scores"]), dtype=np.float64).reshape(-1),
            tuple(phrases[int(i)] for i in idx),
        )

    def __len__(self) -> int:
        return len(self.labels)

    def __getitem__(self, keep: np.ndarray) -> Detections:
        """The detections where the boolean mask (or index array) ``keep`` selects, like supervision's indexing."""
        idx = np.arange(len(self))[np.asarray(keep)]
        return Detections(
            self.boxes[idx].reshape(-1, 4), self.scores[idx], tuple(self.labels[i] for i in idx)
        )

    def __iter__(self) -> Iterator[Detection]:
        for b, s, lab in zip(self.boxes, self.scores, self.labels, strict=True):
            yield Detection((float(b[0]), float(b[1]), float(b[2]), float(b[3])), float(s), lab)

    def shifted(self, dx_px: float, dy_px: float, scale: float = 1.0) -> Detections:
        """Boxes mapped to another image: ``box * scale + (dx, dy)`` (crop -> source image)."""
        b = self.boxes * scale + np.array([dx_px, dy_px, dx_px, dy_px])
        return Detections(b, self.scores.copy(), self.labels)


class VlmAnswer(BaseModel):
    """What a vision-language model said about one image crop (also the JSON schema sent to the model)."""

    model_config = ConfigDict(frozen=True, extra="ignore")

    present: bool = Field(description="true if the asked-for object is visible in the image")
    objects: list[str] = Field(default_factory=list, description="names of the relevant objects seen")
    description: str = Field(default="", description="one short sentence about what is seen")

    @classmethod
    def from_json_text(cls, text: str, backend: str) -> VlmAnswer:
        """Parse a model's JSON reply; malformed text raises :class:`BackendError` naming the backend."""
        try:
            return cls.model_validate_json(text)
        except ValueError as exc:
            snippet = text if len(text) <= 200 else text[:200] + "..."
            from flexifly.models.wire import Failure, ModelCallError

            raise ModelCallError(
                f"{backend} returned a malformed answer ({exc.__class__.__name__}): {snippet!r}",
                Failure.MALFORMED,
            ) from exc


def _to_numpy(value: Any) -> Any:
    if hasattr(value, "detach"):
        return value.detach().cpu().numpy()
    return value
