"""The benchmarks ``flexifly bench NAME`` knows, by name -> "module:function".

Each function takes keyword options (``seed: int``, ``quick: bool``, ``out: Path | None``) and returns a JSON-able dict.
Imported lazily so one benchmark's heavy dependencies never slow another.
"""

from __future__ import annotations

import importlib
from collections.abc import Callable
from typing import Any

from flexifly.errors import ConfigError

BENCHES: dict[str, str] = {
    "fields": "flexifly.bench.world:fields_speed",
    "perception-calibration": "flexifly.bench.perception_calibration:calibrate",
    "perception-audit": "flexifly.bench.perception_audit:run",
    "drone": "flexifly.bench.drone:run",
    "drone-speed": "flexifly.bench.drone:speed",
    "arck-speed": "flexifly.bench.vision:arck_speed",
    "regions": "flexifly.bench.vision:regions",
    "localization": "flexifly.bench.cameras:localization",
    "planning": "flexifly.assistant.planning.bench:planning",
    "tasks": "flexifly.bench.tasks:run",
    "segmentation-sim": "flexifly.bench.segmentation_sim:run",
    "render-speed": "flexifly.bench.render_speed:speed",
    "segment-speed": "flexifly.bench.vision:segment_speed",
    "fuzz": "flexifly.cli.fuzz:run",
    "soak": "flexifly.bench.soak:run",
    "ask-latency": "flexifly.bench.ask_latency:run",
}

#: benchmarks whose document has its own text for people ("module:function" taking the document, returning text);
#: the others are printed by the command line's generic summary
TEXTS: dict[str, str] = {
    "tasks": "flexifly.bench.report:results_markdown",
    "ask-latency": "flexifly.bench.ask_latency:text",
}


def get_bench(name: str) -> Callable[..., dict[str, Any]]:
    """The benchmark function registered as ``name``."""
    target = BENCHES.get(name)
    if target is None:
        raise ConfigError(f"unknown benchmark '{name}'; known: {', '.join(sorted(BENCHES))}")
    module_name, _, attr = target.partition(":")
    return getattr(importlib.import_module(module_name), attr)


def get_text(name: str) -> Callable[[dict[str, Any]], str] | None:
    """The function that writes benchmark ``name``'s document as text, when it has one."""
    target = TEXTS.get(name)
    if target is None:
        return None
    module_name, _, attr = target.partition(":")
    return getattr(importlib.import_module(module_name), attr)
