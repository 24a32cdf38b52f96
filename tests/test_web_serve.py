"""`flexifly serve` as a real process: the page, 401 without a token, the first-start token, and a restart in the
middle of a mission (killed with SIGKILL): the new server shows the mission interrupted, with its data."""

from __future__ import annotations

import os
import re
import signal
import subprocess
import sys
import time
from pathlib import Path

import httpx
import pytest

from wire import free_port

pytest.importorskip("fastapi")
pytest.importorskip("uvicorn")


class Server:
    def __init__(self, db: Path, log: Path) -> None:
        self.port = free_port()
        self.log = log
        self.base = f"http://127.0.0.1:{self.port}"
        cmd = [sys.executable, "-m", "flexifly.cli.main", "serve", "--port", str(self.port), "--db", str(db)]
        self.proc = subprocess.Popen(
            [*cmd, "--log-level", "warning"], stdout=subprocess.DEVNULL, stderr=log.open("w")
        )
        deadline = time.time() + 60
        while time.time() < deadline:
            if self.proc.poll() is not None:
                pytest.fail(f"flexifly serve exited: {log.read_text()}")
            try:
                if httpx.get(self.base + "/api/health", timeout=1).status_code == 200:
                    return
            except httpx.TransportError:
                time.sleep(0.2)
        pytest.fail(f"flexifly serve did not start: {log.read_text()}")

    def kill(self) -> None:
        if self.proc.poll() is None:
            os.kill(self.proc.pid, signal.SIGKILL)
        self.proc.wait(10)


def test_serve_page_auth_and_restart_mid_mission(tmp_path: Path) -> None:
    db = tmp_path / "flexifly.db"
    first = Server(db, tmp_path / "first.log")
    try:
        page = httpx.get(first.base + "/")
        assert page.status_code == 200 and "<title>FlexiFly</title>" in page.text
        assert httpx.get(first.base + "/static/app.js").status_code == 200
        r = httpx.post(first.base + "/api/commands", json={"command": "where is my phone?"})
        assert r.status_code == 401
        # a Host header that is not loopback is refused (DNS-rebinding guard on a loopback bind)
        assert httpx.get(first.base + "/api/missions", headers={"Host": "evil.example"}).status_code == 400
        found = re.findall(r"ffy_[0-9a-f]{8}_[A-Za-z0-9_\-]+", first.log.read_text())
        assert found, "the first start prints a token on stderr"
        auth = {"Authorization": f"Bearer {found[0]}"}
        r = httpx.post(
            first.base + "/api/commands", json={"command": "where is the warmest place to sit?"}, headers=auth
        )
        assert r.status_code == 202, r.text
        mid = r.json()["mission_id"]
        deadline = time.time() + 30
        kinds: list[str] = []
        while time.time() < deadline and "drone" not in kinds:
            evs = httpx.get(f"{first.base}/api/missions/{mid}/events").json()["events"]
            kinds = [e["kind"] for e in evs]
            time.sleep(0.05)
        assert "drone" in kinds, kinds
        status_before = httpx.get(f"{first.base}/api/missions/{mid}").json()["status"]
    finally:
        first.kill()  # mid-flight: no clean shutdown
    assert status_before == "running", "the mission ended before the kill; cannot test the restart"

    second = Server(db, tmp_path / "second.log")
    try:
        assert not re.search(r"ffy_[0-9a-f]{8}_", second.log.read_text()), "no new token on a later start"
        d = httpx.get(f"{second.base}/api/missions/{mid}").json()
        assert d["status"] == "interrupted", d
        assert d["track"], "the data recorded before the kill is still there"
        kinds_after = [
            e["kind"] for e in httpx.get(f"{second.base}/api/missions/{mid}/events").json()["events"]
        ]
        assert kinds_after[: len(kinds)] == kinds and kinds_after[-1] == "status"
        state = httpx.get(second.base + "/api/state").json()
        assert state["drone"]["flying"] is False and state["busy_mission"] is None
        # the old token still works after the restart (it is in the db, hashed)
        r = httpx.post(f"{second.base}/api/missions/{mid}/cancel", headers=auth)
        assert r.status_code == 409 and "interrupted" in r.json()["detail"]
    finally:
        second.kill()


def test_a_token_sent_in_a_url_is_refused_and_not_written_to_the_log(tmp_path: Path) -> None:
    """Issue 24: ``?token=`` is refused, but the access log wrote the secret down; now it shows the id only."""
    port = free_port()
    log = tmp_path / "serve.log"
    cmd = [
        sys.executable,
        "-m",
        "flexifly.cli.main",
        "serve",
        "--port",
        str(port),
        "--db",
        str(tmp_path / "f.db"),
    ]
    proc = subprocess.Popen(
        cmd, stdout=log.open("w"), stderr=subprocess.STDOUT
    )  # uvicorn's access log: stdout
    try:
        deadline = time.time() + 60
        token = ""
        while time.time() < deadline and proc.poll() is None:
            found = re.search(r"ffy_[0-9a-f]{8}_[A-Za-z0-9_\-]+", log.read_text())
            try:
                if found and httpx.get(f"http://127.0.0.1:{port}/api/health", timeout=1).status_code == 200:
                    token = found.group(0)
                    break
            except httpx.TransportError:
                pass
            time.sleep(0.2)
        assert token, log.read_text()
        r = httpx.post(
            f"http://127.0.0.1:{port}/api/commands?token={token}", json={"command": "where is my phone?"}
        )
        assert r.status_code == 401
    finally:
        proc.terminate()
        proc.wait(20)
    text = log.read_text()
    secret = token.split("_", 2)[2]
    access = [line for line in text.splitlines() if "/api/commands" in line]
    assert access and all(f"token=ffy_{token.split('_')[1]}_<redacted>" in line for line in access), text
    assert text.count(secret) == 2, (
        text
    )  # only where the first start shows it once: the token and the page URL
