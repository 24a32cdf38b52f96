"""What the rules planner refuses before planning, each with a plain answer saying what FlexiFly can do instead:
commands that are empty, too long, wordless or not in English (:func:`validate_command`), switching things
("turn off the stove"), other assistants' jobs ("set a timer"); and capitalised unknown words read as people."""

from __future__ import annotations

import re
from collections.abc import Sequence

from flexifly.assistant.planning import lexicon as lx
from flexifly.assistant.planning.plan import PlanError
from flexifly.assistant.planning.text import (
    MAX_COMMAND_CHARS,
    Word,
    known_words,
    lemma_candidates,
    unknown_words,
)

SUPPORTED = "temperature, humidity, light, PM2.5, CO2 and alcohol vapour, or look with its camera"


def refuse_switching(words: Sequence[Word]) -> None:
    """ "turn off the stove": say the drone cannot switch things, and how to check them instead."""
    content = [w for w in words if w.lemma not in lx.POLITE]
    put_on = len(content) > 2 and content[0].lemma == "put" and content[-1].raw == "on"
    if put_on and content[-2].lemma in lx.STATE_OBJECTS:  # "put the kettle on": switch it on
        content = [Word(raw="switch", lemma="switch"), *content[1:]]
    if not content or content[0].lemma not in lx.SWITCH_VERBS:
        return
    thing = next(
        (w for w in content[1:] if w.lemma in lx.STATE_OBJECTS or w.lemma in lx.UNSENSED_STATES), None
    )
    if thing is None:
        return
    cannot = lx.SWITCH_VERBS[content[0].lemma]
    if thing.lemma in lx.STATE_OBJECTS:
        verb = "are" if thing.raw.endswith("s") else "is"
        offer = f'I can check it for you: ask "{verb} the {thing.raw} {lx.STATE_OBJECTS[thing.lemma].event}?"'
    else:
        offer = f"Nor can I tell whether the {thing.raw} is open"
    raise PlanError(f"I cannot {cannot}: the drone senses, looks and drops payloads. {offer}.")


_CAPITALISED = re.compile(r"\b[A-Z][a-z]+\b")


def unknown_names(text: str) -> str:
    """Capitalised words inside a sentence that no table knows and no determiner precedes are names of people
    ("where is Bob?", "is Carol in the kitchen?"); not "the Dyson fan", "my Kindle" or "Bob's keys"."""

    def is_name(m: re.Match[str]) -> bool:
        before = text[: m.start()].rstrip()
        if not before or before[-1] in ".!?":
            return False  # the first word of a sentence is capitalised anyway
        previous = before.split()[-1].lower()
        if previous in lx.DETERMINERS or previous in ("his", "her", "their", "its"):
            return False
        if text[m.end() : m.end() + 2] in ("'s", "’s"):
            return False
        known = known_words()
        return not any(c in known for c in lemma_candidates(m.group(0).lower()))  # no typo matching: names

    return _CAPITALISED.sub(lambda m: "the person" if is_name(m) else m.group(0), text)


def _imperative_job(words: Sequence[Word]) -> str | None:
    """The job a request asks for as an imperative the drone cannot do ("book a taxi", "make me a coffee", "call
    my mum": ``IMPERATIVE_JOBS``): its verb first, then whom or what (a determiner or a person); None when it is
    conditional ("call me if the stove is on" is a watch) or the verb is a noun ("dust levels in the lab?")."""
    content = [w for w in words if w.lemma not in lx.POLITE or w.raw in lx.IMPERATIVE_JOBS]
    if len(content) < 2 or any(w.lemma in lx.CONDITIONS for w in words):
        return None
    verb, nxt = content[0], content[1]
    job = lx.IMPERATIVE_JOBS.get(verb.raw) or lx.IMPERATIVE_JOBS.get(verb.lemma)
    whom = nxt.lemma in lx.DETERMINERS or nxt.lemma in lx.PERSON_DEST or nxt.raw in {"up", "out", "some"}
    tells = (
        verb.lemma in lx.NOTIFY_VERBS
        and any(  # "text me the temperature": a reading, told
            w.lemma in lx.MEASURE_NOUNS
            or w.lemma in lx.CRITERIA
            or w.lemma in lx.EVENTS
            or w.lemma in lx.OBJECTS
            for w in content[1:]
        )
    )
    return job if job is not None and whom and not tells else None


def refuse_other_jobs(words: Sequence[Word]) -> None:
    """ "set a timer", "play some music", "is it raining?", "book a taxi": say plainly that this is not what
    FlexiFly does."""
    lemmas = {w.lemma for w in words} | {w.raw for w in words}
    named = (
        None
        if lemmas & lx.FIND_WORDS
        else next((lx.NOT_TASKS[w.raw] for w in words if w.raw in lx.NOT_TASKS), None)
    )
    job = named or _imperative_job(words)  # "where is my alarm clock?" is a search; "make tea": the tea
    if job is not None:
        raise PlanError(
            f"I cannot {job}: FlexiFly finds things, checks states, reads the air and light, watches for events "
            "and delivers payloads in this space."
        )


CAN_DO = (
    'FlexiFly can find things ("where is my phone?"), check a state ("is the stove still on?"), read the air and '
    'light ("how warm is the kitchen?"), watch for an event ("tell me if the food burns") and deliver what its '
    'station loads ("bring me my medicine")'
)


"""What FlexiFly can do, said with every request it cannot take."""


def validate_command(command: str) -> str:
    """The stripped command; :class:`PlanError` (a plain answer saying what was understood and what FlexiFly can
    do) when it is empty, too long, has no words (only punctuation or emoji) or is not in English."""
    if not isinstance(command, str) or not command.strip():
        raise PlanError(f"the command is empty. {CAN_DO}.")
    text = " ".join(command.split())
    if len(text) > MAX_COMMAND_CHARS:
        raise PlanError(
            f"the command is {len(text)} characters long; the limit is {MAX_COMMAND_CHARS} (say it in a sentence). "
            f"{CAN_DO}."
        )
    letters = [c for c in text if c.isalpha()]
    if not letters:
        raise PlanError(f'I found no words in "{text[:40]}". {CAN_DO}.')
    foreign = sum(not c.isascii() for c in letters)
    if foreign >= 2 and foreign > 0.1 * len(letters):  # "où sont mes clés ?"; not "the café table"
        raise PlanError(f'I understand requests in English only, and "{text[:60]}" is not. {CAN_DO}.')
    words = re.findall(r"[a-z]{2,}", text.lower())
    unknown = unknown_words(text)
    if len(unknown) >= 2 and 2 * len(unknown) >= len(words):  # "wo ist mein Handy", "asdf qwer"
        shown = ", ".join(f'"{w}"' for w in unknown[:3])
        raise PlanError(f"I understand requests in English only, and do not know {shown}. {CAN_DO}.")
    return text
