"""Questions about the system itself ("how much battery is left?", "what sensors do you have?", "where is the
drone?", "what can you do?"), answered from the drone's and the station's live state without flying.

They are recognised before planning, whatever the planner: the space's cameras and drone cannot find "the
battery" of the drone, and a search for it would fly every surface. A thing that merely shares a word ("where is
the AA battery?", "find my sensor kit") stays a search.
"""

from __future__ import annotations

from collections.abc import Collection, Iterable, Sequence
from dataclasses import dataclass
from enum import StrEnum

from flexifly.assistant.planning.plan import Modality
from flexifly.assistant.planning.text import normalise
from flexifly.assistant.result import SystemState
from flexifly.drone.modules import ModuleKind, get_module
from flexifly.drone.station.base import SlotContent
from flexifly.errors import ConfigError


class Topic(StrEnum):
    """What a question about the system asks."""

    BATTERY = "battery"  # charge and flight time left
    MODULES = "modules"  # the module fitted, the rack, what they let the drone do
    DRONE = "drone"  # where the drone is and what it is doing
    CAPABILITIES = "capabilities"  # what a person can ask
    GREETING = "greeting"  # "hello": a hello and what a person can ask
    THANKS = "thanks"  # "thank you": you're welcome


_SEARCH_VERBS = frozenset(
    {"where", "find", "locate", "look", "bring", "fetch", "get", "search", "give", "take"}
)
_SELF = frozenset({"you", "your", "drone", "drones", "system", "flexifly", "yourself"})
_BATTERY_WORDS = frozenset({"battery", "batteries", "charge", "charged", "charging"})
_BATTERY_ASKS = frozenset(
    {"level", "left", "remaining", "charge", "charged", "charging", "percent", "percentage", "status", "life",
     "low", "full", "much", "state", "empty", "flat", "at"}
)  # fmt: skip
_MODULE_WORDS = frozenset(
    {"module", "modules", "sensor", "sensors", "payload", "payloads", "rack", "slot", "slots"}
)
_MODULE_ASKS = frozenset(
    {"what", "which", "list", "show", "have", "available", "attached", "fitted", "loaded", "installed", "carry",
     "carrying", "equipped", "mounted", "on", "in", "has", "got"}
)  # fmt: skip
_DRONE_ASKS = frozenset({"status", "doing", "busy", "flying", "ready", "state", "docked", "charging", "now"})
#: words of a reading: "what's the humidity sensor reading?" is a measurement, not a question about the rack
_READING_WORDS = frozenset(
    {"temperature", "humidity", "light", "co2", "pm25", "air", "alcohol", "reading", "readings", "read", "measure",
     "say", "show", "value"}
)  # fmt: skip
_POLITE = frozenset({"please", "hey", "hi", "ok", "okay", "so", "and", "tell", "me", "can", "could", "would"})


_GREETINGS = frozenset(
    {"hello", "hi", "hey", "hiya", "howdy", "good", "morning", "afternoon", "evening", "there"}
)
_THANKS = frozenset(
    {"thanks", "thank", "you", "cheers", "ta", "great", "ok", "okay", "perfect", "so", "much", "a", "lot"}
)


def topic_of(command: str) -> Topic | None:
    """The system topic ``command`` asks about, or None when it is a task for the space."""
    words = [w for w in normalise(command).split() if w not in (".", ",")]
    if not words:
        return None
    bag = set(words)
    if bag <= _GREETINGS and bag - {"good", "there"}:
        return Topic.GREETING
    if bag <= _THANKS and bag & {"thanks", "thank", "cheers", "ta"}:
        return Topic.THANKS
    content = [w for w in words if w not in _POLITE] or words
    bag = set(words)
    joined = " ".join(words)
    if joined in ("help", "help me", "status", "system status") or any(
        p in joined
        for p in ("what can you do", "what can i ask", "what do you do", "how do i use", "what are you")
    ):
        return Topic.CAPABILITIES if "status" not in joined else Topic.DRONE
    about_self = bool(bag & _SELF)
    if content[0] in _SEARCH_VERBS:
        # "where is the drone?" is about the system; "where is the battery?" is a search
        return (
            Topic.DRONE
            if content[0] == "where" and bag & {"drone", "you"} and not bag & _BATTERY_WORDS
            else None
        )
    if bag & _BATTERY_WORDS and (bag & _BATTERY_ASKS - {"charge"} or about_self) and not bag & _MODULE_WORDS:
        return Topic.BATTERY
    if "how long" in joined and "fly" in bag:
        return Topic.BATTERY  # "how long can you fly?"
    if (
        bag & _MODULE_WORDS
        and bag & _MODULE_ASKS
        and not bag & _READING_WORDS - {"show"}
        and (about_self or content[0] in ("what", "which", "list", "show"))
    ):
        return Topic.MODULES
    if (bag & {"drone"} and bag & _DRONE_ASKS) or (
        bag >= {"are", "you"} and bag & {"busy", "ready", "flying"}
    ):
        return Topic.DRONE
    return None


@dataclass(frozen=True)
class Facts:
    """What the answers are made of: the live state, the rack, and the flight time the battery has left."""

    state: SystemState
    rack: Sequence[SlotContent]
    flight_left_s: float  # at the fitted module's flight power, to the cut-off
    modalities: Collection[Modality] | None  # what the rack lets the drone do (None: unknown)
    current_mission: str | None = None  # the question's own mission (not "busy")


