"""API tokens for the web server: random bearer secrets, stored only as keyed hashes; a back-off on wrong ones.

A token reads ``ffy_<id>_<secret>``: ``id`` (8 hex) finds the row, ``secret`` (32 url-safe bytes, 256 bits) is checked
against ``HMAC-SHA256(server key, id:secret)`` with :func:`hmac.compare_digest`. The secret is 256 random bits, so a
slow password hash adds nothing (nobody can guess it, with or without the hash), and a keyed hash makes every check
cost the same microseconds: an unknown id is compared against a dummy digest, so neither the time nor the CPU a wrong
token costs tells which ids exist (issue 24: scrypt made a wrong secret for a real id cost 168 ms against 8 ms). The
server key (32 random bytes) lives in the ``server_keys`` table of the same file; reading the file gives the hashes
and the key, which still does not give a secret.

Tokens made before this change were stored as ``scrypt(secret, salt)`` (``scheme = 'scrypt'``). They still work: the
first time one is used it is checked with scrypt once and rewritten as a keyed hash. Until then its id costs more to
check than an unknown one; ``flexifly token --list`` marks such tokens (rotate them to close that).

The plain token is shown once, when it is made, and never stored. The table lives in the same SQLite file as the
missions (``api_tokens``), so the CLI (``flexifly token``) and the server share it, and a revocation by the CLI takes
effect at the server's next request (nothing is cached in process).
"""

from __future__ import annotations

import hashlib
import hmac
import logging
import math
import re
import secrets
import sqlite3
import threading
import time
from collections import OrderedDict
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

from flexifly.errors import ConfigError
from flexifly.store import check as dbcheck

PREFIX = "ffy"
# legacy scrypt cost (tokens made before keyed hashes): n=2**14, r=8, the RFC 7914 interactive baseline
SCRYPT_N, SCRYPT_R, SCRYPT_P, SCRYPT_LEN = 2**14, 8, 1, 32
_TOKEN = re.compile(r"ffy_([0-9a-f]{8})_([A-Za-z0-9_\-]{16,128})")
"""The shape of a token: anything else is refused before the database is asked (the shape is public)."""
LAST_USED_EVERY_S = 60.0
"""``last_used`` is written at most this often per token, so reads do not turn into a write per request."""


def redact(text: str) -> str:
    """``text`` with the secret of every API token in it masked (the id stays, to tell which token it was)."""
    return _TOKEN.sub(lambda m: f"{PREFIX}_{m.group(1)}_<redacted>", text)


class RedactTokens(logging.Filter):
    """Masks token secrets in log records: a client that puts its token in a URL is refused (tokens go in the
    ``Authorization`` header only), but the access log would still have written the secret down."""

    def filter(self, record: logging.LogRecord) -> bool:
        if isinstance(record.msg, str):
            record.msg = redact(record.msg)
        if isinstance(record.args, tuple):
            record.args = tuple(redact(a) if isinstance(a, str) else a for a in record.args)
        return True


_SCHEMA = """
CREATE TABLE IF NOT EXISTS api_tokens (
    id TEXT PRIMARY KEY, name TEXT NOT NULL, salt BLOB NOT NULL, hash BLOB NOT NULL,
    created REAL NOT NULL, last_used REAL, revoked INTEGER NOT NULL DEFAULT 0
);
CREATE TABLE IF NOT EXISTS server_keys (name TEXT PRIMARY KEY, key BLOB NOT NULL);
"""


class TokenError(ConfigError):
    """A token id is unknown or a token file cannot be opened."""


@dataclass(frozen=True)
class TokenInfo:
    """A stored token, without its secret. Times are UNIX seconds. ``scheme``: ``hmac``, or ``scrypt`` (legacy)."""

    id: str
    name: str
    created: float
    last_used: float | None
    revoked: bool
    scheme: str = "hmac"


def _scrypt(secret: str, salt: bytes) -> bytes:
    return hashlib.scrypt(
        secret.encode(), salt=salt, n=SCRYPT_N, r=SCRYPT_R, p=SCRYPT_P, dklen=SCRYPT_LEN, maxmem=64 * 2**20
    )


