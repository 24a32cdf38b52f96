"""Where the ceiling cameras can localise the drone, and `scenario validate` saying where they cannot."""

from __future__ import annotations

import json
import re
from pathlib import Path

import numpy as np
from typer.testing import CliRunner

from flexifly.cli.main import app
from flexifly.world import World
from flexifly.world.geometry import FLIGHT_HEIGHTS_M, covered, room_coverage

SCENARIOS = Path(__file__).resolve().parents[1] / "src" / "flexifly" / "world" / "scenarios"


def test_built_in_rooms_are_seen_at_sensing_heights() -> None:
    for name in ("office", "home", "lab"):
        sc = World.load(name).scenario
        for z in FLIGHT_HEIGHTS_M:
            assert min(room_coverage(sc, z).values()) >= 0.99, (name, z)


def test_a_point_is_covered_only_inside_some_image() -> None:
    sc = World.load("office").scenario
    cam = sc.cameras[0]
    below = np.array([[cam.at[0], cam.at[1]]])
    assert covered([cam], below, 1.0).all()
    assert not covered([cam], np.array([[cam.at[0] + 6.0, cam.at[1]]]), 1.0).any()
    # higher planes are closer to the lens: the same camera sees less of them
    grid = np.stack(np.meshgrid(np.linspace(0, 10, 41), np.linspace(0, 8, 33)), -1).reshape(-1, 2)
    assert covered([cam], grid, 1.8).sum() < covered([cam], grid, 1.0).sum()


def test_validate_warns_about_rooms_the_cameras_do_not_see(tmp_path: Path) -> None:
    text = (SCENARIOS / "home.yaml").read_text()
    kept = [line for line in text.splitlines() if not re.match(r"\s+- \{id: cam_(?!living1)", line)]
    path = tmp_path / "one_camera.yaml"
    path.write_text("\n".join(kept) + "\n")
    res = CliRunner().invoke(app, ["scenario", "validate", str(path), "--json"])
    assert res.exit_code == 0, res.output
    doc = json.loads(res.stdout)
    assert doc["camera_coverage"]["1"]["kitchen"] == 0.0
    assert any("'kitchen'" in w and "cannot be localised" in w for w in doc["warnings"])
    ok = CliRunner().invoke(app, ["scenario", "validate", str(SCENARIOS / "home.yaml"), "--json"])
    assert json.loads(ok.stdout)["warnings"] == []
