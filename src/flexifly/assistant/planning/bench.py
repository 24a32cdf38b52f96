"""``flexifly bench planning``: the rules planner on held-out phrasings of the seed's tasks.

The corpus below was written after the planner and its tests, and is not used to tune it: it measures how the
planner does on wording it has not seen. Each entry: the command and its expected legs as
"task_class:modality:decision" (modality and decision "?" for a leg waiting on a clarification question).
"""

from __future__ import annotations

import time
from pathlib import Path
from typing import Any

from flexifly.assistant.planning.plan import PlanError
from flexifly.assistant.planning.rules import RulesPlanner

HELD_OUT: tuple[tuple[str, str, tuple[str, ...]], ...] = (
    # (seed scenario, command, expected legs)
    ("find phone", "any idea where my phone went?", ("id:camera:present",)),
    ("find phone", "locate my iphone", ("id:camera:present",)),
    ("find phone", "I seem to have lost my mobile phone", ("id:camera:present",)),
    ("find phone", "help me find my cell", ("id:camera:present",)),
    ("find key", "where have my keys gone", ("id:camera:present",)),
    ("find key", "can you spot my keyring anywhere", ("id:camera:present",)),
    ("find key", "I can't remember where I put my house keys", ("id:camera:present",)),
    ("sit - temperature", "I'm freezing, where should I sit?", ("id:temperature:maximum",)),
    ("sit - temperature", "which seat is the warmest right now", ("id:temperature:maximum",)),
    ("sit - temperature", "find me a cool chair, it's too hot", ("id:temperature:minimum",)),
    ("sit - temperature", "where's the coldest spot on the sofa", ("id:temperature:minimum",)),
    ("sit - temperature", "show me the least chilly bench", ("id:temperature:maximum",)),
    ("sit - humidity", "where can I sit where the air is driest", ("id:humidity:minimum",)),
    ("sit - humidity", "most humid seat please", ("id:humidity:maximum",)),
    ("sit - humidity", "a seat that isn't damp", ("id:humidity:minimum",)),
    ("sit - light", "I want to read, where is the brightest chair", ("id:light:maximum",)),
    ("sit - light", "where can I sit in the shade", ("id:light:minimum",)),
    ("sit - light", "somewhere to sit away from the sun", ("id:light:minimum",)),
    ("sit - light", "a well lit place to sit", ("id:light:maximum",)),
    ("sit - vague", "where's the nicest place to sit", ("id:?:?",)),
    ("sit - vague", "which chair would be most comfortable for me", ("id:?:?",)),
    ("faucet", "is my faucet still on", ("state:humidity:above_ambient",)),
    ("faucet", "did someone leave the tap running", ("state:humidity:above_ambient",)),
    ("faucet", "is the kitchen sink leaking", ("state:humidity:above_ambient",)),
    ("stove", "did I forget to turn off the stove", ("state:temperature:above_ambient",)),
    ("stove", "is the oven still hot", ("state:temperature:above_ambient",)),
    ("stove", "are the burners on", ("state:temperature:above_ambient",)),
    ("food", "let me know if my dinner starts to burn", ("surveillance:pm25:above_ambient",)),
    ("food", "watch the pan and tell me if there is smoke", ("surveillance:pm25:above_ambient",)),
    ("food", "alert me when the food burns", ("surveillance:pm25:above_ambient",)),
    ("chemical", "notify me if something spills on the lab bench", ("surveillance:alcohol:above_ambient",)),
    (
        "chemical",
        "keep an eye on my experiment in case a chemical spills",
        ("surveillance:alcohol:above_ambient",),
    ),
    ("chemical", "warn me if the solvent leaks", ("surveillance:alcohol:above_ambient",)),
    ("medicine", "please get me my medication", ("actuation:actuator:deliver_to",)),
    ("medicine", "could you deliver my pills", ("actuation:actuator:deliver_to",)),
    ("medicine", "I need my inhaler", ("actuation:actuator:deliver_to",)),
    (
        "T1 actuate+actuate",
        "fetch my medicine and some crisps",
        ("actuation:actuator:deliver_to", "actuation:actuator:deliver_to"),
    ),
    (
        "T1 actuate+actuate",
        "bring me a snack, then my pills",
        ("actuation:actuator:deliver_to", "actuation:actuator:deliver_to"),
    ),
    (
        "T2 sense+actuate",
        "leave the rat poison wherever it is warmest",
        ("id:temperature:maximum", "actuation:actuator:deliver_to"),
    ),
    (
        "T2 sense+actuate",
        "drop bait in the hottest corner",
        ("id:temperature:maximum", "actuation:actuator:deliver_to"),
    ),
    (
        "T2 sense+actuate",
        "put some poison in the darkest spots",
        ("id:light:minimum", "actuation:actuator:deliver_to"),
    ),
    (
        "T3 sense+sense",
        "where is a bright and humid spot for my plant",
        ("id:light:maximum", "id:humidity:maximum"),
    ),
    (
        "T3 sense+sense",
        "find the dampest, sunniest place for a fern",
        ("id:humidity:maximum", "id:light:maximum"),
    ),
    (
        "T3 sense+sense",
        "a cool place to sit that's out of the sunlight",
        ("id:temperature:minimum", "id:light:minimum"),
    ),
)


def _signature(plan_legs: Any) -> tuple[str, ...]:
    return tuple(
        f"{leg.task_class.value}:{leg.modality.value if leg.modality else '?'}:"
        f"{leg.decision.value if leg.decision else '?'}"
        for leg in plan_legs
    )


def planning(seed: int = 0, quick: bool = False, out: Path | None = None) -> dict[str, Any]:
    """Accuracy (exact legs) and latency of ``rules://`` on :data:`HELD_OUT`; ``seed`` and ``out`` are unused."""
    planner = RulesPlanner()
    corpus = HELD_OUT[::3] if quick else HELD_OUT
    failures: list[dict[str, Any]] = []
    per_scenario: dict[str, list[int]] = {}
    start = time.perf_counter()
    for scenario, command, expected in corpus:
        try:
            got: tuple[str, ...] | str = _signature(planner.plan(command).legs)
        except PlanError as exc:
            got = f"error: {exc}"
        ok = got == expected
        per_scenario.setdefault(scenario, []).append(int(ok))
        if not ok:
            failures.append({"command": command, "expected": list(expected), "got": got})
    elapsed_s = time.perf_counter() - start
    correct = sum(sum(v) for v in per_scenario.values())
    return {
        "planner": "rules://",
        "commands": len(corpus),
        "correct": correct,
        "accuracy": correct / len(corpus),
        "per_scenario_accuracy": {k: sum(v) / len(v) for k, v in per_scenario.items()},
        "mean_latency_ms": 1000.0 * elapsed_s / len(corpus),
        "failures": failures,
    }
