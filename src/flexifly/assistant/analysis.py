"""Deterministic, noise-aware decisions from what the drone measured.

Readings are compared with their uncertainties (the settled value's standard error from the first-order fit, and
the part's noise) and with an ambient reference measured in the same sortie, never with fixed guesses.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from enum import StrEnum

#: a difference counts when it exceeds this many combined standard errors (two-sided ~99 %)
SIGNIFICANCE_SIGMAS = 2.6


@dataclass(frozen=True)
class Measured:
    """A settled value (in the leg's unit), its standard error (the readings' noise and the fit) and the reading's
    stated accuracy (±, the part's datasheet, or the station reference's once the module was zeroed against it;
    NaN: not known) at one candidate."""

    label: str
    value: float
    uncertainty: float
    accuracy: float = math.nan


def combine(first: Measured, again: Measured) -> Measured:
    """Two readings of one place as one: their inverse-variance mean (the better-settled one counts more)."""
    if not math.isfinite(first.value) or not math.isfinite(first.uncertainty):
        return again
    if not math.isfinite(again.value) or not math.isfinite(again.uncertainty):
        return first
    w1 = 1.0 / max(first.uncertainty, 1e-9) ** 2
    w2 = 1.0 / max(again.uncertainty, 1e-9) ** 2
    value = (w1 * first.value + w2 * again.value) / (w1 + w2)
    return Measured(first.label, value, 1.0 / math.sqrt(w1 + w2), again.accuracy)


class Separation(StrEnum):
    """How the best of two readings stands against the runner-up."""

    #: the readings separate them, by more than the sensor's accuracy
    APART = "apart"
    #: the readings separate them, but by less than the sensor's accuracy: about the same
    WITHIN_ACCURACY = "within accuracy"
    #: the readings' noise could still swap them, though they may be further apart than the accuracy
    UNSURE = "unsure"
    #: both lie within the sensor's accuracy of each other whatever the noise: about the same, for sure
    SAME = "same"


def separation(best: Measured, runner: Measured) -> Separation:
    """Whether the readings tell ``best`` from ``runner``: the gap against the combined standard error
    (:data:`SIGNIFICANCE_SIGMAS`) and against the reading's stated accuracy."""
    gap = abs(best.value - runner.value)
    sigma = math.hypot(best.uncertainty, runner.uncertainty)
    acc = best.accuracy if math.isfinite(best.accuracy) else 0.0
    if not math.isfinite(sigma):
        return Separation.UNSURE
    if gap + SIGNIFICANCE_SIGMAS * sigma <= acc:
        return Separation.SAME
    if gap < SIGNIFICANCE_SIGMAS * sigma:
        return Separation.UNSURE
    return Separation.APART if gap > acc else Separation.WITHIN_ACCURACY


def decided(best: Measured, runner: Measured) -> bool:
    """Whether more readings of the two could not change the answer: the readings already order them, or both
    lie within the accuracy of each other whatever the noise (an honest "about the same")."""
    return separation(best, runner) is not Separation.UNSURE


def needed_uncertainty(best: Measured, runner: Measured) -> float:
    """The standard error each of the two readings needs for :func:`decided` to hold at their present gap."""
    gap = abs(best.value - runner.value)
    acc = best.accuracy if math.isfinite(best.accuracy) else 0.0
    return max(gap, acc - gap) / SIGNIFICANCE_SIGMAS / math.sqrt(2.0)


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


def best_on_others(
    per_leg: Sequence[Sequence[float]], maximum: Sequence[bool], leg: int, tied: Sequence[int]
) -> int:
    """Of the ``tied`` candidates (those criterion ``leg`` cannot tell apart), the one best on the other criteria:
    the sum of their z-scores over every candidate (signed by direction). The first of ``tied`` without others."""
    n = len(per_leg[0])
    score = dict.fromkeys(tied, 0.0)
    for k, (values, up) in enumerate(zip(per_leg, maximum, strict=True)):
        if k == leg:
            continue
        mean = sum(values) / n
        sd = math.sqrt(sum((v - mean) ** 2 for v in values) / n) or 1.0
        for i in tied:
            score[i] += (values[i] - mean) / sd * (1 if up else -1)
    return max(tied, key=lambda i: score[i])
