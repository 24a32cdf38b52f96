"""One state machine for a mission's life (issue 24): a cancel either wins (the mission ends cancelled) or is refused;
nothing overwrites a final status; two processes never own one mission (a lease on the store). The real session on
the simulator, the real SQLite store, a second process for the lease."""

from __future__ import annotations

import subprocess
import sys
import textwrap
import threading
from collections.abc import Callable
from pathlib import Path
from typing import Any

import pytest

from flexifly.sim.session import open_session
from flexifly.store import EventKind, MissionStatus, open_store
from flexifly.store.base import LIFE, MissionTransitionError, can_move

COMMAND = "where is the best place to sit?"  # asks which criterion, then flies to the seats and answers early


def test_the_life_table_keeps_final_states_final() -> None:
    for final in (
        MissionStatus.ANSWERED,
        MissionStatus.CANCELLED,
        MissionStatus.INTERRUPTED,
        MissionStatus.FAILED,
    ):
        assert LIFE[final] == frozenset()
        assert not can_move(final, MissionStatus.RUNNING) and can_move(final, final)
    assert can_move(MissionStatus.NEEDS_CLARIFICATION, MissionStatus.RUNNING)
    assert not can_move(MissionStatus.NEEDS_CLARIFICATION, MissionStatus.ANSWERED)


def test_store_refuses_overwriting_a_final_status(tmp_path: Path) -> None:
    store = open_store(f"sqlite:///{tmp_path / 'f.db'}")
    rec = store.create_mission("x")
    store.update_mission(rec.id, MissionStatus.RUNNING)
    store.update_mission(rec.id, MissionStatus.CANCELLED)
    with pytest.raises(MissionTransitionError, match="is cancelled; it cannot become answered"):
        store.update_mission(rec.id, MissionStatus.ANSWERED, result={"answer": "late"})
    assert store.get_mission(rec.id).status is MissionStatus.CANCELLED
    assert store.get_mission(rec.id).result is None  # nothing of the refused change was written


def test_cancel_during_the_flight_home_is_refused(tmp_path: Path) -> None:
    """The answer is out (``returning``) and the drone flies home: a cancel now cannot change the outcome, so it
    says so (it used to reply True while the mission ended answered)."""
    store = open_store(f"sqlite:///{tmp_path / 'f.db'}")
    session = open_session("office", seed=2, store=store)
    first = session.ask(COMMAND)
    replies: list[bool] = []

    def on_event(e) -> None:  # type: ignore[no-untyped-def]
        if e.kind is EventKind.ANSWER and e.data.get("returning"):
            replies.append(session.cancel(first.mission_id))

    second = session.ask(COMMAND, ["1"], mission_id=first.mission_id, on_event=on_event)
    assert second.answered_early and replies == [False]
    assert (
        second.status == "answered" and store.get_mission(first.mission_id).status is MissionStatus.ANSWERED
    )


@pytest.mark.parametrize("at", [EventKind.PLAN, EventKind.QUESTION])
def test_a_cancel_accepted_before_the_outcome_wins(tmp_path: Path, at: EventKind) -> None:
    """A cancel the session accepted (True) always ends the mission cancelled, even when nothing flew (a question
    being asked: it used to end needs_clarification)."""
    store = open_store(f"sqlite:///{tmp_path / 'f.db'}")
    session = open_session("office", seed=2, store=store)
    replies: list[bool] = []
    mid: list[str] = []

    def on_event(e) -> None:  # type: ignore[no-untyped-def]
        mid.append(e.mission_id)
        if e.kind is at and not replies:
            replies.append(session.cancel(e.mission_id))

    result = session.ask(COMMAND, on_event=on_event)
    assert replies == [True]
    assert result.status == "cancelled" and store.get_mission(mid[0]).status is MissionStatus.CANCELLED
    assert store.events(mid[0])[-1].kind is EventKind.ANSWER


def test_an_answer_after_a_cancel_does_not_fly(tmp_path: Path) -> None:
    store = open_store(f"sqlite:///{tmp_path / 'f.db'}")
    session = open_session("office", seed=2, store=store)
    first = session.ask(COMMAND)
    store.update_mission(first.mission_id, MissionStatus.CANCELLED)  # what a cancel of a waiting mission does
    with pytest.raises(MissionTransitionError):
        session.ask(COMMAND, ["1"], mission_id=first.mission_id)
    assert not [e for e in store.events(first.mission_id) if e.kind is EventKind.READING]
    assert session.state().busy_mission is None  # the session is free for the next command


