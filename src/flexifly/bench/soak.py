"""``flexifly bench soak``: missions through the HTTP API of a real ``flexifly serve`` process, killed with SIGKILL
between them, and the invariants that must hold across the restarts (issue 24).

The server runs as a subprocess on a temporary SQLite database with the simulated devices (``--sim-speed 0``). A
client submits a cycle of commands (sensing, finding, a delivery, a question about the system, a clarification that
is answered, one that is cancelled, a cancel in flight, a command it cannot understand), follows each mission's
events until the mission ends, and at each restart point kills the server with SIGKILL, in turn while a mission flies
and while a mission waits for the answer to its question (answered on the restarted server, it must then fly).

**Lost**, precisely:

- an *event* is lost when its seq was acknowledged, i.e. returned to a client by the API (the mission's event list),
  or was committed, i.e. is in the database file right after the kill (what the store said it wrote: ``add_event``
  returns only after SQLite committed the row), and after the restart the API no longer returns an event with that
  seq, or returns one whose mission, kind or data differ;
- a *reading* is lost when a ``reading`` event (what a mission's ``readings`` are made of) acknowledged or committed
  that way is absent after the restart.

``left_running`` counts missions the restarted server (and, at the end, the database) still holds ``running`` or
``pending``; every mission must end ``answered``, ``failed``, ``cancelled`` or ``interrupted`` (the last only for the
one in flight at a kill), as its command's expectation says (``unexpected`` lists those that did not).
"""

from __future__ import annotations

import json
import os
import re
import signal
import socket
import sqlite3
import subprocess
import sys
import tempfile
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from flexifly.errors import ConfigError, MissingExtraError
from flexifly.store.base import FINAL, MissionStatus

#: longest a mission may take to end in the soak before it counts as stuck, s (wall clock; a flight takes 1-6 s)
MISSION_TIMEOUT_S = 120.0
#: longest a (re)started server may take to answer /api/health, s
START_TIMEOUT_S = 90.0
POLL_S = 0.05

_LIVE = {MissionStatus.RUNNING.value, MissionStatus.PENDING.value}
_FINAL = {s.value for s in FINAL}


@dataclass(frozen=True)
class Plan:
    """One kind of mission in the cycle: the command, what the client does meanwhile, the end states allowed."""

    command: str
    act: str  # "wait", "answer" (the clarification's first option), "drop" (cancel the question), "cancel" (in flight)
    ends: frozenset[str]


_ANSWERED = frozenset({"answered"})
CYCLE: tuple[Plan, ...] = (
    Plan("where is the warmest place to sit?", "wait", _ANSWERED),
    Plan("where is my phone?", "wait", _ANSWERED),
    Plan("what is the battery level?", "wait", _ANSWERED),
    Plan("find it", "answer", _ANSWERED),
    Plan("bring it to me", "drop", frozenset({"cancelled"})),
    Plan("what is the temperature here?", "cancel", frozenset({"cancelled", "answered"})),
    Plan("is the air ok?", "wait", _ANSWERED),
    Plan("bring me my medicine", "wait", _ANSWERED),
    Plan("measure it", "wait", frozenset({"failed"})),
)
#: what runs at a kill, in turn: a flight (it then ends interrupted, or answered when it was faster than the kill),
#: and a question waiting for its answer (it must survive the restart: answered on the new server, it flies)
KILLS: tuple[Plan, ...] = (
    Plan("where is the warmest place to sit?", "kill", frozenset({"interrupted", "answered"})),
    Plan("find it", "kill-question", _ANSWERED),
)
KILLED_STATUS = "killed"


@dataclass
class Seen:
    """What the client was told (acknowledged) and what the database held after each kill (committed)."""

    events: dict[int, tuple[str, str, str]] = field(default_factory=dict)
    readings: set[int] = field(default_factory=set)

    def add(self, e: dict[str, Any]) -> None:
        self.events[int(e["seq"])] = (str(e["mission_id"]), str(e["kind"]), _canon(e["data"]))
        if e["kind"] == "reading":
            self.readings.add(int(e["seq"]))


@dataclass
class Outcome:
    mission_id: str
    command: str
    status: str
    expected: frozenset[str]


