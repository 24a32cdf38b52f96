"""Execution time: flying for most tasks; for watches, the response from the event to the alert."""

from __future__ import annotations

import pytest

from flexifly.bench.metrics import LegScore, TrialRecord, macro_performance, performance


def _rec(drone_s: float, response_s: float | None = None) -> TrialRecord:
    return TrialRecord(
        "s", 0, 0, "flexifly", "answered", True, (LegScore(1, 0, 0, True),), 1, 0.5, drone_s, drone_s, 1.0,
        0.2, None, response_s,
    )  # fmt: skip


def test_watch_execution_time_is_the_response_and_other_tasks_fly() -> None:
    # the last watch saw nothing happen
    watch = performance([_rec(500.0, 40.0), _rec(480.0, 60.0), _rec(600.0, None)])
    assert watch.response_time_s == pytest.approx(50.0)
    assert watch.execution_time_s == pytest.approx(0.5 + 50.0)
    assert watch.drone_time_s == pytest.approx(1580.0 / 3)  # the whole watch's flying is still reported
    find = performance([_rec(30.0), _rec(50.0)])
    assert find.response_time_s is None and find.execution_time_s == pytest.approx(40.5)
    mixed = macro_performance([watch, find])
    assert mixed.execution_time_s == pytest.approx((50.5 + 40.5) / 2)
    assert mixed.response_time_s is None
    assert macro_performance([watch]).execution_time_s == pytest.approx(50.5)


def test_execution_time_ends_at_the_answer_and_until_docked_adds_the_flight_home() -> None:
    from dataclasses import replace

    find = performance([replace(_rec(30.0), return_s=10.0), replace(_rec(50.0), return_s=14.0)])
    assert find.return_s == pytest.approx(12.0) and find.drone_time_s == pytest.approx(40.0)
    assert find.execution_time_s == pytest.approx(0.5 + 40.0 - 12.0)
    assert find.until_docked_s == pytest.approx(40.5)
    watch = performance([replace(_rec(500.0, 40.0), return_s=0.0)])
    assert watch.until_docked_s == pytest.approx(watch.execution_time_s)  # a watch's alert: nothing to add
    both = macro_performance([find, watch])
    assert both.execution_time_s == pytest.approx((28.5 + 40.5) / 2)
    assert both.until_docked_s == pytest.approx((40.5 + 40.5) / 2)
    d = find.as_dict()
    assert d["return_s"] == 12.0 and d["until_docked_s"] == 40.5 and d["execution_time_s"] == 28.5


def test_model_time_that_overlapped_the_swap_counts_once() -> None:
    """0.4 s of the 0.5 s model time ran while the station swapped (inside the drone time): counted once; a
    watch's execution time (model + response) has no swap in it and is unchanged."""
    from dataclasses import replace

    find = performance([replace(_rec(30.0), overlap_s=0.4), replace(_rec(50.0), overlap_s=0.4)])
    assert find.execution_time_s == pytest.approx(0.5 + 40.0 - 0.4) and find.as_dict()["overlap_s"] == 0.4
    assert find.until_docked_s == pytest.approx(40.1)
    watch = performance([replace(_rec(500.0, 40.0), overlap_s=0.3)])
    assert watch.execution_time_s == pytest.approx(40.5)
    both = macro_performance([find, watch])
    assert both.execution_time_s == pytest.approx((40.1 + 40.5) / 2)
    assert both.overlap_s == pytest.approx(0.2)