def test_cancel_and_answer_at_once_through_the_api(tmp_path: Path) -> None:
    """Both requests at the same moment, several times: whenever the cancel says cancelled the mission ends
    cancelled, and whenever it is refused the mission ends otherwise (it used to say cancelled, then fly)."""
    pytest.importorskip("fastapi")
    from fastapi.testclient import TestClient

    from flexifly.web.app import create_app

    store = open_store(f"sqlite:///{tmp_path / 'f.db'}")
    session = open_session("office", seed=2, store=store)
    app = create_app(session, store)
    _, token = app.state.tokens.create("t")
    auth = {"Authorization": f"Bearer {token}"}
    client = TestClient(app, client=("127.0.0.1", 1), base_url="http://localhost")
    outcomes = []
    for _ in range(4):
        r = client.post("/api/commands", json={"command": COMMAND}, headers=auth)
        assert r.status_code == 202, r.text
        mid = r.json()["mission_id"]
        assert app.state.runner.wait_idle(60)
        replies = _at_once(
            {
                "answer": lambda m=mid: client.post(
                    f"/api/missions/{m}/answer", json={"answer": "1"}, headers=auth
                ),
                "cancel": lambda m=mid: client.post(f"/api/missions/{m}/cancel", headers=auth),
            }
        )
        assert app.state.runner.wait_idle(120)
        cancel_r, answer_r = replies["cancel"], replies["answer"]  # (both finished)
        status = store.get_mission(mid).status
        readings = [e for e in store.events(mid) if e.kind is EventKind.READING]
        if cancel_r.status_code == 200:
            assert cancel_r.json()["cancelled"] is True
            assert status is MissionStatus.CANCELLED, (status, len(readings))
        else:
            assert cancel_r.status_code == 409, cancel_r.text
            assert status is MissionStatus.ANSWERED
            assert answer_r.status_code == 202
        if answer_r.status_code == 409:
            assert not readings  # the answer lost: nothing flew
        outcomes.append((cancel_r.status_code, answer_r.status_code))
    assert outcomes


def _at_once(calls: dict[str, Callable[[], Any]]) -> dict[str, Any]:
    """Run the calls in threads released together; their results by name."""
    go = threading.Barrier(len(calls))
    out: dict[str, Any] = {}

    def run(name: str, call: Callable[[], Any]) -> None:
        go.wait()
        out[name] = call()

    threads = [threading.Thread(target=run, args=item) for item in calls.items()]
    for t in threads:
        t.start()
    for t in threads:
        t.join(60)
    return out


_CLI_MISSION = textwrap.dedent(
    """
    import sys
    from flexifly.store import MissionStatus, open_store
    store = open_store("sqlite:///" + sys.argv[1])
    rec = store.create_mission("a CLI command")
    store.update_mission(rec.id, MissionStatus.RUNNING)
    print(rec.id, flush=True)
    sys.stdin.readline()  # runs until told to finish
    store.update_mission(rec.id, MissionStatus.ANSWERED, result={"answer": "done"})
    print(store.get_mission(rec.id).status.value, flush=True)
    """
)


def test_a_server_does_not_take_over_a_live_cli_mission(tmp_path: Path) -> None:
    """A CLI mission runs in another process on the same database: a server starting meanwhile leaves it alone
    (it used to mark it interrupted, later overwritten to answered); once that process is killed, it is recovered."""
    db = tmp_path / "f.db"
    cli = subprocess.Popen(
        [sys.executable, "-c", _CLI_MISSION, str(db)],
        stdin=subprocess.PIPE,
        stdout=subprocess.PIPE,
        text=True,
    )
    try:
        assert cli.stdout is not None and cli.stdin is not None
        mid = cli.stdout.readline().strip()
        server = open_store(f"sqlite:///{db}")
        assert server.mark_interrupted() == []
        assert server.get_mission(mid).status is MissionStatus.RUNNING
        with pytest.raises(MissionTransitionError, match="another process"):
            server.update_mission(mid, MissionStatus.CANCELLED)
        cli.stdin.write("\n")
        cli.stdin.flush()
        assert cli.stdout.readline().strip() == "answered"
    finally:
        cli.kill()
        cli.wait(10)
    # a mission whose process died (kill -9) is interrupted by the next start
    crashed = subprocess.Popen(
        [sys.executable, "-c", _CLI_MISSION, str(db)],
        stdin=subprocess.PIPE,
        stdout=subprocess.PIPE,
        text=True,
    )
    assert crashed.stdout is not None
    dead = crashed.stdout.readline().strip()
    crashed.kill()
    crashed.wait(10)
    server = open_store(f"sqlite:///{db}")
    assert server.mark_interrupted() == [dead]
    assert server.get_mission(dead).status is MissionStatus.INTERRUPTED
