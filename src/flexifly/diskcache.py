"""A small on-disk cache of pure, deterministic simulator products (arrays plus a JSON note), kept between runs.

What goes in here is a function of its inputs only (the renderer's room layer of a ceiling camera, say), so that a
later process can read it instead of computing it again; the key is a hash of every input and of the code that
computes it (:func:`code_fingerprint`), so a changed floor plan, calibration or renderer never reads an old entry.
It is the simulator's (like a real camera's own pixels, nothing the system under test can see or ask for).

Files live in ``$FLEXIFLY_CACHE_DIR`` (default ``$XDG_CACHE_HOME/flexifly``, else ``~/.cache/flexifly``), one
folder per kind of product; ``FLEXIFLY_DISK_CACHE=0`` turns the cache off. A file is ``MAGIC``, an 8-byte header
length, a JSON header (the full key, the note, each array's dtype, shape and stored length) and the arrays,
zlib-compressed (level 1: fast to write and read; zlib's own checksum finds a damaged array) or as they are with a
CRC-32 each. Only plain numeric dtypes are accepted, nothing is
unpickled. A file that is cut, corrupt, of another format or of another key reads as a miss (and is removed); a
write goes to a temporary file that is renamed into place, so readers in other processes never see half a file.
Each folder keeps its :data:`MAX_ENTRIES` most recently used files.
"""

from __future__ import annotations

import contextlib
import functools
import hashlib
import json
import os
import struct
import tempfile
import zlib
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

MAGIC = b"FLEXIFLY-CACHE 1\n"
#: files kept per folder (a room layer is about 0.85 MB: the 21 ceiling cameras of the built-in spaces fit)
MAX_ENTRIES = 64
_KINDS = "biuf"  # bool, signed and unsigned integers, floats: the dtypes an entry may hold
_SUFFIX = ".bin"


def cache_root(env: Mapping[str, str] | None = None) -> Path | None:
    """The cache folder (``$FLEXIFLY_CACHE_DIR``, else ``$XDG_CACHE_HOME/flexifly``, else ``~/.cache/flexifly``), or
    None when ``FLEXIFLY_DISK_CACHE=0``."""
    env = os.environ if env is None else env
    if env.get("FLEXIFLY_DISK_CACHE", "1") == "0":
        return None
    if env.get("FLEXIFLY_CACHE_DIR"):
        return Path(env["FLEXIFLY_CACHE_DIR"]).expanduser()
    base = Path(env["XDG_CACHE_HOME"]).expanduser() if env.get("XDG_CACHE_HOME") else Path.home() / ".cache"
    return base / "flexifly"


def store(kind: str) -> ArrayStore | None:
    """The store of ``kind`` (a folder name) under :func:`cache_root`, or None when the cache is off."""
    root = cache_root()
    return None if root is None else ArrayStore(root / kind)


@functools.lru_cache(maxsize=32)
def code_fingerprint(*files: str) -> str:
    """SHA-256 of the bytes of these source files (the code an entry's product comes from), with numpy's version;
    "" when a file cannot be read (then nothing should be cached: the caller cannot tell old code from new)."""
    h = hashlib.sha256(np.__version__.encode())
    for f in files:
        try:
            h.update(Path(f).read_bytes())
        except OSError:
            return ""
    return h.hexdigest()


def key_of(*parts: bytes | str) -> str:
    """A hex key from the parts (each length-prefixed, so that no two different part lists give the same bytes)."""
    h = hashlib.sha256()
    for p in parts:
        b = p.encode() if isinstance(p, str) else bytes(p)
        h.update(struct.pack("<Q", len(b)))
        h.update(b)
    return h.hexdigest()


