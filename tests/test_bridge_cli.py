"""The bridges from the command line: ``flexifly serve --mqtt/--webhook`` and the deployment file's ``mqtt:`` and
``webhook:``; bad addresses are one-line errors; a real server process publishes to a real broker."""

from __future__ import annotations

import json
import signal
import subprocess
import sys
import time
from pathlib import Path

import httpx
import pytest

pytest.importorskip("fastapi")
pytest.importorskip("paho.mqtt.client")
from flexifly.cli.deployment import load_deployment, load_integrations
from flexifly.cli.main import main
from flexifly.errors import ConfigError
from mqtt_broker import Broker, free_port
from test_bridge_mqtt import HA, Listener


def test_the_deployment_file_names_the_bridges(tmp_path: Path) -> None:
    f = tmp_path / "deploy.yaml"
    f.write_text(
        "scenario: lab\nmqtt: mqtt://ha:pw@broker.lan:1883?node=lab\nwebhook: https://hooks.example/ff\n"
    )
    cfg, scenario, _ = load_deployment(f, "office", 0, 0.0)  # the assistant's settings are unaffected
    assert scenario == "lab" and cfg.sim_pace == 0.0
    assert load_integrations(f) == {
        "mqtt": "mqtt://ha:pw@broker.lan:1883?node=lab",
        "webhook": "https://hooks.example/ff",
    }
    f.write_text("mqtt: 5\n")
    for read in (load_integrations, lambda p: load_deployment(p, "office", 0, 0.0)):  # one model reads both
        with pytest.raises(ConfigError, match="mqtt must be an address string"):
            read(f)


@pytest.mark.parametrize(
    ("argv", "needle"),
    [
        (["serve", "--mqtt", "http://broker"], "must start with mqtt:// or mqtts://"),
        (["serve", "--mqtt", "mqtt://broker?nodes=x"], "unknown option(s) nodes"),
        (["serve", "--webhook", "ftp://x"], "must be an http:// or https:// URL"),
    ],
)
def test_bad_bridge_addresses_are_one_line_errors(
    argv: list[str],
    needle: str,
    tmp_path: Path,
    monkeypatch: pytest.MonkeyPatch,
    capsys: pytest.CaptureFixture[str],
) -> None:
    monkeypatch.setattr(sys, "argv", ["flexifly", *argv, "--db", str(tmp_path / "f.db")])
    with pytest.raises(SystemExit) as exc:
        main()
    err = capsys.readouterr().err
    assert exc.value.code == 2 and needle in err and "Traceback" not in err


def test_serve_with_mqtt_in_the_deployment_file_publishes_to_the_broker(tmp_path: Path) -> None:
    broker = Broker(tmp_path / "broker")
    broker.start()
    ha = Listener(broker.port, "ha-serve")
    port = free_port()
    conf = tmp_path / "deploy.yaml"
    conf.write_text(f"scenario: office\nsim_pace: 0\nmqtt: mqtt://127.0.0.1:{broker.port}?node=served\n")
    log = tmp_path / "serve.log"
    cmd = [sys.executable, "-m", "flexifly.cli.main", "serve", "--config", str(conf), "--port", str(port)]
    proc = subprocess.Popen(
        [*cmd, "--db", str(tmp_path / "f.db"), "--log-level", "warning"],
        stdout=subprocess.DEVNULL,
        stderr=log.open("w"),
    )
    try:
        cfg = ha.wait(
            lambda: ha.json(HA.replace("flexifly_test", "flexifly_served").format("sensor", "battery")),
            timeout_s=90,
            why="the served node's battery config",
        )[-1]
        assert cfg["state_topic"] == "flexifly/served/drone/state"
        state = httpx.get(f"http://127.0.0.1:{port}/api/state", timeout=5).json()
        assert state["integrations"]["mqtt"]["state"] == "connected"
        assert f"connected to mqtt://127.0.0.1:{broker.port}" in log.read_text()
        proc.send_signal(signal.SIGTERM)
        proc.wait(30)
        # a clean stop says offline (the last will says it when the process dies without one)
        statuses = [p for p, *_ in ha.on("flexifly/served/status")]
        deadline = time.monotonic() + 5
        while statuses[-1] != b"offline" and time.monotonic() < deadline:
            time.sleep(0.05)
            statuses = [p for p, *_ in ha.on("flexifly/served/status")]
        assert statuses[0] == b"online" and statuses[-1] == b"offline", statuses
        assert json.loads(ha.on("flexifly/served/drone/state")[-1][0])["state"] == "docked"
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait(10)
        ha.close()
        broker.stop()
