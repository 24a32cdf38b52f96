"""The soak of issue 24 at a size the suite affords: missions through the API of a real `flexifly serve` process
killed with SIGKILL twice, with the invariants of `flexifly bench soak` (docs/security.md defines "lost"); and the
loss check itself on events that were dropped or changed, so that it can fail."""

from __future__ import annotations

import pytest

from flexifly.bench.soak import losses, soak

pytest.importorskip("fastapi")
pytest.importorskip("uvicorn")
pytest.importorskip("httpx")


def test_six_missions_two_kills_nothing_lost() -> None:
    report = soak(missions=6, restarts=2)
    assert report["missions"] == 6 and report["missions_in_db"] == 6, report
    assert report["lost_events"] == 0 and report["changed_events"] == 0, report
    assert report["lost_readings"] == 0, report
    assert report["left_running"] == 0, report
    assert report["unexpected"] == [], report
    # the kills hit flying missions (else the restart was not tested): they end interrupted, with readings kept
    assert report["by_status"].get("interrupted", 0) >= 1, report
    assert report["events_checked"] > 0 and report["readings_checked"] > 0, report


def test_the_loss_check_sees_a_dropped_or_changed_event() -> None:
    want = {1: ("m1", "command", "{}"), 2: ("m1", "reading", '{"value":21.5}'), 3: ("m1", "answer", "{}")}
    assert losses(want, dict(want)) == (set(), set())
    after = {1: want[1], 2: ("m1", "reading", '{"value":21.6}')}
    assert losses(want, after) == ({3}, {2})
