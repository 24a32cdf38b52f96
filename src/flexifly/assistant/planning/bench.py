"""``flexifly bench planning``: planners scored on phrasings written for the benchmark.

The corpus (``data/bench_phrasings.yaml``, 300+ commands) was written before the planner was tuned on it and is kept
apart from the tests' examples. Each class alternates a dev half (looked at while improving the planner) and a
held-out half (only scored). Its held-out half's misses were fixed in a later session, so a second set
(``data/bench_phrasings_heldout2.yaml``, split ``held-out2``, with a made-up floor plan for the names of a person's
own space) was written before the next change and is only scored. Every further ``data/bench_phrasings_*.yaml`` is
a split of its own, named by the file (``heldout3`` -> ``held-out3``, ``dev3`` -> ``dev3``: a development set,
looked at while improving the planner), each planned with its own ``_floor``; each split is reported on its own.
Scored with and without the learned embedding stage (``rules://?embeddings=off``); an entry is right
when the plan's legs ("task_class:modality:decision"), its first question's kind, the target or payload it names,
or a refusal (a plain one-line answer saying what FlexiFly can do) are all as written down.
"""

from __future__ import annotations

import time
from collections.abc import Sequence
from dataclasses import dataclass
from functools import cache
from importlib import resources
from pathlib import Path
from typing import Any

import yaml

from flexifly.assistant.planning import create_planner
from flexifly.assistant.planning.places import FloorItem
from flexifly.assistant.planning.plan import PlanError, TaskClass, TaskPlan
from flexifly.assistant.planning.rules import RulesPlanner
from flexifly.errors import FlexiFlyError
from flexifly.progress import track

#: words of which a refusal must name at least one: what FlexiFly can do instead
CAN_DO_WORDS = ("find", "check", "watch", "deliver", "sense", "measure", "look")


@dataclass(frozen=True)
class Phrasing:
    """One benchmark command and the plan expected for it."""

    group: str
    command: str
    split: str  # "dev" / "held-out" (the first file's halves), else the file's own ("held-out2", "dev3", ...)
    legs: tuple[str, ...] = ()
    ask: str | None = None
    target: str | None = None
    payload: str | None = None
    refuse: bool = False
    tags: tuple[str, ...] = ()
    floor: bool = False  # planned with the file's floor plan (:func:`floor_plan`)
    source: str = ""  # the corpus file it is from (whose ``_floor`` it is planned with)


#: the first corpus file: its classes alternate dev and held-out entries
FIRST_FILE = "data/bench_phrasings.yaml"
#: the group whose entries are planned with the floor plan (names from the person's own space)
FLOOR_GROUP = "floor"


def split_of(name: str) -> str | None:
    """The split a corpus file's entries are scored as: None for the first file (alternating dev / held-out),
    else from its name: ``bench_phrasings_heldout3.yaml`` -> "held-out3", ``bench_phrasings_dev3.yaml`` ->
    "dev3"."""
    stem = Path(name).name.removesuffix(".yaml")
    if stem == "bench_phrasings":
        return None
    tail = stem.removeprefix("bench_phrasings_")
    return "held-out" + tail.removeprefix("heldout") if tail.startswith("heldout") else tail


def corpus_files() -> tuple[str, ...]:
    """Every ``data/bench_phrasings*.yaml`` of the package, the first file first: a new set (a held-out set
    written by someone else, a development set) is scored as its own split by being there."""
    data = resources.files("flexifly.assistant.planning").joinpath("data")
    names = sorted(
        f"data/{f.name}"
        for f in data.iterdir()
        if f.name.startswith("bench_phrasings") and f.name.endswith(".yaml")
    )
    return tuple(sorted(names, key=lambda n: n != FIRST_FILE))


def _load(name: str) -> dict[str, Any]:
    text = resources.files("flexifly.assistant.planning").joinpath(name).read_text("utf-8")
    loaded: dict[str, Any] = yaml.safe_load(text)
    return loaded


