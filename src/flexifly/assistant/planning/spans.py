"""Spans of a clause the rules read: places and purposes, the thing a search is about, payloads, watch lengths,
rooms, what a request for readings measures and whether a clause asks for a description."""

from __future__ import annotations

from collections.abc import Collection, Sequence
from itertools import pairwise

from flexifly.assistant.planning import lexicon as lx
from flexifly.assistant.planning.criteria import compares
from flexifly.assistant.planning.plan import (
    Modality,
    Target,
    TargetKind,
)
from flexifly.assistant.planning.text import Word

_END_OF_NOUN = (
    lx.PREPOSITIONS
    | lx.CONDITIONS
    | lx.CONJUNCTIONS
    | lx.STATE_WORDS
    | {
        ".",
        "is",
        "are",
        "was",
        "were",
        "went",
        "gone",
        "go",
        "be",
        "down",
        "somewhere",
    }  # "where the notebook went"
)


def dedupe(targets: list[Target]) -> list[Target]:
    seen: set[str] = set()
    out = []
    for t in targets:
        if t.label not in seen:
            seen.add(t.label)
            out.append(t)
    return out


def places_in(words: Sequence[Word]) -> list[Target]:
    """Named places and the places a purpose implies ("to sit" -> chair, sofa, bench, stool)."""
    out: list[Target] = []
    prev_furniture = False
    prev_raw = ""
    for w in words:
        coffee, prev_raw = prev_raw == "coffee" and w.lemma == "table", w.raw
        if coffee:  # "coffee table": a kind of its own (not any table)
            out.append(Target(label="coffee table", kind=TargetKind.PLACE))
            prev_furniture = True
            continue
        if w.lemma in lx.FURNITURE:
            if prev_furniture:  # "kitchen table" is one place
                out[-1] = Target(label=f"{out[-1].label} {w.lemma}", kind=TargetKind.PLACE)
            else:
                out.append(Target(label=w.lemma, kind=TargetKind.PLACE))
            prev_furniture = True
            continue
        number = w.raw if w.raw.isdigit() else lx.NUMBER_WORDS.get(w.raw)
        if prev_furniture and number is not None and " " not in out[-1].label:  # "bench 2": that one
            out[-1] = Target(label=f"{out[-1].label} {int(float(number))}", kind=TargetKind.PLACE)
            prev_furniture = False
            continue
        prev_furniture = False
        if w.lemma in lx.PURPOSES:
            out.extend(Target(label=p, kind=TargetKind.PLACE) for p in lx.PURPOSES[w.lemma])
    rooms = [  # "in the kitchen": its fixtures ("the kitchen table" stays one place)
        Target(label=p, kind=TargetKind.PLACE)
        for t in out
        if t.label in lx.ROOM_PLACES
        for p in lx.ROOM_PLACES[t.label]
    ]
    return dedupe([t for t in out if t.label not in lx.ROOM_PLACES] + rooms)


def has_generic_place(words: Sequence[Word]) -> bool:
    return any(w.lemma in lx.GENERIC_PLACE_WORDS or w.lemma in lx.PURPOSES for w in words)


def _names_nothing(w: Word) -> bool:
    """Words that are never part of a thing's name: vague ones ("my stuff", "anything"), time ("for 20 minutes"),
    coming and going ("a box appears", "gone")."""
    return any(
        x in table
        for x in (w.lemma, w.raw)
        for table in (lx.VAGUE_THINGS, lx.TIME_UNITS_S, lx.NUMBER_WORDS, lx.APPEARANCE, lx.ABSENCE)
    )


