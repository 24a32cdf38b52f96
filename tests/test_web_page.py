"""The page in real headless Chromium (Debian's /usr/bin/chromium, driven over the DevTools protocol): type a command,
answer the clarification by clicking, watch the drone move, see the answer; screenshots at laptop and phone width.
Skipped when Chromium is not installed. Set FLEXIFLY_SCREENSHOTS=DIR to keep the screenshots."""

from __future__ import annotations

import base64
import json
import os
import re
import shutil
import socket
import subprocess
import tempfile
import threading
import time
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import httpx
import pytest
import yaml

CHROMIUM = Path("/usr/bin/chromium")
if not CHROMIUM.exists():
    pytest.skip("headless Chromium (/usr/bin/chromium) is not installed", allow_module_level=True)
pytest.importorskip("fastapi")
uvicorn = pytest.importorskip("uvicorn")
ws_client = pytest.importorskip("websockets.sync.client")

from flexifly.sim.session import open_session  # noqa: E402
from flexifly.store import open_store  # noqa: E402
from flexifly.web.app import create_app  # noqa: E402
from flexifly.world import load_scenario  # noqa: E402

FLAGS = [
    "--headless",
    "--no-sandbox",
    "--disable-gpu",
    "--disable-quic",
    "--no-first-run",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
    "--remote-debugging-port=0",
    "--remote-allow-origins=http://127.0.0.1",
]


class Browser:
    """A headless Chromium page over the DevTools protocol (what Playwright does, without the dependency)."""

    def __init__(self, width: int, height: int) -> None:
        self.profile = tempfile.mkdtemp(prefix="ffy-chromium-")
        self.proc = subprocess.Popen(
            [
                str(CHROMIUM),
                *FLAGS,
                f"--user-data-dir={self.profile}",
                f"--window-size={width},{height}",
                "about:blank",
            ],
            stdout=subprocess.DEVNULL,
            stderr=subprocess.PIPE,
            text=True,
        )
        url = None
        deadline = time.time() + 30
        while url is None and time.time() < deadline:
            line = self.proc.stderr.readline() if self.proc.stderr else ""
            m = re.search(r"DevTools listening on (ws://\S+)", line)
            url = m.group(1) if m else None
            if not line and self.proc.poll() is not None:
                break
        if url is None:
            self.close()
            pytest.fail("chromium did not start")
        port = re.search(r":(\d+)/", url).group(1)  # type: ignore[union-attr]
        page = next(p for p in httpx.get(f"http://127.0.0.1:{port}/json/list").json() if p["type"] == "page")
        self._conn = ws_client.connect(
            page["webSocketDebuggerUrl"], max_size=2**26, origin="http://127.0.0.1"
        )
        self.ws = self._conn.__enter__()
        self._id = 0
        self.call("Page.enable")
        self.call(
            "Emulation.setDeviceMetricsOverride",
            width=width,
            height=height,
            deviceScaleFactor=1,
            mobile=width < 600,
        )

    def call(self, method: str, **params: Any) -> dict[str, Any]:
        self._id += 1
        self.ws.send(json.dumps({"id": self._id, "method": method, "params": params}))
        while True:
            msg = json.loads(self.ws.recv(timeout=30))
            if msg.get("id") == self._id:
                if "error" in msg:
                    raise RuntimeError(f"{method}: {msg['error']}")
                return msg.get("result", {})

    def js(self, expr: str) -> Any:
        r = self.call("Runtime.evaluate", expression=expr, returnByValue=True, awaitPromise=True)
        if "exceptionDetails" in r:
            raise RuntimeError(r["exceptionDetails"].get("text", "script error"))
        return r["result"].get("value")

    def wait(self, expr: str, timeout_s: float = 30.0) -> Any:
        deadline = time.time() + timeout_s
        while time.time() < deadline:
            try:
                value = self.js(expr)
            except RuntimeError:  # the page is still loading (elements not there yet)
                value = None
            if value:
                return value
            time.sleep(0.05)
        raise AssertionError(f"timed out waiting for: {expr}")

    def screenshot(self, path: Path) -> bytes:
        data = base64.b64decode(self.call("Page.captureScreenshot", format="png")["data"])
        path.write_bytes(data)
        return data

    def close(self) -> None:
        if getattr(self, "_conn", None) is not None:
            self._conn.__exit__(None, None, None)
        self.proc.terminate()
        self.proc.wait(10)
        shutil.rmtree(self.profile, ignore_errors=True)


