"""Alerts leaving FlexiFly: a real spill watch on the simulated lab, its alert as a Home Assistant event on a real
broker (with the latency from the mission event), by webhook to a local HTTP server that first fails, and through a
broker that goes away and comes back (queued, then sent)."""

from __future__ import annotations

import json
import threading
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import pytest

pytest.importorskip("fastapi")
pytest.importorskip("paho.mqtt.client")
from flexifly.bridge.events import Alert
from flexifly.bridge.webhook import WebhookNotifier
from flexifly.store.base import EventKind
from mqtt_broker import Broker
from test_bridge_mqtt import HA, ROOT, Listener, Served
from wire import Request, WireServer

SPILL = "tell me if any chemicals spill"
#: the issue's goal: an HA event within 2 s of the mission event (the poll of the store is 0.2 s)
ALERT_LATENCY_BOUND_S = 2.0


class Receiver(WireServer):
    """A local webhook receiver: answers the first ``fail`` requests with 500, then 200; with ``hang`` it holds the
    very first one unanswered until ``release`` is set. Records every body."""

    def __init__(self, fail: int = 1, hang: bool = False) -> None:
        self.bodies: list[dict[str, Any]] = []
        self.answers: list[int] = []
        self.release = threading.Event()
        self.arrived = threading.Event()
        self.fail, self.hang = fail, hang
        if not hang:
            self.release.set()
        super().__init__(self._answer)

    def _answer(self, request: Request) -> tuple[int, bytes] | None:
        self.bodies.append(request.json())
        self.arrived.set()
        if request.n == 0 and self.hang:  # held until the test lets go; the sender gave up on it long before
            self.release.wait(20)
            return None
        code = 500 if request.n < self.fail else 200
        self.answers.append(code)
        return code, b"{}"

    def close(self) -> None:
        self.release.set()
        super().close()


@pytest.fixture
def broker(tmp_path: Path) -> Iterator[Broker]:
    b = Broker(tmp_path / "broker")
    b.start()
    yield b
    b.stop()


def _answer_event_wall_time(served: Served, mission_id: str) -> float:
    answers = [e for e in served.store.events(mission_id, 0, 5000) if e.kind is EventKind.ANSWER]
    assert answers, "the watch gave no answer"
    return answers[0].wall_time


def test_a_spill_alert_reaches_home_assistant_as_an_event_and_the_webhook(
    broker: Broker, tmp_path: Path
) -> None:
    ha = Listener(broker.port, "ha-spill")
    hook = Receiver(fail=1)
    served = Served(tmp_path / "f.db", "lab", broker.url, webhook=hook.url("/hook"))
    try:
        ha.wait(lambda: ha.json(HA.format("event", "alert")), why="the alert event entity")
        mid = served.submit(SPILL)
        watch_cfg = HA.format("binary_sensor", f"watch_{mid}")
        cfg = ha.wait(lambda: ha.json(watch_cfg), why="the watch's binary sensor")[0]
        assert cfg["device_class"] == "running" and cfg["state_topic"] == f"{ROOT}/watch/{mid}"
        running = ha.wait(lambda: ha.json(f"{ROOT}/watch/{mid}"), why="the watch state")[0]
        assert running["running"] is True and running["command"] == SPILL
        got = ha.wait(lambda: ha.on(f"{ROOT}/alerts"), timeout_s=240, why="the alert")
        assert len(got) == 1
        payload, retained, received = got[0]
        alert = json.loads(payload)
        assert not retained and alert["event_type"] == "alert" and alert["mission_id"] == mid
        assert "spill" in alert["what"] and alert["place"] == "puddle" and alert["room"]
        assert alert["unit"] == "ppm" and alert["value"] > alert["ambient"] > 0
        assert alert["text"].startswith("Alert:") and alert["event_s"] <= alert["sim_time_s"]
        # the latency is measured from the stored mission event (its wall time, carried in the alert) to the
        # moment the alert arrived at the subscriber through the broker
        assert alert["event_wall_time"] == _answer_event_wall_time(served, mid)
        latency_s = received - alert["event_wall_time"]
        print(f"alert latency, mission event -> HA event over {broker.kind}: {latency_s * 1000:.0f} ms")
        assert 0 <= latency_s < ALERT_LATENCY_BOUND_S
        ended = ha.wait(
            lambda: [w for w in ha.json(f"{ROOT}/watch/{mid}") if not w["running"]], why="the watch ending"
        )
        assert ended[0]["alerted"] is True
        ha.wait(lambda: [p for p, *_ in ha.on(watch_cfg) if p == b""], why="the watch entity removed")
        last = ha.wait(lambda: ha.json(f"{ROOT}/alerts/last"), why="the retained last alert")
        assert last[-1]["id"] == alert["id"]
        served.settle()
        hooks = ha.wait(
            lambda: served.client.get("/api/state").json()["integrations"]["webhook"]["sent"] == 1
        )
        assert hooks
        assert hook.answers == [500, 200] and len(hook.bodies) == 2
        assert hook.bodies[0] == hook.bodies[1] and hook.bodies[1]["type"] == "flexifly.alert"
        assert hook.bodies[1]["alert"]["id"] == alert["id"] and hook.bodies[1]["node"] == "test"
        wh = served.client.get("/api/state").json()["integrations"]["webhook"]
        assert wh["attempts"] == 2 and wh["queued_alerts"] == 0 and wh["last_error"] is None
    finally:
        served.close()
        hook.close()
        ha.close()


