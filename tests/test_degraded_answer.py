"""A vision model that fails or is slow mid-command, against a local HTTP server speaking Ollama's format (issue 24):
the answer says what could not be seen and why, sensor readings still answer, a find says it could not confirm,
no traceback; a slow model is reported while the command waits (``flexifly ask``'s progress, the web timeline)."""

from __future__ import annotations

import json
import subprocess
import sys
import time
from collections.abc import Callable, Iterator
from pathlib import Path

import pytest

from flexifly.assistant.session import DeploymentConfig
from flexifly.sim.session import open_session
from flexifly.store.base import Event, EventKind
from flexifly.store.narrate import narrate
from wire import Request, WireServer, encode, ollama_chat

pytest.importorskip("ollama")


def ollama_reply(present: bool) -> bytes:
    return encode(
        ollama_chat(json.dumps({"present": present, "objects": [], "description": "A floor."}), "llava")
    )


class FakeOllama(WireServer):
    """``/api/chat`` answered by ``reply(call number) -> (status, body bytes, delay s)``."""

    def __init__(self, reply: Callable[[int], tuple[int, bytes, float]]) -> None:
        def answer(request: Request) -> tuple[int, bytes]:
            status, body, delay_s = reply(request.n)
            time.sleep(delay_s)
            return status, body

        super().__init__(answer)
        self.address = f"ollama://127.0.0.1:{self.port}/llava"


@pytest.fixture()
def serve() -> Iterator[Callable[[Callable[[int], tuple[int, bytes, float]]], FakeOllama]]:
    made: list[FakeOllama] = []

    def start(reply: Callable[[int], tuple[int, bytes, float]]) -> FakeOllama:
        made.append(FakeOllama(reply))
        return made[-1]

    yield start
    for s in made:
        s.close()


ERROR = json.dumps({"error": "CUDA out of memory"}).encode()


def test_a_dead_vlm_still_answers_a_sensing_task(serve: Callable) -> None:
    """Every call 500: the seats come from the floor plan and the readings answer; the answer names what the model
    could not look at (a server error, then 'not asked' once the model counts as down)."""
    server = serve(lambda n: (500, ERROR, 0.0))
    vlm = f"{server.address}?timeout=5&attempts=2&backoff=0"
    session = open_session(config=DeploymentConfig(vlm=vlm), seed=4)
    result = session.ask("where is the warmest place to sit?")
    assert result.status == "answered", result.answer
    assert "°C" in result.answer and result.locations, result.answer
    assert "Not everything could be seen" in result.answer and server.address in result.answer
    whys = {u.why for u in result.degraded}
    assert whys == {"server error", "not asked"}, whys
    assert server.hits == 2 * 3, "three failures (two tries each), then the model is not asked again"
    failed = [u for u in result.degraded if u.why == "server error"]
    assert all(u.what.startswith("ceiling-camera crop ") and " m)" in u.what for u in failed), failed
    assert all("500" in u.detail and "\n" not in u.detail for u in failed)


def test_a_find_with_a_flaky_vlm_says_it_could_not_confirm(serve: Callable) -> None:
    """Calls fail in turn with a 503 and a malformed body; the others say 'not there'. The find cannot confirm
    anything and says so (with the reasons), instead of failing the command."""
    replies = [(503, ERROR, 0.0), (200, b"<html>bad gateway</html>", 0.0), (200, ollama_reply(False), 0.0)]
    server = serve(lambda n: replies[n % 3])
    session = open_session(config=DeploymentConfig(vlm=f"{server.address}?timeout=5&attempts=1&backoff=0"))
    result = session.ask("where is my phone?")
    assert result.status == "answered", result.answer
    assert result.model_calls > 0 and result.error is None
    assert not result.locations
    assert "I could not confirm that" in result.answer and "your phone may be where" in result.answer
    whys = {u.why for u in result.degraded}
    assert {"server error", "malformed reply"} <= whys, whys
    assert any(u.what.startswith("the close-up at ") for u in result.degraded), [
        u.what for u in result.degraded
    ]


def test_a_slow_vlm_is_reported_while_the_command_waits(serve: Callable) -> None:
    """The first call takes 2 s; with progress=0.5 the command reports the wait as events, narrated as 'Waiting for
    the model at ollama://... (N s of 10 s)'."""
    server = serve(lambda n: (200, ollama_reply(False), 2.0 if n == 0 else 0.0))
    vlm = f"{server.address}?timeout=10&progress=0.5"
    session = open_session(config=DeploymentConfig(vlm=vlm))
    seen: list[Event] = []
    result = session.ask("where is my phone?", on_event=seen.append)
    assert result.status == "answered" and not result.degraded
    waits = [e for e in seen if e.kind is EventKind.WAITING]
    assert waits, [e.kind for e in seen]
    assert waits[0].data["model"] == server.address and waits[0].data["limit_s"] == 10.0
    text = narrate(waits[0])
    assert text.startswith(f"Waiting for the model at {server.address} (") and text.endswith(" s of 10 s)"), (
        text
    )


