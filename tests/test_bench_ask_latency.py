"""``flexifly bench ask-latency``: the CLI run end to end and the parts, measured in fresh processes (no timing
goal is asserted here: the goal is the benchmark's own ``goal.met``)."""

from __future__ import annotations

from flexifly.bench.ask_latency import COMMAND, run
from flexifly.bench.registry import BENCHES


def test_ask_latency_runs_the_cli_and_times_each_part() -> None:
    assert "ask-latency" in BENCHES
    doc = run(quick=True)
    assert doc["command"] == COMMAND and doc["runs"] == 1
    assert doc["status"] == "answered" and doc["correct"] is True  # the measured ask did its job
    cli, parts = doc["cli"], doc["parts"]
    assert cli["wall_s"] > 0 and cli["cpu_s"] > 0 and len(cli["each"]) == 1
    assert 0 < parts["to_answer_s"] <= parts["ask_s"]  # the answer goes out before the flight home ends
    for key in ("import_s", "startup_s", "picture_s", "import_cpu_s", "startup_cpu_s", "ask_cpu_s"):
        assert parts[key] > 0
    assert doc["goal"]["met"] == (cli["wall_s"] <= doc["goal"]["cli_wall_s_at_most"])
