"""Events as sentences (``flexifly.store.narrate``): the words of ``flexifly ask``'s progress and the web timeline,
on the events of a real mission on the simulator and on the cases the issue names."""

from __future__ import annotations

import re

import pytest

from flexifly.sim.session import open_session
from flexifly.store import open_store
from flexifly.store.base import Event, EventKind
from flexifly.store.narrate import narrate, value_text


def _e(kind: EventKind, **data: object) -> Event:
    return Event("m1", kind, dict(data), 12.0)


@pytest.mark.parametrize(
    ("event", "text"),
    [
        (
            _e(EventKind.SWAP, ok=True, attached="temperature", duration_s=4.329999999999998),
            "Fitted the temperature module in 4.3 s",
        ),
        (
            _e(
                EventKind.READING, target="chair2@3.48,5.74", quantity="temperature", value=25.4999, unit="°C"
            ),
            "Chair2 at (3.5, 5.7) m: temperature 25.5 °C",
        ),
        (
            _e(EventKind.READING, target="ambient", quantity="alcohol", value=0.9256941231549329, unit="ppm"),
            "The ambient reference point: alcohol 0.9 ppm",
        ),
        (
            _e(EventKind.READING, target="desk@1,2", quantity="pm25", value=35.6, unit="µg/m³"),
            "Desk at (1.0, 2.0) m: PM2.5 36 µg/m³",
        ),
        (
            _e(EventKind.SWAP, ok=False, attached=None, duration_s=20.04),
            "Could not fit the next module in 20.0 s",
        ),
        (
            _e(EventKind.DRONE, target="puddle@2.07,5.26", x_m=2.0783457968584655, y_m=5.264316355468963),
            "Reached puddle at (2.1, 5.3) m",
        ),
        (_e(EventKind.COMMAND, answer="2", answers=["2"]), "You answered: 2"),
        (
            _e(
                EventKind.QUESTION,
                text="Which one?",
                options=[{"number": 1, "text": "the desk"}, {"number": 2, "text": "the sofa"}],
            ),
            "Asked: Which one? (1. the desk; 2. the sofa)",
        ),
        (
            _e(EventKind.STATUS, status="answered", return_s=20.2345),
            "The drone is back on the station, 20.2 s after the answer (answered)",
        ),
        (_e(EventKind.STATUS, status="interrupted"), "Mission interrupted (the server stopped while it ran)"),
        (
            _e(
                EventKind.MISSION_PLANNED,
                stages=[{"module": "alcohol", "targets": [[1, 2], [3, 4]]}],
                estimated_s=61.7,
            ),
            "Flight planned: 2 stops with the alcohol module, about 62 s",
        ),
        (
            _e(
                EventKind.PLAN,
                legs=[{"task_class": "surveillance", "modality": "alcohol", "targets": []}],
                clarify=False,
            ),
            "Plan: watch alcohol",
        ),
        (
            _e(EventKind.DRONE, target=["not", "a", "string"]),
            "Drone update",
        ),  # odd data: the kind, not a traceback
    ],
)
def test_sentences(event: Event, text: str) -> None:
    assert narrate(event) == text


def test_values_keep_the_units_meaningful_digits() -> None:
    assert value_text(21.04999, "°C") == "21.0 °C" and value_text(47.6, "% RH") == "48 % RH"
    assert value_text(412.3, "ppm") == "412 ppm" and value_text(3.21, "lux") == "3.2 lux"
    assert value_text(float("nan"), "°C") == "? °C"


def test_a_real_missions_events_read_as_sentences() -> None:
    from flexifly.web.schemas import EventOut

    store = open_store("sqlite:///:memory:")
    session = open_session(scenario="office", seed=4, store=store)
    try:
        session.ask("where is the warmest place to sit?")
    finally:
        session.close()
    events = store.events(None, 0, 5000)
    kinds = {e.kind for e in events}
    assert {EventKind.READING, EventKind.SWAP, EventKind.DRONE, EventKind.PERCEPTION} <= kinds
    for e in events:
        line = narrate(e)
        assert EventOut.of(e).text == line  # the web timeline shows the same words
        assert not re.search(r"\d\.\d{3,}", line), line  # no float with more digits than its unit means
        assert "=" not in line and "{" not in line and "..." not in line and "[" not in line, line
        assert line[0].isupper() or line[0] == '"', line


def test_a_wait_for_a_model_and_a_degraded_answer_are_sentences() -> None:
    wait = {
        "model": "ollama://host:11434/llava",
        "waited_s": 12.2,
        "limit_s": 60.0,
        "attempt": 1,
        "attempts": 3,
    }
    assert (
        narrate(Event("m", EventKind.WAITING, wait))
        == "Waiting for the model at ollama://host:11434/llava (12 s of 60 s)"
    )
    again = narrate(Event("m", EventKind.WAITING, {**wait, "attempt": 2}))
    assert again.endswith("(12 s of 60 s, try 2 of 3)")
    assert (
        narrate(Event("m", EventKind.WAITING, {"model": "x", "waited_s": "soon"}))
        == "Waiting for the model at x"
    )
    answer = narrate(Event("m", EventKind.ANSWER, {"status": "answered", "answer": "22.3 °C.", "unseen": 3}))
    assert answer == "Answered without 3 model looks (a model failed): 22.3 °C."