class Server:
    """``flexifly serve`` as a subprocess on ``db``; :meth:`kill` is SIGKILL (no clean shutdown)."""

    def __init__(self, db: Path, log: Path, port: int) -> None:
        import httpx

        self.base = f"http://127.0.0.1:{port}"
        self.log = log
        cmd = [sys.executable, "-m", "flexifly.cli.main", "serve", "--port", str(port), "--db", str(db)]
        with log.open("a") as err:
            self.proc = subprocess.Popen(
                [*cmd, "--sim-speed", "0", "--log-level", "warning"], stdout=subprocess.DEVNULL, stderr=err
            )
        t0 = time.monotonic()
        while time.monotonic() - t0 < START_TIMEOUT_S:
            if self.proc.poll() is not None:
                raise ConfigError(f"flexifly serve exited ({self.proc.returncode}): {_tail(log)}")
            try:
                if httpx.get(self.base + "/api/health", timeout=2).status_code == 200:
                    self.start_s = time.monotonic() - t0
                    return
            except httpx.TransportError:
                time.sleep(0.1)
        self.kill()
        raise ConfigError(f"flexifly serve did not answer within {START_TIMEOUT_S:.0f} s: {_tail(log)}")

    def kill(self) -> None:
        if self.proc.poll() is None:
            os.kill(self.proc.pid, signal.SIGKILL)
        self.proc.wait(30)


class Client:
    """The API calls the soak makes, with the token in the header; every event it is shown goes into ``seen``."""

    def __init__(self, base: str, token: str, seen: Seen) -> None:
        import httpx

        self.http = httpx.Client(base_url=base, headers={"Authorization": f"Bearer {token}"}, timeout=30)
        self.seen = seen

    def post(self, path: str, body: dict[str, Any] | None = None) -> Any:
        return self.http.post(path, json=body)

    def mission(self, mid: str) -> dict[str, Any]:
        r = self.http.get(f"/api/missions/{mid}")
        r.raise_for_status()
        detail: dict[str, Any] = r.json()
        return detail

    def events(self, mid: str, after: int) -> list[dict[str, Any]]:
        r = self.http.get(f"/api/missions/{mid}/events", params={"after": after})
        r.raise_for_status()
        evs: list[dict[str, Any]] = r.json()["events"]
        for e in evs:
            self.seen.add(e)
        return evs

    def all_events(self) -> dict[int, tuple[str, str, str]]:
        out: dict[int, tuple[str, str, str]] = {}
        after = 0
        while True:
            r = self.http.get("/api/events", params={"after": after, "limit": 5000})
            r.raise_for_status()
            evs = r.json()["events"]
            if not evs:
                return out
            for e in evs:
                out[int(e["seq"])] = (str(e["mission_id"]), str(e["kind"]), _canon(e["data"]))
            after = int(evs[-1]["seq"])

    def statuses(self) -> dict[str, str]:
        out: dict[str, str] = {}
        offset = 0
        while True:
            r = self.http.get("/api/missions", params={"limit": 500, "offset": offset})
            r.raise_for_status()
            rows = r.json()["missions"]
            out.update({m["id"]: m["status"] for m in rows})
            if len(rows) < 500:
                return out
            offset += 500

    def close(self) -> None:
        self.http.close()


def _canon(data: Any) -> str:
    return json.dumps(data, sort_keys=True, separators=(",", ":"))


def _tail(log: Path, lines: int = 5) -> str:
    try:
        return " | ".join(log.read_text(errors="replace").strip().splitlines()[-lines:])
    except OSError:
        return "(no log)"


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])


def _committed(db: Path) -> dict[int, tuple[str, str, str]]:
    """Every event in the database file (read after a kill, with no server running: what the store committed)."""
    con = sqlite3.connect(db)
    try:
        rows = con.execute("SELECT seq, mission_id, kind, data FROM events").fetchall()
    finally:
        con.close()
    return {int(s): (str(m), str(k), _canon(json.loads(d))) for s, m, k, d in rows}


