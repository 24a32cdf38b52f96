"""``flexifly bench ask-latency``: how long ``flexifly ask "where is my phone?"`` takes on the simulator, end to end.

What "answer" means: the CLI prints the answer (its first line of standard output, flushed) before it draws the
mission picture; ``answer_s`` is the wall time from spawning the process until that line arrives, ``exit_s`` until
the process has exited (the picture written). The goal (issue 25) is the answer within :data:`GOAL_S`.

Cold and warm, measured separately, each in fresh processes so that start-up is counted as a user pays it:

- ``cold``: each run with its own empty FlexiFly cache folder (``FLEXIFLY_CACHE_DIR``), as the first ask on a
  machine: the simulator renders every ceiling camera's room layer and writes it (:mod:`flexifly.diskcache`). The
  operating system's file cache is warm all the same (the package's files were read by the runs before; the
  benchmark cannot empty it), so a really first run after a boot is slower by the disk reads;
- ``warm``: the runs after one that filled a cache folder, as every later ask on that machine.

Then the parts, in a probe process that does what the CLI does (warm cache, the same numba choice as the CLI:
``flexifly ask`` takes the numpy paths unless ``FLEXIFLY_NUMBA`` is set), timing each step: ``import_s`` (the
assistant's modules), ``startup_s`` (``Session``: the staged world, the simulated cameras, drone and station),
``ask_s`` (``Session.ask``: planning, perception, mission, answer and the flight home), of which ``to_answer_s``
(until the answer event went out; the drone flies home after it), ``model_time_s`` (the simulated models' own
timing), and ``picture_s`` (the mission picture the CLI writes); the same parts' CPU seconds (``*_cpu_s``), which a
loaded machine does not inflate as much as wall time.

Each is repeated ``runs`` times (3; ``--quick``: 1) and the median reported. The benchmark never reads or writes the
user's own cache folder (it uses temporary ones).
"""

from __future__ import annotations

import json
import os
import statistics
import subprocess
import sys
import tempfile
import threading
import time
from pathlib import Path
from typing import IO, Any

from flexifly.errors import FlexiFlyError

COMMAND = "where is my phone?"
GOAL_S = 2.0  # issue 25: the answer within 2 s of wall time on this machine
RUNS = 3

_PROBE = """
import json, os, sys, time
if "FLEXIFLY_NUMBA" not in os.environ:  # as flexifly ask (flexifly.cli.main.ONE_SHOT)
    os.environ["FLEXIFLY_NUMBA"] = "0"
t0 = time.perf_counter(); c0 = time.process_time()
from flexifly.sim.session import open_session
from flexifly.store.base import EventKind
import flexifly.accel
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
    "numba": flexifly.accel.HAVE_NUMBA,
}))
"""


def _child_cpu_s() -> float:
    import resource

    r = resource.getrusage(resource.RUSAGE_CHILDREN)
    return r.ru_utime + r.ru_stime


def _cli_run(folder: Path, seed: int, cache: Path) -> dict[str, Any]:
    """One ``flexifly ask`` subprocess in ``folder`` with FlexiFly's cache in ``cache``: wall seconds from spawn
    until the answer's first line is on its standard output (``answer_s``) and until it exits (``exit_s``), its CPU
    seconds, and that line."""
    cmd = [
        sys.executable,
        "-m",
        "flexifly.cli.main",
        "ask",
        COMMAND,
        *(["--seed", str(seed)] if seed else []),
    ]
    env = {**_env(), "FLEXIFLY_CACHE_DIR": str(cache)}
    env.pop("FLEXIFLY_DISK_CACHE", None)
    answer: list[tuple[float, str, float | None]] = []
    with tempfile.TemporaryFile("w+") as err:
        c0, t0 = _child_cpu_s(), time.perf_counter()
        proc = subprocess.Popen(cmd, cwd=folder, stdout=subprocess.PIPE, stderr=err, text=True, env=env)
        reader = threading.Thread(target=_read_lines, args=(proc.stdout, t0, proc.pid, answer), daemon=True)
        reader.start()
        rc = proc.wait()
        wall = time.perf_counter() - t0
        cpu = _child_cpu_s() - c0
        reader.join()
        err.seek(0)
        stderr = err.read()
    if rc != 0:
        raise FlexiFlyError(f"flexifly ask failed (exit {rc}): {stderr.strip()[-300:]}")
    if not answer:
        raise FlexiFlyError("flexifly ask printed no answer on its standard output")
    at, text, answer_cpu = answer[0]
    return {"answer_s": at, "exit_s": wall, "answer_cpu_s": answer_cpu, "cpu_s": cpu, "answer": text}


def _read_lines(
    stream: IO[str] | None, t0: float, pid: int, answer: list[tuple[float, str, float | None]]
) -> None:
    """Read the child's standard output to its end, noting when its first non-empty line (the answer) arrived and
    the child's CPU seconds by then."""
    if stream is None:
        return
    for line in stream:
        if line.strip() and not answer:
            answer.append((time.perf_counter() - t0, line.strip(), _cpu_of(pid)))


