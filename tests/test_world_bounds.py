"""Bounds where a floor plan enters (issue 24): numbers finite and physically plausible, ids printable, no-fly zones
that make sense, YAML size and alias limits, image pixel caps. Each case is a mutation of the built-in office that
was accepted (or was a traceback, a MemoryError, half a minute) before."""

from __future__ import annotations

import subprocess
import sys
import zlib
from pathlib import Path
from typing import Any

import pytest
import yaml

from flexifly.errors import ConfigError, ScenarioError
from flexifly.vision.segmentation import image_size_px, read_image
from flexifly.world.scenario import MAX_YAML_BYTES, _Yaml12Loader, builtin_path, parse_scenario


def _office() -> dict[str, Any]:
    return yaml.load(builtin_path("office").read_text(), Loader=_Yaml12Loader)  # (YAML 1.2: 'on' is a key)


def _parse(doc: dict[str, Any]) -> None:
    parse_scenario(yaml.safe_dump(doc), "mutated.yaml")


def _set(doc: dict[str, Any], path: str, value: Any) -> dict[str, Any]:
    keys = path.split(".")
    node: Any = doc
    for k in keys[:-1]:
        node = node[int(k)] if k.isdigit() else node[k]
    last = keys[-1]
    node[int(last) if last.isdigit() else last] = value
    return doc


@pytest.mark.parametrize(
    ("path", "value", "words"),
    [
        ("rooms.0.box", [0, 0, 1e300, 1e300], "less than or equal to 1000"),
        ("rooms.0.box", [0, 0, 2000, 2000], "less than or equal to 1000"),
        ("rooms.0.box", [0, 0, 300, 300], "at most 100 m on a side"),
        ("rooms.0.box", [0, 0, float("nan"), 8], "finite number"),
        ("ceiling_m", float("inf"), "finite number"),
        ("ceiling_m", 1e308, "less than or equal to 10"),
        ("ceiling_m", 0.5, "greater than or equal to 1.8"),
        ("furniture.0.center", [float("-inf"), 6.4], "finite number"),
        ("furniture.0.id", "desk\x1b[2J", "unprintable character U+001B"),
        ("station.id", "sta\x1btion", "unprintable character U+001B"),
        ("objects.0.id", "", "at least 1 character"),
        ("people", [{"id": "p" * 65, "at": [1, 1]}], "at most 64 characters"),
        ("no_fly.0.z_m", [2.2, 0.0], "top > bottom"),
        ("no_fly", [{"id": "all", "box": [0, 0, 10, 8]}], "closes the whole room 'office'"),
        ("cameras.0.resolution", [100000, 100000], "at most 4096 px"),
    ],
)
def test_implausible_floor_plans_are_refused_with_the_place(path: str, value: Any, words: str) -> None:
    with pytest.raises(ScenarioError) as refused:
        _parse(_set(_office(), path, value))
    assert words in str(refused.value), str(refused.value)
    assert str(refused.value).startswith("mutated.yaml")


def test_a_station_inside_a_no_fly_zone_is_refused() -> None:
    doc = _office()
    x, y = doc["station"]["at"]
    doc["no_fly"].append({"id": "pad_zone", "box": [x - 0.3, y - 0.3, x + 0.3, y + 0.3], "z_m": [0.0, 2.0]})
    with pytest.raises(ScenarioError, match="contains the station"):
        _parse(doc)


def test_the_built_in_floor_plans_pass() -> None:
    for name in ("office", "home", "lab"):
        parse_scenario(builtin_path(name).read_text(), name)


def test_a_yaml_alias_bomb_is_refused_before_it_expands() -> None:
    lines = ["a0: &a0 [x, x, x, x, x, x, x, x, x, x]"]
    lines += [f"a{i}: &a{i} [{', '.join([f'*a{i - 1}'] * 10)}]" for i in range(1, 9)]  # 10**9 values
    lines += ["name: bomb", "rooms: [{id: r, box: [0, 0, 1, 1]}]"]
    with pytest.raises(ScenarioError, match="expands to more than"):
        parse_scenario("\n".join(lines), "bomb.yaml")


def test_yaml_size_and_depth_limits() -> None:
    with pytest.raises(ScenarioError, match=f"at most {MAX_YAML_BYTES} are read"):
        parse_scenario("name: big\ndescription: " + "x" * MAX_YAML_BYTES, "big.yaml")
    with pytest.raises(ScenarioError, match=r"nested too deeply|syntax error"):
        parse_scenario("a: " + "[" * 100_000, "deep.yaml")


def _png_header(width: int, height: int) -> bytes:
    ihdr = width.to_bytes(4, "big") + height.to_bytes(4, "big") + bytes([8, 2, 0, 0, 0])
    chunk = b"IHDR" + ihdr
    return b"\x89PNG\r\n\x1a\n" + len(ihdr).to_bytes(4, "big") + chunk + zlib.crc32(chunk).to_bytes(4, "big")


def test_an_image_over_the_pixel_cap_is_refused_from_its_header(tmp_path: Path) -> None:
    big = tmp_path / "big.png"
    big.write_bytes(_png_header(24000, 24000) + b"\x00" * 1000)  # says 576 MP; nothing is decoded
    with pytest.raises(ConfigError, match="24000 x 24000 px; at most 40 megapixels"):
        read_image(big)
    r = subprocess.run(
        [sys.executable, "-m", "flexifly.cli.main", "regions", str(big)],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert r.returncode == 2 and "megapixels" in r.stderr and "Traceback" not in r.stderr
    assert image_size_px(_png_header(640, 480)) == (640, 480)


def test_a_png_cut_short_is_one_line_without_libpng_noise(tmp_path: Path) -> None:
    """Half a PNG: refused in one line, and libpng says nothing on stderr (found by bench fuzz: 'libpng error: PNG
    input buffer is incomplete' came before the reason)."""
    import cv2
    import numpy as np

    ok, buf = cv2.imencode(".png", np.random.default_rng(0).integers(0, 255, (256, 256, 3), dtype=np.uint8))
    assert ok
    whole = tmp_path / "whole.png"
    whole.write_bytes(buf.tobytes() + b"trailing bytes after IEND are allowed")
    assert read_image(whole).shape == (256, 256, 3)
    cut = tmp_path / "cut.png"
    cut.write_bytes(buf.tobytes()[:-2])  # inside the IEND chunk's CRC
    with pytest.raises(ConfigError, match="a PNG cut short"):
        read_image(cut)
    cut.write_bytes(buf.tobytes()[: len(buf) // 2])
    r = subprocess.run(
        [sys.executable, "-m", "flexifly.cli.main", "regions", str(cut)],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert r.returncode == 2 and r.stderr.strip().splitlines() == [
        f"error: cannot read image {cut} (a PNG cut short: no IEND chunk)"
    ], r.stderr


def test_a_jpeg_size_is_read_from_its_frame_header(tmp_path: Path) -> None:
    import cv2
    import numpy as np

    ok, buf = cv2.imencode(".jpg", np.zeros((48, 64, 3), np.uint8))
    assert ok and image_size_px(buf.tobytes()) == (64, 48)


def test_a_reason_stays_one_line_when_the_file_holds_line_breaks() -> None:
    """A key with U+2028 (a line break to str.splitlines) is escaped in the reason (found by bench fuzz)."""
    doc = _office()
    doc["rooms"][0]["bad\u2028key"] = 1
    with pytest.raises(ScenarioError) as refused:
        _parse(doc)
    lines = str(refused.value).splitlines()
    assert len(lines) == 1 and "bad\\u2028key: unknown field" in lines[0]
