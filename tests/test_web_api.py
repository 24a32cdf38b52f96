"""The HTTP API over the real assistant session on the simulator: auth, validation, limits, commands with their
events, a clarification round-trip, cancel, and the event streams (ASGI test client; no network)."""

from __future__ import annotations

from collections.abc import Iterator
from pathlib import Path

import pytest

pytest.importorskip("fastapi")
from fastapi.testclient import TestClient

from flexifly.sim.session import open_session
from flexifly.store import open_store
from flexifly.web.app import create_app

LOCAL = ("127.0.0.1", 41000)
REMOTE = ("203.0.113.7", 41000)  # TEST-NET-3: a client that is not on the loopback address


class Served:
    def __init__(self, db: Path) -> None:
        self.store = open_store(f"sqlite:///{db}")
        self.session = open_session(scenario="office", seed=0, store=self.store)
        self.app = create_app(self.session, self.store)
        _, self.token = self.app.state.tokens.create("test")
        self.auth = {"Authorization": f"Bearer {self.token}"}
        self.local = TestClient(self.app, client=LOCAL, base_url="http://localhost")
        self.remote = TestClient(self.app, client=REMOTE, base_url="http://192.0.2.10")

    def submit(self, command: str) -> str:
        r = self.local.post("/api/commands", json={"command": command}, headers=self.auth)
        assert r.status_code == 202, r.text
        return r.json()["mission_id"]

    def settle(self, timeout_s: float = 60.0) -> None:
        assert self.app.state.runner.wait_idle(timeout_s), "mission did not finish"

    def detail(self, mission_id: str) -> dict:
        r = self.local.get(f"/api/missions/{mission_id}")
        assert r.status_code == 200, r.text
        return r.json()


@pytest.fixture(scope="module")
def served(tmp_path_factory: pytest.TempPathFactory) -> Iterator[Served]:
    s = Served(tmp_path_factory.mktemp("web") / "flexifly.db")
    yield s
    s.settle()


# -- authentication ------------------------------------------------------------------------------------------------
def test_writes_need_a_valid_token(served: Served) -> None:
    body = {"command": "where is my phone?"}
    r = served.local.post("/api/commands", json=body)
    assert r.status_code == 401
    assert r.json()["error"] == "unauthorized" and "Bearer" in r.json()["detail"]
    assert r.headers["www-authenticate"].startswith("Bearer")
    for header in (
        "Bearer ffy_deadbeef_notasecret",
        "Bearer " + served.token + "x",
        "Basic dXNlcjpwYXNz",
        "Bearer",
    ):
        r = served.local.post("/api/commands", json=body, headers={"Authorization": header})
        assert r.status_code == 401, header
    r = served.local.post("/api/missions/nope/cancel")
    assert r.status_code == 401
    assert served.store.list_missions() == []  # nothing was started by any of them


def test_reads_are_open_on_loopback_only(served: Served) -> None:
    assert served.local.get("/api/state").status_code == 200
    assert served.local.get("/api/missions").status_code == 200
    for path in ("/api/state", "/api/missions", "/api/map", "/api/cameras", "/api/events"):
        r = served.remote.get(path)
        assert r.status_code == 401, path
        assert served.remote.get(path, headers=served.auth).status_code == 200, path
    assert served.remote.get("/api/health").json()["status"] == "ok"  # liveness is always open


def test_cors_closed_and_security_headers(served: Served) -> None:
    r = served.local.options(
        "/api/commands",
        headers={"Origin": "https://evil.example", "Access-Control-Request-Method": "POST"},
    )
    assert "access-control-allow-origin" not in r.headers
    page = served.local.get("/")
    assert page.status_code == 200 and "FlexiFly" in page.text
    assert "default-src 'self'" in page.headers["content-security-policy"]
    assert page.headers["x-frame-options"] == "DENY"


# -- validation and limits -----------------------------------------------------------------------------------------
@pytest.mark.parametrize(
    ("body", "field", "words"),
    [
        ({}, "command", "Field required"),
        ({"command": ""}, "command", "at least 1"),
        ({"command": "   "}, "command", "at least 1"),
        ({"command": "x" * 501}, "command", "at most 500"),
        ({"command": "where is my phone?", "system": "magic"}, "system", "flexifly"),
        ({"command": "where is my phone?", "speed": 3}, "speed", "Extra inputs"),
        ({"command": 5}, "command", "valid string"),
        ({"command": "a\x00b"}, "command", "U+0000 (control character)"),
    ],
)
def test_bad_command_bodies(served: Served, body: dict, field: str, words: str) -> None:
    r = served.local.post("/api/commands", json=body, headers=served.auth)
    assert r.status_code == 422, r.text
    doc = r.json()
    assert doc["error"] == "validation_error"
    assert any(e["field"] == field and words in e["message"] for e in doc["errors"]), doc
    assert field in doc["detail"]