def _cpu_of(pid: int) -> float | None:
    """CPU seconds (user + system) process ``pid`` has used so far, from ``/proc`` (None where there is none)."""
    try:
        fields = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()
        return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")
    except (OSError, ValueError, IndexError):
        return None


def _probe_run(folder: Path, seed: int, cache: Path) -> dict[str, Any]:
    """The parts, timed inside one fresh process (FlexiFly's cache in ``cache``)."""
    proc = subprocess.run(
        [sys.executable, "-c", _PROBE, COMMAND, str(seed)],
        cwd=folder,
        capture_output=True,
        text=True,
        env={**_env(), "FLEXIFLY_CACHE_DIR": str(cache)},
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


def _series(rows: list[dict[str, Any]]) -> dict[str, Any]:
    return {
        "answer_s": _median(rows, "answer_s"),
        "exit_s": _median(rows, "exit_s"),
        "answer_cpu_s": _median(rows, "answer_cpu_s")
        if all(r["answer_cpu_s"] is not None for r in rows)
        else None,
        "cpu_s": _median(rows, "cpu_s"),
        "each": [{k: (round(v, 3) if isinstance(v, float) else v) for k, v in r.items()} for r in rows],
    }


def run(seed: int = 0, quick: bool = False, out: Path | None = None) -> dict[str, Any]:
    """The document: the CLI's time to answer and to exit, cold and warm (medians over the runs, each run listed),
    and the parts; ``seed``: the simulated trial's (``flexifly ask --seed``)."""
    runs = 1 if quick else RUNS
    with tempfile.TemporaryDirectory(prefix="flexifly-ask-latency-") as tmp:
        folder = Path(tmp)
        cold = [_cli_run(folder, seed, folder / f"cold-cache-{i}") for i in range(runs)]
        warm_cache = folder / "cold-cache-0"  # filled by the first cold run
        warm = [_cli_run(folder, seed, warm_cache) for _ in range(runs)]
        probes = [_probe_run(folder, seed, warm_cache) for _ in range(runs)]
    parts = {
        k: _median(probes, k)
        for k in (
            *("import_s", "startup_s", "ask_s", "to_answer_s", "model_time_s", "picture_s", "probe_cpu_s"),
            *("import_cpu_s", "startup_cpu_s", "ask_cpu_s", "picture_cpu_s"),
        )
    }
    answers = {r["answer"] for r in cold + warm}
    if len(answers) != 1:
        raise FlexiFlyError(f"the cold and warm runs gave different answers: {sorted(answers)}")
    doc: dict[str, Any] = {
        "command": COMMAND,
        "runs": runs,
        "answer": answers.pop(),
        "answer_means": "answer_s: wall seconds from spawning `flexifly ask` until its first line of standard output "
        "(the answer, printed before the mission picture is drawn); answer_cpu_s: the CPU seconds it had used by then; "
        "exit_s: wall seconds until it exited (the picture written); cpu_s: its CPU seconds in all",
        "cold": _series(cold),
        "warm": _series(warm),
        "numba": probes[-1]["numba"],
        "parts": parts,
        "status": probes[-1]["status"],
        "correct": probes[-1]["correct"],
        "goal": {
            "answer_s_at_most": GOAL_S,
            "met": _median(warm, "answer_s") <= GOAL_S,
            "met_cold": _median(cold, "answer_s") <= GOAL_S,
        },
    }
    if out is not None:
        out.mkdir(parents=True, exist_ok=True)
        (out / "ask_latency.json").write_text(json.dumps(doc, indent=2))
        doc["outputs"] = {"json": str(out / "ask_latency.json")}
    return doc


def text(doc: dict[str, Any]) -> str:
    """The document for people: the answer's and the exit's time, cold and warm, the parts and the goal."""

    def series(s: dict[str, Any]) -> str:
        cpu = f" ({s['answer_cpu_s']:.2f} s CPU)" if s.get("answer_cpu_s") is not None else ""
        return f"answer {s['answer_s']:.2f} s{cpu}, exit {s['exit_s']:.2f} s ({s['cpu_s']:.2f} s CPU)"

    p, g = doc["parts"], doc["goal"]
    lines = [
        f'flexifly ask "{doc["command"]}": median of {doc["runs"]}, wall seconds from spawn (the answer: the first '
        "line the CLI prints, before it draws the picture)",
        f"  cold (an empty cache folder): {series(doc['cold'])}",
        f"  warm (the runs after):        {series(doc['warm'])}",
        f"  parts (warm, CPU s): import {p['import_cpu_s']:.2f}, session {p['startup_cpu_s']:.2f}, "
        f"ask {p['ask_cpu_s']:.2f}, picture {p['picture_cpu_s']:.2f}; numba {'on' if doc['numba'] else 'off'}",
        f"  goal: the answer within {g['answer_s_at_most']:.1f} s: warm {'met' if g['met'] else 'not met'}, "
        f"cold {'met' if g['met_cold'] else 'not met'}",
    ]
    return "\n".join(lines)