def _token(db: Path) -> str:
    out = subprocess.run(
        [sys.executable, "-m", "flexifly.cli.main", "token", "--db", str(db), "--name", "soak", "--json"],
        capture_output=True,
        text=True,
        timeout=120,
        check=False,
    )
    found = re.search(r"ffy_[0-9a-f]{8}_[A-Za-z0-9_\-]+", out.stdout)
    if out.returncode != 0 or found is None:
        raise ConfigError(f"flexifly token failed: {out.stderr.strip()[-300:]}")
    return found.group(0)


def drive(
    client: Client, plan: Plan, on_kill: Callable[[], None] | None = None, mission_id: str | None = None
) -> Outcome:
    """Run one mission of ``plan`` through the API to its end; for ``kill``, until ``on_kill`` has killed the
    server once the drone flies (``kill-question``: once the mission waits for an answer). ``mission_id``: go on with
    that mission (a question asked before a restart, answered now). Raises ConfigError when the API misbehaves (a
    5xx, a mission stuck)."""
    if mission_id is None:
        r = client.post("/api/commands", {"command": plan.command})
        if r.status_code != 202:
            raise ConfigError(f"POST /api/commands '{plan.command}': {r.status_code} {r.text[:200]}")
        mid = str(r.json()["mission_id"])
    else:
        mid = mission_id
    after, acted = 0, False
    t0 = time.monotonic()
    while time.monotonic() - t0 < MISSION_TIMEOUT_S:
        for e in client.events(mid, after):
            after = max(after, int(e["seq"]))
            if e["kind"] == "drone" and not acted and plan.act in ("cancel", "kill"):
                acted = True
                if plan.act == "kill" and on_kill is not None:
                    on_kill()
                    return Outcome(mid, plan.command, KILLED_STATUS, plan.ends)
                c = client.post(f"/api/missions/{mid}/cancel")
                if c.status_code not in (200, 409):
                    raise ConfigError(f"cancel {mid}: {c.status_code} {c.text[:200]}")
        status = str(client.mission(mid)["status"])
        waiting = status == MissionStatus.NEEDS_CLARIFICATION.value
        if waiting and not acted and plan.act == "kill-question" and on_kill is not None:
            on_kill()
            return Outcome(mid, plan.command, KILLED_STATUS, plan.ends)
        if waiting and not acted and plan.act in ("answer", "drop", "kill-question"):
            acted = True
            c = (
                client.post(f"/api/missions/{mid}/cancel")
                if plan.act == "drop"
                else client.post(f"/api/missions/{mid}/answer", {"answer": "1"})
            )
            if c.status_code not in (200, 202):
                raise ConfigError(f"{plan.act} {mid}: {c.status_code} {c.text[:200]}")
            continue
        if status in _FINAL or (waiting and plan.act == "wait"):
            client.events(mid, after)  # the last events (the answer)
            return Outcome(mid, plan.command, status, plan.ends)
        time.sleep(POLL_S)
    raise ConfigError(f"mission {mid} ('{plan.command}') did not end within {MISSION_TIMEOUT_S:.0f} s")


