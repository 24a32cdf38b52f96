"""The SQLite store keeps missions, events and images across reopening, and marks interrupted missions."""

from __future__ import annotations

from pathlib import Path

import pytest

from flexifly.errors import ConfigError, UnknownBackendError
from flexifly.store import Event, EventKind, MissionStatus, open_store


def test_missions_events_and_images_survive_a_reopen(tmp_path: Path) -> None:
    db = tmp_path / "f.db"
    store = open_store(f"sqlite:///{db}")
    m = store.create_mission("where is my phone?", {"scenario": "office"})
    store.update_mission(m.id, MissionStatus.RUNNING, plan={"legs": [{"modality": "camera"}]})
    e1 = store.add_event(Event(m.id, EventKind.PLAN, {"legs": 1}, 0.5))
    e2 = store.add_event(Event(m.id, EventKind.READING, {"value": 21.5, "unit": "°C"}, 12.0))
    iid = store.add_image(m.id, "closeup", b"\x89PNG fake bytes")
    store.close()

    again = open_store(f"sqlite:///{db}")
    assert again.mark_interrupted() == [m.id]
    got = again.get_mission(m.id)
    assert got.status is MissionStatus.INTERRUPTED and got.plan == {"legs": [{"modality": "camera"}]}
    assert got.config == {"scenario": "office"}
    events = again.events(m.id)
    assert [e.seq for e in events[:2]] == [e1.seq, e2.seq] and events[1].data["unit"] == "°C"
    assert events[-1].kind is EventKind.STATUS
    assert again.events(m.id, after_seq=e1.seq)[0].seq == e2.seq
    assert again.get_image(iid) == b"\x89PNG fake bytes"
    assert again.list_missions()[0].id == m.id


def test_unknown_ids_and_bad_addresses_fail_clearly(tmp_path: Path) -> None:
    store = open_store("sqlite:///:memory:")
    with pytest.raises(ConfigError, match="no mission 'nope'"):
        store.get_mission("nope")
    with pytest.raises(UnknownBackendError, match="sqlite://"):
        open_store("mongodb://x")
    with pytest.raises(ConfigError, match="does not exist"):
        open_store(f"sqlite:///{tmp_path}/missing/folder/f.db")
