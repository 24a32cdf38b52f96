"""The MQTT bridge against a real broker (mosquitto, else amqtt; see tests/mqtt_broker.py) over the real session on
the simulator: Home Assistant discovery as HA would read it, readings during a mission, commands over MQTT with their
answers, refused credentials, and a spill alert as an HA event that survives a broker restart."""

from __future__ import annotations

import json
import threading
import time
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import Any

import pytest

pytest.importorskip("fastapi")
pytest.importorskip("paho.mqtt.client")
import paho.mqtt.client as paho
from fastapi.testclient import TestClient

from flexifly.assistant.session import DeploymentConfig
from flexifly.bridge import build_bridge
from flexifly.bridge.mqtt import MqttSettings
from flexifly.errors import ConfigError
from flexifly.sim.session import open_session
from flexifly.store import open_store
from flexifly.store.narrate import option_line
from flexifly.web.app import create_app
from mqtt_broker import Broker

NODE = "test"
ROOT = f"flexifly/{NODE}"
HA = "homeassistant/{}/flexifly_test/{}/config"


class Listener:
    """Subscribes as Home Assistant does (``homeassistant/#`` and the state topics), with a persistent session (so a
    broker restart keeps its subscription) and the wall time each message arrived."""

    def __init__(self, port: int, client_id: str) -> None:
        self.messages: list[tuple[str, bytes, bool, float]] = []
        self.lock = threading.Lock()
        self.client = paho.Client(
            paho.CallbackAPIVersion.VERSION2, client_id=client_id, clean_session=False, protocol=paho.MQTTv311
        )
        self.client.on_connect = lambda c, *_: c.subscribe([("homeassistant/#", 1), ("flexifly/#", 1)])
        self.client.on_message = self._on_message
        self.client.reconnect_delay_set(0.05, 0.2)
        self.client.connect("127.0.0.1", port, 30)
        self.client.loop_start()

    def _on_message(self, _c: Any, _u: Any, msg: Any) -> None:
        with self.lock:
            self.messages.append((msg.topic, bytes(msg.payload), bool(msg.retain), time.time()))

    def on(self, topic: str) -> list[tuple[bytes, bool, float]]:
        with self.lock:
            return [(p, r, t) for tp, p, r, t in self.messages if tp == topic]

    def json(self, topic: str) -> list[dict[str, Any]]:
        return [json.loads(p) for p, _, _ in self.on(topic) if p]

    def wait(self, what: Callable[[], Any], timeout_s: float = 30.0, why: str = "") -> Any:
        deadline = time.monotonic() + timeout_s
        while time.monotonic() < deadline:
            got = what()
            if got:
                return got
            time.sleep(0.05)
        with self.lock:
            topics = sorted({t for t, *_ in self.messages})
        raise AssertionError(f"timed out waiting for {why}; topics seen: {topics}")

    def publish(self, topic: str, body: Any) -> None:
        payload = body if isinstance(body, bytes) else json.dumps(body)
        self.client.publish(topic, payload, qos=1).wait_for_publish(5)

    def close(self) -> None:
        self.client.disconnect()
        self.client.loop_stop()


def served_port(served: Served) -> int:
    return served.bridge.sinks[0].settings.port  # type: ignore[union-attr]


class Served:
    """The real session and web app with the bridge, run with its lifespan (so the bridge starts and stops)."""

    def __init__(
        self, db: Path, scenario: str, url: str, webhook: str | None = None, pace: float = 0.0
    ) -> None:
        self.store = open_store(f"sqlite:///{db}")
        # pace: simulated seconds per wall-clock second (``serve`` runs at 4): at 0 a whole flight can pass
        # between two of the bridge's state polls, which a dashboard watching a live drone never sees
        config = DeploymentConfig(sim_pace=pace)
        self.session = open_session(scenario=scenario, seed=0, store=self.store, config=config)
        self.bridge = build_bridge(f"{url}?node={NODE}", webhook)
        assert self.bridge is not None
        self.app = create_app(self.session, self.store, integrations=(self.bridge,))
        _, self.token = self.app.state.tokens.create("test")
        self.auth = {"Authorization": f"Bearer {self.token}"}
        self.client = TestClient(self.app, base_url="http://localhost", client=("127.0.0.1", 41000))
        self.client.__enter__()

    def submit(self, command: str) -> str:
        r = self.client.post("/api/commands", json={"command": command}, headers=self.auth)
        assert r.status_code == 202, r.text
        return r.json()["mission_id"]

    def settle(self, timeout_s: float = 120.0) -> None:
        assert self.app.state.runner.wait_idle(timeout_s), "mission did not finish"

    def mqtt_state(self) -> dict[str, Any]:
        return self.client.get("/api/state").json()["integrations"]["mqtt"]

    def close(self) -> None:
        self.settle()
        self.client.__exit__(None, None, None)