def noun_phrase(words: Sequence[Word]) -> str | None:
    """The content noun phrase of ``words`` (up to 3 words), for things no table knows ("my passport")."""
    phrase: list[str] = []
    for w in words:
        if phrase and (w.lemma in _END_OF_NOUN or w.raw in _END_OF_NOUN):
            break
        if (
            w.lemma in lx.FILLER
            or w.lemma in lx.DETERMINERS
            or w.raw in lx.FILLER
            or w.lemma in lx.FIND_WORDS
            or w.lemma in lx.NEGATIONS  # "I can't find it": nothing named
        ):
            continue
        if (
            w.lemma in lx.WH
            or w.lemma in lx.ACT_VERBS
            or w.lemma in lx.NOTIFY_VERBS
            or w.lemma in lx.WATCH_VERBS
        ):
            continue
        if w.lemma in lx.PREPOSITIONS or w.lemma in lx.CONDITIONS or not w.raw.isalpha():
            continue
        if _names_nothing(w):
            continue
        phrase.append(w.raw)
        if len(phrase) == 3:
            break
    return " ".join(phrase) if phrase else None


def thing_of(words: Sequence[Word]) -> Target | None:
    """The object or person a find/state/surveillance segment is about; of two objects in a row the second ("the
    dog's ball": the ball)."""
    for i, w in enumerate(words):
        if w.lemma in lx.OBJECTS:
            nxt = words[i + 1] if i + 1 < len(words) else None
            head = nxt if nxt is not None and nxt.lemma in lx.OBJECTS else w
            return Target(label=lx.OBJECTS[head.lemma], kind=TargetKind.OBJECT)
    for w in words:
        if w.lemma in lx.PEOPLE:
            return Target(label="person", kind=TargetKind.PERSON)
    noun = noun_phrase([w for w in words if w.lemma not in lx.FURNITURE])
    return Target(label=noun, kind=TargetKind.OBJECT) if noun else None


def watch_s(words: Sequence[Word]) -> float:
    """Watch length from "for 10 minutes", "for an hour", "the next 30 s", else a time of day ("tonight",
    ``TIME_OF_DAY_S``); ``DEFAULT_WATCH_S`` otherwise."""
    for a, b in pairwise(words):
        unit = lx.TIME_UNITS_S.get(b.lemma) or lx.TIME_UNITS_S.get(b.raw)
        if unit is None:
            continue
        value = 1.0 if a.raw in {"next", "an", "a", "the", "one"} else lx.NUMBER_WORDS.get(a.raw)
        if value is None:
            try:
                value = float(a.raw)
            except ValueError:
                continue
        if value > 0:
            return min(float(value) * unit, 86400.0)
    for w in words:
        if w.lemma in lx.TIME_OF_DAY_S:
            return lx.TIME_OF_DAY_S[w.lemma]
    return lx.DEFAULT_WATCH_S


def measured_modalities(
    words: Sequence[Word], start: str | None = None, modules: Collection[Modality] | None = None
) -> list[Modality]:
    """What a request for readings asks to measure, in order ("how warm is the kitchen?" -> temperature; "check
    the air quality" -> PM2.5 and CO2); empty when the words are no such request (a comparison, a yes/no question,
    a search). ``start``: the segment's first content word (None: a continuation, "... and the humidity");
    ``modules``: the space's, so that air quality is what it can measure of it."""
    if any(compares(w) for w in words):
        return []
    lem = [w.lemma for w in words]
    out: list[Modality] = []
    air: tuple[Modality, ...] = ()
    for i, w in enumerate(words):
        if (
            w.lemma == "air" or w.raw == "air"
        ):  # "how dry is the air?" is humidity; "how is the air?" its quality
            air = lx.MEASURE_NOUNS["air"]
            continue
        mods = lx.MEASURE_NOUNS.get(w.lemma) or lx.MEASURE_NOUNS.get(w.raw) or ()
        if len(mods) > 1 and modules is not None:
            mods = tuple(m for m in mods if m in modules) or mods
        if not mods and w.lemma in lx.CRITERIA and i > 0 and lem[i - 1] == "how":
            mods = (lx.CRITERIA[w.lemma][0],)  # "how warm", "how stuffy"
        out.extend(m for m in mods if m not in out)
    if not out and air:
        out = [m for m in air if modules is None or m in modules] or list(air)
    if not out:
        return []
    asks = start is None or start in {"what", "whats", "how", "know"} | lx.MEASURE_VERBS
    asks = asks or start in lx.MEASURE_NOUNS or "how" in lem[:2]
    asks = asks or (start in lx.STATE_STARTS and bool({"air", "airquality"} & set(lem)))  # "is the air ok?"
    if not asks or {"if", "whether", "where", "which", "who"} & set(lem):
        return []
    return out