@cache
def floor_plan(source: str | None = None) -> tuple[FloorItem, ...]:
    """The made-up floor plan (``_floor``) of corpus file ``source`` that its ``floor`` group is planned with
    (each file's own: one set's items must not change another's answers); None: every file's items."""
    names = corpus_files() if source is None else (source,)
    return tuple(
        FloorItem(str(e["id"]), str(e["kind"]), float(e["x"]), float(e["y"]))
        for name in names
        for e in _load(name).get("_floor", ())
    )


@cache
def corpus() -> tuple[Phrasing, ...]:
    """The benchmark's phrasings: the first file's classes split alternately into dev and held-out, the second
    file's all ``held-out2``."""
    out: list[Phrasing] = []
    for name in corpus_files():
        for group, entries in _load(name).items():
            if group.startswith("_"):
                continue
            out.extend(_phrasing(group, i, e, split_of(name), name) for i, e in enumerate(entries))
    return tuple(out)


def _phrasing(group: str, i: int, e: dict[str, Any], split: str | None, source: str = "") -> Phrasing:
    return Phrasing(
        group=group,
        command=e["c"] * int(e.get("repeat", 1)),
        split=split or ("dev" if i % 2 == 0 else "held-out"),
        legs=tuple(e.get("legs", ())),
        ask=e.get("ask"),
        target=e.get("target"),
        payload=e.get("payload"),
        refuse=bool(e.get("refuse", False)),
        tags=tuple(e.get("tags", ())),
        floor=group == FLOOR_GROUP,
        source=source,
    )


def signature(plan: TaskPlan) -> tuple[str, ...]:
    """ "task_class:modality:decision" per leg, "?" for a field waiting on a question."""
    return tuple(
        f"{leg.task_class.value}:{leg.modality.value if leg.modality else '?'}:"
        f"{leg.decision.value if leg.decision else '?'}"
        for leg in plan.legs
    )


def score(p: Phrasing, plan: TaskPlan | None, error: str | None) -> tuple[bool, str]:
    """Whether the outcome is the one expected, and what it was (for the failure list)."""
    if error is not None:
        one_line = "\n" not in error and 0 < len(error) <= 600
        says_what = any(w in error.lower() for w in CAN_DO_WORDS)
        return p.refuse and one_line and says_what, f"refused: {error[:200]}"
    if plan is None:
        return False, "no plan and no answer"
    got = signature(plan)
    shown = " ".join(got) + (f" ask={plan.question.kind}" if plan.question else "")
    if p.refuse or got != p.legs:
        return False, shown
    if p.ask is not None and (plan.question is None or plan.question.kind != p.ask):
        return False, shown
    if p.ask is None and plan.question is not None:
        return False, shown
    if p.target is not None and plan.legs and p.target not in {t.label for t in plan.legs[0].targets}:
        return False, f"{shown} targets={[t.label for t in plan.legs[0].targets]}"
    if p.payload is not None:
        act = next((leg for leg in plan.legs if leg.task_class is TaskClass.ACTUATION), None)
        if act is None or act.payload != p.payload:
            return False, f"{shown} payload={act.payload if act else None}"
    return True, shown