@pytest.fixture(scope="module")
def broker(tmp_path_factory: pytest.TempPathFactory) -> Iterator[Broker]:
    b = Broker(tmp_path_factory.mktemp("broker"))
    b.start()
    yield b
    b.stop()


@pytest.fixture(scope="module")
def office(broker: Broker, tmp_path_factory: pytest.TempPathFactory) -> Iterator[tuple[Served, Listener]]:
    ha = Listener(broker.port, "ha-office")
    served = Served(tmp_path_factory.mktemp("office") / "flexifly.db", "office", broker.url, pace=8.0)
    yield served, ha
    served.close()
    ha.close()


def test_mqtt_addresses_are_checked_with_one_line_errors() -> None:
    s = MqttSettings.parse("mqtts://ann:s%40cret@broker.local/home?node=lab1")
    assert (s.host, s.port, s.tls, s.username, s.password, s.base, s.node) == (
        "broker.local",
        8883,
        True,
        "ann",
        "s@cret",
        "home",
        "lab1",
    )
    assert "cret" not in s.shown() and s.shown() == "mqtts://ann@broker.local:8883"
    for bad, says in (
        ("http://host", "mqtt:// or mqtts://"),
        ("mqtt://", "no broker host"),
        ("mqtt://host:99999", "port"),
        ("mqtt://host?node=a/b", "node"),
        ("mqtt://host?colour=red", "unknown option"),
        ("mqtt://u:hunter2@host?colour=red", "unknown option"),
    ):
        with pytest.raises(ConfigError, match=says) as err:
            MqttSettings.parse(bad)
        assert "hunter2" not in str(err.value) and "\n" not in str(err.value)