def describes(words: Sequence[Word], start: str | None) -> bool:
    """ "what's on the counter?", "describe my desk", "what do you see?", "is there anything on the table?": say
    what is there (no thing named to look for, no quantity to read)."""
    lem = [w.lemma for w in words]
    has = set(lem)
    if "describe" in has:
        return True
    if any(
        w.lemma in lx.OBJECTS or w.lemma in lx.MEASURE_NOUNS or w.lemma in lx.CRITERIA or w.lemma in lx.EVENTS
        for w in words
    ):
        return False  # "is something burning in the kitchen?" is a check, not a description
    room = any(lx.ROOMS.get(w.lemma) or lx.ROOMS.get(w.raw) for w in words)
    if room and "around" in has and has & {"look", "see"}:
        return True  # "look around the living room": what is there
    surface = any(w.lemma in lx.FURNITURE for w in words) or bool(has & {"it", "them"})  # "... what's on it"
    placed = (bool(has & {"on", "at", "under", "in"}) and surface) or (
        "in" in has and room  # "what is in the living room?"
    )
    seeing = bool(has & {"see", "there"})
    if start in {"what", "whats"} or (start in {"tell", "show"} and has & {"what", "whats"}):
        return placed or (seeing and "where" not in has)  # "tell me what's on the lab bench"
    vague = bool(has & {"anything", "something"})
    return (start in lx.STATE_STARTS or start in {"anything", "something"}) and vague and placed


def measure_places(words: Sequence[Word]) -> list[Target]:
    """Where to read: rooms ("the kitchen": its air), furniture ("my desk") and objects ("the kettle"), in order;
    none for the whole space. A room word before a furniture word is one place ("the kitchen table")."""
    out: list[Target] = []
    rest: list[Word] = []
    for i, w in enumerate(words):
        room = lx.ROOMS.get(w.lemma) or lx.ROOMS.get(w.raw)
        nxt = words[i + 1].lemma if i + 1 < len(words) else ""
        if room is not None and nxt not in lx.FURNITURE:
            out.append(Target(label=room, kind=TargetKind.PLACE))
        elif w.lemma not in lx.WHOLE_SPACE:
            rest.append(w)
    # "near the plant" is no plant's place; "the oven" is what the floor plan calls the stove (below)
    out += places_in([w for w in rest if w.lemma not in lx.PURPOSES and w.lemma not in lx.STATE_OBJECTS])
    out += [
        Target(
            label=lx.OBJECTS.get(w.lemma)
            or (lx.STATE_OBJECTS[w.lemma].targets[0] if w.lemma in lx.STATE_OBJECTS else w.lemma),
            kind=TargetKind.OBJECT,
        )
        for w in rest
        if (w.lemma in lx.OBJECTS or w.lemma in lx.STATE_OBJECTS or w.lemma == "plant")
        and w.lemma not in lx.MEASURE_NOUNS  # "the light" here is what to read
    ]
    return dedupe(out)


def rooms_named(words: Sequence[Word]) -> list[Target]:
    """The rooms ``words`` name ("the living room", "hallway"), not a room word before furniture ("the kitchen
    table")."""
    out = []
    for i, w in enumerate(words):
        room = lx.ROOMS.get(w.lemma) or lx.ROOMS.get(w.raw)
        nxt = words[i + 1].lemma if i + 1 < len(words) else ""
        if room is not None and nxt not in lx.FURNITURE:
            out.append(Target(label=room, kind=TargetKind.PLACE))
    return dedupe(out)


def payload_of(words: Sequence[Word]) -> str | None:
    for w in words:
        if w.lemma in lx.PAYLOADS:
            return lx.PAYLOADS[w.lemma]
    return noun_phrase(words)
