"""Text handling for the rules planner: normalising, tokenising, lemmatisation-lite and typo matching.

Deliberately small and deterministic: suffix rules (-est, -er, -ing, -ed, -s) reduce a word to a lexicon lemma,
and :mod:`difflib` (ratio cut-offs plus a one-swap rule) repairs typos, so "wamrest", "phne" and "kyes" still land.
A word of English is never "repaired": "stapler" is a stapler, not a typo of "staler" (stale air, CO2); the word
list is pyspellchecker's English frequency dictionary (any word it counts is a word).
"""

from __future__ import annotations

import difflib
import re
from collections.abc import Iterable
from dataclasses import dataclass
from functools import lru_cache

from flexifly.assistant.planning import lexicon as lx

MAX_COMMAND_CHARS = 500
"""Longer commands are refused: they are not spoken requests and would only slow the planner and the models."""


@dataclass(frozen=True)
class Word:
    """One token: as typed (lower-cased) and its lexicon lemma (the token itself when nothing matched)."""

    raw: str
    lemma: str

    @property
    def known(self) -> bool:
        return self.lemma in known_words()


def _tables() -> Iterable[Iterable[str]]:
    return (
        lx.CRITERIA,
        lx.AVERSIONS,
        lx.UNSUPPORTED,
        lx.VAGUE,
        lx.NEGATORS,
        lx.OBJECTS,
        lx.PEOPLE,
        lx.PAYLOADS,
        lx.FURNITURE,
        lx.PURPOSES,
        lx.GENERIC_PLACE_WORDS,
        lx.STATE_OBJECTS,
        lx.EVENTS,
        lx.TIME_UNITS_S,
        lx.ACT_VERBS,
        lx.WATCH_VERBS,
        lx.NOTIFY_VERBS,
        lx.CONDITIONS,
        lx.STATE_STARTS,
        lx.NOW_WORDS,
        lx.STATE_WORDS,
        lx.WH,
        lx.FIND_WORDS,
        lx.CONJUNCTIONS,
        lx.PERSON_DEST,
        lx.DETERMINERS,
        lx.PREPOSITIONS,
        lx.FILLER,
        lx.PAIN_WORDS,
        lx.IMPERATIVE_JOBS,
        lx.ENSURE_WORDS,
    )


@lru_cache(maxsize=1)
def known_words() -> frozenset[str]:
    """Every lemma some lexicon table knows."""
    return frozenset(w for table in _tables() for w in table)


@lru_cache(maxsize=1)
def _fuzzy_forms() -> dict[str, str]:
    """Spellings typo matching compares against -> their lemma (lemmas plus -er/-est/-ing/-s forms)."""
    forms: dict[str, str] = {}
    for w in known_words():
        if len(w) < 4 or w in lx.FILLER or w in lx.DETERMINERS or w in lx.PREPOSITIONS or " " in w:
            continue
        forms[w] = w
        if w in lx.ADJECTIVES:
            stem = w[:-1] + "i" if w.endswith("y") else w
            for suffix in ("er", "est"):
                forms.setdefault((stem[:-1] if stem.endswith("e") else stem) + suffix, w)
        if w in lx.ACT_VERBS or w in lx.EVENTS:
            forms.setdefault((w[:-1] if w.endswith("e") else w) + "ing", w)
        forms.setdefault(w + "s", w)
    return forms


_REQUEST_VERBS = lx.ACT_VERBS | lx.WATCH_VERBS | {"find", "check", "locate", "look", "search"}
_COMMA_IMPERATIVE = re.compile(r",\s*(?=(?:" + "|".join(sorted(_REQUEST_VERBS)) + r")\b)")


_EMOJI = re.compile("|".join(re.escape(e) for e in sorted(lx.EMOJI, key=len, reverse=True)))
_INDEFINITE = frozenset(
    {"who", "anybody", "anyone", "everybody", "everyone", "somebody", "someone", "people"}
)
_OWNER = re.compile(r"\b(?:" + "|".join(sorted(lx.PEOPLE - _INDEFINITE)) + r")'s\s+(?=[a-z])")
"""A person's possessive before a thing ("mum's glasses", "the baby's bottle"); "someone's at the door" is none."""


def _comma_clauses(s: str) -> str:
    """A comma between two requests ends a clause: the part before it asks something itself (a wh-word or an
    imperative first) and an imperative follows ("where's the warmest room, take my meds there"). Other commas
    are not clause ends: "a bright, humid spot", "the air is so dry, find me a seat" (the complaint is the
    seat's criterion), "I'm thirsty, get me water" (the context is read with its request)."""
    out: list[str] = []
    for part in s.split(","):
        clause = re.split(r" \. ", " ".join(out).rsplit(" . ", 1)[-1] if out else "")[-1]
        first = next(iter(re.findall(r"[a-z]+", clause)), "")
        asks = first in lx.WH or first in _REQUEST_VERBS
        if out and asks and _COMMA_IMPERATIVE.match("," + part):
            out.append(" . " + part)
        elif out:
            out[-1] += "," + part
            continue
        else:
            out.append(part)
    return "".join(out)