@pytest.fixture(scope="module")
def server(tmp_path_factory: pytest.TempPathFactory) -> Iterator[tuple[str, str]]:
    db = tmp_path_factory.mktemp("page") / "flexifly.db"
    store = open_store(f"sqlite:///{db}")
    # the office with two people waving, so that a delivery has two fitting spots to choose from
    office = load_scenario("office").model_dump(mode="json")
    office["people"] += [
        {"id": "dana", "at": [4.6, 4.6], "posture": "waving"},
        {"id": "eli", "at": [8.4, 3.2], "posture": "waving"},
    ]
    space = tmp_path_factory.mktemp("space") / "two_wavers.yaml"
    space.write_text(yaml.safe_dump(office))
    app = create_app(open_session(scenario=str(space), seed=0, store=store, stage=False), store)
    _, token = app.state.tokens.create("browser")
    sock = socket.socket()
    sock.bind(("127.0.0.1", 0))
    port = sock.getsockname()[1]
    srv = uvicorn.Server(uvicorn.Config(app, log_level="warning"))
    thread = threading.Thread(target=srv.run, kwargs={"sockets": [sock]}, daemon=True)
    thread.start()
    base = f"http://127.0.0.1:{port}"
    deadline = time.time() + 20
    while time.time() < deadline:
        try:
            if httpx.get(base + "/api/health", timeout=1).status_code == 200:
                break
        except httpx.TransportError:
            time.sleep(0.1)
    yield base, token
    srv.should_exit = True
    thread.join(10)
    app.state.runner.wait_idle(30)


def _shots() -> Path:
    out = os.environ.get("FLEXIFLY_SCREENSHOTS")
    if out:
        Path(out).mkdir(parents=True, exist_ok=True)
        return Path(out)
    return Path(tempfile.mkdtemp(prefix="ffy-shots-"))


