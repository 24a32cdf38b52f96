"""``flexifly bench ask-latency``: the CLI run end to end, cold and warm, and the parts, measured in fresh processes
(no timing goal is asserted here: the goal is the benchmark's own ``goal.met``)."""

from __future__ import annotations

import os

from flexifly.bench.ask_latency import COMMAND, run
from flexifly.bench.registry import BENCHES, get_text


def test_ask_latency_runs_the_cli_cold_and_warm_and_times_each_part() -> None:
    assert "ask-latency" in BENCHES
    doc = run(quick=True)
    assert doc["command"] == COMMAND and doc["runs"] == 1
    assert doc["status"] == "answered" and doc["correct"] is True  # the measured ask did its job
    assert doc["answer"].startswith("Your phone is")  # the first line the CLI printed: the answer
    for series in ("cold", "warm"):
        s = doc[series]
        assert len(s["each"]) == 1 and s["each"][0]["answer"] == doc["answer"]
        assert (
            0 < s["answer_s"] < s["exit_s"]
        )  # the answer is out before the picture is drawn and the CLI exits
        assert s["cpu_s"] > 0
        assert s["answer_cpu_s"] is None or 0 < s["answer_cpu_s"] <= s["cpu_s"] + 0.05
    parts = doc["parts"]
    assert 0 < parts["to_answer_s"] <= parts["ask_s"]  # the answer goes out before the flight home ends
    for key in ("import_s", "startup_s", "picture_s", "import_cpu_s", "startup_cpu_s", "ask_cpu_s"):
        assert parts[key] > 0
    if "FLEXIFLY_NUMBA" not in os.environ:
        assert doc["numba"] is False  # flexifly ask takes the numpy paths unless told otherwise
    assert doc["goal"]["met"] == (doc["warm"]["answer_s"] <= doc["goal"]["answer_s_at_most"])
    assert doc["goal"]["met_cold"] == (doc["cold"]["answer_s"] <= doc["goal"]["answer_s_at_most"])
    fmt = get_text("ask-latency")
    assert fmt is not None
    shown = fmt(doc)
    assert f"answer {doc['warm']['answer_s']:.2f} s" in shown and "cold (an empty cache folder)" in shown