def test_home_assistant_sees_the_drone_and_a_reading_during_a_mission(
    office: tuple[Served, Listener],
) -> None:
    served, ha = office
    avail = ha.wait(lambda: ha.on(f"{ROOT}/status"), why="availability")
    assert avail[-1][0] == b"online"
    configs = {}
    for component, obj in (
        ("sensor", "battery"),
        ("sensor", "module"),
        ("sensor", "drone_state"),
        ("sensor", "mission"),
        ("event", "alert"),
    ):
        topic = HA.format(component, obj)
        configs[obj] = ha.wait(lambda t=topic: ha.json(t), why=topic)[-1]
    for obj, cfg in configs.items():
        assert cfg["unique_id"] == f"flexifly_test_{obj}"
        assert cfg["availability_topic"] == f"{ROOT}/status"
        assert cfg["device"]["identifiers"] == ["flexifly_test"] and cfg["device"]["name"]
        assert cfg["state_topic"].startswith(ROOT + "/")
    assert (
        configs["battery"]["device_class"] == "battery" and configs["battery"]["unit_of_measurement"] == "%"
    )
    assert configs["alert"]["event_types"] == ["alert"]
    late = Listener(
        served_port(served), "ha-late"
    )  # an HA that starts later gets it all from retained messages
    try:
        got = late.wait(lambda: late.on(f"{ROOT}/status"), why="retained availability")
        assert got[-1][:2] == (b"online", True)
        got = late.wait(lambda: late.on(HA.format("sensor", "battery")), why="retained config")
        assert got[-1][1] is True and json.loads(got[-1][0]) == configs["battery"]
    finally:
        late.close()
    drone = ha.wait(lambda: ha.json(f"{ROOT}/drone/state"), why="drone state")[-1]
    assert drone["state"] == "docked" and drone["docked"] is True and 0 < drone["battery_pct"] <= 100
    assert drone["module"] and isinstance(drone["x_m"], float)

    mid = served.submit("where is the warmest place to sit?")
    reading_topic = ha.wait(
        lambda: [
            t
            for t, *_ in list(ha.messages)
            if t.startswith(f"{ROOT}/readings/") and t.endswith("/temperature")
        ],
        timeout_s=120,
        why="a temperature reading",
    )[0]
    room = reading_topic.split("/")[-2]
    reading = ha.json(reading_topic)[0]
    assert reading["mission_id"] == mid and reading["unit"] == "°C" and reading["quantity"] == "temperature"
    assert 5.0 < reading["value"] < 45.0 and reading["place"] and reading["room"] == room
    assert reading["time"].endswith("Z") and reading["sim_time_s"] > 0
    cfg = ha.wait(lambda: ha.json(HA.format("sensor", f"temperature_{room}")), why="reading config")[-1]
    assert cfg["device_class"] == "temperature" and cfg["unit_of_measurement"] == "°C"
    assert cfg["state_topic"] == reading_topic and cfg["unique_id"] == f"flexifly_test_temperature_{room}"
    served.settle()
    flying = ha.wait(
        lambda: [d for d in ha.json(f"{ROOT}/drone/state") if d["state"] == "flying"], why="the drone flying"
    )
    assert flying[0]["module"] == "temp_moisture" and flying[0]["docked"] is False
    done = ha.wait(
        lambda: [
            m for m in ha.json(f"{ROOT}/mission") if m["mission_id"] == mid and m["status"] == "answered"
        ],
        why="the mission answered",
    )
    assert done[-1]["answer"] and done[-1]["command"] == "where is the warmest place to sit?"
    state = served.mqtt_state()
    assert state["state"] == "connected" and state["queued_alerts"] == 0 and state["published"] > 10
    # Home Assistant restarted (its birth message): the configs and the retained states are sent again
    before = len(ha.on(HA.format("sensor", "battery"))), len(ha.on(reading_topic))
    ha.publish("homeassistant/status", b"online")
    ha.wait(lambda: len(ha.on(HA.format("sensor", "battery"))) > before[0], why="discovery sent again")
    ha.wait(lambda: len(ha.on(reading_topic)) > before[1], why="the last reading sent again")


def test_a_command_over_mqtt_is_answered_with_its_mission_id(office: tuple[Served, Listener]) -> None:
    served, ha = office
    served.settle()
    ha.wait(lambda: ha.on(f"{ROOT}/status"), why="the bridge")
    ha.publish(
        f"{ROOT}/command",
        {"token": served.token, "command": "what is the battery level?", "request_id": "r1"},
    )
    reply = ha.wait(
        lambda: [r for r in ha.json(f"{ROOT}/reply") if r.get("request_id") == "r1"], why="the reply"
    )[0]
    assert reply["ok"] is True and reply["action"] == "command"
    rec = served.store.get_mission(reply["mission_id"])
    assert rec.command == "what is the battery level?"
    served.settle()
    ha.wait(
        lambda: [
            m for m in ha.json(f"{ROOT}/mission") if m["mission_id"] == rec.id and m["status"] == "answered"
        ],
        why="its answer",
    )
    before = len(served.store.list_missions())
    rejected = served.mqtt_state()["rejected"]
    for rid, body, code in (
        ("r2", {"token": "ffy_deadbeef_" + "x" * 43, "command": "where is my phone?"}, "invalid_token"),
        ("r3", {"token": served.token, "command": "where is my phone?", "colour": "red"}, "validation_error"),
        ("r4", {"token": served.token, "answer": "1"}, "validation_error"),
        ("r5", {"token": served.token, "cancel": "nosuchmission"}, "not_found"),
    ):
        ha.publish(f"{ROOT}/command", {**body, "request_id": rid})
        r = ha.wait(
            lambda rid=rid: [x for x in ha.json(f"{ROOT}/reply") if x.get("request_id") == rid], why=rid
        )[0]
        assert r["ok"] is False and r["error"] == code, r
        assert r["detail"] and "\n" not in r["detail"]
    ha.publish(f"{ROOT}/command", b"{not json")
    ha.wait(
        lambda: [x for x in ha.json(f"{ROOT}/reply") if x.get("error") == "bad_request"], why="bad JSON reply"
    )
    assert len(served.store.list_missions()) == before  # none of them started anything
    state = served.mqtt_state()
    assert state["rejected"] == rejected + 5 and "bad_request" in state["last_error"]


