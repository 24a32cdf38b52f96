"""The learned object evidence (issue 27): features, training on a tiny COCO set the test draws, the numpy export,
the checked model file, the ``arck-learned`` region method and ``flexifly train objectness``'s bad input."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from flexifly.errors import ConfigError
from flexifly.vision.arck_learned import arck_learned_with
from flexifly.vision.objectness import FEATURE_NAMES, ObjectnessModel, load_model, packaged_model_path
from flexifly.vision.objectness_train import export, positive, read_coco, train
from flexifly.vision.regions import ASPECT_MAX, ASPECT_MIN, propose_regions
from flexifly.vision.segmentation import create_segmenter, mask_set

pytest.importorskip("sklearn")
cv2 = pytest.importorskip("cv2")


def _scene(rng: np.random.Generator, w: int = 200, h: int = 150) -> tuple[np.ndarray, list[list[float]]]:
    """A textured background with a few flat-coloured rectangles and discs (the objects), and their COCO boxes."""
    img = rng.integers(90, 150, size=(h, w, 3), dtype=np.uint8)
    img = cv2.GaussianBlur(img, (5, 5), 1.5)
    boxes = []
    for _ in range(int(rng.integers(3, 6))):
        bw, bh = int(rng.integers(12, 50)), int(rng.integers(12, 50))
        x, y = int(rng.integers(0, w - bw)), int(rng.integers(0, h - bh))
        colour = tuple(int(c) for c in rng.integers(0, 256, size=3))
        if rng.random() < 0.5:
            cv2.rectangle(img, (x, y), (x + bw - 1, y + bh - 1), colour, -1)
        else:
            cv2.ellipse(img, (x + bw // 2, y + bh // 2), (bw // 2, bh // 2), 0, 0, 360, colour, -1)
        boxes.append([float(x), float(y), float(bw), float(bh)])
    return img, boxes


def _coco(folder: Path, n: int = 4, seed: int = 1) -> tuple[Path, Path]:
    rng = np.random.default_rng(seed)
    images, anns = [], []
    (folder / "images").mkdir(parents=True)
    for i in range(n):
        img, boxes = _scene(rng)
        name = f"{i:03d}.png"
        cv2.imwrite(str(folder / "images" / name), img[:, :, ::-1])
        images.append(
            {"id": i, "file_name": name, "width": img.shape[1], "height": img.shape[0], "license": 1}
        )
        anns += [{"id": len(anns), "image_id": i, "category_id": 1, "bbox": b, "iscrowd": 0} for b in boxes]
    ann = folder / "instances.json"
    doc = {"images": images, "annotations": anns, "categories": [{"id": 1, "name": "thing"}],
           "licenses": [{"id": 1, "name": "test drawing"}]}  # fmt: skip
    ann.write_text(json.dumps(doc))
    return folder / "images", ann


@pytest.fixture(scope="module")
def trained(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, Path, Path]:
    root = tmp_path_factory.mktemp("coco")
    images, ann = _coco(root)
    out = root / "model.npz"
    train([read_coco(images, ann)], out)
    return out, images, ann


def test_training_on_a_tiny_set_gives_a_model_that_loads_and_scores(trained: tuple[Path, Path, Path]) -> None:
    out, images, ann = trained
    model = load_model(out)
    parent = images.parent.name
    assert model.meta["images"] == [f"{parent}/{i:03d}.png" for i in range(4)]
    sources = out.with_suffix(".txt").read_text().splitlines()
    assert any("000.png\ttest drawing" in line for line in sources)
    img = cv2.imread(str(images / "000.png"))[:, :, ::-1].copy()
    ms = mask_set(create_segmenter("graph://"), img, features=True)
    assert ms.features is not None and ms.features.shape == (len(ms), len(FEATURE_NAMES))
    p = model.score(ms.features)
    assert p.shape == (len(ms),) and np.all((p >= 0) & (p <= 1))
    # the drawn objects are what it learned: segments matching a drawn box score higher than the rest
    gt = np.array(json.loads(ann.read_text())["annotations"][0]["bbox"])
    boxes = np.array([[a["bbox"][0], a["bbox"][1], a["bbox"][0] + a["bbox"][2], a["bbox"][1] + a["bbox"][3]]
                      for a in json.loads(ann.read_text())["annotations"] if a["image_id"] == 0])  # fmt: skip
    pos = positive(ms.boxes, boxes)
    assert gt.size == 4 and pos.any() and p[pos].mean() > p[~pos].mean()
    # reproducible: the same images and seed give the same trees
    again = out.parent / "again.npz"
    train([read_coco(images, ann)], again)
    twin = load_model(again)
    assert np.array_equal(twin.threshold, model.threshold) and np.array_equal(twin.value, model.value)


def test_numpy_export_scores_as_scikit_learn_does() -> None:
    from sklearn.ensemble import HistGradientBoostingClassifier

    rng = np.random.default_rng(3)
    x = rng.normal(size=(3000, len(FEATURE_NAMES))).astype(np.float32)
    y = (x[:, 0] + 0.5 * x[:, 3] * x[:, 7] + rng.normal(0, 0.5, 3000)) > 0.3
    clf = HistGradientBoostingClassifier(max_iter=30, max_leaf_nodes=15, random_state=0).fit(x, y)
    model = export(clf, {})
    xt = rng.normal(size=(500, len(FEATURE_NAMES))).astype(np.float32)
    np.testing.assert_allclose(model.score(xt), clf.predict_proba(xt)[:, 1], atol=1e-5)


def test_stamp_mismatch_corrupt_and_missing_files_name_the_file_and_the_command(
    trained: tuple[Path, Path, Path], tmp_path: Path
) -> None:
    model = load_model(trained[0])
    other = ObjectnessModel(**{**model.__dict__, "meta": {**model.meta, "feature_set": "graph-segment-v0"}})
    stale = tmp_path / "stale.npz"
    other.save(stale)
    with pytest.raises(ConfigError, match=r"stale\.npz.*graph-segment-v0.*flexifly train objectness"):
        load_model(stale)
    bad = tmp_path / "bad.npz"
    bad.write_bytes(b"not a zip file at all")
    with pytest.raises(ConfigError, match=r"bad\.npz is corrupt.*flexifly train objectness"):
        load_model(bad)
    cut = tmp_path / "cut.npz"
    cut.write_bytes(trained[0].read_bytes()[:200])
    with pytest.raises(ConfigError, match=r"cut\.npz is corrupt"):
        load_model(cut)
    with pytest.raises(ConfigError, match=r"nowhere\.npz not found.*flexifly train objectness"):
        load_model(tmp_path / "nowhere.npz")


def test_arck_learned_keeps_the_budget_and_the_aspect_range(trained: tuple[Path, Path, Path]) -> None:
    model = load_model(trained[0])
    rng = np.random.default_rng(7)
    img, _ = _scene(rng, 320, 180)
    ms = mask_set(create_segmenter("graph://"), img, features=True)
    for k in (1, 2, 3, 5):
        crops = arck_learned_with(ms, k, model)
        assert 1 <= len(crops) <= k
        for c in crops:
            assert ASPECT_MIN <= c.aspect <= ASPECT_MAX
            assert 0 <= c.box[0] < c.box[2] <= 320 and 0 <= c.box[1] < c.box[3] <= 180
            assert c.method == "arck-learned"
    with pytest.raises(ConfigError, match="needs object-evidence features"):
        arck_learned_with(mask_set(create_segmenter("graph://"), img), 5, model)


def test_shipped_model_is_small_loads_and_names_its_images() -> None:
    path = packaged_model_path()
    assert path.stat().st_size < 5 * 1024 * 1024
    model = load_model(path)
    names = path.with_suffix(".txt").read_text()
    assert all(n.split("/")[-1] in names for n in model.meta["images"])  # type: ignore[attr-defined]
    rng = np.random.default_rng(2)
    img, _ = _scene(rng, 320, 240)
    crops = propose_regions(mask_set(create_segmenter("graph://"), img, features=True), 5, "arck-learned")
    assert 1 <= len(crops) <= 5


def _cli(*args: str) -> subprocess.CompletedProcess[str]:
    env = {**os.environ, "PYTHONWARNINGS": "ignore"}
    return subprocess.run([sys.executable, "-m", "flexifly.cli.main", *args], capture_output=True, text=True,
                          timeout=120, env=env)  # fmt: skip


def test_train_cli_bad_input_is_one_line(tmp_path: Path) -> None:
    r = _cli("train", "objectness", "--out", str(tmp_path / "m.npz"), "--images", str(tmp_path / "none"),
             "--annotations", str(tmp_path / "a.json"))  # fmt: skip
    assert r.returncode != 0 and "Traceback" not in r.stderr
    assert r.stderr.strip().splitlines() == [f"error: image folder {tmp_path / 'none'} not found"]
    (tmp_path / "imgs").mkdir()
    empty = tmp_path / "empty.json"
    empty.write_text(
        json.dumps({"images": [{"id": 1, "file_name": "x.jpg"}], "annotations": [], "categories": []})
    )
    r = _cli("train", "objectness", "--out", str(tmp_path / "m.npz"), "--images", str(tmp_path / "imgs"),
             "--annotations", str(empty))  # fmt: skip
    assert r.returncode != 0 and "Traceback" not in r.stderr
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1 and "no annotated instances" in lines[0] and "empty.json" in lines[0]
    images, ann = _coco(tmp_path / "c", n=1)
    (images / "000.png").unlink()
    r = _cli(
        "train",
        "objectness",
        "--out",
        str(tmp_path / "m.npz"),
        "--images",
        str(images),
        "--annotations",
        str(ann),
    )
    lines = r.stderr.strip().splitlines()
    assert r.returncode != 0 and len(lines) == 1 and "000.png" in lines[0] and "Traceback" not in r.stderr
    assert not (tmp_path / "m.npz").exists()
