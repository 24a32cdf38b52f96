"""Issue 24's holes in the HTTP API, each as the attack that found it: cross-site WebSocket hijacking, DNS rebinding,
tokens in URLs, the cost of a wrong secret, unlimited guessing; and the answers that were tracebacks (huge query
integers, odd headers, chunked bodies, headers missing on error answers, /docs from a CDN). The real session on the
simulator behind the ASGI test client."""

from __future__ import annotations

import hashlib
import sqlite3
from collections.abc import Iterator
from pathlib import Path

import pytest

pytest.importorskip("fastapi")
from fastapi.testclient import TestClient
from starlette.websockets import WebSocketDisconnect

from flexifly.sim.session import open_session
from flexifly.store import open_store
from flexifly.web import tokens as tokens_mod
from flexifly.web.app import WebSettings, create_app
from flexifly.web.tokens import Backoff, TokenStore

LOCAL = ("127.0.0.1", 41000)
REMOTE = ("203.0.113.7", 41000)
EVIL = "https://evil.example"
WS_LOCAL = "ws://localhost:8000/api/ws"  # the test client's WebSocket URLs name the host they connect to
WS_REMOTE = "ws://192.0.2.10:8000/api/ws"


def ws_refused(client: TestClient, url: str, headers: dict[str, str] | None = None) -> int:
    """The close code of a WebSocket handshake the server refuses (fails the test when it is accepted)."""
    try:
        with client.websocket_connect(url, headers=dict(headers or {})) as ws:
            ws.receive_json()
    except WebSocketDisconnect as exc:
        return int(exc.code)
    raise AssertionError(f"{url} was accepted")


class FakeClock:
    """Monotonic seconds the test moves by hand (the back-off is about time; the test must not sleep)."""

    def __init__(self) -> None:
        self.t = 1000.0

    def __call__(self) -> float:
        return self.t


class Served:
    def __init__(self, db: Path, settings: WebSettings | None = None) -> None:
        self.store = open_store(f"sqlite:///{db}")
        self.session = open_session(scenario="office", seed=0, store=self.store)
        self.clock = FakeClock()
        self.app = create_app(
            self.session,
            self.store,
            settings=settings,
            backoff=Backoff(free=5, first_s=2.0, clock=self.clock),
        )
        _, self.token = self.app.state.tokens.create("test")
        self.auth = {"Authorization": f"Bearer {self.token}"}
        self.local = TestClient(self.app, client=LOCAL, base_url="http://localhost:8000")
        self.remote = TestClient(self.app, client=REMOTE, base_url="http://192.0.2.10:8000")


@pytest.fixture(scope="module")
def served(tmp_path_factory: pytest.TempPathFactory) -> Iterator[Served]:
    s = Served(
        tmp_path_factory.mktemp("websec") / "flexifly.db",
        WebSettings(bound_host="0.0.0.0", allowed_hosts=("flexifly.home.arpa",)),
    )
    yield s
    s.app.state.runner.wait_idle(60)


# -- cross-site WebSocket hijacking and cross-site reads ------------------------------------------------------------
def test_websocket_from_a_foreign_origin_is_refused(served: Served) -> None:
    assert ws_refused(served.local, WS_LOCAL, {"Origin": EVIL}) == 4403
    assert ws_refused(served.local, WS_LOCAL, {"Origin": "null"}) == 4403
    # the page's own origin (and a program without an Origin) still connect
    with served.local.websocket_connect(WS_LOCAL, headers={"Origin": "http://localhost:8000"}) as ws:
        ws.close()
    with served.local.websocket_connect(WS_LOCAL) as ws:
        ws.close()


def test_event_stream_and_reads_from_a_foreign_origin_are_refused(served: Served) -> None:
    for path in ("/api/events/stream?follow=false", "/api/state", "/api/missions", "/api/cameras"):
        r = served.local.get(path, headers={"Origin": EVIL})
        assert r.status_code == 403, path
        assert r.json()["error"] == "forbidden_origin"
        assert "content-security-policy" in r.headers
    r = served.local.get(
        "/api/state", headers={"Sec-Fetch-Site": "cross-site"}
    )  # an <img>/no-cors load elsewhere
    assert r.status_code == 403
    r = served.local.post(
        "/api/commands", json={"command": "where is my phone?"}, headers={**served.auth, "Origin": EVIL}
    )
    assert r.status_code == 403
    assert served.local.get("/api/state", headers={"Origin": "http://localhost:8000"}).status_code == 200
    assert (
        served.local.get("/", headers={"Sec-Fetch-Site": "cross-site"}).status_code == 200
    )  # a link to the page