def _module_label(name: str | None) -> str:
    if name is None:
        return "no module"
    try:
        label = get_module(name).label
    except ConfigError:  # a name the catalogue does not know: say it as it is
        return name
    return label[0].lower() + label[1:] if label[1:2].islower() else label  # "light", "CO2"


def _battery(f: Facts) -> str:
    d = f.state.drone
    fitted = f"with the {_module_label(d.module)} module" if d.module else "with no module fitted"
    low = " It is low: the station swaps or charges it before the next sortie." if d.battery_pct < 30 else ""
    return (
        f"The drone's battery is at {d.battery_pct:.0f} % ({d.battery_v:.2f} V): about "
        f"{f.flight_left_s / 60:.1f} min of flight {fitted}.{low} Longer missions are split into sorties, with "
        "a battery swap or charge at the station in between."
    )


def _rack(f: Facts) -> str:
    """The rack's modules in slot order, one entry per module kind ("3 x actuator loaded with a, b and c")."""
    order: list[str] = []
    payloads: dict[str, list[str]] = {}
    count: dict[str, int] = {}
    for slot in f.rack:
        if slot.module is None:
            continue
        if slot.module not in count:
            order.append(slot.module)
        count[slot.module] = count.get(slot.module, 0) + 1
        if slot.payload:
            payloads.setdefault(slot.module, []).append(slot.payload)
    items = []
    for name in order:
        item = (f"{count[name]} x " if count[name] > 1 else "") + _module_label(name)
        if name in payloads:
            item += " loaded with " + _and(payloads[name])
        items.append(item)
    empty = sum(slot.module is None for slot in f.rack)
    text = "In the station's rack: " + ("; ".join(items) if items else "nothing")
    return text + (f"; {empty} empty slot{'s' if empty > 1 else ''}." if empty else ".")


def _and(words: Sequence[str]) -> str:
    return words[0] if len(words) == 1 else ", ".join(words[:-1]) + " and " + words[-1]


def _can(modalities: Collection[Modality] | None, rack: Sequence[SlotContent]) -> str:
    if modalities is None:
        return ""
    sensed = [m for m in Modality if m in modalities and m not in (Modality.CAMERA, Modality.ACTUATOR)]
    parts = []
    if sensed:
        parts.append("measure " + _and([m.words for m in sensed]))
    if Modality.CAMERA in modalities:
        parts.append("look up close with the camera module")
    payloads = sorted({s.payload for s in rack if s.payload})
    if Modality.ACTUATOR in modalities:
        parts.append("deliver " + (_and(payloads) if payloads else "a payload"))
    return (
        ("So the drone can " + "; ".join(parts) + ".")
        if parts
        else "The rack holds nothing the drone can use."
    )


def _modules(f: Facts) -> str:
    d = f.state.drone
    fitted = f"Fitted now: {_module_label(d.module)}." if d.module else "No module is fitted now."
    return f"{fitted} {_rack(f)} {_can(f.modalities, f.rack)}".strip()


def _drone(f: Facts) -> str:
    d = f.state.drone
    if d.flying and d.x_m is not None and d.y_m is not None and d.z_m is not None:
        where = f"flying at ({d.x_m:.1f}, {d.y_m:.1f}) m, {d.z_m:.1f} m up"
    elif d.flying:
        where = "flying, but the cameras have lost it"
    else:
        where = "docked on the ground station"
    busy = f.state.busy_mission
    doing = f" on mission {busy}" if busy and busy != f.current_mission else ", ready for a task"
    module = f"the {_module_label(d.module)} module" if d.module else "no module"
    return f"The drone is {where}{doing}, with {module} and {d.battery_pct:.0f} % battery."


def _capabilities(f: Facts) -> str:
    examples = ['find things ("where is my phone?")', 'check a state ("is my stove still on?")']
    mods = f.modalities
    if mods is None or set(mods) - {Modality.CAMERA, Modality.ACTUATOR}:
        examples += [
            'measure ("how warm is the kitchen?")',
            'choose a place ("where is the warmest place to sit?")',
            'watch for events ("tell me if any chemicals spill")',
        ]
    if mods is None or Modality.ACTUATOR in mods:
        examples.append('deliver ("bring me my medicine")')
    examples.append('say what is somewhere ("what\'s on the table?")')
    return (
        "I can "
        + ", ".join(examples[:-1])
        + " and "
        + examples[-1]
        + ". I ask when a request is vague. "
        + _can(mods, f.rack)
    ).strip()


_ANSWERS = {
    Topic.GREETING: lambda f: "Hello! " + _capabilities(f),
    Topic.THANKS: lambda f: "You're welcome.",
    Topic.BATTERY: _battery,
    Topic.MODULES: _modules,
    Topic.DRONE: _drone,
    Topic.CAPABILITIES: _capabilities,
}


def answer(topic: Topic, facts: Facts) -> str:
    """The plain-language answer to a system question."""
    return _ANSWERS[topic](facts)


def rack_modalities(modules: Iterable[str | None]) -> set[Modality]:
    """What the modules named (catalogue names of rack slots; None for an empty one) let the drone do."""
    out: set[Modality] = set()
    for name in modules:
        if name is None:
            continue
        spec = get_module(name)
        out |= {Modality(q.value) for q in spec.quantities}
        if spec.kind is ModuleKind.CAMERA:
            out.add(Modality.CAMERA)
        if spec.kind is ModuleKind.ACTUATOR:
            out.add(Modality.ACTUATOR)
    return out