def test_malformed_and_oversized_bodies(served: Served) -> None:
    headers = {**served.auth, "Content-Type": "application/json"}
    r = served.local.post("/api/commands", content=b'{"command": ', headers=headers)
    assert r.status_code == 422 and "not valid JSON" in r.json()["detail"]
    r = served.local.post("/api/commands", content=b"x" * 20_000, headers=headers)
    assert r.status_code == 413 and "larger than 16384 bytes" in r.json()["detail"]
    r = served.local.get("/api/missions", params={"limit": 0})
    assert r.status_code == 422 and "limit" in r.json()["detail"]
    assert served.local.get("/api/missions/nope").status_code == 404
    r = served.local.get("/api/cameras/nope.png")
    assert r.status_code == 404 and "cameras:" in r.json()["detail"]
    assert served.local.get("/api/images/nope").status_code == 404


# -- views -----------------------------------------------------------------------------------------------------------
def test_views(served: Served) -> None:
    m = served.local.get("/api/map").json()
    assert m["scenario"] == "office" and m["scale_px_per_m"] > 10 and m["station"] is not None
    plan = served.local.get("/api/plan.png")
    assert plan.headers["content-type"] == "image/png" and plan.content[:4] == b"\x89PNG"
    cams = served.local.get("/api/cameras").json()["cameras"]
    assert cams
    tile = served.local.get(f"/api/cameras/{cams[0]}.png")
    assert tile.status_code == 200 and tile.content[:4] == b"\x89PNG"
    st = served.local.get("/api/state").json()
    assert {"drone", "station_slots", "sim_time_s"} <= set(st)
    schema = served.local.get("/openapi.json").json()
    for path in ("/api/commands", "/api/missions/{mission_id}/answer", "/api/missions/{mission_id}/cancel"):
        assert path in schema["paths"]


# -- missions on the simulator ---------------------------------------------------------------------------------------
def test_command_runs_with_events_and_streams(served: Served) -> None:
    mid = served.submit("where is my phone?")
    served.settle()
    d = served.detail(mid)
    assert d["status"] == "answered", d
    assert d["answer"] and d["result"]["answer"] == d["answer"]
    kinds = [e["kind"] for e in served.local.get(f"/api/missions/{mid}/events").json()["events"]]
    assert kinds[0] == "command" and "plan" in kinds and "answer" in kinds
    assert "drone" in kinds and d["track"], "the drone flew and its track was recorded"
    # server-sent events: the stored events, each with its seq as id
    with served.local.stream("GET", "/api/events/stream", params={"mission_id": mid, "follow": "false"}) as s:
        lines = list(s.iter_lines())
    assert s.headers["content-type"].startswith("text/event-stream")
    ids = [int(x[4:]) for x in lines if x.startswith("id: ")]
    assert len(ids) == len(kinds) and ids == sorted(ids)
    # resume after the 3rd event (Last-Event-ID): only the later ones come
    with served.local.stream(
        "GET",
        "/api/events/stream",
        params={"mission_id": mid, "follow": "false"},
        headers={"Last-Event-ID": str(ids[2])},
    ) as s:
        again = [int(x[4:]) for x in s.iter_lines() if x.startswith("id: ")]
    assert again == ids[3:]
    # WebSocket: the same events as JSON
    with served.local.websocket_connect(f"ws://localhost/api/ws?mission_id={mid}") as ws:
        first = [ws.receive_json() for _ in range(3)]
    assert [e["kind"] for e in first] == kinds[:3]
    with pytest.raises(Exception), served.remote.websocket_connect("ws://192.0.2.10/api/ws") as ws:  # noqa: B017
        ws.receive_json()
    hist = served.local.get("/api/missions").json()
    assert hist["missions"][0]["id"] == mid and hist["last_seq"] >= ids[-1]


