"""Clauses of a command (split at conjunctions and sentence ends) and their kind: a delivery, a watch, a check, a
search for a place, a reading, a description, a find, or a fragment continuing the clause before it."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Literal

from flexifly.assistant.planning import lexicon as lx
from flexifly.assistant.planning.criteria import compares, extract_criteria
from flexifly.assistant.planning.spans import (
    describes,
    has_generic_place,
    measured_modalities,
    places_in,
    rooms_named,
)
from flexifly.assistant.planning.text import (
    Word,
    tokenise,
)

Kind = Literal["act", "surv", "state", "sense", "measure", "describe", "find", "fragment"]


_WISH = frozenset({"need", "want", "like", "love", "fancy", "crave"})
_WHICHEVER = frozenset({"whichever", "which", "each", "every", "both", "any"})


@dataclass
class Segment:
    """One clause of the command and what the planner made of it."""

    words: list[Word]
    kind: Kind = "fragment"
    act_at: int = -1

    @property
    def lemmas(self) -> list[str]:
        return [w.lemma for w in self.words]

    @property
    def text(self) -> str:
        return " ".join(w.raw for w in self.words)[:200]


def split_segments(words: list[Word]) -> list[Segment]:
    """Clauses at conjunctions and sentence ends; a clause "while I ..." ("while I'm out") is context, dropped."""
    segments: list[list[Word]] = [[]]
    context: set[int] = set()
    for i, w in enumerate(words):
        if w.lemma in lx.CONJUNCTIONS or w.raw in {".", ","}:
            if segments[-1]:
                segments.append([])
            nxt = words[i + 1].raw if i + 1 < len(words) else ""
            if w.raw == "while" and nxt in lx.WHILE_PEOPLE:
                context.add(len(segments) - 1)
            continue
        segments[-1].append(w)
    return [Segment(words=s) for k, s in enumerate(segments) if s and k not in context]


def need_at(words: Sequence[Word]) -> int | None:
    """Where a clause about the person says what they need ("I'm parched", "I am so hungry": ``NEEDS``); None
    when it does not, or when it asks for something itself ("I'm hungry, bring me ...")."""
    lem = [w.lemma for w in words]
    if not (lem[:2] in (["i", "am"], ["i", "feel"], ["i", "have"]) or lem[:1] == ["im"]):
        return None  # "I'm parched", "I feel peckish", "I've got a headache"
    got = {i for i in range(1, len(lem)) if lem[i] == "get" and lem[i - 1] == "have"}  # "I've got": has
    if any(
        (x in lx.ACT_VERBS and i not in got) or x in lx.WH or x in lx.FIND_WORDS for i, x in enumerate(lem)
    ):
        return None
    return next((i for i, w in enumerate(words) if w.lemma in lx.NEEDS or w.raw in lx.NEEDS), None)


def animal_need_at(words: Sequence[Word]) -> int | None:
    """Where a clause says an animal it names needs something ("the cat is hungry", "the dog looks thirsty"):
    the need word after the animal; None otherwise."""
    for i, w in enumerate(words):
        if (w.lemma in lx.NEEDS or w.raw in lx.NEEDS) and any(
            lx.OBJECTS.get(x.lemma) in lx.ANIMALS for x in words[:i]
        ):
            return i
    return None


def classify(seg: Segment, command_start: str | None) -> None:
    content = [w for w in seg.words if w.lemma not in lx.POLITE]
    if content and content[0].lemma in lx.IMPERATIVE_WATCH_VERBS:  # "mind the oven": watch it
        at = seg.words.index(content[0])
        seg.words[at] = content[0] = Word(raw=content[0].raw, lemma="watch")
    lem = seg.lemmas
    needs = need_at(seg.words)
    if needs is None and lem and lem[0] not in lx.WH | lx.STATE_STARTS:
        needs = animal_need_at(seg.words)  # "the cat is hungry": feed the cat
    if needs is not None:
        seg.kind, seg.act_at = "act", needs  # "I'm parched": water for the person
        return
    if lem[:2] == ["time", "for"] and any(w.lemma in lx.PAYLOADS for w in seg.words[2:]):
        seg.kind, seg.act_at = "act", 1  # "time for my meds": bring them
        return
    start = content[0].lemma if content else None
    question_start = (start in lx.WH or start in lx.STATE_STARTS) or (
        command_start in lx.WH and start not in lx.ACT_VERBS
    )
    has = set(lem)
    # "can I have my vitamins, please?", "can I get a glass of water?"
    asks_for = next((i for i in range(1, len(lem)) if lem[i] in {"have", "get"} and lem[i - 1] == "i"), None)
    if asks_for is not None and any(w.lemma in lx.PAYLOADS for w in seg.words[asks_for:]):
        seg.kind, seg.act_at = "act", asks_for  # "can I have my vitamins, please?"
        return
    if content and not question_start:
        first = seg.words.index(content[0])
        nxt = lem[first + 1] if first + 1 < len(lem) else ""
        verb_like = (start != "get" or nxt in lx.PERSON_DEST | lx.DETERMINERS) and (
            start != "water" or nxt in lx.DETERMINERS | lx.REFERENCES | _WHICHEVER | {"plant", "flower"}
        )  # "get me ...", "water the plants", "water whichever plant ..." (not "water is leaking")
        asks_reading = any(
            w.lemma in lx.MEASURE_NOUNS or w.raw in lx.READING_WORDS for w in seg.words[first + 1 : first + 4]
        )  # "give me the temperature", "give me a reading of ..."
        told = first > 0 and seg.words[first - 1].lemma in {"i", "we"}  # "I put my keys down somewhere"
        if start in lx.ACT_VERBS and verb_like and not asks_reading and not told:
            seg.kind, seg.act_at = "act", first
            return
        if told and start in lx.ACT_VERBS:
            seg.kind = "find"  # what the person put somewhere is to be found
            return
        wish = next((i for i, lemma in enumerate(lem) if lemma in _WISH), None)
        if wish is not None and any(w.lemma in lx.PAYLOADS for w in seg.words[wish:]):
            seg.kind, seg.act_at = "act", wish
            return
    criteria = extract_criteria(seg.words)
    if has & lx.ENSURE_WORDS and not has & lx.WATCH_VERBS:
        # "make sure the pasta doesn't burn": a watch for the event; "make sure the oven is off": a check now
        checked = bool(has & set(lx.STATE_OBJECTS) and has & lx.STATE_WORDS)
        seg.kind = "surv" if has & set(lx.EVENTS) or not checked else "state"
        return
    notify = has & lx.NOTIFY_VERBS and has & lx.CONDITIONS
    if has & lx.WATCH_VERBS or notify:
        conditional_now = has & {"if", "incase", "should"} and not has & (lx.ONGOING | lx.CHANGES)
        state_like = has & set(lx.STATE_OBJECTS) and has & lx.STATE_WORDS and not has & set(lx.EVENTS)
        seg.kind = "state" if conditional_now and (has & lx.NOW_WORDS or state_like) else "surv"
        return
    lead = next((w.lemma for w in content if w.lemma not in lx.DETERMINERS), None)
    if criteria.unsupported and not criteria.pairs:
        seg.kind = "sense"  # "what's the wifi like in the bedroom?": no module senses it (said so)
        return
    if has & lx.OCCUPANCY.keys() and places_in(seg.words) and not has & lx.WATCH_VERBS:
        seg.kind = (
            "state"  # "how many desks are free?", "where is a free chair?": who sits where, by the cameras
        )
        return
    if describes(seg.words, lead):
        seg.kind = "describe"
        return
    if measured_modalities(seg.words, lead):
        seg.kind = "measure"
        return
    checks = bool(has & {"check", "see", "whether"}) and bool(has & {"if", "whether"})
    # "do you know where my keys are?", "I have no idea where my phone is": a find, not a check
    lost_words = {"seen", "lost", "misplace", "misplaced", "find", "locate", "where", "somewhere", "anywhere"}
    raw = {w.raw for w in seg.words}
    lost = bool(has & lost_words or raw & {"spotted", "noticed"})  # as typed: "spotted" is no "spot"
    if start == "who":  # "who is in the kitchen?": whether anyone is there (the cameras cannot tell who)
        seg.kind = "state"
        return
    named = {t.label for t in places_in(seg.words) + rooms_named(seg.words)}
    if has & {"than", "or"} and criteria.pairs and any(compares(w) for w in seg.words) and len(named) >= 2:
        # "is it warmer in the bedroom than in the living room?", "is the bedroom or the office brighter?"
        seg.kind = "sense"  # which of them is
        return
    if start in lx.FEELING and criteria.pairs and not has & set(lx.STATE_OBJECTS):
        # "I'm freezing": a warmer place ("I'm sweating, which chair is coolest": that chair)
        seg.kind = "sense"
        return
    if (start in lx.STATE_STARTS or checks) and not lost:
        placey = ("there" in has or has & set(lx.PURPOSES)) and (criteria.pairs or criteria.vague)
        seg.kind = "sense" if placey else "state"
        return
    # a thing, not a thing's furniture ("a spot for the cat bed" chooses a place)
    thing = any(
        w.lemma in lx.OBJECTS and (i + 1 == len(lem) or lem[i + 1] not in lx.FURNITURE)
        for i, w in enumerate(seg.words)
    )
    # "where is my plant?" finds it; "where should I put my plant?", "a spot for my plant" choose a place for it
    choosing = {
        "should",
        "could",
        "can",
        "would",
        "shall",
        "for",
        "somewhere",
        "spot",
        "place",
        "best",
        "good",
    }
    if (
        "plant" in has
        and not has & choosing
        and (start in lx.WH or has & lx.FIND_WORDS)
        and not criteria.pairs
    ):
        seg.kind = "find"
        return
    if start in ("where", "wheres") and has & {"should", "shall"} and not thing and not criteria.pairs:
        seg.kind = "sense"  # "where should I go?": a place, by what? (a question)
        return
    if (
        start in ("where", "wheres")
        and thing
        and not has & choosing
        and not any(compares(w) for w in seg.words)
        and not has & set(lx.PURPOSES)
    ):
        seg.kind = "find"  # "where is the ethanol?": the thing (its name is no criterion here)
        return
    if (
        criteria.pairs
        or criteria.unsupported
        or (criteria.vague and not thing)
        or (has_generic_place(seg.words) and not thing and (start in lx.WH or has & lx.FIND_WORDS))
    ):
        seg.kind = "sense"
    elif has & set(lx.STATE_OBJECTS) and has & (lx.STATE_WORDS | {"check"}) and not has & lx.FIND_WORDS:
        seg.kind = (
            "state"  # "I think I left the faucet on, can you check?", "maybe the tap is still running?"
        )
    elif has & lx.FIND_WORDS or start in lx.WH:
        seg.kind = "find"
    elif has & set(lx.EVENTS):
        seg.kind = "state"  # "water is leaking in the bathroom", "smoke in the kitchen!": check it now
    else:
        seg.kind = "fragment"


def is_context(words: Sequence[Word]) -> bool:
    """Words about how the person is ("I'm thirsty", "my head hurts") that name no criterion, thing, event or
    state object: context for the request after them, not a task."""
    lem = [w.lemma for w in words]
    about_me = lem[:2] in (["i", "am"], ["i", "feel"], ["i", "have"]) or lem[:1] in (["im"], ["my"])
    named = extract_criteria([w for w in words if w.lemma not in lx.NEEDS])  # "my throat is parched": a need
    names = any(
        w.lemma in lx.OBJECTS or w.lemma in lx.EVENTS or w.lemma in lx.STATE_OBJECTS or w.lemma in lx.PAYLOADS
        for w in words
    )
    return about_me and not named.pairs and not named.vague and not names


def drop_context(segments: list[Segment]) -> list[Segment]:
    """A clause about how the person is, before their request ("I'm thirsty. Bring me a drink", "my head hurts
    and ..."), is dropped when a request follows."""
    first = segments[0].words if segments else []
    about = is_context(first) or need_at(first) is not None
    if len(segments) >= 2 and about and segments[1].kind != "fragment":
        return segments[1:]
    return segments


def strip_context(text: str) -> str:
    """ "I'm peckish, bring me some crisps": the request after a leading clause about the person (commas are
    not clause ends elsewhere: "a bright, humid spot")."""
    head, comma, rest = text.partition(",")
    if comma and rest.strip() and (is_context(tokenise(head)) or _body_before_delivery(head, rest)):
        return rest.strip()
    return text


def _body_before_delivery(head: str, rest: str) -> bool:
    """ "my mouth is dry, could you get me some water": how the person's body is, before a delivery, is why
    they ask (its "dry" is no place to find)."""
    said = [w.lemma for w in tokenise(head)]
    about_body = len(said) >= 2 and said[0] == "my" and said[1] in lx.BODY_PARTS
    wanted = tokenise(rest)
    delivery = any(w.lemma in lx.ACT_VERBS for w in wanted) and any(w.lemma in lx.PAYLOADS for w in wanted)
    return about_body and delivery
