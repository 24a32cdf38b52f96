"""`--config FILE` (serve and ask): the deployment file's settings, its simulator pace, devices, clear errors."""

from __future__ import annotations

from pathlib import Path

import pytest

from flexifly.cli.deployment import load_deployment
from flexifly.cli.serve import WATCHABLE_SIM_PACE
from flexifly.errors import ConfigError


def test_config_pace_and_addresses(tmp_path: Path) -> None:
    f = tmp_path / "deploy.yaml"
    f.write_text("scenario: home\nseed: 3\nvlm: ollama://localhost:11434/llava:7b\nsim_pace: 0\n")
    cfg, scenario, seed = load_deployment(f, "office", 0, WATCHABLE_SIM_PACE)
    assert (scenario, seed, cfg.vlm, cfg.sim_pace) == ("home", 3, "ollama://localhost:11434/llava:7b", 0)
    f.write_text("k: 4\n")
    cfg, scenario, _ = load_deployment(f, "office", 0, WATCHABLE_SIM_PACE)
    assert cfg.k == 4 and cfg.sim_pace == WATCHABLE_SIM_PACE and scenario == "office"


@pytest.mark.parametrize(
    ("text", "match"),
    [
        ("sim_pace: -1\n", "sim_pace"),
        ("sim_pace: fast\n", "sim_pace"),
        ("vlm: 3\n", "address"),
        ("bogus: 1\n", "unknown"),
        ("seed: -2\n", "non-negative"),
        ("cameras: rtsp://cam\n", "list of address"),
        # all simulated or all devices, and real models on devices (sim:// reads the simulator's labels)
        ("drone: radio://0/80/2M/E7E7E7E7E7\n", "ground_station, cameras simulated"),
        (
            'drone: radio://0/80/2M/E7E7E7E7E7\nground_station: serial:///dev/ttyUSB0\ncameras: ["rtsp://c?id=cam0"]\n',
            "vlm sim:// reads the simulator's label layer",
        ),
        ("carrier: tcp://pi.local:7070\n", "carrier is the real drone's board"),
        # options on the simulated devices were silently ignored (the scenario sets them up)
        ('ground_station: "sim://?pad=wobbly"\n', "ground_station 'sim://[?]pad=wobbly'.*takes no options"),
        ('drone: "sim://?seed=abc"\n', "simulated drone is set up by the scenario"),
    ],
)
def test_bad_config_names_the_setting(tmp_path: Path, text: str, match: str) -> None:
    f = tmp_path / "deploy.yaml"
    f.write_text(text)
    with pytest.raises(ConfigError, match=match):
        load_deployment(f, "office", 0, WATCHABLE_SIM_PACE)


def test_a_device_deployment_file(tmp_path: Path) -> None:
    f = tmp_path / "deploy.yaml"
    f.write_text(
        "scenario: my_lab.yaml\ndrone: radio://0/80/2M/E7E7E7E7E7\nground_station: serial:///dev/ttyUSB0?baud=115200\n"
        "cameras:\n  - rtsp://10.0.0.5/stream?id=cam0\n  - /dev/video2?id=cam1\ncarrier: tcp://pi.local:7070\n"
        "vlm: ollama://localhost:11434/llava:7b\ndetector: hf:///models/owlv2-base\n"
    )
    cfg, scenario, _ = load_deployment(f, "office", 0, 0.0)
    devices = cfg.devices()
    assert scenario == "my_lab.yaml" and devices is not None
    assert devices.cameras == ("rtsp://10.0.0.5/stream?id=cam0", "/dev/video2?id=cam1")
    assert (devices.drone, devices.carrier) == ("radio://0/80/2M/E7E7E7E7E7", "tcp://pi.local:7070")