def test_ask_prints_the_wait_and_the_degraded_answer(serve: Callable, tmp_path: Path) -> None:
    """`flexifly ask` as a user runs it: the progress line while the model is slow, then the degraded answer,
    exit 0, no traceback."""
    server = serve(lambda n: (200, ollama_reply(False), 1.5) if n == 0 else (503, ERROR, 0.0))
    vlm = f"{server.address}?timeout=10&attempts=1&progress=0.5"
    run = subprocess.run(
        [
            sys.executable,
            "-m",
            "flexifly.cli.main",
            "ask",
            "where is my phone?",
            "--vlm",
            vlm,
            "--out",
            "m.png",
        ],
        capture_output=True,
        text=True,
        cwd=tmp_path,
        timeout=300,
        check=False,
    )
    assert run.returncode == 0, run.stderr[-2000:]
    assert "Traceback" not in run.stderr
    assert f"Waiting for the model at {server.address} (" in run.stderr
    assert "I could not confirm that" in run.stdout and "server error" in run.stdout


def test_the_web_timeline_narrates_the_wait(serve: Callable, tmp_path: Path) -> None:
    """Through the API: the mission's events include the wait, with its sentence (what the page shows)."""
    pytest.importorskip("fastapi")
    from fastapi.testclient import TestClient

    from flexifly.store import open_store
    from flexifly.web.app import create_app

    server = serve(lambda n: (200, ollama_reply(False), 1.5 if n == 0 else 0.0))
    store = open_store(f"sqlite:///{tmp_path / 'f.db'}")
    session = open_session(
        store=store, config=DeploymentConfig(vlm=f"{server.address}?timeout=10&progress=0.5")
    )
    app = create_app(session, store)
    _, token = app.state.tokens.create("test")
    client = TestClient(app, base_url="http://localhost", headers={"Authorization": f"Bearer {token}"})
    r = client.post("/api/commands", json={"command": "where is my phone?"})
    assert r.status_code == 202, r.text
    mid = r.json()["mission_id"]
    assert app.state.runner.wait_idle(120)
    events = client.get(f"/api/missions/{mid}/events").json()["events"]
    waits = [e for e in events if e["kind"] == "waiting"]
    assert waits and waits[0]["text"].startswith(f"Waiting for the model at {server.address} ("), events
    assert client.get(f"/api/missions/{mid}").json()["status"] == "answered"


def test_plan_reports_a_slow_planner(serve: Callable, tmp_path: Path) -> None:
    """`flexifly plan` with a language model that takes 1.5 s: the wait is printed while it lasts (the reply is
    not a plan, so it then ends with one line, no traceback)."""
    server = serve(lambda n: (200, ollama_reply(False), 1.5))
    llm = f"ollama://127.0.0.1:{server.port}/llama3.1:8b?timeout=10&attempts=1&progress=0.5"
    run = subprocess.run(
        [sys.executable, "-m", "flexifly.cli.main", "plan", "where is my phone?", "--llm", llm],
        capture_output=True,
        text=True,
        cwd=tmp_path,
        timeout=300,
        check=False,
    )
    assert f"Waiting for the model at ollama://127.0.0.1:{server.port}/llama3.1:8b (" in run.stderr, (
        run.stderr
    )
    assert "Traceback" not in run.stderr


def test_locate_says_what_it_could_not_see(serve: Callable, tmp_path: Path) -> None:
    """`flexifly locate`: one failed crop is listed in `unseen`; a model that answers nothing is an error line."""

    def locate(server: FakeOllama) -> subprocess.CompletedProcess[str]:
        vlm = f"{server.address}?attempts=1"
        cmd = [sys.executable, "-m", "flexifly.cli.main", "locate", "phone", "--vlm", vlm, "--json"]
        return subprocess.run(cmd, capture_output=True, text=True, cwd=tmp_path, timeout=300, check=False)

    some = locate(serve(lambda n: (503, ERROR, 0.0) if n == 1 else (200, ollama_reply(False), 0.0)))
    assert some.returncode == 0, some.stderr[-1000:]
    unseen = json.loads(some.stdout)["unseen"]
    assert [(u["why"], u["what"].startswith("ceiling-camera crop 2 of ")) for u in unseen] == [
        ("server error", True)
    ]
    none = locate(serve(lambda n: (503, ERROR, 0.0)))
    assert none.returncode != 0 and "Traceback" not in none.stderr
    assert "nothing could be seen: the vision-language model at" in none.stderr


