"""``arck-learned``: ``arck-window``'s greedy window cover with each mask's credit weighted by learned objectness.

The masks must carry object-evidence features (``mask_set(segmenter, image, features=True)``), of the set the model
was fitted on (``graph://``'s own, or per-mask ones for ``sam://`` and other segmenters); the scorer is the shipped
:mod:`~flexifly.vision.objectness` model (``graph://``), or the file named by ``$FLEXIFLY_OBJECTNESS``.
The candidate windows, hence the aspect range [0.67, 1.5], and the crop budget are ``arck-window``'s.
"""

from __future__ import annotations

import os

import numpy as np

from flexifly.errors import ConfigError
from flexifly.vision.arck import greedy_windows
from flexifly.vision.objectness import ObjectnessModel, default_model
from flexifly.vision.types import MaskSet, Region

#: Weight of a mask = WEIGHT_FLOOR + P(object) ** WEIGHT_POWER: the floor keeps the unweighted votes of clutter
#: (what ``arck-window`` lives on) and the learned term lifts the masks that look like whole objects.
WEIGHT_FLOOR = 1.0
WEIGHT_POWER = 1.0
MODEL_ENV = "FLEXIFLY_OBJECTNESS"


def mask_weights(scores: np.ndarray) -> np.ndarray:
    """Credit weight (N,) of each mask from its P(object) (N,)."""
    return WEIGHT_FLOOR + np.asarray(scores, dtype=np.float64) ** WEIGHT_POWER


def arck_learned_with(masks: MaskSet, k: int, model: ObjectnessModel) -> list[Region]:
    """``arck-learned`` with an explicit scorer (the bench's cross-validation folds pass their own)."""
    if masks.features is None:
        raise ConfigError(
            "region method arck-learned needs object-evidence features: "
            "mask_set(segmenter, image, features=True)"
        )
    model.check_features(masks.feature_set)
    return greedy_windows(masks, k, mask_weights(model.score(masks.features)), "arck-learned")


def arck_learned(masks: MaskSet, k: int = 5) -> list[Region]:
    """Registry entry: the shipped model (or ``$FLEXIFLY_OBJECTNESS``)."""
    return arck_learned_with(masks, k, default_model(os.environ.get(MODEL_ENV) or None))
