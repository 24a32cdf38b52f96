"""Persistence of commands, plans, missions, readings, images and events (SQLite by default)."""

from flexifly.store.base import Event, EventKind, MissionRecord, MissionStatus, Store, open_store

__all__ = ["Event", "EventKind", "MissionRecord", "MissionStatus", "Store", "open_store"]