class _DownDetector:
    """A detector server that is down: every call fails as the wire layer reports it (no detector backend speaks
    HTTP yet, so this stands in for one)."""

    name = "http://127.0.0.1:9/detector"

    def detect(self, image: object, phrases: object, labels: object = None) -> object:
        from flexifly.models.wire import Failure, ModelCallError

        raise ModelCallError(f"cannot reach {self.name} (connection refused)", Failure.UNREACHABLE)


def test_a_failing_detector_names_the_crops_the_vlm_said_yes_for() -> None:
    """The simulated VLM answers, the detector fails: each failed call is named by the crop it was about (a crop
    the VLM said yes for), and after three the detector is not asked again."""
    from flexifly.assistant.degraded import TolerantDetector
    from flexifly.assistant.perception import Perception
    from flexifly.sim.space import SimSpace
    from flexifly.world.generator import make_find_trial

    trial = make_find_trial("phone", 3, "office")
    space = SimSpace.build(trial.world, 3)
    perception = Perception(space.plan, space.cameras, sim=space.sim, seed=3)
    perception.detector = TolerantDetector(_DownDetector(), perception.blind)  # type: ignore[arg-type]
    snap = perception.snapshot()
    survey = perception.survey(snap, ["phone", "desk", "chair"], "arck")
    failed = perception.blind.log
    assert failed, "the VLM said yes for no crop: nothing was asked of the detector"
    assert {u.role for u in failed} == {"detector"}
    assert [u.why for u in failed[:3]] == ["unreachable"] * len(failed[:3])
    assert all(u.why == "not asked" for u in failed[3:])
    assert all(u.what.startswith("ceiling-camera crop ") for u in failed), [u.what for u in failed]
    assert not any(p.from_detector for p in survey.places)


def test_a_vlm_that_times_out_is_named_as_a_timeout(serve: Callable) -> None:
    """Every reply comes after the 1 s timeout: three timeouts, then the model is not asked again; readings answer."""
    server = serve(lambda n: (200, ollama_reply(False), 1.5))
    session = open_session(config=DeploymentConfig(vlm=f"{server.address}?timeout=1&attempts=1"), seed=4)
    result = session.ask("where is the warmest place to sit?")
    assert result.status == "answered" and "°C" in result.answer, result.answer
    assert [u.why for u in result.degraded[:3]] == ["timeout"] * 3, result.degraded[:3]
    assert "failed 3 times (timeout)" in result.answer


def test_a_find_whose_box_checks_fail_says_so_instead_of_not_confirmed(serve: Callable) -> None:
    """Every VLM call fails (500): the close-ups' detector boxes could not be checked. The answer says that (they
    may be the phone), not that a second look did not confirm them (issue 23's wording bug)."""
    server = serve(lambda n: (500, ERROR, 0.0))
    session = open_session(config=DeploymentConfig(vlm=f"{server.address}?timeout=5&attempts=1&backoff=0"))
    result = session.ask("where is my phone?")
    assert result.status == "answered", result.answer
    assert not result.locations
    assert "that could not be checked: the vision-language model failed to answer" in result.answer, (
        result.answer
    )
    assert "did not confirm (something that looks like" not in result.answer, result.answer


def test_boxes_the_vlm_refused_get_a_second_closer_look(serve: Callable) -> None:
    """A VLM that answers every question "no" (a working model that never agrees): the search finds nothing, so each
    detector box it refused is looked at again in a second, lower close-up centred on it (issue 23), at most
    SECOND_LOOKS of them, and the answer says so; nothing is confirmed."""
    from flexifly.assistant.tasks.find import SECOND_LOOKS

    server = serve(lambda n: (200, ollama_reply(False), 0.0))
    session = open_session(config=DeploymentConfig(vlm=f"{server.address}?timeout=5&attempts=1&backoff=0"))
    result = session.ask("where is my phone?")
    assert result.status == "answered", result.answer
    assert not result.locations and not result.degraded
    evidence = [c for leg in result.legs for c in leg.candidates]
    again = [c for c in evidence if c.source == "second look"]
    assert 1 <= len(again) <= SECOND_LOOKS, result.answer
    assert all(not c.verdict for c in evidence)
    assert f"looked again at {len(again)} refused box" in result.answer, result.answer
    assert "did not confirm (something that looks like a phone" in result.answer
    plan = session.space.plan
    tops = [f.top_m for f in plan.furniture]
    # each second look's spot lies on a surface of the floor plan (the refused box's), checked like any close-up
    assert all(any(abs(c.z_m - t) < 1e-6 for t in tops) for c in again), [c.z_m for c in again]