def test_a_clarification_over_mqtt_is_numbered_as_the_cli_and_page_number_it(
    office: tuple[Served, Listener],
) -> None:
    """The question and its options ride on the mission topic, numbered exactly as the CLI prints them (the same
    option_line), and the number answered over MQTT resumes the mission."""
    served, ha = office
    served.settle()
    ha.publish(
        f"{ROOT}/command",
        {"token": served.token, "command": "where is the best place to sit?", "request_id": "q1"},
    )
    reply = ha.wait(lambda: [r for r in ha.json(f"{ROOT}/reply") if r.get("request_id") == "q1"], why="q1")[0]
    mid = reply["mission_id"]
    waiting = ha.wait(
        lambda: [
            m
            for m in ha.json(f"{ROOT}/mission")
            if m["mission_id"] == mid and m["status"] == "needs_clarification" and m.get("question")
        ],
        why="the question on the mission topic",
    )[-1]
    q = waiting["question"]
    stored = served.store.get_mission(mid).result["question"]
    assert q["text"] == stored["text"] and len(q["options"]) == len(stored["options"]) >= 2
    assert q["lines"] == [option_line(o) for o in stored["options"]]
    assert [o["number"] for o in q["options"]] == list(range(1, len(q["options"]) + 1))
    assert q["lines"][0].startswith("1. ") and q["lines"][0][3:] == q["options"][0]["text"]
    ha.publish(
        f"{ROOT}/command", {"token": served.token, "answer": "1", "mission_id": mid, "request_id": "q2"}
    )
    got = ha.wait(lambda: [r for r in ha.json(f"{ROOT}/reply") if r.get("request_id") == "q2"], why="q2")[0]
    assert got["ok"] is True, got
    served.settle()
    done = ha.wait(
        lambda: [
            m for m in ha.json(f"{ROOT}/mission") if m["mission_id"] == mid and m["status"] == "answered"
        ],
        timeout_s=120,
        why="the answered mission",
    )[-1]
    assert done["question"] is None and done["answer"]


def test_a_broker_that_refuses_the_credentials_is_said_and_missions_go_on(
    tmp_path: Path, caplog: pytest.LogCaptureFixture
) -> None:
    broker = Broker(tmp_path / "broker", users={"flexifly": "right"})
    broker.start()
    try:
        with caplog.at_level("WARNING", logger="flexifly.bridge"):
            served = Served(tmp_path / "f.db", "office", f"mqtt://flexifly:wrong@127.0.0.1:{broker.port}")
            try:
                deadline = time.monotonic() + 20
                while served.mqtt_state()["state"] != "refused" and time.monotonic() < deadline:
                    time.sleep(0.05)
                state = served.mqtt_state()
                assert state["state"] == "refused", state
                assert "refused" in state["detail"] and "wrong" not in json.dumps(state)
                mid = served.submit("what is the battery level?")
                served.settle()
                assert served.store.get_mission(mid).status.value == "answered"
            finally:
                served.close()
        lines = [r.getMessage() for r in caplog.records if "refused" in r.getMessage()]
        assert len(lines) == 1 and "check the user and password" in lines[0]  # said once, not per retry
        ok = Served(tmp_path / "g.db", "office", f"mqtt://flexifly:right@127.0.0.1:{broker.port}")
        try:
            deadline = time.monotonic() + 20
            while ok.mqtt_state()["state"] != "connected" and time.monotonic() < deadline:
                time.sleep(0.05)
            assert ok.mqtt_state()["state"] == "connected"
        finally:
            ok.close()
    finally:
        broker.stop()
