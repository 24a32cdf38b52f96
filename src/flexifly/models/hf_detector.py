"""``hf://PATH``: open-vocabulary detection with Grounding DINO or OWLv2 from local weights (transformers).

The model family is read from the folder's ``config.json`` (``model_type`` ``grounding-dino`` or ``owlv2``).
Options (query): ``threshold`` box score (default 0.3), ``text_threshold`` (Grounding DINO, 0.25) -- the defaults of
the Grounding DINO model card; OWLv2 uses ``threshold`` only (its card suggests 0.1-0.3).
"""

from __future__ import annotations

import json
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from flexifly.errors import ConfigError, MissingExtraError
from flexifly.models.local_weights import check_device, device, weights_folder
from flexifly.models.types import Detections
from flexifly.models.vision import LabelLayer
from flexifly.registry import Address

FAMILIES = ("grounding-dino", "owlv2")


@dataclass
class HfDetector:
    path: Path
    family: str
    threshold: float = 0.3
    text_threshold: float = 0.25
    device: str = "cpu"
    calls: int = 0
    _model: Any = field(default=None, repr=False)
    _processor: Any = field(default=None, repr=False)

    @property
    def name(self) -> str:
        return f"hf://{self.path}"

    def _load(self) -> None:
        if self._model is not None:
            return
        try:
            import torch  # noqa: F401
            import transformers
        except ImportError as exc:
            raise MissingExtraError("the hf:// detector", "transformers", "torch/transformers") from exc
        check_device(self.device, "hf")
        if self.family == "owlv2":
            self._model = transformers.Owlv2ForObjectDetection.from_pretrained(str(self.path)).eval()
            self._processor = transformers.Owlv2Processor.from_pretrained(str(self.path))
        else:
            self._model = transformers.AutoModelForZeroShotObjectDetection.from_pretrained(
                str(self.path)
            ).eval()
            self._processor = transformers.AutoProcessor.from_pretrained(str(self.path))
        self._model = self._model.to(self.device)

    def detect(
        self, image: np.ndarray, phrases: Sequence[str], labels: LabelLayer | None = None
    ) -> Detections:
        import torch

        self._load()
        self.calls += 1
        phrases = [p.strip() for p in phrases if p.strip()]
        if not phrases:
            raise ConfigError("the detector needs at least one non-empty phrase")
        h, w = image.shape[:2]
        if self.family == "owlv2":
            inputs = self._processor(text=[phrases], images=image, return_tensors="pt").to(self.device)
            with torch.no_grad():
                out = self._model(**inputs)
            # OWLv2 pads to a square: boxes are relative to the padded side
            side = max(h, w)
            # transformers >= 4.51 names it post_process_grounded_object_detection; older ones only have the plain name
            post = (
                getattr(self._processor, "post_process_grounded_object_detection", None)
                or self._processor.post_process_object_detection
            )
            res = post(out, threshold=self.threshold, target_sizes=torch.tensor([[side, side]]))[0]
            det = Detections.from_owlv2(res, phrases)
        else:
            text = ". ".join(p.lower() for p in phrases) + "."
            inputs = self._processor(images=image, text=text, return_tensors="pt").to(self.device)
            with torch.no_grad():
                out = self._model(**inputs)
            res = self._processor.post_process_grounded_object_detection(
                out,
                inputs["input_ids"],
                threshold=self.threshold,
                text_threshold=self.text_threshold,
                target_sizes=[(h, w)],
            )[0]
            det = Detections.from_grounding_dino(res)
        b = np.clip(det.boxes, 0, [w, h, w, h])
        ok = (b[:, 2] - b[:, 0] >= 1) & (b[:, 3] - b[:, 1] >= 1)
        return Detections(
            b[ok], det.scores[ok], tuple(lab for lab, k in zip(det.labels, ok, strict=True) if k)
        )


def create(address: Address) -> HfDetector:
    """``hf:///path/to/model?threshold=0.3&device=cuda`` or ``hf://org/name`` from the local Hugging Face cache."""
    path = weights_folder(address, "hf")
    cfg = path / "config.json"
    if not cfg.is_file():
        raise ConfigError(f"no model at {path} (expected a save_pretrained folder with config.json)")
    model_type = json.loads(cfg.read_text()).get("model_type", "")
    if model_type not in FAMILIES:
        raise ConfigError(f"hf:// detector at {path} is '{model_type}'; supported: {', '.join(FAMILIES)}")
    try:
        return HfDetector(
            path,
            model_type,
            float(address.query.get("threshold", 0.3)),
            float(address.query.get("text_threshold", 0.25)),
            device(address, "hf"),
        )
    except ValueError as exc:
        raise ConfigError(f"bad hf:// option in {address.raw!r}: {exc}") from exc
