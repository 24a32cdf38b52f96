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


def test_environment_variables_override_each_address(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    from flexifly.cli.deployment import ENV, DeploymentFile, load_integrations

    f = tmp_path / "deploy.yaml"
    f.write_text("vlm: ollama://localhost:11434/llava:7b\nmqtt: mqtt://broker.lan\nk: 4\n")
    assert set(ENV) == {
        k for k, v in DeploymentFile.model_fields.items() if k not in ("scenario", "seed", "k", "sim_pace")
    }
    monkeypatch.setenv("FLEXIFLY_VLM", "ollama://gpu-box:11434/qwen2.5vl:7b")
    monkeypatch.setenv("FLEXIFLY_MQTT", "mqtts://ha@broker.example:8883")
    monkeypatch.setenv("FLEXIFLY_LLM", "")  # empty: the file's (here the default) stays
    cfg, _, _ = load_deployment(f, "office", 0, 0.0)
    assert (cfg.vlm, cfg.llm, cfg.k) == ("ollama://gpu-box:11434/qwen2.5vl:7b", "rules://", 4)
    assert load_integrations(f)["mqtt"] == "mqtts://ha@broker.example:8883"
    monkeypatch.setenv("FLEXIFLY_CAMERAS", "rtsp://a?id=cam0, rtsp://b?id=cam1")
    monkeypatch.setenv("FLEXIFLY_DRONE", "radio://0/80/2M/E7E7E7E7E7")
    monkeypatch.setenv("FLEXIFLY_GROUND_STATION", "serial:///dev/ttyUSB0")
    monkeypatch.setenv("FLEXIFLY_VLM", "ollama://gpu-box:11434/llava:7b")
    monkeypatch.setenv("FLEXIFLY_DETECTOR", "hf:///models/owlv2")
    cfg, _, _ = load_deployment(f, "office", 0, 0.0)
    assert cfg.cameras == ("rtsp://a?id=cam0", "rtsp://b?id=cam1") and cfg.drone.startswith("radio://")


@pytest.mark.parametrize(
    ("text", "says"),
    [
        ("k: 0\n", "k must be a positive integer, got 0"),
        ('k: "5"\n', "k must be a positive integer, got '5'"),
        ("sim_pace: .inf\n", "sim_pace must be a number >= 0"),
        ("cameras: [3]\n", "cameras must be a list of address strings, got 3"),
        ("webhook: ''\n", "webhook must be an address string"),
    ],
)
def test_each_bad_value_is_one_line_naming_its_setting(tmp_path: Path, text: str, says: str) -> None:
    f = tmp_path / "deploy.yaml"
    f.write_text(text)
    with pytest.raises(ConfigError) as err:
        load_deployment(f, "office", 0, 0.0)
    assert says in str(err.value) and "\n" not in str(err.value) and str(f) in str(err.value)