class TokenStore:
    """Creates, verifies, lists and revokes API tokens in an SQLite file (``:memory:`` for a throw-away server)."""

    def __init__(self, path: str | Path) -> None:
        self.path = str(path)
        if self.path != ":memory:":
            why = dbcheck.problem(Path(self.path).expanduser())
            if why is not None:  # (connecting would turn an empty file into a new database)
                raise dbcheck.refusal(Path(self.path), why)
        try:
            self._db = sqlite3.connect(self.path, check_same_thread=False, isolation_level=None)
            self._db.execute("PRAGMA busy_timeout=5000")
            self._db.executescript(_SCHEMA)
            cols = {r[1] for r in self._db.execute("PRAGMA table_info(api_tokens)")}
            if "scheme" not in cols:  # a file from before keyed hashes: its rows are scrypt
                self._db.execute("ALTER TABLE api_tokens ADD COLUMN scheme TEXT NOT NULL DEFAULT 'scrypt'")
            self._db.execute(
                "INSERT OR IGNORE INTO server_keys (name, key) VALUES ('token_hmac', ?)",
                (secrets.token_bytes(32),),
            )
            self._key = bytes(
                self._db.execute("SELECT key FROM server_keys WHERE name = 'token_hmac'").fetchone()[0]
            )
        except sqlite3.DatabaseError as exc:
            raise TokenError(f"cannot open the token table in {self.path}: {exc}") from None
        self._lock = threading.Lock()
        self._dummy = self._digest("00000000", secrets.token_urlsafe(32))

    def _digest(self, tid: str, secret: str) -> bytes:
        return hmac.new(self._key, f"{tid}:{secret}".encode(), hashlib.sha256).digest()

    def create(self, name: str = "default") -> tuple[TokenInfo, str]:
        """A new token: its stored info and the plain token (show it once; it cannot be recovered)."""
        tid = secrets.token_hex(4)
        secret = secrets.token_urlsafe(32)
        now = time.time()
        with self._lock:
            self._db.execute(
                "INSERT INTO api_tokens (id, name, salt, hash, created, scheme) VALUES (?, ?, ?, ?, ?, 'hmac')",
                (tid, name, b"", self._digest(tid, secret), now),
            )
        return TokenInfo(tid, name, now, None, False), f"{PREFIX}_{tid}_{secret}"

    def verify(self, token: str) -> str | None:
        """The token's id when ``token`` is a live token, else None.

        One keyed hash and one constant-time comparison whether the id exists or not (a legacy scrypt row pays
        scrypt once, then is rewritten)."""
        m = _TOKEN.fullmatch(token)
        if m is None:
            return None
        tid, secret = m.group(1), m.group(2)
        with self._lock:
            row = self._db.execute(
                "SELECT salt, hash, scheme, last_used FROM api_tokens WHERE id = ? AND revoked = 0", (tid,)
            ).fetchone()
        digest = self._digest(tid, secret)
        if row is not None and row[2] == "scrypt":
            return self._verify_legacy(tid, secret, bytes(row[0]), bytes(row[1]), digest)
        stored = bytes(row[1]) if row is not None else self._dummy
        if not hmac.compare_digest(digest, stored) or row is None:
            return None
        now = time.time()
        if row[3] is None or now - float(row[3]) >= LAST_USED_EVERY_S:
            with self._lock:
                self._db.execute("UPDATE api_tokens SET last_used = ? WHERE id = ?", (now, tid))
        return tid

    def _verify_legacy(self, tid: str, secret: str, salt: bytes, stored: bytes, digest: bytes) -> str | None:
        if not hmac.compare_digest(_scrypt(secret, salt), stored):
            return None
        with self._lock:
            self._db.execute(
                "UPDATE api_tokens SET hash = ?, salt = ?, scheme = 'hmac', last_used = ? WHERE id = ?",
                (digest, b"", time.time(), tid),
            )
        return tid

    def list(self) -> list[TokenInfo]:
        """All tokens, oldest first (revoked ones included, flagged)."""
        with self._lock:
            rows = self._db.execute(
                "SELECT id, name, created, last_used, revoked, scheme FROM api_tokens ORDER BY created"
            ).fetchall()
        return [TokenInfo(r[0], r[1], r[2], r[3], bool(r[4]), r[5]) for r in rows]

    def live_count(self) -> int:
        """How many tokens are not revoked."""
        with self._lock:
            return int(self._db.execute("SELECT COUNT(*) FROM api_tokens WHERE revoked = 0").fetchone()[0])

    def revoke(self, token_id: str) -> None:
        """Revoke a token by id; raises :class:`TokenError` naming the known ids when there is none."""
        with self._lock:
            cur = self._db.execute("UPDATE api_tokens SET revoked = 1 WHERE id = ?", (token_id,))
        if cur.rowcount == 0:
            known = ", ".join(t.id for t in self.list()) or "none"
            raise TokenError(f"no token with id '{token_id}'; known ids: {known}")

    def close(self) -> None:
        with self._lock:
            self._db.close()


class Backoff:
    """Per-client back-off on wrong tokens: after ``free`` wrong tokens a client waits, twice as long each time.

    A client (an IP address) that sends a wrong token ``free`` times in a row may try again after ``first_s``
    seconds, then ``2 * first_s``, ... up to ``max_s``; meanwhile every request it makes with a token is answered
    429 with ``Retry-After`` without checking the token. A valid token clears its record. At most ``max_clients``
    records are kept (the oldest go first), so a flood of addresses cannot grow memory without bound. ``clock`` is
    monotonic seconds (a parameter so tests need no sleeping).
    """

    def __init__(
        self,
        free: int = 5,
        first_s: float = 1.0,
        max_s: float = 300.0,
        max_clients: int = 10_000,
        clock: Callable[[], float] = time.monotonic,
    ) -> None:
        self.free, self.first_s, self.max_s, self.max_clients, self.clock = (
            free,
            first_s,
            max_s,
            max_clients,
            clock,
        )
        self._lock = threading.Lock()
        self._clients: OrderedDict[str, tuple[int, float]] = (
            OrderedDict()
        )  # client -> (failures, locked until)

    def retry_after_s(self, client: str) -> int:
        """Whole seconds the client must still wait (0: it may try a token now)."""
        with self._lock:
            rec = self._clients.get(client)
        if rec is None:
            return 0
        left = rec[1] - self.clock()
        return math.ceil(left) if left > 0 else 0

    def failed(self, client: str) -> int:
        """Record a wrong token; returns the wait it starts, whole seconds (0 while under ``free``)."""
        with self._lock:
            failures = self._clients.pop(client, (0, 0.0))[0] + 1
            wait = (
                0.0 if failures < self.free else min(self.max_s, self.first_s * 2 ** (failures - self.free))
            )
            self._clients[client] = (failures, self.clock() + wait)
            while len(self._clients) > self.max_clients:
                self._clients.popitem(last=False)
        return math.ceil(wait)

    def succeeded(self, client: str) -> None:
        with self._lock:
            self._clients.pop(client, None)
