"""One sentence per stored event, for people: the CLI's progress lines and the web page's timeline (``EventOut.text``).

Values are rounded to what their unit means (0.1 °C, 1 % RH, 1 lux, 1 µg/m³, 1 ppm; positions to 0.1 m, durations to
0.1 s), places are named by their label and position (``chair at (3.5, 5.7) m``), lists are counted or named in
full. Unknown kinds or fields fall back to the kind's name, never to a dict dump.
"""

from __future__ import annotations

import contextlib
import math
from collections.abc import Callable
from typing import Any

from flexifly.store.base import Event, EventKind

#: decimals worth showing per unit: the sensors' resolution is finer, their accuracy is not (SHT3x ±0.2 °C, ±2 % RH;
#: BH1750 ±20 %; PMS5003 ±10 µg/m³; SCD4x ±50 ppm; MQ-3 a few ppm)
UNIT_DECIMALS = {"°C": 1, "% RH": 0, "lux": 0, "µg/m³": 0, "ppm": 0}
TASK_VERBS = {"id": "find", "state": "check", "surveillance": "watch", "actuation": "deliver"}


def value_text(value: Any, unit: str) -> str:
    """``25.5 °C``, ``404 ppm``; a value below 10 in a 0-decimal unit keeps one decimal (``0.9 ppm``)."""
    if not isinstance(value, int | float) or isinstance(value, bool) or not math.isfinite(value):
        return f"? {unit}".strip()
    nd = UNIT_DECIMALS.get(unit, 2)
    if nd == 0 and abs(value) < 10:
        nd = 1
    return f"{value:.{nd}f} {unit}".strip()


def place_text(target: Any, x_m: Any = None, y_m: Any = None) -> str:
    """A reading or drone target (``chair@3.48,5.74``, ``ambient``) as words."""
    label, _, where = (target if isinstance(target, str) else "").partition("@")
    if label == "ambient":
        return "the ambient reference point"
    xs, _, ys = where.partition(",")
    with contextlib.suppress(ValueError):  # no position in the id: the caller's, if any
        x_m, y_m = float(xs), float(ys)
    if _num(x_m) and _num(y_m):
        return f"{label or 'a point'} at ({x_m:.1f}, {y_m:.1f}) m"
    return label or "a point"


def _num(v: Any) -> bool:
    return isinstance(v, int | float) and not isinstance(v, bool) and math.isfinite(v)


def _names(items: list[str], most: int = 4) -> str:
    if len(items) <= most:
        return ", ".join(items)
    return ", ".join(items[:most]) + f" and {len(items) - most} more"


def _plural(n: int, word: str) -> str:
    return f"{n} {word}{'' if n == 1 else 's'}"


def _command(d: dict[str, Any]) -> str:
    if "answer" in d and "command" not in d:
        return f"You answered: {d['answer']}"
    if d.get("answers"):  # the page test and people look for these words
        answers = ", ".join(map(str, d["answers"]))
        return f"Planned again with your answers: {d.get('command', '')} (answers: {answers})"
    return f"Command: {d.get('command', '')}"


def _plan(d: dict[str, Any]) -> str:
    legs = [leg for leg in d.get("legs") or [] if isinstance(leg, dict)]

    def leg_text(leg: dict[str, Any]) -> str:
        verb = TASK_VERBS.get(str(leg.get("task_class")), str(leg.get("task_class", "")))
        what = [str(x) for x in (leg.get("payload"), leg.get("modality")) if x]
        targets = [str(t.get("label")) for t in leg.get("targets") or [] if isinstance(t, dict)]
        return " ".join([verb, *what]) + (f" ({_names(targets)})" if targets else "")

    text = "Plan: " + ("; then ".join(leg_text(leg) for leg in legs) if legs else "nothing to do")
    return text + (" — it needs a clarification" if d.get("clarify") else "")


def option_line(option: dict[str, Any]) -> str:
    """A clarification option as every surface shows it (CLI, page, MQTT): ``2. chair 3 (x 1.6 m, y 2.8 m)``."""
    return f"{option.get('number')}. {option.get('text')}"


def _question(d: dict[str, Any]) -> str:
    options = [o for o in d.get("options") or [] if isinstance(o, dict)]
    listed = "; ".join(option_line(o) for o in options)
    return f"Asked: {d.get('text', '')}" + (f" ({listed})" if listed else "")


def _perception(d: dict[str, Any]) -> str:
    cands = [c for c in d.get("candidates") or [] if isinstance(c, dict)]
    targets = [str(t) for t in d.get("targets") or []]
    n_regions = len(d.get("regions") or [])
    looked = f"Looked for {_names(targets)}" if targets else "Looked"
    where = f" in {_plural(n_regions, 'crop')}" if n_regions else ""
    found = _names([place_text(c.get("label"), c.get("x_m"), c.get("y_m")) for c in cands], 3)
    return f"{looked}{where}: " + (
        f"{_plural(len(cands), 'candidate')} ({found})" if cands else "nothing found"
    )


