"""Option values more than one command takes, parsed one way: ``--db`` is the same form for every command."""

from __future__ import annotations

from pathlib import Path

from flexifly.errors import ConfigError

DB_HELP = "SQLite store file (missions, events, images, tokens); sqlite:///PATH is the same"


def db_path(text: str, memory_ok: bool = False) -> Path:
    """``--db``'s file: a path (``flexifly.db``) or the store address of one (``sqlite:///flexifly.db``,
    ``sqlite:////abs/flexifly.db``). ``:memory:`` (nothing kept) only where ``memory_ok``."""
    raw = text.strip()
    if "://" in raw:
        scheme, _, rest = raw.partition("://")
        if scheme != "sqlite":
            raise ConfigError(f"--db {text}: not an SQLite file; give a path or sqlite:///PATH")
        raw = rest[1:] if rest.startswith("/") else rest
    if not raw:
        raise ConfigError(f"--db {text!r} names no file; e.g. --db flexifly.db")
    if raw == ":memory:" and not memory_ok:
        raise ConfigError("--db :memory: keeps nothing (the tokens and history would be gone); give a file")
    return Path(raw) if raw == ":memory:" else Path(raw).expanduser()