def test_page_command_clarify_fly_answer(server: tuple[str, str]) -> None:
    base, token = server
    shots = _shots()
    b = Browser(1280, 900)
    try:
        b.call("Page.navigate", url=f"{base}/#token={token}")
        b.wait("document.getElementById('plan').complete && document.getElementById('plan').naturalWidth > 0")
        assert b.js("location.hash") == ""  # the token left the address bar
        b.js(
            "document.getElementById('command').value = 'where is the best place to sit?';"
            "document.getElementById('send').click(); true"
        )
        b.wait("!document.getElementById('clarify').hidden")
        n_options = b.js("document.querySelectorAll('#clarify-options button').length")
        assert n_options >= 2
        b.screenshot(shots / "web-clarify.png")
        b.js("document.querySelector('#clarify-options button').click(); true")
        # watch the drone move: its marker on the map changes place while the mission runs
        first = b.wait(
            "(d => d && d.getAttribute('cx') + ',' + d.getAttribute('cy'))(document.getElementById('drone-dot'))"
        )
        b.wait(
            "(d => d && d.getAttribute('cx') + ',' + d.getAttribute('cy') !== "
            + json.dumps(first)
            + ")(document.getElementById('drone-dot'))"
        )
        b.wait("document.getElementById('m-status').textContent === 'answered'", timeout_s=60)
        b.wait(
            "!document.getElementById('answer').hidden && document.getElementById('answer-text').textContent"
        )
        assert b.js("document.querySelectorAll('#timeline li').length") >= 4
        # the readings' labels on the map are placed clear of each other (neighbouring seats' labels overlapped);
        # the map draws them as the readings' events arrive, which may be after the status says answered
        b.wait("document.querySelectorAll('#overlay text.label').length >= 4", timeout_s=30)
        overlaps = b.js(
            "(() => { const bs = [...document.querySelectorAll('#overlay text.label')].map(t => t.getBBox());"
            " let n = 0; for (let i = 0; i < bs.length; i++) for (let j = i + 1; j < bs.length; j++) {"
            " const a = bs[i], c = bs[j];"
            " if (a.x < c.x + c.width && c.x < a.x + a.width && a.y < c.y + c.height && c.y < a.y + a.height) n++; }"
            " return [bs.length, n]; })()"
        )
        assert overlaps[0] >= 4 and overlaps[1] == 0, overlaps
        # every candidate in the evidence names its place: labels repeat ("chair"), positions do not
        rows = b.js("[...document.querySelectorAll('#evidence .ev')].map(r => r.textContent)")
        assert rows and all(re.search(r" at \(-?\d+\.\d, -?\d+\.\d\) m", r) for r in rows), rows
        # each row says what it is (a drone reading, settled or left early), not "score 0.50 — camera" on every row
        assert all("score" not in r and "— camera" not in r for r in rows), rows
        assert all(re.search(r"drone reading ~?\d+\.\d °C", r) for r in rows), rows
        assert any(re.search(r"chair \d\b", r) for r in rows), rows  # seats named as the answer names them
        # the charts name places, not reading ids ("chair@8.80,4.65"); the plan under the overlay carries no marks,
        # so the map prints each temperature once (on the overlay)
        chart_text = b.js("[...document.querySelectorAll('#charts .t')].map(t => t.textContent).join('|')")
        assert "@" not in chart_text and chart_text, chart_text
        assert "mission_id" not in b.js("document.getElementById('plan').src")
        labels = b.js("[...document.querySelectorAll('#overlay text.label')].map(t => t.textContent)")
        assert len(labels) == len(set(labels)) and all(re.search(r"\d °C$", t) for t in labels), labels
        assert b.js("document.querySelectorAll('#charts canvas').length") >= 1
        assert b.js("document.querySelectorAll('#history li').length") >= 1
        b.wait(
            "document.getElementById('plan').complete"
        )  # the plan with the answer (set with the answer text)
        png = b.screenshot(shots / "web-laptop.png")
        assert png[:4] == b"\x89PNG" and len(png) > 20_000
        # a delivery with several fitting spots: the spots are numbered on the map; click one
        b.js(
            "document.getElementById('command').value = 'bring me my medicine';"
            "document.getElementById('send').click(); true"
        )
        # wait until the dialog shows the new question (the previous one's options may still be on screen)
        spots = b.wait(
            "(() => { const s = document.querySelectorAll('#overlay .spot').length;"
            " const o = document.querySelectorAll('#clarify-options button').length;"
            " return s >= 2 && s === o ? s : 0; })()"
        )
        assert spots >= 2
        b.screenshot(shots / "web-delivery.png")
        b.js(
            "document.querySelector('#overlay .spot[data-option=\"1\"]')"
            ".dispatchEvent(new MouseEvent('click', {bubbles: true})); true"
        )
        b.wait(
            "[...document.querySelectorAll('#timeline li')].some(li => li.textContent.includes('You answered: 1'))"
        )
        b.wait(  # the command run again with the answer says so on the timeline
            "[...document.querySelectorAll('#timeline li')].some(li =>"
            " li.textContent.includes('Planned again with your answers: bring me my medicine'))"
        )
    finally:
        b.close()
    phone = Browser(390, 1400)
    try:
        phone.call("Page.navigate", url=f"{base}/")
        phone.wait(
            "document.querySelectorAll('#history li').length > 0 && document.getElementById('plan').naturalWidth > 0"
        )
        width = phone.js("document.documentElement.scrollWidth")
        wide = phone.js(
            "[...document.querySelectorAll('body *')].filter(e => e.getBoundingClientRect().right > 391)"
            ".slice(0, 5).map(e => e.tagName + '#' + e.id + '.' + e.className).join(' ')"
        )
        assert width <= 390, f"the page scrolls sideways on a phone ({width} px): {wide}"
        phone.wait("document.getElementById('answer-text').textContent")
        phone.screenshot(shots / "web-phone.png")
    finally:
        phone.close()
