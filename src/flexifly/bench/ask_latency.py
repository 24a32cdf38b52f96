"""``flexifly bench ask-latency``: how long ``flexifly ask "where is my phone?"`` takes on the simulator, end to end.

Two measurements, each in fresh processes so that start-up is counted as a user pays it (the operating system's file
cache is warm after the first run, as on a machine that has run FlexiFly before):

- the full CLI: ``flexifly ask "where is my phone?"`` run as a subprocess in a scratch folder (it writes its
  ``mission.png`` there), timed from spawn to exit (wall clock), with its CPU time (user + system, from the child's
  resource usage);
- the parts, in one probe process that does what the CLI does, timing each step: ``import_s`` (the assistant's
  modules), ``startup_s`` (``Session``: the staged world, the simulated cameras, drone and station), ``ask_s``
  (``Session.ask``: planning, perception, mission, answer and the flight home), of which ``to_answer_s`` (until the
  answer event went out; the drone flies home after it), ``model_time_s`` (the simulated models' own timing), and
  ``picture_s`` (the mission picture the CLI writes); the same parts' CPU seconds (``*_cpu_s``), which a loaded
  machine does not inflate as it does wall time.

Each is repeated ``runs`` times (3; ``--quick``: 1) and the median reported. Goal (issue 25): the CLI's median wall
time at most :data:`GOAL_S`. The machine's load changes wall times; the CPU times say what the code costs.
"""

from __future__ import annotations

import json
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

from flexifly.errors import FlexiFlyError

COMMAND = "where is my phone?"
GOAL_S = 2.0  # issue 25: the answer within 2 s of wall time on this machine
RUNS = 3

_PROBE = """
import json, sys, time
t0 = time.perf_counter(); c0 = time.process_time()
from flexifly.sim.session import open_session
from flexifly.store.base import EventKind
t1 = time.perf_counter(); c1 = time.process_time()
session = open_session(scenario="office", seed=int(sys.argv[2]))
t2 = time.perf_counter(); c2 = time.process_time()
answered = []
def on_event(e):
    if e.kind is EventKind.ANSWER and not answered:
        answered.append(time.perf_counter())
result = session.ask(sys.argv[1], [], system="flexifly", on_event=on_event)
t3 = time.perf_counter(); c3 = time.process_time()
png = session.render_plan_png(result.mission_id, caption=True)
t4 = time.perf_counter(); c4 = time.process_time()
session.close()
print(json.dumps({
    "import_s": t1 - t0, "startup_s": t2 - t1, "ask_s": t3 - t2,
    "to_answer_s": (answered[0] if answered else t3) - t2, "model_time_s": result.model_time_s,
    "picture_s": t4 - t3, "probe_cpu_s": time.process_time() - c0, "import_cpu_s": c1 - c0,
    "startup_cpu_s": c2 - c1, "ask_cpu_s": c3 - c2, "picture_cpu_s": c4 - c3, "status": result.status,
    "correct": bool(result.ground_truth and result.ground_truth.get("correct")), "picture_bytes": len(png),
}))
"""


def _child_cpu_s() -> float:
    import resource

    r = resource.getrusage(resource.RUSAGE_CHILDREN)
    return r.ru_utime + r.ru_stime


def _cli_run(folder: Path, seed: int) -> dict[str, float]:
    """One ``flexifly ask`` subprocess in ``folder``: wall seconds from spawn to exit and its CPU seconds."""
    cmd = [
        sys.executable,
        "-m",
        "flexifly.cli.main",
        "ask",
        COMMAND,
        *(["--seed", str(seed)] if seed else []),
    ]
    c0, t0 = _child_cpu_s(), time.perf_counter()
    proc = subprocess.run(cmd, cwd=folder, capture_output=True, text=True, env=_env())
    wall, cpu = time.perf_counter() - t0, _child_cpu_s() - c0
    if proc.returncode != 0:
        raise FlexiFlyError(f"flexifly ask failed (exit {proc.returncode}): {proc.stderr.strip()[-300:]}")
    return {"wall_s": wall, "cpu_s": cpu}


def _probe_run(folder: Path, seed: int) -> dict[str, Any]:
    """The parts, timed inside one fresh process."""
    proc = subprocess.run(
        [sys.executable, "-c", _PROBE, COMMAND, str(seed)],
        cwd=folder,
        capture_output=True,
        text=True,
        env=_env(),
    )
    if proc.returncode != 0:
        raise FlexiFlyError(f"the ask-latency probe failed: {proc.stderr.strip()[-300:]}")
    parts: dict[str, Any] = json.loads(proc.stdout.strip().splitlines()[-1])
    return parts


def _env() -> dict[str, str]:
    env = dict(os.environ)
    env.setdefault("PYTHONHASHSEED", "0")
    return env


def _median(rows: list[dict[str, Any]], key: str) -> float:
    return round(statistics.median(float(r[key]) for r in rows), 3)


def run(seed: int = 0, quick: bool = False, out: Path | None = None) -> dict[str, Any]:
    """The document: the CLI's wall and CPU seconds, and the parts (medians over the runs, each run listed);
    ``seed``: the simulated trial's (``flexifly ask --seed``)."""
    runs = 1 if quick else RUNS
    with tempfile.TemporaryDirectory(prefix="flexifly-ask-latency-") as tmp:
        folder = Path(tmp)
        cli = [_cli_run(folder, seed) for _ in range(runs)]
        probes = [_probe_run(folder, seed) for _ in range(runs)]
    parts = {
        k: _median(probes, k)
        for k in (
            *("import_s", "startup_s", "ask_s", "to_answer_s", "model_time_s", "picture_s", "probe_cpu_s"),
            *("import_cpu_s", "startup_cpu_s", "ask_cpu_s", "picture_cpu_s"),
        )
    }
    wall = _median(cli, "wall_s")
    doc: dict[str, Any] = {
        "command": COMMAND,
        "runs": runs,
        "cli": {"wall_s": wall, "cpu_s": _median(cli, "cpu_s"), "each": cli},
        "parts": parts,
        "status": probes[-1]["status"],
        "correct": probes[-1]["correct"],
        "goal": {"cli_wall_s_at_most": GOAL_S, "met": wall <= GOAL_S},
    }
    if out is not None:
        out.mkdir(parents=True, exist_ok=True)
        (out / "ask_latency.json").write_text(json.dumps(doc, indent=2))
        doc["outputs"] = {"json": str(out / "ask_latency.json")}
    return doc
