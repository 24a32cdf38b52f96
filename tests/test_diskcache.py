"""The on-disk cache of simulator products (:mod:`flexifly.diskcache`) and the ceiling cameras' room layers in it.

A stored entry reads back bit for bit; a cut, corrupt, foreign or stale file reads as a miss and is removed; a room
layer read from the cache gives the same static layer as a render from scratch, and any change of its inputs (the
furniture, the calibration, the renderer's code) gives another key.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from flexifly import diskcache
from flexifly.cameras import render
from flexifly.cameras.base import Calibration
from flexifly.cameras.render import CameraRenderer, StaticLayer, clear_caches
from flexifly.cameras.scene import room_faces
from flexifly.diskcache import ArrayStore, cache_root
from flexifly.world.generator import make_trial
from flexifly.world.world import World

ARRAYS = {
    "a": np.arange(12, dtype=np.float32).reshape(3, 4),
    "b": np.array([True, False, True]),
    "c": np.array([-3, 7], np.int64),
}


def _same(got: dict[str, np.ndarray], want: dict[str, np.ndarray]) -> bool:
    return set(got) == set(want) and all(
        got[k].dtype == want[k].dtype and np.array_equal(got[k], want[k]) for k in want
    )


def test_round_trip_and_read_only(tmp_path: Path) -> None:
    s = ArrayStore(tmp_path / "kind")
    assert s.get("k" * 64) is None  # nothing yet (and no folder)
    s.put("k" * 64, ARRAYS, {"n": 3})
    got = s.get("k" * 64)
    assert got is not None and got[1] == {"n": 3} and _same(got[0], ARRAYS)
    assert not got[0]["a"].flags.writeable
    assert s.get("j" * 64) is None


@pytest.mark.parametrize("damage", ["flip", "cut", "magic", "trailing", "header"])
def test_damaged_file_is_a_miss_and_removed(tmp_path: Path, damage: str) -> None:
    s = ArrayStore(tmp_path)
    key = "d" * 64
    s.put(key, ARRAYS)
    path = s.path(key)
    data = bytearray(path.read_bytes())
    if damage == "flip":
        data[-5] ^= 0xFF  # inside the last compressed array
    elif damage == "cut":
        data = data[: len(data) // 2]
    elif damage == "magic":
        data[:4] = b"XXXX"
    elif damage == "trailing":
        data += b"\0"
    else:
        at = len(diskcache.MAGIC) + 8
        data[at : at + 1] = b"["  # the JSON header no longer parses
    path.write_bytes(bytes(data))
    assert s.get(key) is None
    assert not path.exists()  # removed: the next put writes it again
    s.put(key, ARRAYS)
    got = s.get(key)
    assert got is not None and _same(got[0], ARRAYS)


def test_an_entry_of_another_key_is_not_read(tmp_path: Path) -> None:
    s = ArrayStore(tmp_path)
    a, b = "a" * 40 + "1" * 24, "a" * 40 + "2" * 24  # the same file name, different keys
    s.put(a, ARRAYS)
    assert s.path(a) == s.path(b)
    assert s.get(b) is None
    assert s.get(a) is None  # removed by the failed read


def test_only_plain_numbers_are_stored(tmp_path: Path) -> None:
    with pytest.raises(TypeError, match="dtype object"):
        ArrayStore(tmp_path).put("o" * 64, {"x": np.array([None, 1], dtype=object)})


def test_the_folder_keeps_its_most_recent_entries(tmp_path: Path) -> None:
    s = ArrayStore(tmp_path, max_entries=3)
    for i in range(5):
        s.put(f"{i}" * 64, {"x": np.array([i])})
    kept = sorted(p.name[0] for p in tmp_path.glob("*.bin"))
    assert len(kept) == 3 and "4" in kept


def test_an_unwritable_folder_is_no_error(tmp_path: Path) -> None:
    blocker = tmp_path / "file"
    blocker.write_text("not a folder")
    s = ArrayStore(blocker / "sub")
    s.put("x" * 64, ARRAYS)  # the cache is a speed-up: nothing is raised
    assert s.get("x" * 64) is None


def test_cache_root_from_the_environment(tmp_path: Path) -> None:
    assert cache_root({"FLEXIFLY_DISK_CACHE": "0", "FLEXIFLY_CACHE_DIR": str(tmp_path)}) is None
    assert cache_root({"FLEXIFLY_CACHE_DIR": str(tmp_path)}) == tmp_path
    assert cache_root({"XDG_CACHE_HOME": str(tmp_path)}) == tmp_path / "flexifly"
    assert cache_root({}) == Path.home() / ".cache" / "flexifly"


def test_key_parts_are_length_prefixed() -> None:
    assert diskcache.key_of("ab", "c") != diskcache.key_of("a", "bc")
    assert diskcache.key_of("ab", "c") == diskcache.key_of(b"ab", b"c")


# --- the ceiling cameras' room layers ---------------------------------------------------------------------------

CAM = 2


def _stored(world: World, store: ArrayStore, cam: int = CAM, seed: int = 5) -> CameraRenderer:
    cal = Calibration.from_mount(world.scenario.cameras[cam])
    return CameraRenderer(world, cal, seed=seed, texture_seed=seed, store=store)


def _fresh(world: World, cam: int = CAM, seed: int = 5) -> StaticLayer:
    cal = Calibration.from_mount(world.scenario.cameras[cam])
    return CameraRenderer(world, cal, seed=seed, texture_seed=seed, cache=False).static(0.0)


def _assert_identical(a: StaticLayer, b: StaticLayer) -> None:
    assert np.array_equal(a.color, b.color)
    assert np.array_equal(a.labels, b.labels)
    assert np.array_equal(a.inv_depth, b.inv_depth)
    assert a.info == b.info


@pytest.fixture(scope="module")
def trial_world() -> World:
    return make_trial("find_phone", 4, "office").world


def test_room_layer_from_the_disk_equals_a_fresh_render(tmp_path: Path, trial_world: World) -> None:
    store = ArrayStore(tmp_path)
    clear_caches()
    first = _stored(trial_world, store).static(0.0)  # built on its first request and written
    assert len(list(tmp_path.glob("*.bin"))) == 1
    fresh = _fresh(trial_world)
    _assert_identical(first, fresh)
    clear_caches()  # a new process: only the disk has it
    calls: list[int] = []
    build = CameraRenderer._room_layer

    def counting(self: CameraRenderer, *a: object) -> object:
        calls.append(1)
        return build(self, *a)  # type: ignore[arg-type]

    CameraRenderer._room_layer = counting  # type: ignore[method-assign]
    try:
        again = _stored(trial_world, store).static(0.0)
    finally:
        CameraRenderer._room_layer = build  # type: ignore[method-assign]
    assert calls == []  # read, not rebuilt
    _assert_identical(again, fresh)
    other = make_trial(
        "stove", 9, "office"
    ).world  # another trial on the same floor plan reads the same entry
    clear_caches()
    _assert_identical(_stored(other, store, seed=77).static(0.0), _fresh(other, seed=77))
    assert len(list(tmp_path.glob("*.bin"))) == 1


def test_a_corrupt_room_entry_is_rebuilt(tmp_path: Path, trial_world: World) -> None:
    store = ArrayStore(tmp_path)
    clear_caches()
    _stored(trial_world, store).static(0.0)
    (path,) = tmp_path.glob("*.bin")
    data = bytearray(path.read_bytes())
    data[len(data) // 2] ^= 0x55
    path.write_bytes(bytes(data))
    clear_caches()
    _assert_identical(_stored(trial_world, store).static(0.0), _fresh(trial_world))
    got = store.get(_key(trial_world))
    assert got is not None  # written again, whole


def _key(world: World, cam: int = CAM) -> str:
    cal = Calibration.from_mount(world.scenario.cameras[cam])
    look = render.DEFAULT_SIM.look
    faces, info = room_faces(world, look)
    return render._room_store_key(cal, look, faces, info)


def test_the_room_key_changes_with_each_input(trial_world: World, monkeypatch: pytest.MonkeyPatch) -> None:
    key = _key(trial_world)
    assert key == _key(make_trial("stove", 9, "office").world)  # the trial's objects are not the room's
    assert key != _key(trial_world, CAM + 1)  # another calibration
    sc = trial_world.scenario
    f0 = sc.furniture[0]
    moved = f0.model_copy(update={"center": (f0.center[0] + 0.05, f0.center[1])})  # a desk 5 cm east
    assert key != _key(World(sc.model_copy(update={"furniture": [moved, *sc.furniture[1:]]})))
    monkeypatch.setattr(diskcache, "code_fingerprint", lambda *files: "another renderer")
    assert key != _key(trial_world)
    monkeypatch.setattr(diskcache, "code_fingerprint", lambda *files: "")
    assert _key(trial_world) == ""  # unreadable source: nothing is stored


def test_close_ups_and_uncached_renderers_store_nothing(tmp_path: Path, trial_world: World) -> None:
    store = ArrayStore(tmp_path)
    cal = Calibration.from_mount(trial_world.scenario.cameras[CAM])
    assert CameraRenderer(trial_world, cal, cache=False, store=store).store is None
    clear_caches()
    CameraRenderer(trial_world, cal).static(0.0)  # no store (a close-up's renderer)
    assert list(tmp_path.glob("*.bin")) == []


def test_uncompressed_entries_round_trip_and_find_damage(tmp_path: Path) -> None:
    s = ArrayStore(tmp_path)
    key = "r" * 64
    s.put(key, ARRAYS, compress=False)
    got = s.get(key)
    assert got is not None and _same(got[0], ARRAYS)
    path = s.path(key)
    data = bytearray(path.read_bytes())
    data[-3] ^= 0x01  # one bit of the last array: its CRC-32 no longer matches
    path.write_bytes(bytes(data))
    assert s.get(key) is None and not path.exists()


def test_the_noise_bank_from_the_disk_is_the_drawn_one(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.setenv("FLEXIFLY_CACHE_DIR", str(tmp_path))
    monkeypatch.delenv("FLEXIFLY_DISK_CACHE", raising=False)
    drawn = np.random.default_rng(render._NOISE_BANK_SEED).standard_normal(
        render._NOISE_BANK_SIZE, np.float32
    )
    first = render._load_noise_bank()  # drawn and stored
    assert (tmp_path / "noise").is_dir()
    again = render._load_noise_bank()  # read back
    assert np.array_equal(first, drawn) and np.array_equal(again, drawn) and not again.flags.writeable
    (path,) = (tmp_path / "noise").glob("*.bin")
    data = bytearray(path.read_bytes())
    data[len(data) // 2] ^= 0x10
    path.write_bytes(bytes(data))
    assert np.array_equal(render._load_noise_bank(), drawn)  # a damaged file is drawn again, not read
