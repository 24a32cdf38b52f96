"""``sam://PATH``: Segment Anything (Hugging Face ``SamModel`` + ``SamProcessor``) from local weights, offline.

Automatic mask generation: a ``points_per_side`` x ``points_per_side`` grid of point prompts (batched), the best of
SAM's three masks per point by predicted IoU, masks below ``pred_iou_thresh`` dropped, then our own NMS on mask
boxes (transformers' mask-generation pipeline needs torchvision, which has no CPU build for the torch here).
Options (query): ``points_per_side`` (default 16), ``pred_iou_thresh`` (0.5), ``nms_iou`` (0.7), ``batch`` (64).
Defaults follow segment-anything's ``SamAutomaticMaskGenerator`` (32 points, 0.88, 0.7) scaled down for CPU.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from flexifly.errors import ConfigError, MissingExtraError
from flexifly.models.local_weights import check_device, device, weights_folder
from flexifly.registry import Address
from flexifly.vision.segmentation import check_image
from flexifly.vision.types import Mask


def box_nms(boxes: np.ndarray, scores: np.ndarray, iou: float) -> np.ndarray:
    """Indices kept by greedy NMS on (N, 4) boxes x0, y0, x1, y1, best score first."""
    order = np.argsort(-scores, kind="stable")
    keep: list[int] = []
    while len(order):
        i = int(order[0])
        keep.append(i)
        rest = order[1:]
        ix = np.clip(
            np.minimum(boxes[i, 2], boxes[rest, 2]) - np.maximum(boxes[i, 0], boxes[rest, 0]), 0, None
        )
        iy = np.clip(
            np.minimum(boxes[i, 3], boxes[rest, 3]) - np.maximum(boxes[i, 1], boxes[rest, 1]), 0, None
        )
        inter = ix * iy
        a = (boxes[i, 2] - boxes[i, 0]) * (boxes[i, 3] - boxes[i, 1])
        b = (boxes[rest, 2] - boxes[rest, 0]) * (boxes[rest, 3] - boxes[rest, 1])
        order = rest[inter / np.maximum(a + b - inter, 1e-9) < iou]
    return np.array(keep, dtype=np.int64)


@dataclass
class SamSegmenter:
    """SAM automatic masks; see the module docstring."""

    path: Path
    points_per_side: int = 16
    pred_iou_thresh: float = 0.5
    nms_iou: float = 0.7
    batch: int = 64
    device: str = "cpu"
    _model: Any = field(default=None, repr=False)
    _processor: Any = field(default=None, repr=False)

    def _load(self) -> None:
        if self._model is not None:
            return
        try:
            import torch  # noqa: F401
            from transformers import SamModel, SamProcessor
        except ImportError as exc:
            raise MissingExtraError("the sam:// segmenter", "transformers", "torch/transformers") from exc
        if not (self.path / "config.json").is_file():
            raise ConfigError(f"no SAM weights at {self.path} (expected a save_pretrained folder)")
        check_device(self.device, "sam")
        self._model = SamModel.from_pretrained(str(self.path)).eval().to(self.device)
        self._processor = SamProcessor.from_pretrained(str(self.path))

    def segment(self, image: np.ndarray) -> list[Mask]:
        self._load()  # first: without torch it names the extra to install
        import torch

        img = check_image(image)
        h, w = img.shape[:2]
        n = self.points_per_side
        xs = (np.arange(n) + 0.5) / n * w
        ys = (np.arange(n) + 0.5) / n * h
        grid = np.stack(np.meshgrid(xs, ys), -1).reshape(-1, 2)
        inputs = self._processor(images=img, return_tensors="pt")
        with torch.no_grad():
            emb = self._model.get_image_embeddings(inputs["pixel_values"].to(self.device))
        fulls: list[np.ndarray] = []
        scores: list[float] = []
        for s in range(0, len(grid), self.batch):
            pts = grid[s : s + self.batch]
            prompt = self._processor(
                images=img, input_points=[[[p.tolist()] for p in pts]], return_tensors="pt"
            )
            with torch.no_grad():
                out = self._model(
                    image_embeddings=emb,
                    input_points=prompt["input_points"].to(self.device),
                    multimask_output=True,
                )
            masks = self._processor.image_processor.post_process_masks(
                out.pred_masks.cpu(), prompt["original_sizes"], prompt["reshaped_input_sizes"]
            )[0]  # (points, 3, H, W) bool
            iou = out.iou_scores[0].cpu().numpy()  # (points, 3)
            best = iou.argmax(1)
            for j in range(len(pts)):
                if iou[j, best[j]] < self.pred_iou_thresh:
                    continue
                m = masks[j, best[j]].cpu().numpy().astype(bool)
                if m.any():
                    fulls.append(m)
                    scores.append(float(iou[j, best[j]]))
        if not fulls:
            return []
        cand = [Mask.from_full(m, sc) for m, sc in zip(fulls, scores, strict=True)]
        boxes = np.array([c.box for c in cand], dtype=np.float64)
        keep = box_nms(boxes, np.array(scores), self.nms_iou)
        return [cand[i] for i in keep]


def create(address: Address) -> SamSegmenter:
    """``sam:///path/to/weights?points_per_side=16&device=cuda`` or ``sam://org/name`` from the local HF cache."""
    path = weights_folder(address, "sam")
    q = address.query
    try:
        return SamSegmenter(
            path=path,
            points_per_side=int(q.get("points_per_side", 16)),
            pred_iou_thresh=float(q.get("pred_iou_thresh", 0.5)),
            nms_iou=float(q.get("nms_iou", 0.7)),
            batch=int(q.get("batch", 64)),
            device=device(address, "sam"),
        )
    except ValueError as exc:
        raise ConfigError(f"bad sam:// option in {address.raw!r}: {exc}") from exc
