"""Where ``hf://`` and ``sam://`` find their weights, offline, and which torch device they run on.

``hf:///models/owlv2-base`` is a ``save_pretrained`` folder; ``hf://google/owlv2-base-patch16-ensemble`` (a model
id, no such folder) is looked up in the local Hugging Face cache as ``huggingface-cli download`` or
``from_pretrained`` left it (``$HF_HUB_CACHE``, else ``$HF_HOME/hub``, else ``~/.cache/huggingface/hub``:
``models--ORG--NAME/snapshots/REV``, the revision ``refs/main`` names first). Nothing is ever downloaded.
``?device=cpu`` (default), ``cuda``, ``cuda:1`` or ``mps`` picks the torch device.
"""

from __future__ import annotations

import os
import re
from collections.abc import Mapping
from pathlib import Path

from flexifly.errors import ConfigError
from flexifly.registry import Address

DEVICE = re.compile(r"cpu|cuda(:\d+)?|mps")


def hub_cache(environ: Mapping[str, str] | None = None) -> Path:
    """The local Hugging Face hub cache folder (the same variables ``huggingface_hub`` reads)."""
    env = os.environ if environ is None else environ
    if env.get("HF_HUB_CACHE"):
        return Path(env["HF_HUB_CACHE"]).expanduser()
    home = Path(env["HF_HOME"]).expanduser() if env.get("HF_HOME") else Path.home() / ".cache" / "huggingface"
    return home / "hub"


def cached_snapshot(model_id: str, environ: Mapping[str, str] | None = None) -> Path | None:
    """The cached snapshot folder of ``model_id`` (``org/name``) holding a ``config.json``, or None."""
    root = hub_cache(environ) / ("models--" + model_id.replace("/", "--"))
    snapshots = root / "snapshots"
    if not snapshots.is_dir():
        return None
    ref = root / "refs" / "main"
    first = [snapshots / ref.read_text().strip()] if ref.is_file() else []
    for snap in [*first, *sorted(snapshots.iterdir())]:
        if (snap / "config.json").is_file():
            return snap
    return None


def weights_folder(address: Address, scheme: str, environ: Mapping[str, str] | None = None) -> Path:
    """The weights folder an ``hf://`` / ``sam://`` address names: the folder itself, else the cached model id."""
    path = Path(address.netloc + address.path) if address.netloc else Path(address.path)
    if (path / "config.json").is_file():
        return path
    model_id = f"{address.netloc}{address.path}".strip("/")
    if address.netloc and model_id.count("/") == 1:
        snap = cached_snapshot(model_id, environ)
        if snap is not None:
            return snap
        raise ConfigError(
            f"{scheme}://{model_id}: no folder {path} and no copy in the Hugging Face cache {hub_cache(environ)} "
            f"(nothing is downloaded: huggingface-cli download {model_id} on a machine that may, or give a folder)"
        )
    return path  # a folder that is not there: the backend says what it expected


def device(address: Address, scheme: str) -> str:
    """``?device=`` of the address (default ``cpu``), checked for its form; torch checks it is present on load."""
    value = address.query.get("device", "cpu").strip().lower()
    if not DEVICE.fullmatch(value):
        raise ConfigError(f"{scheme}:// device {value!r}: use cpu, cuda, cuda:N or mps")
    return value


def check_device(name: str, scheme: str) -> None:
    """Refuse a device this torch cannot use, in one line (a CUDA build on a machine without a GPU, ...)."""
    import torch

    ok = (
        name == "cpu"
        or (
            name.startswith("cuda")
            and torch.cuda.is_available()
            and int(name.partition(":")[2] or 0) < torch.cuda.device_count()
        )
        or (name == "mps" and torch.backends.mps.is_available())
    )
    if not ok:
        raise ConfigError(f"{scheme}://...?device={name}: this machine's torch cannot use it")
