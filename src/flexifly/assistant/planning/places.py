"""Names from the person's own space: "Anna's desk", "the comfy chair by the window", "desk 3".

The planner is given the floor plan's items (:class:`FloorItem`: id, kind, position; windows and doors too) and reads
a mention of one in a command: by its name (the id as said: ``anna_desk`` is "Anna's desk", ``desk3`` "desk 3"), or
by its kind and where it is ("the chair by the window" is the chair nearest a window). One item found: the plan
names it (its label is what the executor resolves: the id as words, or kind and number). Two that fit as well: a
question with both as options. Nothing here knows a built-in space; the items come from the floor plan in use.
"""

from __future__ import annotations

import math
import re
from collections.abc import Iterable, Sequence
from dataclasses import dataclass

NEAR_WORDS = ("by", "near", "next to", "beside", "at", "under", "close to", "nearest")
"""What says an item is told by what it is near ("the chair by the window")."""
TIE_M = 0.5
"""Two items whose distances to the landmark differ by less than this (metres) fit equally: the person is asked."""


@dataclass(frozen=True)
class FloorItem:
    """One item of the floor plan: ``id`` as in the plan, ``kind`` (chair, desk, window, ...), centre in metres
    (world frame: x east, y north)."""

    id: str
    kind: str
    x_m: float
    y_m: float

    @property
    def label(self) -> str:
        """What the executor resolves: kind and number for ``desk3`` ("desk 3"), else the id as words."""
        kind = self.kind.replace("_", " ")
        m = re.fullmatch(r"[a-z_]*?_?(\d+)", self.id)
        return f"{kind} {m.group(1)}" if m else self.id.replace("_", " ")

    @property
    def name_words(self) -> tuple[str, ...]:
        """The id as words ("anna_desk" -> anna, desk; "desk3" -> desk, 3)."""
        return tuple(re.findall(r"[a-z]+|\d+", self.id.lower()))


@dataclass(frozen=True)
class Mention:
    """Where a command names floor-plan items: the characters ``start:end``, the kind said, the items that fit."""

    start: int
    end: int
    kind: str
    items: tuple[FloorItem, ...]


def floor_items(furniture: Iterable[object], rooms: Iterable[object] = ()) -> list[FloorItem]:
    """Floor items from a scenario's furniture (``id``, ``kind``, ``center``) and its rooms' windows and doors."""
    out = [
        FloorItem(str(f.id), str(f.kind), float(f.center[0]), float(f.center[1]))  # type: ignore[attr-defined]
        for f in furniture
    ]
    for room in rooms:
        x0, y0, x1, y1 = room.box  # type: ignore[attr-defined]
        for kind in ("windows", "doors"):
            for i, w in enumerate(getattr(room, kind, ())):
                mid = (w.from_m + w.to_m) / 2.0
                x, y = {"south": (mid, y0), "north": (mid, y1), "west": (x0, mid), "east": (x1, mid)}[w.wall]
                out.append(FloorItem(f"{room.id}_{kind[:-1]}_{i + 1}", kind[:-1], x, y))  # type: ignore[attr-defined]
    return out


def _kind_words(kind: str) -> str:
    return kind.replace("_", " ")


_POSSESSIVE = r"(?:['’]s)?"


def _owner(word: str) -> str:
    """A name word as said before the rest: "dads" in ``dads_armchair`` is also "dad's" (an id has no apostrophe)."""
    if len(word) > 3 and word.endswith("s"):
        return re.escape(word[:-1]) + r"['’]?s"
    return re.escape(word)


def find_mentions(text: str, items: Sequence[FloorItem]) -> list[Mention]:
    """Mentions of the floor plan's items in ``text``: names first ("Anna's desk"), then a kind told by a landmark
    ("the chair by the window"). A plain kind ("the chair") is no mention: it means every item of that kind."""
    out: list[Mention] = []
    kinds = {_kind_words(i.kind) for i in items}
    for item in items:
        words = item.name_words
        if len(words) < 2 or words[-1].isdigit() or " ".join(words) in kinds:
            continue  # "desk 3" is read by the rules planner already; a name is more than a kind
        joined = _POSSESSIVE + r"\s+"
        said = [_owner(w) if k < len(words) - 1 else re.escape(w) for k, w in enumerate(words)]
        m = re.search(r"\b" + joined.join(said) + r"\b", text, re.IGNORECASE)
        if m:
            out.append(Mention(m.start(), m.end(), item.kind, (item,)))
    near = "|".join(re.escape(w) for w in NEAR_WORDS)
    for kind in sorted(kinds, key=len, reverse=True):
        pattern = (
            rf"\b(?:[a-z]+\s+)?{re.escape(kind)}s?\s+(?:{near})\s+(?:the\s+|my\s+|a\s+)?"
            r"([a-z]+(?:\s+[a-z]+){0,2})"
        )
        for m in re.finditer(pattern, text, re.IGNORECASE):
            found = _landmark(m.group(1).lower(), kinds)
            if found is None or found[0] == kind or any(x.start <= m.start() < x.end for x in out):
                continue
            landmark, length = found
            fits = _nearest(
                [i for i in items if _kind_words(i.kind) == kind],
                [i for i in items if _kind_words(i.kind) == landmark],
            )
            if fits:
                start = m.start() + (len(m.group(0)) - len(m.group(0).lstrip()))
                out.append(Mention(start, m.start(1) + length, kind.replace(" ", "_"), tuple(fits)))
    return sorted(out, key=lambda x: x.start)


def _landmark(words: str, kinds: set[str]) -> tuple[str, int] | None:
    """The kind the first words of a landmark phrase name ("window", "big window", "windows") and the length of
    the phrase up to it (characters)."""
    for m in re.finditer(r"[a-z]+", words):
        for k in sorted(kinds, key=len, reverse=True):
            end = m.start() + len(k)
            if words.startswith(k, m.start()) and (end == len(words) or not words[end].isalpha()):
                return k, end
            if words.startswith(k + "s", m.start()) and (
                end + 1 == len(words) or not words[end + 1].isalpha()
            ):
                return k, end + 1
    return None


def _nearest(candidates: Sequence[FloorItem], landmarks: Sequence[FloorItem]) -> list[FloorItem]:
    """The candidates nearest a landmark; several when they are about as near (within :data:`TIE_M`)."""
    if not candidates or not landmarks:
        return []
    dist = {c: min(math.hypot(c.x_m - m.x_m, c.y_m - m.y_m) for m in landmarks) for c in candidates}
    best = min(dist.values())
    return sorted((c for c in candidates if dist[c] - best < TIE_M), key=lambda c: dist[c])