def soak(missions: int = 200, restarts: int = 5, folder: Path | None = None) -> dict[str, Any]:
    """Run ``missions`` missions with ``restarts`` SIGKILL restarts spread between them; the report's counts are
    the invariants (all zero when nothing was lost) plus what ran."""
    try:
        import httpx  # noqa: F401
    except ImportError:
        raise MissingExtraError("flexifly bench soak", "web", "httpx") from None
    if missions < restarts + 1 or restarts < 0:
        raise ConfigError(f"a soak needs at least restarts + 1 missions, got {missions} and {restarts}")
    wall0 = time.monotonic()
    with tempfile.TemporaryDirectory(prefix="flexifly-soak-", dir=folder) as tmp:
        db = Path(tmp) / "soak.db"
        log = Path(tmp) / "serve.log"
        token = _token(db)
        seen = Seen()
        committed: dict[int, tuple[str, str, str]] = {}
        outcomes: list[Outcome] = []
        lost_events: set[int] = set()
        lost_readings: set[int] = set()
        changed: set[int] = set()
        left_running: set[str] = set()
        start_s: list[float] = []
        # the kills fall after equal shares of the missions (each kill during the share's last mission)
        bounds = [round(missions * (k + 1) / (restarts + 1)) for k in range(restarts)]
        server = Server(db, log, _free_port())
        start_s.append(server.start_s)
        client = Client(server.base, token, seen)
        try:
            for n in range(missions):
                if n + 1 in bounds:
                    kill = KILLS[bounds.index(n + 1) % len(KILLS)]
                    outcomes.append(drive(client, kill, server.kill))
                    server.kill()  # (already dead when the drone flew; a mission faster than that ends first)
                    client.close()
                    committed.update(_committed(db))
                    server = Server(db, log, _free_port())
                    start_s.append(server.start_s)
                    client = Client(server.base, token, seen)
                    after = client.all_events()
                    gone, diff = losses({**committed, **seen.events}, after)
                    lost_events |= gone
                    changed |= diff
                    lost_readings |= (seen.readings | _readings(committed)) - after.keys()
                    statuses = client.statuses()
                    left_running |= {m for m, s in statuses.items() if s in _LIVE}
                    for o in outcomes:
                        if o.status != KILLED_STATUS:
                            continue
                        o.status = statuses.get(o.mission_id, "missing")
                        if (
                            o.status == MissionStatus.NEEDS_CLARIFICATION.value
                        ):  # the question outlived the kill
                            o.status = drive(client, KILLS[1], mission_id=o.mission_id).status
                else:
                    outcomes.append(drive(client, CYCLE[n % len(CYCLE)]))
            statuses = client.statuses()
            final_events = client.all_events()
        finally:
            client.close()
            server.kill()
        con = sqlite3.connect(db)
        try:
            stored = dict(con.execute("SELECT id, status FROM missions").fetchall())
        finally:
            con.close()
    gone, diff = losses({**committed, **seen.events}, final_events)
    lost_events |= gone
    changed |= diff
    lost_readings |= (seen.readings | _readings(committed)) - final_events.keys()
    left_running |= {m for m, s in {**statuses, **stored}.items() if s in _LIVE}
    for o in outcomes:
        o.status = stored.get(o.mission_id, "missing") if o.status in (KILLED_STATUS, *_LIVE) else o.status
    unexpected = [
        {"mission_id": o.mission_id, "command": o.command, "status": o.status, "expected": sorted(o.expected)}
        for o in outcomes
        if o.status not in o.expected
    ]
    by_status: dict[str, int] = {}
    for o in outcomes:
        by_status[o.status] = by_status.get(o.status, 0) + 1
    return {
        "missions": len(outcomes),
        "restarts": restarts,
        "lost_events": len(lost_events),
        "changed_events": len(changed),
        "lost_readings": len(lost_readings),
        "left_running": len(left_running),
        "unexpected": unexpected,
        "by_status": dict(sorted(by_status.items())),
        "missions_in_db": len(stored),
        "events_checked": len(seen.events | committed),
        "readings_checked": len(seen.readings | _readings(committed)),
        "restart_s_max": round(max(start_s[1:], default=0.0), 2),
        "wall_s": round(time.monotonic() - wall0, 1),
    }


def losses(
    want: dict[int, tuple[str, str, str]], got: dict[int, tuple[str, str, str]]
) -> tuple[set[int], set[int]]:
    """(seqs of ``want`` absent from ``got``, seqs whose mission, kind or data differ there): lost and changed."""
    gone = {seq for seq in want if seq not in got}
    return gone, {seq for seq, e in want.items() if seq in got and got[seq] != e}


def _readings(events: dict[int, tuple[str, str, str]]) -> set[int]:
    return {s for s, (_, kind, _) in events.items() if kind == "reading"}


def run(seed: int = 0, quick: bool = False, out: Path | None = None) -> dict[str, Any]:
    """``flexifly bench soak``: 200 missions with 5 SIGKILL restarts (``--quick``: 24 missions, 2 restarts)."""
    del seed  # the simulator's seed is the server's default; the cycle of commands is fixed
    report = soak(24, 2) if quick else soak(200, 5)
    if out is not None:
        (out / "soak.json").write_text(json.dumps(report, indent=2) + "\n")
    return report
