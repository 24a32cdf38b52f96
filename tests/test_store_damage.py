"""Database damage (issue 24): a 0-byte or smashed file is refused with a clear message (it used to become an empty
database, or a traceback), `flexifly db check` finds the damage and `--repair` keeps a backup and salvages the
readable rows, damaged pages met while serving are a clear 4xx, and `--new-db` sets a bad file aside."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

from flexifly.store import EventKind, open_store
from flexifly.store.base import Event
from flexifly.store.check import StoreError, problem, set_aside
from flexifly.web.tokens import TokenStore

PAGE = 4096  # SQLite's default page size


def _flexifly(*args: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [sys.executable, "-m", "flexifly.cli.main", *args], capture_output=True, text=True, timeout=120
    )


def _filled(db: Path, events: int = 3000, image_kib: int = 0) -> list[str]:
    store = open_store(f"sqlite:///{db}")
    mid = store.create_mission("where is my phone?").id
    for i in range(events):
        store.add_event(Event(mid, EventKind.READING, {"i": i, "value": 21.5, "pad": "x" * 60}))
    for k in range(image_kib // 512):
        store.add_image(mid, f"img{k}", os.urandom(512 * 1024))
    store.close()  # (checkpoints the WAL into the file)
    return [mid]


def _smash(db: Path, first_page: int, pages: int) -> None:
    with db.open("r+b") as f:
        f.seek(first_page * PAGE)
        f.write(b"\xa5" * (pages * PAGE))


def test_an_empty_file_is_refused_not_made_a_new_database(tmp_path: Path) -> None:
    db = tmp_path / "flexifly.db"
    db.write_bytes(b"")
    with pytest.raises(StoreError, match="is empty"):
        open_store(f"sqlite:///{db}")
    with pytest.raises(StoreError, match="is empty"):
        TokenStore(db)
    assert db.stat().st_size == 0  # untouched
    r = _flexifly("token", "--db", str(db))
    assert r.returncode == 2 and "is empty" in r.stderr and "Traceback" not in r.stderr
    assert len(r.stderr.strip().splitlines()) == 1
    r = _flexifly("db", "check", "--db", str(db))
    assert r.returncode == 1 and "empty" in r.stdout + r.stderr


def test_a_file_that_is_not_a_database_is_refused(tmp_path: Path) -> None:
    db = tmp_path / "notes.db"
    db.write_text("my shopping list\n" * 200)
    with pytest.raises(StoreError, match="not an SQLite database"):
        open_store(f"sqlite:///{db}")


def test_smashed_pages_are_refused_found_and_repaired(tmp_path: Path) -> None:
    db = tmp_path / "flexifly.db"
    _filled(db)
    size = db.stat().st_size
    _smash(db, first_page=20, pages=6)
    damaged = db.read_bytes()
    with pytest.raises(StoreError, match="is damaged") as refused:
        open_store(f"sqlite:///{db}")
    assert "flexifly db check" in str(refused.value)
    r = _flexifly("db", "check", "--db", str(db), "--json")
    doc = json.loads(r.stdout)
    assert r.returncode == 1 and doc["ok"] is False and doc["problems"]
    r = _flexifly("db", "check", "--db", str(db), "--repair", "--json")
    doc = json.loads(r.stdout)
    assert r.returncode == 0, r.stderr
    assert doc["repaired"] and doc["ok"] and doc["problems_after"] == []
    assert Path(doc["backup"]).read_bytes() == damaged  # the original, as it was, before anything changed
    assert 0 < doc["kept"]["events"] < 3000 and doc["lost"]["events"] > 0 and doc["kept"]["missions"] == 1
    store = open_store(f"sqlite:///{db}")  # the repaired file opens and reads
    assert len(store.events(limit=5000)) == doc["kept"]["events"]
    assert db.stat().st_size <= size
    assert _flexifly("db", "check", "--db", str(db)).returncode == 0


def test_damaged_pages_met_while_serving_are_a_clear_4xx(tmp_path: Path) -> None:
    pytest.importorskip("fastapi")
    from fastapi.testclient import TestClient

    from flexifly.sim.session import open_session
    from flexifly.web.app import create_app

    db = tmp_path / "flexifly.db"
    _filled(db, events=3000, image_kib=6 * 1024)  # larger than SQLite's 2 MiB page cache
    store = open_store(f"sqlite:///{db}")
    app = create_app(open_session("office", seed=0, store=store), store)
    client = TestClient(
        app, client=("127.0.0.1", 1), base_url="http://localhost", raise_server_exceptions=False
    )
    _smash(db, first_page=12, pages=30)  # the events' pages, underneath the running server
    r = client.get("/api/events?limit=5000")
    assert r.status_code == 409, r.text
    assert r.json()["error"] == "store_damaged" and "flexifly db check" in r.json()["detail"]
    assert "Traceback" not in r.text and "x-frame-options" in r.headers
    with client.stream("GET", "/api/events/stream?follow=false") as s:
        text = "".join(s.iter_text())
    assert "event: store_damaged" in text
    assert client.get("/api/health").status_code == 200  # the rest still answers


def test_new_db_sets_a_bad_file_aside_and_keeps_a_good_one(tmp_path: Path) -> None:
    good = tmp_path / "good.db"
    _filled(good, events=10)
    assert set_aside(good) is None and problem(good) is None
    bad = tmp_path / "bad.db"
    bad.write_bytes(b"")
    aside = set_aside(bad)
    assert aside is not None and aside.exists() and not bad.exists()
    store = open_store(f"sqlite:///{bad}")
    assert store.list_missions() == []
