"""Scoring an answer against a simulated trial's truth, with the seed's definitions.

Identification: a reported location within :data:`HIT_RADIUS_M` of a correct target is a true positive, every other
reported location a false positive, a missed target a false negative; the trial is accurate when the target is found
and nothing else is reported. State: "on" is the positive class; a failed or refused state answer is wrong (a false
negative when the thing is on). Surveillance: an alert that names the place of the event (within
:data:`EVENT_RADIUS_M`) no earlier than the event and at most :data:`ALERT_WITHIN_S` after it is a true positive;
any other alert (before the event, with no event, elsewhere, unplaced or late) a false positive, a missed event a
false negative. Delivery: the payload lands within :data:`DROP_RADIUS_M` of the target. A location inside one of
the truth's ``target_areas_m`` (the surface a staged "spot" stands on, and the seats or surfaces a sensor cannot
tell apart from the best one) counts as the target too.
"""

from __future__ import annotations

import math
from typing import Any

from flexifly.assistant.result import LegOutcome
from flexifly.world.generator import Truth

HIT_RADIUS_M = 0.5
DROP_RADIUS_M = 0.6
#: an alert names the place of the event when it is this close to it (m)
EVENT_RADIUS_M = 1.0
#: an alert counts when it comes at most this long after the event (s): twice the seed's longest mean time to
#: confirm a watched event (62.5 s for food burning, 55.2 s for a chemical spill, its system-performance table),
#: rounded down to two minutes; later, the food has burnt and the spill has spread
ALERT_WITHIN_S = 120.0


def score_leg(
    outcome: LegOutcome, truth: Truth, drops_xy: list[tuple[float, float]] | None = None
) -> dict[str, Any]:
    """tp/fp/fn counts and ``correct`` for one leg."""
    if truth.state is not None or (truth.task in ("stove", "faucet")):
        actual = bool(truth.state)
        if outcome.status != "done" or outcome.state is None:  # no answer is not "off"
            return _counts(False, False, actual, False)
        said = bool(outcome.state)
        return _counts(said and actual, said and not actual, actual and not said, said == actual)
    if truth.task in ("burning_food", "spill"):
        happened = truth.event_s is not None
        if outcome.status == "failed":
            return _counts(False, False, happened, False)
        detected = outcome.event_s is not None
        tp = bool(detected and happened and _alert_right(outcome, truth))
        fp = detected and not tp
        fn = happened and not tp
        return _counts(tp, fp, fn, tp or (not happened and not detected))
    if truth.task.startswith("deliver_"):
        if outcome.status != "done":
            return _counts(False, False, True, False)
        if drops_xy:
            x, y = drops_xy[-1]
        elif outcome.locations:
            x, y = outcome.locations[0].x_m, outcome.locations[0].y_m
        else:
            return _counts(False, False, True, False)
        d = min(math.hypot(x - tx, y - ty) for tx, ty in truth.target_xy_m)
        ok = d <= DROP_RADIUS_M or _in_areas(x, y, truth)
        return {**_counts(ok, not ok, not ok, ok), "offset_m": d}
    hits = [
        any(math.hypot(loc.x_m - tx, loc.y_m - ty) <= HIT_RADIUS_M for tx, ty in truth.target_xy_m)
        or _in_areas(loc.x_m, loc.y_m, truth)
        for loc in outcome.locations
    ]
    found = int(any(hits))
    wrong = len(hits) - sum(hits)
    return _counts(found, wrong, 1 - found, bool(found and wrong == 0))


def _alert_right(outcome: LegOutcome, truth: Truth) -> bool:
    """An alert that comes in time (not before the event, at most ALERT_WITHIN_S after it) and names its place."""
    if truth.event_s is None or outcome.event_s is None:
        return False
    late = outcome.event_s - truth.event_s
    if not -1e-6 <= late <= ALERT_WITHIN_S:
        return False
    return any(
        math.hypot(loc.x_m - tx, loc.y_m - ty) <= EVENT_RADIUS_M
        for loc in outcome.locations
        for tx, ty in truth.target_xy_m
    )


def _in_areas(x_m: float, y_m: float, truth: Truth) -> bool:
    return any(x0 <= x_m <= x1 and y0 <= y_m <= y1 for x0, y0, x1, y1 in truth.target_areas_m)


def _counts(tp: int | bool, fp: int | bool, fn: int | bool, correct: bool) -> dict[str, Any]:
    return {"tp": int(tp), "fp": int(fp), "fn": int(fn), "correct": bool(correct)}


def score(legs: list[LegOutcome], truth: Truth, drops_xy: list[tuple[float, float]]) -> dict[str, Any]:
    """The whole trial: per leg, and correct when every leg is."""
    truths = list(truth.legs) or [truth]
    per_leg = []
    drop_iter = list(drops_xy)
    for i, t in enumerate(truths):
        outcome = legs[i] if i < len(legs) else None
        if outcome is None:
            per_leg.append({"tp": 0, "fp": 0, "fn": 1, "correct": False})
            continue
        drops = [drop_iter.pop(0)] if t.task.startswith("deliver_") and drop_iter else None
        per_leg.append(score_leg(outcome, t, drops))
    return {
        "task": truth.task,
        "correct": all(p["correct"] for p in per_leg),
        "legs": per_leg,
        "targets": list(truth.targets) or [x for t in truths for x in t.targets],
        "target_xy_m": [list(xy) for t in truths for xy in t.target_xy_m],
        "state": truth.state,
        "event_s": truth.event_s,
    }