def test_listed_cors_origin_is_allowed(tmp_path: Path) -> None:
    s = Served(tmp_path / "f.db", WebSettings(cors_origins=("https://dash.example",)))
    r = s.local.get("/api/state", headers={"Origin": "https://dash.example"})
    assert r.status_code == 200
    assert r.headers["access-control-allow-origin"] == "https://dash.example"
    assert s.local.get("/api/state", headers={"Origin": EVIL}).status_code == 403


# -- DNS rebinding -------------------------------------------------------------------------------------------------
@pytest.mark.parametrize(
    "path", ["/api/state", "/api/missions", "/api/cameras/cam_ne.png", "/api/health", "/"]
)
def test_a_foreign_host_name_is_refused_on_every_bind(served: Served, path: str) -> None:
    r = served.local.get(path, headers={"Host": "rebind.attacker.example"})
    assert r.status_code == 400, path
    assert r.json()["error"] == "bad_host" and "rebind.attacker.example" in r.json()["detail"]
    assert ws_refused(served.local, WS_LOCAL, {"Host": "rebind.attacker.example:8000"}) == 4403


@pytest.mark.parametrize(
    "host", ["localhost:8000", "127.0.0.1", "[::1]:8000", "192.0.2.10:8000", "flexifly.home.arpa:8000"]
)
def test_loopback_names_addresses_and_configured_names_pass(served: Served, host: str) -> None:
    assert served.local.get("/api/health", headers={"Host": host}).status_code == 200, host


def test_the_bound_host_name_passes(tmp_path: Path) -> None:
    s = Served(tmp_path / "f.db", WebSettings(bound_host="pi.local"))
    assert s.local.get("/api/health", headers={"Host": "pi.local:8000"}).status_code == 200
    assert s.local.get("/api/health", headers={"Host": "other.local:8000"}).status_code == 400


# -- tokens --------------------------------------------------------------------------------------------------------
def test_a_token_in_the_url_is_not_accepted(served: Served) -> None:
    assert served.remote.get("/api/state", headers=served.auth).status_code == 200
    r = served.remote.get(f"/api/state?token={served.token}")
    assert r.status_code == 401 and r.json()["error"] == "unauthorized"
    r = served.remote.get(f"/api/events/stream?follow=false&token={served.token}")
    assert r.status_code == 401
    assert ws_refused(served.remote, f"{WS_REMOTE}?token={served.token}") == 4401
    with served.remote.websocket_connect(WS_REMOTE, headers=served.auth) as ws:
        ws.close()


