"""Criteria a person names ("the warmest", "not too bright", "the air is so dry"): modality and direction, with
negation, feelings, complaints and aversions turning the direction around (docs/planning.md, step 3)."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field

from flexifly.assistant.planning import lexicon as lx
from flexifly.assistant.planning.plan import (
    Decision,
    Modality,
)
from flexifly.assistant.planning.text import Word

FLIP = {
    Decision.MAXIMUM: Decision.MINIMUM,
    Decision.MINIMUM: Decision.MAXIMUM,
    Decision.ABOVE_AMBIENT: Decision.BELOW_AMBIENT,
    Decision.BELOW_AMBIENT: Decision.ABOVE_AMBIENT,
}


@dataclass
class Criteria:
    """Criteria found in some words: (modality, decision) pairs in order, one per modality, and any vague word."""

    pairs: list[tuple[Modality, Decision]] = field(default_factory=list)
    vague: str | None = None
    unsupported: tuple[str, str] | None = None  # (word as typed, what it would need)


def _body_feels(words: Sequence[Word], i: int) -> bool:
    """ "my hands are cold", "my feet are freezing": a part of the person's body within three words before the
    criterion at ``i`` (the person feels it, as in "I'm cold")."""
    return any(
        (words[j].lemma in lx.BODY_PARTS or words[j].raw in lx.BODY_PARTS) and words[j - 1].lemma == "my"
        for j in range(max(1, i - 3), i)
    )


_DEGREE = frozenset(
    {
        "a",
        "bit",
        "little",
        "so",
        "really",
        "very",
        "quite",
        "rather",
        "pretty",
        "kind",
        "of",
        "too",
        "all",
        "super",
    }
)
"""Words of degree between a feeling and what is felt ("I'm feeling a bit chilly", "I am so very cold")."""


def _feels(words: Sequence[Word], i: int) -> bool:
    """A feeling word (``FEELING``: am, feel, getting) just before the criterion at ``i``, past words of degree
    only: "I'm freezing", "I'm feeling a bit chilly"; not "I am looking for a cold spot"."""
    j = i - 1
    while j >= 0 and words[j].lemma in _DEGREE and i - j <= lx.NEGATION_WINDOW:
        j -= 1
    return j >= 0 and (words[j].lemma in lx.FEELING or words[j].raw in lx.FEELING)


def _said_of_here(words: Sequence[Word], i: int) -> bool:
    """ "it's baltic in here, where can I go", "it feels chilly, find me a warm seat": the clause opens by saying how
    it is here (it is / it feels + a plain criterion word) and then asks for a place: a complaint, the person
    wants the other way. Not a superlative ("it is warmest where?") nor a question ("is it cold?")."""
    lem = [w.lemma for w in words]
    if (
        len(lem) < 3
        or lem[0] != "it"
        or lem[1] not in {"is", "feel", "feels", "get", "gets"}
        or compares(words[i])
    ):
        return False
    if any(x not in _DEGREE for x in lem[2:i]):
        return False
    return any(x in lx.WH or x in lx.FIND_WORDS or x in lx.ACT_VERBS for x in lem[i + 1 :])


def _in_pain(words: Sequence[Word], i: int) -> bool:
    """A word of pain (``PAIN_WORDS``: hurt, sore, aching) within ``NEGATION_WINDOW`` words before the criterion at
    ``i`` or two after it ("the sunlight hurts my eyes"): what the person suffers from, as an aversion."""
    return any(
        words[j].lemma in lx.PAIN_WORDS or words[j].raw in lx.PAIN_WORDS
        for j in range(max(0, i - lx.NEGATION_WINDOW), min(len(words), i + 3))
    )


def extract_criteria(words: Sequence[Word]) -> Criteria:
    """Criteria named in ``words``; a negator within ``NEGATION_WINDOW`` words turns the next one around, as does a
    feeling ("I'm freezing") or a complaint ("the air is so dry"). One criterion per modality: the first mention,
    unless a later one is asked for more plainly (a superlative, "more"/"less": "my skin is dry, where's the most
    humid spot"; or what the person suffers from, ``AVERSIONS``: "the sun is in my eyes")."""
    out = Criteria()
    strength: dict[Modality, int] = {}
    negated_at = -100
    for i, w in enumerate(words):
        if w.lemma in lx.NEGATORS:
            negated_at = i
            continue
        if w.lemma in lx.AVERSIONS:
            modality, decision = lx.AVERSIONS[w.lemma]
            rank = 3
        elif w.lemma in lx.CRITERIA and _in_pain(words, i):
            # "my eyes hurt from the light", "my throat is sore from the dry air": less of what hurts
            modality, decision = lx.CRITERIA[w.lemma]
            decision = FLIP[decision]
            rank = 3
        elif w.lemma in lx.CRITERIA:
            modality, decision = lx.CRITERIA[w.lemma]
            before = words[max(0, i - 2) : i]
            feeling = _feels(words, i) or _body_feels(words, i)
            negated = i - negated_at <= lx.NEGATION_WINDOW
            complaint = (  # not "tell me if it gets too stuffy": there "too stuffy" is the event
                not negated
                and any(p.lemma in lx.COMPLAINT_INTENSIFIERS for p in before[-1:])
                and not any(p.lemma in lx.CONDITIONS for p in words[:i])
                and words[0].lemma
                not in lx.STATE_STARTS  # "is the room too dark?" asks, it does not complain
            )
            complaint = complaint or _said_of_here(words, i)
            if feeling != negated or complaint:
                decision = FLIP[decision]
                negated_at = -100
            asked = compares(w) or any(p.lemma in lx.COMPARATIVES for p in before[-1:])
            rank = 2 if asked else 1
        else:
            rank = 0
        if rank:
            if modality not in strength:
                out.pairs.append((modality, decision))
                strength[modality] = rank
            elif rank > strength[modality]:
                out.pairs = [(m, decision if m is modality else d) for m, d in out.pairs]
                strength[modality] = rank
        elif w.lemma in lx.VAGUE and out.vague is None:
            out.vague = w.raw
        elif w.lemma in lx.UNSUPPORTED and out.unsupported is None:
            out.unsupported = (w.raw, lx.UNSUPPORTED[w.lemma])
    return out


def compares(w: Word) -> bool:
    """ "warmest", "hotter", "most", "highest": the words ask for a comparison, not a reading."""
    if w.lemma in lx.COMPARATIVES or w.raw in lx.COMPARATIVES:
        return True
    return w.raw != w.lemma and w.lemma in lx.CRITERIA and w.raw.endswith(("est", "er"))
