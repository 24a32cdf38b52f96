"""``hf://`` and ``sam://`` weights: a folder, or a model id found in the local Hugging Face cache (offline,
nothing downloaded), and ``?device=`` checked for its form before anything loads."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from flexifly.errors import ConfigError
from flexifly.models import hf_detector
from flexifly.models.local_weights import cached_snapshot, hub_cache
from flexifly.registry import Address
from flexifly.vision import seg_sam


def _cache(root: Path, model_id: str, model_type: str, revs: tuple[str, ...] = ("abc123",)) -> Path:
    """A hub cache laid out as huggingface_hub leaves it: refs/main naming the last snapshot."""
    repo = root / ("models--" + model_id.replace("/", "--"))
    for rev in revs:
        snap = repo / "snapshots" / rev
        snap.mkdir(parents=True)
        (snap / "config.json").write_text(json.dumps({"model_type": model_type}))
    (repo / "refs").mkdir(parents=True)
    (repo / "refs" / "main").write_text(revs[-1])
    return repo / "snapshots" / revs[-1]


def test_a_model_id_is_found_in_the_local_cache(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setenv("HF_HOME", str(tmp_path / "hf"))
    monkeypatch.delenv("HF_HUB_CACHE", raising=False)
    assert hub_cache() == tmp_path / "hf" / "hub"
    snap = _cache(tmp_path / "hf" / "hub", "google/owlv2-base-patch16", "owlv2", ("old", "new"))
    assert cached_snapshot("google/owlv2-base-patch16") == snap  # refs/main's revision first
    det = hf_detector.create(Address.parse("hf://google/owlv2-base-patch16?device=cuda:1&threshold=0.2"))
    assert (det.path, det.family, det.device, det.threshold) == (snap, "owlv2", "cuda:1", 0.2)
    monkeypatch.setenv("HF_HUB_CACHE", str(tmp_path / "hub2"))  # the variable huggingface_hub reads first
    sam_snap = _cache(tmp_path / "hub2", "facebook/sam-vit-base", "sam")
    seg = seg_sam.create(Address.parse("sam://facebook/sam-vit-base?device=mps"))
    assert (seg.path, seg.device) == (sam_snap, "mps")


def test_a_folder_still_works_and_defaults_to_the_cpu(tmp_path: Path) -> None:
    folder = tmp_path / "owl"
    folder.mkdir()
    (folder / "config.json").write_text(json.dumps({"model_type": "owlv2"}))
    det = hf_detector.create(Address.parse(f"hf://{folder}"))
    assert (det.path, det.device) == (folder, "cpu")


def test_bad_devices_and_missing_models_are_one_line(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setenv("HF_HUB_CACHE", str(tmp_path / "empty"))
    folder = tmp_path / "owl"
    folder.mkdir()
    (folder / "config.json").write_text(json.dumps({"model_type": "owlv2"}))
    for bad, says in (
        (f"hf://{folder}?device=gpu", "device 'gpu': use cpu, cuda, cuda:N or mps"),
        ("hf://nobody/no-such-model", "no copy in the Hugging Face cache"),
        (f"sam://{folder}?device=tpu", "device 'tpu'"),
    ):
        create = hf_detector.create if bad.startswith("hf") else seg_sam.create
        with pytest.raises(ConfigError, match=says) as err:
            create(Address.parse(bad))
        assert "\n" not in str(err.value)