def _mission_planned(d: dict[str, Any]) -> str:
    stages = [s for s in d.get("stages") or [] if isinstance(s, dict)]
    stops = sum(len(s.get("targets") or []) for s in stages)
    modules = [str(s.get("module")) for s in stages if s.get("module")]
    text = f"Flight planned: {_plural(stops, 'stop')}"
    if modules:
        text += f" with the {' then '.join(modules)} module{'s' if len(modules) > 1 else ''}"
    if _num(d.get("estimated_s")):
        text += f", about {d['estimated_s']:.0f} s"
    return text


def _drone(d: dict[str, Any]) -> str:
    if isinstance(d.get("target"), str) and d["target"]:
        return f"Reached {place_text(d['target'], d.get('x_m'), d.get('y_m'))}"
    if _num(d.get("x_m")) and _num(d.get("y_m")):
        return f"Drone at ({d['x_m']:.1f}, {d['y_m']:.1f}) m"
    return "Drone update"


def _swap(d: dict[str, Any]) -> str:
    module = d.get("attached") or d.get("module") or d.get("to")
    took = f" in {d['duration_s']:.1f} s" if _num(d.get("duration_s")) else ""
    if d.get("ok") is False:
        return f"Could not fit the {module or 'next'} module{took}"
    if not module:
        return f"Took the module off{took}"
    return f"Fitted the {module} module{took}" + (" (ahead of the flight)" if d.get("ahead") else "")


def _reading(d: dict[str, Any]) -> str:
    place = place_text(d.get("target") or d.get("label"))
    quantity = str(d.get("quantity", "")).replace("pm25", "PM2.5").replace("co2", "CO2")
    return f"{place[0].upper()}{place[1:]}: {quantity} {value_text(d.get('value'), str(d.get('unit', '')))}".replace(
        ":  ", ": "
    )


def _answer(d: dict[str, Any]) -> str:
    if d.get("status") == "needs_clarification":
        return f"Waiting for your answer: {d.get('answer', '')}".rstrip(": ")
    prefix = {"failed": "Failed: ", "cancelled": ""}.get(str(d.get("status")), "")
    unseen = d.get("unseen")
    if isinstance(unseen, int) and not isinstance(unseen, bool) and unseen > 0:
        prefix = f"Answered without {_plural(unseen, 'model look')} (a model failed): "
    text = prefix + str(d.get("answer") or d.get("status") or "answered")
    return text + (" (the drone flies back now)" if d.get("returning") else "")


def _waiting(d: dict[str, Any]) -> str:
    """``waiting for the model at ollama://host/llava (12 s of 60 s)``, with the try when it is not the first."""
    text = f"Waiting for the model at {d.get('model') or 'the model server'}"
    if _num(d.get("waited_s")) and _num(d.get("limit_s")):
        waited = f"{d['waited_s']:.1f}" if d["waited_s"] < 1 else f"{d['waited_s']:.0f}"  # (0.5 s, not 0 s)
        text += f" ({waited} s of {d['limit_s']:.0f} s"
        attempt, attempts = d.get("attempt"), d.get("attempts")
        if isinstance(attempt, int) and isinstance(attempts, int) and attempt > 1:
            text += f", try {attempt} of {attempts}"
        text += ")"
    return text


def _status(d: dict[str, Any]) -> str:
    status = str(d.get("status", ""))
    if _num(d.get("return_s")):
        return f"The drone is back on the station, {d['return_s']:.1f} s after the answer ({status})"
    words = {
        "cancelled": "Mission cancelled",
        "interrupted": "Mission interrupted (the server stopped while it ran)",
        "answered": "Mission answered",
        "failed": "Mission failed",
    }
    return words.get(status, f"Mission {status}".strip())


_BY_KIND: dict[EventKind, Callable[[dict[str, Any]], str]] = {
    EventKind.COMMAND: _command,
    EventKind.PLAN: _plan,
    EventKind.QUESTION: _question,
    EventKind.PERCEPTION: _perception,
    EventKind.MISSION_PLANNED: _mission_planned,
    EventKind.DRONE: _drone,
    EventKind.SWAP: _swap,
    EventKind.READING: _reading,
    EventKind.IMAGE: lambda d: f"Stored image {d.get('name') or d.get('label') or ''}".rstrip(),
    EventKind.ANSWER: _answer,
    EventKind.ERROR: lambda d: f"Error: {d.get('error') or d.get('message') or 'unknown'}",
    EventKind.STATUS: _status,
    EventKind.WAITING: _waiting,
}


def narrate(event: Event) -> str:
    """The event as one sentence (see the module doc); never raises on odd data, falls back to the kind."""
    try:
        return _BY_KIND[event.kind](event.data or {})
    except (KeyError, TypeError, ValueError, AttributeError):
        return event.kind.value.replace("_", " ").capitalize()
