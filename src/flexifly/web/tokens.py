"""API tokens for the web server: random bearer secrets, stored only as salted scrypt hashes.

A token reads ``ffy_<id>_<secret>``: ``id`` (8 hex) finds the row, ``secret`` (32 url-safe bytes, 256 bits) is checked
against ``scrypt(secret, salt, n=2**14, r=8, p=1)`` with :func:`hmac.compare_digest`. The plain token is shown once,
when it is made, and never stored. The table lives in the same SQLite file as the missions (``api_tokens``), so the
CLI (``flexifly token``) and the server share it. Verified tokens are remembered in-process by their SHA-256 digest
so a request does not pay scrypt's ~50 ms each time; revoking clears that cache.
"""

from __future__ import annotations

import hashlib
import hmac
import secrets
import sqlite3
import threading
import time
from dataclasses import dataclass
from pathlib import Path

from flexifly.errors import ConfigError

PREFIX = "ffy"
# scrypt cost: n=2**14, r=8 uses 16 MiB and ~50 ms on a laptop core (the parameters RFC 7914 and the Python docs
# give as the interactive-login baseline); the secret is already 256 random bits, so this is defence in depth.
SCRYPT_N, SCRYPT_R, SCRYPT_P, SCRYPT_LEN = 2**14, 8, 1, 32

_SCHEMA = """
CREATE TABLE IF NOT EXISTS api_tokens (
    id TEXT PRIMARY KEY, name TEXT NOT NULL, salt BLOB NOT NULL, hash BLOB NOT NULL,
    created REAL NOT NULL, last_used REAL, revoked INTEGER NOT NULL DEFAULT 0
);
"""


class TokenError(ConfigError):
    """A token id is unknown or a token file cannot be opened."""


@dataclass(frozen=True)
class TokenInfo:
    """A stored token, without its secret. Times are UNIX seconds."""

    id: str
    name: str
    created: float
    last_used: float | None
    revoked: bool


def _hash(secret: str, salt: bytes) -> bytes:
    return hashlib.scrypt(
        secret.encode(), salt=salt, n=SCRYPT_N, r=SCRYPT_R, p=SCRYPT_P, dklen=SCRYPT_LEN, maxmem=64 * 2**20
    )


class TokenStore:
    """Creates, verifies, lists and revokes API tokens in an SQLite file (``:memory:`` for a throw-away server)."""

    def __init__(self, path: str | Path) -> None:
        self.path = str(path)
        try:
            self._db = sqlite3.connect(self.path, check_same_thread=False, isolation_level=None)
            self._db.execute("PRAGMA busy_timeout=5000")
            self._db.executescript(_SCHEMA)
        except sqlite3.DatabaseError as exc:
            raise TokenError(f"cannot open the token table in {self.path}: {exc}") from None
        self._lock = threading.Lock()
        self._verified: dict[bytes, str] = {}

    def create(self, name: str = "default") -> tuple[TokenInfo, str]:
        """A new token: its stored info and the plain token (show it once; it cannot be recovered)."""
        tid = secrets.token_hex(4)
        secret = secrets.token_urlsafe(32)
        salt = secrets.token_bytes(16)
        now = time.time()
        with self._lock:
            self._db.execute(
                "INSERT INTO api_tokens (id, name, salt, hash, created) VALUES (?, ?, ?, ?, ?)",
                (tid, name, salt, _hash(secret, salt), now),
            )
        return TokenInfo(tid, name, now, None, False), f"{PREFIX}_{tid}_{secret}"

    def verify(self, token: str) -> str | None:
        """The token's id when ``token`` is a live token, else None. Constant-time comparison of the hash."""
        digest = hashlib.sha256(token.encode()).digest()
        with self._lock:
            cached = self._verified.get(digest)
        if cached is not None:
            return cached
        parts = token.split("_", 2)
        if len(parts) != 3 or parts[0] != PREFIX or not parts[1] or not parts[2]:
            return None
        tid, secret = parts[1], parts[2]
        with self._lock:
            row = self._db.execute(
                "SELECT salt, hash FROM api_tokens WHERE id = ? AND revoked = 0", (tid,)
            ).fetchone()
        if row is None or not hmac.compare_digest(_hash(secret, bytes(row[0])), bytes(row[1])):
            return None
        with self._lock:
            self._verified[digest] = tid
            self._db.execute("UPDATE api_tokens SET last_used = ? WHERE id = ?", (time.time(), tid))
        return tid

    def list(self) -> list[TokenInfo]:
        """All tokens, oldest first (revoked ones included, flagged)."""
        with self._lock:
            rows = self._db.execute(
                "SELECT id, name, created, last_used, revoked FROM api_tokens ORDER BY created"
            ).fetchall()
        return [TokenInfo(r[0], r[1], r[2], r[3], bool(r[4])) for r in rows]

    def live_count(self) -> int:
        """How many tokens are not revoked."""
        with self._lock:
            return int(self._db.execute("SELECT COUNT(*) FROM api_tokens WHERE revoked = 0").fetchone()[0])

    def revoke(self, token_id: str) -> None:
        """Revoke a token by id; raises :class:`TokenError` naming the known ids when there is none."""
        with self._lock:
            cur = self._db.execute("UPDATE api_tokens SET revoked = 1 WHERE id = ?", (token_id,))
            self._verified.clear()
        if cur.rowcount == 0:
            known = ", ".join(t.id for t in self.list()) or "none"
            raise TokenError(f"no token with id '{token_id}'; known ids: {known}")

    def close(self) -> None:
        with self._lock:
            self._db.close()