def normalise(text: str) -> str:
    """Lower-case, expand contractions, fold multi-word phrases (``lexicon.PHRASES``) into single tokens."""
    s = text.lower().replace("’", "'").replace("‘", "'")
    s = _EMOJI.sub(lambda m: f" {lx.EMOJI[m.group(0)]} ", s) if _EMOJI.search(s) else s
    for short, long in lx.CONTRACTIONS.items():
        end = r"\b" if short[-1].isalnum() else ""  # a whole word: "wat" is "what", "water" is water
        s = re.sub(rf"\b{re.escape(short)}{end}", long, s)
    s = _OWNER.sub("", s)  # "grandad's walking stick": the stick (the cameras cannot tell whose)
    s = re.sub(r"(\w)'s\b", r"\1", s)  # possessive: "mom's" -> "mom"
    s = re.sub(r"pm\s*2[.,]\s*5", "pm25", s)
    s = re.sub(r"[?!;]", " . ", s)  # a question or exclamation ends a sentence, as a full stop does
    # a comma before an imperative ends a clause ("where's the warmest room, take my meds there"); other commas
    # do not ("a bright, humid spot")
    s = _comma_clauses(s)
    s = re.sub(r"[^a-z0-9.\s]", " ", s)
    s = re.sub(r"(?<!\d)\.|\.(?!\d)", " . ", s)
    s = " " + re.sub(r"\s+", " ", s).strip() + " "
    for phrase in sorted(lx.PHRASES, key=len, reverse=True):
        s = s.replace(f" {phrase} ", f" {lx.PHRASES[phrase]} ")
        s = s.replace(f" {phrase} ", f" {lx.PHRASES[phrase]} ")  # overlapping repeats
    return s.strip()


def lemma_candidates(token: str) -> list[str]:
    """Possible lemmas of ``token`` by suffix rules, most literal first ("sunniest" -> ..., "sunny")."""
    if token in lx.IRREGULAR:
        return [lx.IRREGULAR[token], token]
    out = [token]

    def add_stem(stem: str) -> None:
        if len(stem) < 2:
            return
        out.append(stem)
        if stem.endswith("i"):
            out.append(stem[:-1] + "y")
        if len(stem) > 2 and stem[-1] == stem[-2] and stem[-1] not in "ls":
            out.append(stem[:-1])
        out.append(stem + "e")

    for suffix in ("iest", "ier", "est", "er", "ing", "ed", "ies", "es", "s", "ly", "ness"):
        if token.endswith(suffix) and len(token) - len(suffix) >= 2:
            stem = token[: -len(suffix)]
            if suffix in ("iest", "ier", "ies"):
                out.append(stem + "y")
            else:
                add_stem(stem)
    if (
        len(token) > 3 and token.endswith("z") and token[-2] in "aeiouy"
    ):  # "keyz", "shoez": a plural said with z
        out.append(token[:-1] + "s")
    # least literal: the singular of a plural entry ("slipper" -> "slippers", "vitamin" -> "vitamins"); typo
    # matching used to reach these, and much else besides
    if len(token) >= 3 and token.isalpha() and not token.endswith("s"):
        out.append(token + "s")
    return out


def _one_swap(a: str, b: str) -> bool:
    """True when ``a`` becomes ``b`` by swapping two neighbouring letters ("kyes" -> "keys")."""
    if len(a) != len(b) or a == b:
        return False
    diff = [i for i in range(len(a)) if a[i] != b[i]]
    return len(diff) == 2 and diff[1] == diff[0] + 1 and a[diff[0]] == b[diff[1]] and a[diff[1]] == b[diff[0]]


@lru_cache(maxsize=1)
def _english() -> frozenset[str]:
    """Words of English (pyspellchecker's frequency dictionary, loaded once): its lower-cased keys read straight from
    the package's ``resources/en.json.gz`` (0.14 s), the same words a ``SpellChecker(language="en")`` holds without
    the counts and letter tables it also builds (0.22 s); through ``SpellChecker`` when that file is not there."""
    import gzip
    import json
    import pkgutil

    try:
        raw = pkgutil.get_data("spellchecker", "resources/en.json.gz")
    except OSError:
        raw = None
    if raw is None:
        from spellchecker import SpellChecker

        return frozenset(SpellChecker(language="en", distance=1).word_frequency.keys())
    return frozenset(key.lower() for key in json.loads(gzip.decompress(raw).decode("utf-8")))


def unknown_words(text: str) -> list[str]:
    """The words of ``text`` (2+ letters) that are neither English (the frequency dictionary) nor, after lemmas and
    typo repair, a lexicon word: "wo ist mein Handy" has two ("ist", "mein")."""
    tokens = re.findall(r"[a-z]+", text.lower())
    return [t for t in tokens if len(t) >= 2 and t not in _english() and lemmatise(t) not in known_words()]


@lru_cache(maxsize=4096)
def lemmatise(token: str) -> str:
    """The lexicon lemma of ``token``; a typo within the cut-offs is corrected; unknown words come back as they are."""
    known = known_words()
    for cand in lemma_candidates(token):
        if cand in known:
            return cand
    if len(token) < 4 or not token.isalpha() or token in lx.COMMON_WORDS or token in _english():
        return token
    forms = _fuzzy_forms()
    for form, lemma in forms.items():
        if _one_swap(token, form):
            return lemma
    cutoff = 0.8 if len(token) >= 7 else 0.84
    match = difflib.get_close_matches(token, list(forms), n=1, cutoff=cutoff)
    return forms[match[0]] if match else token


def tokenise(text: str) -> list[Word]:
    """Normalised words of ``text`` with their lemmas; '.' and ',' stay as separate tokens."""
    return [Word(raw=t, lemma=lemmatise(t)) for t in normalise(text).split()]
