"""SQLite store (the default): one file, WAL journal, safe to share between the CLI and the server."""

from __future__ import annotations

import json
import sqlite3
import threading
import time
import uuid
from pathlib import Path
from typing import Any

from flexifly.errors import ConfigError
from flexifly.registry import Address
from flexifly.store.base import Event, EventKind, MissionRecord, MissionStatus

_SCHEMA = """
CREATE TABLE IF NOT EXISTS missions (
    id TEXT PRIMARY KEY, command TEXT NOT NULL, status TEXT NOT NULL,
    created REAL NOT NULL, updated REAL NOT NULL, plan TEXT, result TEXT, config TEXT
);
CREATE TABLE IF NOT EXISTS events (
    seq INTEGER PRIMARY KEY AUTOINCREMENT, mission_id TEXT NOT NULL, kind TEXT NOT NULL,
    sim_time_s REAL NOT NULL, wall_time REAL NOT NULL, data TEXT NOT NULL
);
CREATE INDEX IF NOT EXISTS events_mission ON events (mission_id, seq);
CREATE TABLE IF NOT EXISTS images (
    id TEXT PRIMARY KEY, mission_id TEXT NOT NULL, name TEXT NOT NULL, png BLOB NOT NULL, created REAL NOT NULL
);
"""


class MissionNotFoundError(ConfigError):
    """No mission (or image) with that id."""


