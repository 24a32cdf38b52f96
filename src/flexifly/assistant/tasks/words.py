"""How answers word things: labels as spoken, plurals and counts, a state from the leg's event, where people
are. Pure text: the floor plan is read in :mod:`.places`."""

from __future__ import annotations

import re
from collections.abc import Sequence

from flexifly.assistant.planning.lexicon import ROOMS, SEAT_LABELS
from flexifly.world.model import Furniture


def spoken(label: str) -> str:
    """A label as an answer writes it: "3D printer" (labels are lower-case for the models)."""
    return re.sub(r"\b3d\b", "3D", label)


def item_name(item: Furniture, among: Sequence[Furniture] = ()) -> str:
    """What a person calls a floor-plan item: its kind when it is the only one ``among`` the space's items ("coffee
    table"), else its kind and number ("bench 3" for bench3, "coffee table 1" for ctable1), else its id."""
    kind = item.kind.replace("_", " ")
    if among and sum(f.kind == item.kind for f in among) == 1:
        return kind
    m = re.fullmatch(r"[a-z_]*?_?(\d+)", item.id)  # "bench3", "ctable1" (a coffee table), "pstand_2"
    return f"{kind} {m.group(1)}" if m else item.id.replace("_", " ")


def is_plural(noun: str) -> bool:
    """Whether an object's name is plural ("keys", "glasses"), for the answer's grammar."""
    last = noun.split()[-1].lower() if noun.split() else ""
    return last.endswith("s") and last not in {
        "glass",
        "lens",
        "bus",
        "class",
        "mattress",
        "dress",
        "compass",
    }


def count_of(n: int, noun: str, plural: str | None = None) -> str:
    """ "1 person", "2 people", "0 surface views": a number with its noun in the right form."""
    return f"{n} {noun if n == 1 else (plural or plural_of(noun))}"


def plural_of(noun: str) -> str:
    """ "desks", "benches", "sofas" (the floor plan's kinds are regular nouns)."""
    return noun + "es" if noun.endswith(("ch", "sh", "s", "x")) else noun + "s"


def state_words(what: str, event: str | None, on: bool) -> str:
    """ "The stove is ON" / "The faucet is not running" / "No food burning at the stove", from the leg's event."""
    if event is None or event in ("on", "off"):
        return f"The {what} is {'ON' if on else 'off'}"
    if " " not in event:  # a state word: open, running, boiling
        return f"The {what} is {event}" if on else f"The {what} is not {event}"
    return f"{event[0].upper()}{event[1:]} at the {what}" if on else f"No {event} at the {what}"


def at_words(labels: Sequence[str]) -> str:
    """ " in the kitchen" / " on the sofa" / " on sofa 1" / " at desk 2" for an answer about people: on a seat,
    at anything else."""
    if not labels:
        return ""
    label = labels[0]
    if label in ROOMS.values():
        return f" in the {label}"
    numbered = label[-1:].isdigit()
    if label.rstrip("0123456789 ") in SEAT_LABELS:
        return f" on {label}" if numbered else f" on the {label}"
    return f" at {label}" if numbered else f" on the {label}"
