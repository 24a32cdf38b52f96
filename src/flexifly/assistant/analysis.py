"""Deterministic, noise-aware decisions from what the drone measured.

Readings are compared with their uncertainties (the settled value's standard error from the first-order fit, and
the part's noise) and with an ambient reference measured in the same sortie, never with fixed guesses.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

#: a difference counts when it exceeds this many combined standard errors (two-sided ~99 %)
SIGNIFICANCE_SIGMAS = 2.6


@dataclass(frozen=True)
class Measured:
    """A settled value (in the leg's unit) and its standard error at one candidate."""

    label: str
    value: float
    uncertainty: float


@dataclass(frozen=True)
class Extreme:
    """The candidate with the highest (or lowest) value, and how sure: the gap to the runner-up in standard errors."""

    index: int
    margin_sigmas: float


def pick_extreme(values: Sequence[Measured], maximum: bool) -> Extreme:
    """Index of the max/min candidate and its margin over the next one in combined standard errors."""
    if not values:
        raise ValueError("no measured candidates to compare")
    sign = 1.0 if maximum else -1.0
    order = sorted(range(len(values)), key=lambda i: -sign * values[i].value)
    best = order[0]
    if len(order) == 1:
        return Extreme(best, math.inf)
    second = order[1]
    if not math.isfinite(values[second].value):  # the runner-up has no reading: nothing to compare with
        return Extreme(best, math.inf)
    gap = abs(values[best].value - values[second].value)
    sigma = math.hypot(values[best].uncertainty, values[second].uncertainty) or 1e-9
    return Extreme(best, gap / sigma if math.isfinite(sigma) else 0.0)


def above_reference(
    value: Measured, reference: Measured, threshold: float, above: bool = True
) -> tuple[bool, float]:
    """Whether ``value`` exceeds the ambient ``reference`` by ``threshold`` (or falls below it), and the excess."""
    excess = (value.value - reference.value) if above else (reference.value - value.value)
    sigma = math.hypot(value.uncertainty, reference.uncertainty)
    return excess > max(threshold, SIGNIFICANCE_SIGMAS * sigma), excess


def combined_rank(per_leg: Sequence[Sequence[float]], maximum: Sequence[bool]) -> int:
    """Index of the candidate best over several criteria: the sum of per-leg z-scores (signed by direction)."""
    n = len(per_leg[0])
    score = [0.0] * n
    for values, up in zip(per_leg, maximum, strict=True):
        mean = sum(values) / n
        sd = math.sqrt(sum((v - mean) ** 2 for v in values) / n) or 1.0
        for i, v in enumerate(values):
            score[i] += (v - mean) / sd * (1 if up else -1)
    return max(range(n), key=lambda i: score[i])