class SqliteStore:
    """:class:`~flexifly.store.base.Store` on SQLite. Thread-safe: one connection guarded by a lock."""

    def __init__(self, path: str | Path) -> None:
        self.path = str(path)
        if self.path != ":memory:":
            parent = Path(self.path).expanduser().resolve().parent
            if not parent.is_dir():
                raise ConfigError(f"store folder {parent} does not exist")
        try:
            self._db = sqlite3.connect(self.path, check_same_thread=False, isolation_level=None)
            self._db.execute("PRAGMA journal_mode=WAL")
            self._db.execute("PRAGMA busy_timeout=5000")
            self._db.executescript(_SCHEMA)
        except sqlite3.DatabaseError as exc:
            raise ConfigError(f"cannot open store {self.path}: {exc}") from None
        self._lock = threading.Lock()

    @classmethod
    def from_address(cls, address: Address) -> SqliteStore:
        """``sqlite:///relative.db``, ``sqlite:////abs/path.db`` or ``sqlite:///:memory:``."""
        path = address.path[1:] if address.path.startswith("/") else address.path
        if not path:
            raise ConfigError(f"store address '{address.raw}' names no file; e.g. sqlite:///flexifly.db")
        return cls(path)

    # -- missions ------------------------------------------------------------------------------------------------
    def create_mission(self, command: str, config: dict[str, Any] | None = None) -> MissionRecord:
        now = time.time()
        mid = uuid.uuid4().hex[:12]
        with self._lock:
            self._db.execute(
                "INSERT INTO missions (id, command, status, created, updated, config) VALUES (?, ?, ?, ?, ?, ?)",
                (mid, command, MissionStatus.PENDING.value, now, now, _dump(config)),
            )
        return self.get_mission(mid)

    def update_mission(
        self,
        mission_id: str,
        status: MissionStatus | None = None,
        plan: dict[str, Any] | None = None,
        result: dict[str, Any] | None = None,
    ) -> MissionRecord:
        current = self.get_mission(mission_id)
        with self._lock:
            self._db.execute(
                "UPDATE missions SET status = ?, plan = ?, result = ?, updated = ? WHERE id = ?",
                (
                    (status or current.status).value,
                    _dump(plan) if plan is not None else _dump(current.plan),
                    _dump(result) if result is not None else _dump(current.result),
                    time.time(),
                    mission_id,
                ),
            )
        return self.get_mission(mission_id)

    def get_mission(self, mission_id: str) -> MissionRecord:
        with self._lock:
            row = self._db.execute(
                "SELECT id, command, status, created, updated, plan, result, config FROM missions WHERE id = ?",
                (mission_id,),
            ).fetchone()
        if row is None:
            raise MissionNotFoundError(f"no mission '{mission_id}'")
        return _mission(row)

    def list_missions(self, limit: int = 50, offset: int = 0) -> list[MissionRecord]:
        with self._lock:
            rows = self._db.execute(
                "SELECT id, command, status, created, updated, plan, result, config FROM missions "
                "ORDER BY created DESC, rowid DESC LIMIT ? OFFSET ?",
                (limit, offset),
            ).fetchall()
        return [_mission(r) for r in rows]

    def mark_interrupted(self) -> list[str]:
        """Mark missions left running by a stopped process as interrupted; returns their ids."""
        live = (MissionStatus.RUNNING.value, MissionStatus.PENDING.value)
        with self._lock:
            pending = [
                r[0]
                for r in self._db.execute("SELECT id FROM missions WHERE status IN (?, ?)", live).fetchall()
            ]
            self._db.execute(
                "UPDATE missions SET status = ?, updated = ? WHERE status IN (?, ?)",
                (MissionStatus.INTERRUPTED.value, time.time(), *live),
            )
        for i in pending:
            self.add_event(Event(i, EventKind.STATUS, {"status": MissionStatus.INTERRUPTED.value}))
        return pending

    # -- events --------------------------------------------------------------------------------------------------
    def add_event(self, event: Event) -> Event:
        now = time.time()
        with self._lock:
            cur = self._db.execute(
                "INSERT INTO events (mission_id, kind, sim_time_s, wall_time, data) VALUES (?, ?, ?, ?, ?)",
                (event.mission_id, event.kind.value, float(event.sim_time_s), now, json.dumps(event.data)),
            )
            seq = int(cur.lastrowid or 0)
        return Event(event.mission_id, event.kind, event.data, event.sim_time_s, seq, now)

    def events(self, mission_id: str | None = None, after_seq: int = 0, limit: int = 1000) -> list[Event]:
        query = "SELECT seq, mission_id, kind, sim_time_s, wall_time, data FROM events WHERE seq > ?"
        args: list[Any] = [after_seq]
        if mission_id is not None:
            query += " AND mission_id = ?"
            args.append(mission_id)
        query += " ORDER BY seq LIMIT ?"
        args.append(limit)
        with self._lock:
            rows = self._db.execute(query, args).fetchall()
        return [Event(r[1], EventKind(r[2]), json.loads(r[5]), r[3], r[0], r[4]) for r in rows]

    def last_seq(self) -> int:
        """The newest event's seq (0 when there is none): where a reader that wants only new events starts."""
        with self._lock:
            row = self._db.execute("SELECT MAX(seq) FROM events").fetchone()
        return int(row[0] or 0)

    # -- images --------------------------------------------------------------------------------------------------
    def add_image(self, mission_id: str, name: str, png: bytes) -> str:
        iid = uuid.uuid4().hex[:16]
        with self._lock:
            self._db.execute(
                "INSERT INTO images (id, mission_id, name, png, created) VALUES (?, ?, ?, ?, ?)",
                (iid, mission_id, name, png, time.time()),
            )
        return iid

    def get_image(self, image_id: str) -> bytes:
        with self._lock:
            row = self._db.execute("SELECT png FROM images WHERE id = ?", (image_id,)).fetchone()
        if row is None:
            raise MissionNotFoundError(f"no image '{image_id}'")
        return bytes(row[0])

    def images(self, mission_id: str) -> list[tuple[str, str]]:
        """(image id, name) of a mission's images, oldest first."""
        with self._lock:
            rows = self._db.execute(
                "SELECT id, name FROM images WHERE mission_id = ? ORDER BY created, rowid", (mission_id,)
            ).fetchall()
        return [(r[0], r[1]) for r in rows]

    def close(self) -> None:
        with self._lock:
            self._db.close()


def _dump(value: dict[str, Any] | None) -> str | None:
    return None if value is None else json.dumps(value)


def _mission(row: tuple) -> MissionRecord:
    return MissionRecord(
        id=row[0],
        command=row[1],
        status=MissionStatus(row[2]),
        created=row[3],
        updated=row[4],
        plan=json.loads(row[5]) if row[5] else None,
        result=json.loads(row[6]) if row[6] else None,
        config=json.loads(row[7]) if row[7] else None,
    )
