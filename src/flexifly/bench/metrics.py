"""Per-trial records and the seed's aggregate metrics over them.

A trial is scored by :func:`flexifly.sim.truth.score` (true/false positives and negatives per leg, ``correct``
per leg and for the whole trial, with the seed's definitions). Here the counts are summed per scenario and system:
precision = tp / (tp + fp), recall = tp / (tp + fn), F1 their harmonic mean (0 when a ratio is undefined, as
scikit-learn's ``zero_division=0``), accuracy = the fraction of correct trials. Class and overall averages are macro
means over scenarios, which is how the seed's "Average" rows are computed (checked against its table).
"""

from __future__ import annotations

import statistics
from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field
from typing import Any


@dataclass(frozen=True)
class LegScore:
    """One leg's counts against the truth; ``offset_m`` is the drop offset (m) of a delivery leg."""

    tp: int
    fp: int
    fn: int
    correct: bool
    offset_m: float | None = None

    @classmethod
    def from_truth(cls, leg: dict[str, Any]) -> LegScore:
        """From one entry of ``AskResult.ground_truth["legs"]``."""
        off = leg.get("offset_m")
        return cls(
            int(leg["tp"]),
            int(leg["fp"]),
            int(leg["fn"]),
            bool(leg["correct"]),
            None if off is None else float(off),
        )


@dataclass(frozen=True)
class TrialRecord:
    """What one system did on one trial: the scores and the costs.

    ``model_time_s`` is measured wall-clock time in the (simulated) models and segmentation; ``drone_time_s`` and
    ``sim_time_s`` are simulated seconds (drone flying / whole command); ``soc_used`` is the energy the command drew
    as a fraction of a full pack's (battery swaps included; 0 when the drone did not fly); ``response_s`` (surveillance with an event that was
    reported in time) the simulated seconds from the event to the alert.
    """

    scenario: str
    index: int
    seed: int
    system: str
    status: str
    correct: bool
    legs: tuple[LegScore, ...]
    prompts: int = 1
    model_time_s: float = 0.0
    drone_time_s: float = 0.0
    sim_time_s: float = 0.0
    wall_time_s: float = 0.0
    soc_used: float = 0.0
    error: str | None = None
    response_s: float | None = None
    return_s: float = 0.0
    overlap_s: float = 0.0
    #: the built-in space the trial was staged in
    space: str = "office"
    #: the trial's true answer in a constant predictor's terms, and the answers that count as right (ties)
    answer: str = ""
    accepted: tuple[str, ...] = ()


@dataclass(frozen=True)
class Scores:
    """Aggregated detection scores (fractions 0..1) and the counts behind them."""

    precision: float
    recall: float
    f1: float
    accuracy: float
    n: int = 0
    tp: int = 0
    fp: int = 0
    fn: int = 0

    def as_dict(self, counts: bool = True) -> dict[str, Any]:
        d: dict[str, Any] = {
            "precision": round(self.precision, 4),
            "recall": round(self.recall, 4),
            "f1": round(self.f1, 4),
            "accuracy": round(self.accuracy, 4),
        }
        if counts:
            d.update(n=self.n, tp=self.tp, fp=self.fp, fn=self.fn)
        return d


def _ratio(a: int, b: int) -> float:
    return a / b if b > 0 else 0.0


def prf(tp: int, fp: int, fn: int) -> tuple[float, float, float]:
    """Precision, recall and F1 from counts (0 where undefined)."""
    p, r = _ratio(tp, tp + fp), _ratio(tp, tp + fn)
    f1 = 2 * p * r / (p + r) if p + r > 0 else 0.0
    return p, r, f1


def aggregate(records: Iterable[TrialRecord]) -> Scores:
    """Summed tp/fp/fn over every leg of ``records`` -> precision/recall/F1; accuracy = mean of ``correct``."""
    recs = list(records)
    tp = sum(leg.tp for r in recs for leg in r.legs)
    fp = sum(leg.fp for r in recs for leg in r.legs)
    fn = sum(leg.fn for r in recs for leg in r.legs)
    p, r, f1 = prf(tp, fp, fn)
    acc = _ratio(sum(1 for x in recs if x.correct), len(recs))
    return Scores(p, r, f1, acc, len(recs), tp, fp, fn)


def macro(scores: Sequence[Scores]) -> Scores:
    """Macro mean of per-scenario scores (the seed's "Average" rows); counts are summed."""
    if not scores:
        return Scores(0.0, 0.0, 0.0, 0.0)
    return Scores(
        statistics.fmean(s.precision for s in scores),
        statistics.fmean(s.recall for s in scores),
        statistics.fmean(s.f1 for s in scores),
        statistics.fmean(s.accuracy for s in scores),
        sum(s.n for s in scores),
        sum(s.tp for s in scores),
        sum(s.fp for s in scores),
        sum(s.fn for s in scores),
    )