def test_readings_and_descriptions_through_the_api(served: Served) -> None:
    mid = served.submit("how humid is the office?")
    served.settle()
    d = served.detail(mid)
    assert d["status"] == "answered" and d["answer"].startswith("Humidity in the office: "), d
    (leg,) = d["result"]["legs"]
    assert leg["unit"] == "% RH" and 20.0 < leg["value"] < 80.0 and d["readings"]
    mid = served.submit("what is on the table?")
    served.settle()
    d = served.detail(mid)
    assert d["status"] == "answered" and "on the table at" in d["answer"], d
    assert d["result"]["legs"][0]["candidates"][0]["image_ids"]  # the close-ups are stored and served
    image = d["result"]["legs"][0]["candidates"][0]["image_ids"][0]
    assert served.local.get(f"/api/images/{image}").headers["content-type"] == "image/png"


def test_clarification_round_trip(served: Served) -> None:
    mid = served.submit("where is the best place to sit?")
    served.settle()
    d = served.detail(mid)
    assert d["status"] == "needs_clarification", d
    q = d["question"]
    assert q["text"] and len(q["options"]) >= 2
    numbers = [o["number"] for o in q["options"]]
    r = served.local.post(
        f"/api/missions/{mid}/answer", json={"answer": str(max(numbers) + 5)}, headers=served.auth
    )
    assert r.status_code == 422 and "not one of the options" in r.json()["detail"]
    assert served.local.post(f"/api/missions/{mid}/answer", json={"answer": "1"}).status_code == 401
    served.session.space.drone.wait(5.0)  # simulated time passes while the question waits (the drone docked)
    now_s = served.local.get("/api/state", headers=served.auth).json()["sim_time_s"]
    assert now_s >= 5.0
    r = served.local.post(f"/api/missions/{mid}/answer", json={"answer": "1"}, headers=served.auth)
    assert r.status_code == 202 and r.json()["mission_id"] == mid
    served.settle()
    d = served.detail(mid)
    assert d["status"] == "answered", d
    assert d["answers"] == ["1"] and d["question"] is None and d["readings"]
    # the answer is on the timeline at the simulated time it was given, not at 0 s
    events = served.local.get(f"/api/missions/{mid}/events", headers=served.auth).json()["events"]
    answered = next(e for e in events if e["kind"] == "command" and "answer" in e["data"])
    assert answered["sim_time_s"] == pytest.approx(now_s)
    r = served.local.post(f"/api/missions/{mid}/answer", json={"answer": "1"}, headers=served.auth)
    assert r.status_code == 409  # no longer waiting


def test_cancel_while_waiting_for_an_answer(served: Served) -> None:
    """A mission waiting for an answer is cancelled without flying; its status event carries the simulated time."""
    mid = served.submit("where is the best place to sit?")
    served.settle()
    assert served.detail(mid)["status"] == "needs_clarification"
    served.session.space.drone.wait(3.0)
    now_s = served.local.get("/api/state", headers=served.auth).json()["sim_time_s"]
    r = served.local.post(f"/api/missions/{mid}/cancel", headers=served.auth)
    assert r.status_code == 200 and r.json()["cancelled"] and r.json()["status"] == "cancelled", r.text
    events = served.local.get(f"/api/missions/{mid}/events", headers=served.auth).json()["events"]
    status = [e for e in events if e["kind"] == "status" and e["data"].get("status") == "cancelled"]
    assert len(status) == 1 and status[0]["sim_time_s"] == pytest.approx(now_s) and now_s >= 3.0


def test_busy_then_cancel(served: Served) -> None:
    mid = served.submit("where is my phone?")
    r = served.local.post("/api/commands", json={"command": "is the stove on?"}, headers=served.auth)
    if r.status_code == 202:  # the first mission ended before the second arrived: nothing to test against
        pytest.skip("mission finished too fast to overlap")
    assert r.status_code == 409 and r.json()["mission_id"] == mid
    r = served.local.post(f"/api/missions/{mid}/cancel", headers=served.auth)
    assert r.status_code == 200, r.text
    served.settle()
    d = served.detail(mid)
    if r.json()["cancelled"]:
        assert d["status"] == "cancelled", d
        assert served.local.get("/api/state").json()["drone"]["flying"] is False
    r = served.local.post(f"/api/missions/{mid}/cancel", headers=served.auth)
    assert r.status_code == 409  # already finished
    assert served.local.get("/api/health").json()["busy_mission"] is None