def run_planner(address: str, phrasings: Sequence[Phrasing]) -> dict[str, Any]:
    """Plan every phrasing with the planner at ``address``: accuracy per class, tag and split, time per command."""
    planner = create_planner(address)
    if isinstance(planner, RulesPlanner):
        planner.warm_up()  # the model and its examples' vectors: loaded once per process, before timing
    planner.plan("where is my phone?")  # load once (a model, if any) before timing
    floored = {
        s: create_planner(address, floor=floor_plan(s)) for s in {p.source for p in phrasings if p.floor}
    }
    rows: list[tuple[Phrasing, bool, str]] = []
    times_s: list[float] = []
    cpu_start = time.process_time()
    for p in track(phrasings, f"bench planning: {address}"):
        plan: TaskPlan | None = None
        error: str | None = None
        start = time.perf_counter()
        try:
            plan = (floored[p.source] if p.floor else planner).plan(p.command)
        except (PlanError, FlexiFlyError) as exc:
            error = str(exc)
        times_s.append(time.perf_counter() - start)
        ok, got = score(p, plan, error)
        rows.append((p, ok, got))
    cpu_s = time.process_time() - cpu_start

    def rate(sel: list[tuple[Phrasing, bool, str]]) -> dict[str, Any]:
        right = sum(ok for _, ok, _ in sel)
        return {"commands": len(sel), "correct": right, "accuracy": right / len(sel) if sel else None}

    groups = sorted({p.group for p in phrasings})
    splits = list(dict.fromkeys(p.split for p in phrasings))
    tags = sorted({t for p in phrasings for t in p.tags})
    ordered = sorted(times_s)
    return {
        "planner": planner.address,
        **rate(rows),
        "dev": rate([r for r in rows if r[0].split == "dev"]),
        "held_out": rate([r for r in rows if r[0].split == "held-out"]),
        "held_out2": rate([r for r in rows if r[0].split == "held-out2"]),
        "per_class": {g: rate([r for r in rows if r[0].group == g]) for g in groups},
        "per_class_held_out": {
            g: rate([r for r in rows if r[0].group == g and r[0].split == "held-out"]) for g in groups
        },
        "per_class_held_out2": {
            g: rate([r for r in rows if r[0].group == g and r[0].split == "held-out2"]) for g in groups
        },
        # every split on its own (the first file's halves, each further file: held-out sets, development sets)
        "splits": {s: rate([r for r in rows if r[0].split == s]) for s in splits},
        "per_class_by_split": {
            s: {g: rate([r for r in rows if r[0].group == g and r[0].split == s]) for g in groups}
            for s in splits
            if s not in ("dev", "held-out")
        },
        "per_tag": {t: rate([r for r in rows if t in r[0].tags]) for t in tags},
        "mean_ms_per_command": 1000.0 * sum(times_s) / len(times_s),
        "p95_ms_per_command": 1000.0 * ordered[int(0.95 * (len(ordered) - 1))],
        # CPU time of this process: what a command costs, less what other processes on a shared machine take
        "cpu_ms_per_command": 1000.0 * cpu_s / len(times_s),
        "failures": [
            {
                "class": p.group,
                "split": p.split,
                "command": p.command[:120],
                "expected": _expected(p),
                "got": got,
            }
            for p, ok, got in rows
            if not ok
        ],
    }


def _expected(p: Phrasing) -> str:
    if p.refuse:
        return "refuse"
    extra = [f"ask={p.ask}"] if p.ask else []
    extra += [f"target={p.target}"] if p.target else []
    extra += [f"payload={p.payload}"] if p.payload else []
    return " ".join([*p.legs, *extra])


def planning(
    seed: int = 0, quick: bool = False, out: Path | None = None, planners: Sequence[str] | None = None
) -> dict[str, Any]:
    """Accuracy and time per command of the rules planner with the embedding stage (when the ``embeddings``
    extra is installed) and without it, on :func:`corpus` (every third phrasing with ``quick``); ``planners``
    scores other addresses instead (an LLM planner at a test server). ``seed`` and ``out`` are unused."""
    from flexifly.assistant.planning.embedding import embeddings_available

    phrasings = corpus()[::3] if quick else corpus()
    if planners is None:
        planners = ["rules://?embeddings=off"] + (
            ["rules://?embeddings=on"] if embeddings_available() else []
        )
    results = [run_planner(a, phrasings) for a in planners]
    return {
        "commands": len(phrasings),
        "classes": sorted({p.group for p in phrasings}),
        "embeddings_installed": embeddings_available(),
        "planners": results,
    }