class ArrayStore:
    """Arrays and a JSON note by key in one folder (see the module docstring for the file format)."""

    def __init__(self, folder: Path, max_entries: int = MAX_ENTRIES) -> None:
        self.folder = folder
        self.max_entries = max_entries

    def path(self, key: str) -> Path:
        return self.folder / f"{key[:40]}{_SUFFIX}"

    def get(self, key: str) -> tuple[dict[str, NDArray[Any]], Any] | None:
        """The arrays (read-only) and note stored under ``key``, or None (no entry, or one that does not read)."""
        path = self.path(key)
        try:
            data = path.read_bytes()
        except OSError:
            return None
        got = _decode(data, key)
        if got is None:
            _remove(path)  # corrupt or stale: the next put writes it again
            return None
        with contextlib.suppress(OSError):
            os.utime(path)  # recently used
        return got

    def put(
        self, key: str, arrays: Mapping[str, NDArray[Any]], note: Any = None, compress: bool = True
    ) -> None:
        """Store ``arrays`` and ``note`` (JSON-able) under ``key``; a folder that cannot be written is left alone
        (the cache is a speed-up, never a reason to fail). ``compress=False``: the arrays as they are, with a CRC-32
        each (random numbers, which zlib cannot shrink, read five times faster so)."""
        try:
            self.folder.mkdir(parents=True, exist_ok=True)
            fd, tmp = tempfile.mkstemp(dir=self.folder, prefix=".tmp-", suffix=_SUFFIX)
            try:
                with os.fdopen(fd, "wb") as f:
                    f.write(_encode(key, arrays, note, compress))
                os.replace(tmp, self.path(key))
            except BaseException:
                _remove(Path(tmp))
                raise
            self._trim()
        except OSError:
            return

    def _trim(self) -> None:
        """Keep the :attr:`max_entries` most recently used files."""
        files = []
        for p in self.folder.glob(f"*{_SUFFIX}"):
            if p.name.startswith(".tmp-"):
                continue
            try:
                files.append((p.stat().st_mtime, p))
            except OSError:
                continue
        files.sort(reverse=True)
        for _, p in files[self.max_entries :]:
            _remove(p)


def _remove(path: Path) -> None:
    with contextlib.suppress(OSError):
        path.unlink()


def _encode(key: str, arrays: Mapping[str, NDArray[Any]], note: Any, compress: bool) -> bytes:
    blobs: list[bytes] = []
    specs: list[dict[str, Any]] = []
    for name, a in arrays.items():
        a = np.ascontiguousarray(a)
        if a.dtype.kind not in _KINDS:
            raise TypeError(f"disk cache: array {name!r} has dtype {a.dtype}, not a plain number type")
        raw = a.tobytes()
        blob = zlib.compress(raw, 1) if compress else raw
        blobs.append(blob)
        spec: dict[str, Any] = {"name": name, "dtype": a.dtype.str, "shape": list(a.shape), "z": len(blob)}
        if not compress:
            spec["crc"] = zlib.crc32(raw)  # zlib's own checksum guards the compressed ones
        specs.append(spec)
    header = json.dumps({"key": key, "note": note, "arrays": specs}).encode()
    return b"".join([MAGIC, struct.pack("<Q", len(header)), header, *blobs])


def _decode(data: bytes, key: str) -> tuple[dict[str, NDArray[Any]], Any] | None:
    """The entry in ``data`` if it is whole, of this format and of ``key``; None otherwise."""
    if not data.startswith(MAGIC) or len(data) < len(MAGIC) + 8:
        return None
    at = len(MAGIC)
    (n,) = struct.unpack_from("<Q", data, at)
    at += 8
    try:
        header = json.loads(data[at : at + n])
        if header.get("key") != key:
            return None
        at += n
        view = memoryview(data)  # slices without copies
        arrays: dict[str, NDArray[Any]] = {}
        for spec in header["arrays"]:
            dtype = np.dtype(spec["dtype"])
            shape = tuple(int(s) for s in spec["shape"])
            end = at + int(spec["z"])
            if dtype.kind not in _KINDS or end > len(data):
                return None
            raw = view[at:end] if "crc" in spec else zlib.decompress(view[at:end])
            at = end
            if len(raw) != dtype.itemsize * int(np.prod(shape)):
                return None
            if "crc" in spec and zlib.crc32(raw) != spec["crc"]:
                return None
            a = np.frombuffer(raw, dtype=dtype).reshape(shape)
            arrays[str(spec["name"])] = a
    except (ValueError, KeyError, TypeError, zlib.error):
        return None
    if at != len(data):
        return None
    return arrays, header.get("note")
