"""`flexifly plan`: text and JSON output, answers, pending questions, errors without tracebacks."""

from __future__ import annotations

import json
import subprocess
import sys

import pytest
from typer.testing import CliRunner

from flexifly.cli.main import app

runner = CliRunner()


def run_json(*args: str) -> dict:
    result = runner.invoke(app, ["plan", *args, "--json"])
    assert result.exit_code == 0, result.output
    return json.loads(result.stdout)


def test_plan_json_shape() -> None:
    doc = run_json("where is the warmest place to sit?")
    assert doc["clarify"] is False and doc["question"] is None and doc["options"] == []
    leg = doc["legs"][0]
    assert (leg["task_class"], leg["modality"], leg["decision"]) == ("id", "temperature", "maximum")
    assert {"chair", "sofa"} <= {t["label"] for t in leg["targets"]}


def test_pending_question_in_json_without_answer() -> None:
    doc = run_json("where is the best place to sit?")
    assert doc["clarify"] is True and "best" in doc["question"]
    assert doc["options"][0]["text"] == "warmest" and doc["options"][0]["number"] == 1
    assert doc["legs"][0]["modality"] is None


@pytest.mark.parametrize(("answer", "modality"), [("2", "temperature"), ("brightest", "light")])
def test_answers(answer: str, modality: str) -> None:
    doc = run_json("where is the best place to sit?", "--answer", answer)
    assert doc["clarify"] is False and doc["legs"][0]["modality"] == modality


def test_text_output_multi_leg() -> None:
    result = runner.invoke(app, ["plan", "put poison in the warmest area"])
    assert result.exit_code == 0
    assert "temperature · maximum" in result.stdout and "payload poison" in result.stdout
    assert "to the result of leg 1" in result.stdout


def test_prompts_on_a_terminal(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr("flexifly.cli.plan._interactive", lambda: True)
    result = runner.invoke(app, ["plan", "where is a nice spot to sit?"], input="banana\ndriest\n")
    assert result.exit_code == 0, result.output
    assert "humidity · minimum" in result.stdout
    assert "names no criterion" in result.stderr  # the bad answer was explained, then asked again


@pytest.mark.parametrize(
    ("args", "needle"),
    [
        (["plan", ""], "empty"),
        (["plan", "where is the best place to sit", "--answer", "42"], "no option 42"),
        (["plan", "where is my phone", "--llm", "foo://x"], "unknown planner scheme"),
    ],
)
def test_errors_are_one_line(args: list[str], needle: str) -> None:
    proc = subprocess.run(
        [sys.executable, "-c", "from flexifly.cli.main import main; main()", *args],
        capture_output=True,
        text=True,
        timeout=60,
    )
    assert proc.returncode != 0
    assert needle in proc.stderr and "Traceback" not in proc.stderr
    assert len(proc.stderr.strip().splitlines()) == 1


def test_a_question_about_the_system_has_no_plan() -> None:
    doc = run_json("how much battery is left?")
    assert doc == {"command": "how much battery is left?", "system_question": "battery", "legs": []}
    text = runner.invoke(app, ["plan", "what sensors do you have?"])
    assert text.exit_code == 0 and "asks about the system (modules)" in text.stdout