def test_a_broker_that_goes_away_and_comes_back_loses_no_alert(broker: Broker, tmp_path: Path) -> None:
    ha = Listener(broker.port, "ha-restart")
    served = Served(tmp_path / "f.db", "lab", broker.url)
    try:
        ha.wait(lambda: ha.json(HA.format("event", "alert")), why="the bridge online")
        broker.stop()
        ha.wait(
            lambda: served.mqtt_state()["state"] in ("disconnected", "unreachable"),
            why="the bridge to notice",
        )
        mid = served.submit(SPILL)
        served.settle(240)  # the whole watch runs while the broker is away: it is not held up
        assert served.store.get_mission(mid).status.value == "answered"
        ha.wait(lambda: served.mqtt_state()["queued_alerts"] == 1, why="the alert queued")
        state = served.mqtt_state()
        assert state["alerts_sent"] == 0
        assert state["state"] in ("disconnected", "unreachable") and state["last_error"]
        broker.start()
        got = ha.wait(lambda: ha.json(f"{ROOT}/alerts"), timeout_s=60, why="the queued alert")
        assert [a["mission_id"] for a in got] == [mid] and "spill" in got[0]["what"]
        ha.wait(lambda: served.mqtt_state()["alerts_sent"] == 1, why="the broker's acknowledgement")
        assert served.mqtt_state()["queued_alerts"] == 0 and served.mqtt_state()["state"] == "connected"
        # the readings taken while the broker was away went out too (paho's queue), not only the latest
        readings = [e for e in served.store.events(mid, 0, 5000) if e.kind is EventKind.READING]
        sent = [
            r
            for t, *_ in list(ha.messages)
            if t.startswith(f"{ROOT}/readings/")
            for r in ha.json(t)
            if r.get("mission_id") == mid
        ]
        assert len({(r["place"], r["sim_time_s"]) for r in sent}) == len(readings)
    finally:
        served.close()
        ha.close()


def test_a_webhook_that_hangs_then_fails_is_retried_and_never_blocks(
    caplog: pytest.LogCaptureFixture,
) -> None:
    hook = Receiver(fail=2, hang=True)
    notifier = WebhookNotifier(
        hook.url("/hook"), node="n", timeout_s=0.5, first_retry_s=0.05, max_retry_s=0.2
    )
    notifier.start()
    alert = Alert(
        id="m1-7-0",
        mission_id="m1",
        command=SPILL,
        what="chemical spill",
        text="Alert: chemical spill at puddle (2.1, 5.3) m, 404 ppm vs 1 ambient, at t = 110 s.",
        place="puddle",
        room="lab",
        x_m=2.07,
        y_m=5.26,
        value=404.0,
        unit="ppm",
        ambient=0.93,
        event_s=110.0,
        sim_time_s=133.0,
        time="2026-01-01T00:00:00.000Z",
        event_wall_time=0.0,
    )
    try:
        with caplog.at_level("WARNING", logger="flexifly.bridge"):
            notifier.on_alert(alert)  # returns at once: the receiver is still holding the first request
            assert hook.arrived.wait(10) and not hook.answers
            for _ in range(400):  # the hung attempt times out (0.5 s), the next is answered 500, then 200
                if notifier.status()["sent"] == 1:
                    break
                threading.Event().wait(0.05)
        status = notifier.status()
        assert status["sent"] == 1 and status["queued_alerts"] == 0 and status["last_error"] is None
        assert (
            hook.answers == [500, 200]
            and len(hook.bodies) == 3
            and all(b["alert"]["id"] == "m1-7-0" for b in hook.bodies)
        )
        lines = [r.getMessage() for r in caplog.records]
        assert any("did not answer within" in m for m in lines), lines
        assert any("answered 500" in m for m in lines), lines
    finally:
        notifier.stop()
        hook.close()