def test_a_wrong_secret_costs_the_same_as_an_unknown_id(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """No slow hash per check (it let a client tell real ids and burn the server's CPU): count the work done."""
    tokens = TokenStore(tmp_path / "f.db")
    info, good = tokens.create()
    calls = {"scrypt": 0, "hmac": 0}
    real_scrypt, real_new = hashlib.scrypt, tokens_mod.hmac.new

    def scrypt(*a: object, **k: object) -> bytes:
        calls["scrypt"] += 1
        return real_scrypt(*a, **k)  # type: ignore[arg-type]

    def new(*a: object, **k: object):  # type: ignore[no-untyped-def]
        calls["hmac"] += 1
        return real_new(*a, **k)  # type: ignore[arg-type]

    monkeypatch.setattr(tokens_mod.hashlib, "scrypt", scrypt)
    monkeypatch.setattr(tokens_mod.hmac, "new", new)
    secret = "x" * 43
    work = []
    for token in (f"ffy_{info.id}_{secret}", f"ffy_0000abcd_{secret}", good):
        calls.update(scrypt=0, hmac=0)
        tokens.verify(token)
        work.append(dict(calls))
    assert work[0] == work[1] == work[2] == {"scrypt": 0, "hmac": 1}


def test_tokens_stored_as_scrypt_keep_working_and_are_rewritten(tmp_path: Path) -> None:
    """A database from before keyed hashes: the old scrypt row verifies once and is migrated."""
    import secrets
    import sqlite3

    db = tmp_path / "old.db"
    con = sqlite3.connect(db)
    con.execute(
        "CREATE TABLE api_tokens (id TEXT PRIMARY KEY, name TEXT NOT NULL, salt BLOB NOT NULL, hash BLOB NOT NULL,"
        " created REAL NOT NULL, last_used REAL, revoked INTEGER NOT NULL DEFAULT 0)"
    )
    secret, salt = secrets.token_urlsafe(32), secrets.token_bytes(16)
    con.execute(
        "INSERT INTO api_tokens (id, name, salt, hash, created) VALUES ('0badc0de', 'old', ?, ?, 1.0)",
        (salt, tokens_mod._scrypt(secret, salt)),
    )
    con.commit()
    con.close()
    tokens = TokenStore(db)
    assert [t.scheme for t in tokens.list()] == ["scrypt"]
    assert tokens.verify(f"ffy_0badc0de_{secret}x") is None
    assert tokens.verify(f"ffy_0badc0de_{secret}") == "0badc0de"
    assert [t.scheme for t in tokens.list()] == ["hmac"]
    assert TokenStore(db).verify(f"ffy_0badc0de_{secret}") == "0badc0de"  # another process, the new hash


def test_wrong_tokens_put_the_client_on_a_back_off(tmp_path: Path) -> None:
    s = Served(tmp_path / "f.db")
    bad = {"Authorization": "Bearer ffy_00000000_" + "y" * 43}
    body = {"command": "where is my phone?"}
    codes = [s.remote.get("/api/state", headers=bad).status_code for _ in range(5)]
    assert codes == [401] * 5
    r = s.remote.get("/api/state", headers=bad)
    assert r.status_code == 429 and r.json()["error"] == "too_many_attempts"
    assert r.headers["retry-after"] == "2"
    # while it waits, even the right token is not looked at; another client is not affected
    assert s.remote.post("/api/commands", json=body, headers=s.auth).status_code == 429
    other = TestClient(s.app, client=("198.51.100.9", 1), base_url="http://192.0.2.10")
    assert other.get("/api/state", headers=s.auth).status_code == 200
    s.clock.t += 2.0
    assert s.remote.get("/api/state", headers=bad).status_code == 401  # the next wrong one doubles the wait
    assert s.remote.get("/api/state", headers=bad).headers["retry-after"] == "4"
    s.clock.t += 4.0
    assert s.remote.get("/api/state", headers=s.auth).status_code == 200  # the right token clears it
    assert s.remote.get("/api/state", headers=bad).status_code == 401


def test_back_off_keeps_a_bounded_number_of_clients() -> None:
    clock = FakeClock()
    b = Backoff(free=1, first_s=10.0, max_clients=3, clock=clock)
    for i in range(10):
        b.failed(f"10.0.0.{i}")
    assert b.retry_after_s("10.0.0.9") == 10 and b.retry_after_s("10.0.0.0") == 0


# -- tracebacks that were ------------------------------------------------------------------------------------------
@pytest.mark.parametrize(
    "path",
    [
        "/api/missions?offset=99999999999999999999",
        f"/api/missions?offset={2**63}",
        "/api/events?after=1e20",
        f"/api/events?after={2**63}",
        "/api/events/stream?after=1e20&follow=false",
        "/api/missions/x/events?after=99999999999999999999",
        "/api/missions?limit=-1",
    ],
)
def test_huge_query_integers_are_422(served: Served, path: str) -> None:
    r = served.local.get(path)
    assert r.status_code == 422, (path, r.text)
    assert r.json()["error"] == "validation_error" and r.json()["errors"]


@pytest.mark.parametrize("value", ["²", "1e20", "-1", "99999999999999999999", "abc"])
def test_bad_last_event_id_is_400(served: Served, value: str) -> None:
    r = served.local.get(
        "/api/events/stream?follow=false", headers={"Last-Event-ID": value.encode("latin-1")}
    )
    assert r.status_code == 400, value
    assert "Last-Event-ID" in r.json()["detail"]
    ok = served.local.get("/api/events/stream?follow=false", headers={"Last-Event-ID": "3"})
    assert ok.status_code == 200


def test_a_chunked_body_over_the_limit_is_413_with_headers(served: Served) -> None:
    def chunks() -> Iterator[bytes]:
        for _ in range(20 * 16):  # 20 MB in 64 KiB chunks, no Content-Length
            yield b"x" * 65536

    r = served.local.post(
        "/api/commands", content=chunks(), headers={**served.auth, "Content-Type": "application/json"}
    )
    assert r.status_code == 413 and r.json()["error"] == "too_large"
    assert r.headers["x-frame-options"] == "DENY" and "content-security-policy" in r.headers
    r = served.local.post(
        "/api/commands", content=b"{", headers={**served.auth, "Content-Length": "99999999999999999999"}
    )
    assert r.status_code == 413


def test_security_headers_on_error_answers(tmp_path: Path) -> None:
    s = Served(tmp_path / "f.db")
    answers = [
        s.local.post(
            "/api/commands", content=b"{not json", headers={**s.auth, "Content-Type": "application/json"}
        ),
        s.local.get("/api/missions/nope"),
        s.local.get("/nope"),
        s.local.get("/api/missions?limit=0"),
        s.local.get("/api/state", headers={"Host": "rebind.attacker.example"}),
    ]
    con = sqlite3.connect(
        s.store.path
    )  # a row no code path writes (a hand edit): an unexpected failure, a 500
    con.execute(
        "INSERT INTO missions (id, command, status, created, updated) VALUES ('m1', 'x', 'answered', 'a', 'b')"
    )
    con.commit()
    con.close()
    with TestClient(s.app, client=LOCAL, base_url="http://localhost", raise_server_exceptions=False) as c:
        answers.append(c.get("/api/missions"))
    assert [r.status_code for r in answers] == [422, 404, 404, 422, 400, 500]
    for r in answers:
        assert r.headers["x-content-type-options"] == "nosniff", r.status_code
        assert "default-src 'self'" in r.headers["content-security-policy"], r.status_code
        assert r.json()["error"], r.status_code
    assert answers[-1].json()["error"] == "internal" and "Traceback" not in answers[-1].text


def test_no_docs_page_from_a_cdn_but_the_schema(served: Served) -> None:
    assert served.local.get("/docs").status_code == 404
    assert served.local.get("/redoc").status_code == 404
    schema = served.local.get("/openapi.json")
    assert schema.status_code == 200 and "/api/commands" in schema.json()["paths"]


# -- control characters and answers ------------------------------------------------------------------------------
@pytest.mark.parametrize(
    "text",
    [
        "where is\x7f my phone?",
        "where is\x85 my phone?",
        "where is \u202emy phone?",
        "\ufeffwhere is my phone?",
    ],
)
def test_control_and_formatting_characters_in_commands_are_refused(served: Served, text: str) -> None:
    r = served.local.post("/api/commands", json={"command": text}, headers=served.auth)
    assert r.status_code == 422, text
    assert r.json()["errors"][0]["field"] == "command" and "U+" in r.json()["detail"]


def test_answers_are_checked_and_an_unmatched_one_gets_a_second_chance(served: Served) -> None:
    r = served.local.post(
        "/api/commands", json={"command": "where is the best place to sit?"}, headers=served.auth
    )
    mid = r.json()["mission_id"]
    assert served.app.state.runner.wait_idle(60)
    assert served.local.get(f"/api/missions/{mid}").json()["status"] == "needs_clarification"
    url = f"/api/missions/{mid}/answer"
    r = served.local.post(url, json={"answer": "\x00\x1b[2J"}, headers=served.auth)
    assert r.status_code == 422 and "U+0000" in r.json()["detail"]
    r = served.local.post(url, json={"answer": "the purple one"}, headers=served.auth)
    assert r.status_code == 422 and r.json()["error"] == "unmatched_answer"
    assert "choose one of: 1)" in r.json()["detail"]
    d = served.local.get(f"/api/missions/{mid}").json()
    assert d["status"] == "needs_clarification" and d["answers"] == [] and d["question"]  # still waiting
    r = served.local.post(url, json={"answer": "the warmest"}, headers=served.auth)
    assert r.status_code == 202, r.text
    assert served.app.state.runner.wait_idle(120)
    assert served.local.get(f"/api/missions/{mid}").json()["status"] == "answered"