def leg_success(records: Sequence[TrialRecord], leg: int) -> float:
    """Fraction of ``records`` whose leg ``leg`` is correct (a missing leg counts as a failure)."""
    return _ratio(sum(1 for r in records if len(r.legs) > leg and r.legs[leg].correct), len(records))


def offsets_m(records: Sequence[TrialRecord]) -> list[float]:
    """Every drop offset (m) recorded in ``records``."""
    return [leg.offset_m for r in records for leg in r.legs if leg.offset_m is not None]


@dataclass(frozen=True)
class Performance:
    """System performance of one group of executions (the seed's performance table).

    ``executions_per_battery`` = 1 / mean battery fraction per execution (None when the drone never flew);
    execution time = model time (measured wall clock) + drone time (simulated flight seconds) until the answer
    went out (``return_s``, the flight back after it, is left out; ``until_docked_s`` puts it in), except for watches:
    a watch lasts as long as the user asked, so its execution time is model time + the response time (event to
    alert, mean over the events reported in time), which is what the seed's "actuate the drone to confirm" measures;
    ``response_time_s`` is None for other tasks. ``overlap_s``: model time that ran while the station fitted the
    flight's module (the swap's seconds are drone time too), counted once.
    """

    n: int
    prompts_per_execution: float
    executions_per_battery: float | None
    model_time_s: float
    drone_time_s: float
    sim_time_s: float
    wall_time_s: float
    response_time_s: float | None = None
    return_s: float = 0.0
    overlap_s: float = 0.0
    extra: dict[str, Any] = field(default_factory=dict)

    @property
    def execution_time_s(self) -> float:
        if self.response_time_s is not None:
            return self.model_time_s + self.response_time_s
        return self.model_time_s + self.drone_time_s - self.return_s - self.overlap_s

    @property
    def until_docked_s(self) -> float:
        """Execution time with the flight back after the answer counted."""
        return self.execution_time_s + (self.return_s if self.response_time_s is None else 0.0)

    def as_dict(self) -> dict[str, Any]:
        return {
            "n": self.n,
            "prompts_per_execution": round(self.prompts_per_execution, 3),
            "executions_per_battery": None
            if self.executions_per_battery is None
            else round(self.executions_per_battery, 2),
            "execution_time_s": round(self.execution_time_s, 2),
            "model_time_s": round(self.model_time_s, 3),
            "drone_time_s": round(self.drone_time_s, 2),
            "sim_time_s": round(self.sim_time_s, 2),
            "wall_time_s": round(self.wall_time_s, 3),
            "response_time_s": None if self.response_time_s is None else round(self.response_time_s, 2),
            "return_s": round(self.return_s, 2),
            "overlap_s": round(self.overlap_s, 3),
            "until_docked_s": round(self.until_docked_s, 2),
        }


def performance(records: Sequence[TrialRecord]) -> Performance:
    """Means over ``records`` (executions); see :class:`Performance`."""
    if not records:
        return Performance(0, 0.0, None, 0.0, 0.0, 0.0, 0.0)
    soc = statistics.fmean(r.soc_used for r in records)
    responses = [r.response_s for r in records if r.response_s is not None]
    return Performance(
        len(records),
        statistics.fmean(r.prompts for r in records),
        1.0 / soc if soc > 1e-9 else None,
        statistics.fmean(r.model_time_s for r in records),
        statistics.fmean(r.drone_time_s for r in records),
        statistics.fmean(r.sim_time_s for r in records),
        statistics.fmean(r.wall_time_s for r in records),
        statistics.fmean(responses) if responses else None,
        statistics.fmean(r.return_s for r in records),
        statistics.fmean(r.overlap_s for r in records),
    )


def macro_performance(parts: Sequence[Performance]) -> Performance:
    """Macro mean of per-scenario performance (the seed's "Average" rows)."""
    parts = [p for p in parts if p.n]
    if not parts:
        return Performance(0, 0.0, None, 0.0, 0.0, 0.0, 0.0)
    epb = [p.executions_per_battery for p in parts if p.executions_per_battery is not None]
    # drone time as it counts for execution (response time for watches), so the macro mean adds up
    overlaps = [p.overlap_s if p.response_time_s is None else 0.0 for p in parts]
    counted = [p.execution_time_s - p.model_time_s + o for p, o in zip(parts, overlaps, strict=True)]
    returns = [p.return_s if p.response_time_s is None else 0.0 for p in parts]
    responses = [p.response_time_s for p in parts if p.response_time_s is not None]
    return Performance(
        sum(p.n for p in parts),
        statistics.fmean(p.prompts_per_execution for p in parts),
        statistics.fmean(epb) if epb else None,
        statistics.fmean(p.model_time_s for p in parts),
        statistics.fmean(c + r for c, r in zip(counted, returns, strict=True)),
        statistics.fmean(p.sim_time_s for p in parts),
        statistics.fmean(p.wall_time_s for p in parts),
        None if len(responses) < len(parts) or not responses else statistics.fmean(responses),
        statistics.fmean(returns),
        statistics.fmean(overlaps),
    )
