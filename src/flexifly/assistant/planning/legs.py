"""One clause made into what a leg needs: a sensing request (:class:`Sense`), a delivery (:class:`Act`), or a
state / surveillance / find leg (:func:`condition_leg`, :func:`find_leg`)."""

from __future__ import annotations

from collections.abc import Collection, Sequence
from dataclasses import dataclass

from flexifly.assistant.planning import lexicon as lx
from flexifly.assistant.planning.criteria import FLIP, extract_criteria
from flexifly.assistant.planning.plan import (
    Decision,
    Leg,
    Modality,
    PlanError,
    Target,
    TargetKind,
    TaskClass,
)
from flexifly.assistant.planning.refusals import CAN_DO, SUPPORTED
from flexifly.assistant.planning.segments import Segment
from flexifly.assistant.planning.spans import (
    dedupe,
    measure_places,
    measured_modalities,
    noun_phrase,
    payload_of,
    places_in,
    rooms_named,
    thing_of,
    watch_s,
)
from flexifly.assistant.planning.text import Word


@dataclass
class Sense:
    """Locations to compare by criteria (one leg per criterion, sharing targets), or to measure at (``measure``:
    one state leg per modality, decision "measure")."""

    pairs: list[tuple[Modality, Decision]]
    vague: str | None
    places: list[Target]
    text: str
    generic: bool = False
    measure: bool = False

    def merge(self, other: Sense) -> None:
        for p in other.pairs:
            if all(m != p[0] for m, _ in self.pairs):
                self.pairs.append(p)
        self.vague = self.vague or other.vague
        self.places = dedupe(self.places + other.places)
        self.text = f"{self.text} and {other.text}"[:200]


@dataclass
class Act:
    payload: str | None  # None: the delivery named nothing (a question asks what)
    destination: list[Target]
    sense: Sense | None
    refers_back: bool
    text: str


def sense_of(seg: Segment) -> Sense:
    c = extract_criteria(seg.words)
    if c.unsupported and not c.pairs:
        word, what = c.unsupported
        raise PlanError(f'no FlexiFly module measures {what} ("{word}"); the drone can sense {SUPPORTED}')
    places = places_in(seg.words)
    lem = [w.lemma for w in seg.words]
    rooms = any(  # "which room", "the coolest room", "rooms"
        w.raw == "rooms"
        or (w.lemma == "room" and i and (lem[i - 1] in {"which", "what"} or lem[i - 1] in lx.CRITERIA))
        for i, w in enumerate(seg.words)
    )
    named = rooms_named(seg.words)
    room_words = {t.label for t in named}
    furniture = places_in(
        [w for w in seg.words if lx.ROOMS.get(w.lemma, lx.ROOMS.get(w.raw)) not in room_words]
    )
    if len(named) >= 2 and not furniture:  # "which is warmer, the kitchen or the bedroom?": those rooms
        places = named
    elif rooms and not places:  # "which room is the brightest?": the rooms themselves
        places = [Target(label=lx.ROOMS_TARGET, kind=TargetKind.PLACE)]
    elif named and (furniture or named[0].label not in lx.ROOM_PLACES):
        # "the coziest spot in the living room", "a chair in the bedroom": the candidates, in those rooms only
        hints = [t for m, _ in c.pairs for t in lx.MODALITY_HINTS[m]]
        base = furniture or [Target(label=t) for t in (*hints, *lx.GENERIC_PLACES)]
        places = dedupe(base + named)
    return Sense(pairs=list(c.pairs), vague=c.vague, places=places, text=seg.text)


def measure_of(seg: Segment, modules: Collection[Modality] | None) -> Sense:
    mods = measured_modalities(seg.words, modules=modules)
    return Sense(
        pairs=[(m, Decision.MEASURE) for m in mods],
        vague=None,
        places=measure_places(seg.words),
        text=seg.text,
        measure=True,
    )


def carry_found(seg: Segment, legs: Sequence[Leg]) -> str | None:
    """Why "... and bring them to me" after a find cannot be done (None when the segment is not that): the
    drone picks nothing up, it drops what the station loads into its hatch."""
    found = bool(legs) and legs[-1].task_class is TaskClass.ID and legs[-1].modality is Modality.CAMERA
    if seg.act_at < 0 or not found or seg.words[seg.act_at].lemma not in lx.CARRY_VERBS:
        return None
    after = seg.words[seg.act_at + 1 :]
    cut = next((i for i, w in enumerate(after) if w.lemma in lx.PREPOSITIONS), len(after))
    what = [
        w.lemma
        for w in after[:cut]
        if (w.lemma not in lx.PERSON_DEST or w.lemma == "them") and w.lemma not in lx.HERE_WORDS
    ]
    if not what or not set(what) <= lx.FOUND_REFERENCES:
        return None
    pronoun = "it" if what == ["it"] or what == ["one"] else "them"
    return (
        f"I cannot bring {pronoun} to you: the drone picks nothing up, it only drops what the ground station "
        "loads into its payload hatch (ask what the station holds)."
    )


def _consumed(words: Sequence[Word]) -> list[Word]:
    """ "something to eat" is a snack, "something to drink" water (``CONSUME_VERBS``): the payload in one word."""
    out = list(words)
    for i in range(len(out) - 2):
        what = lx.CONSUME_VERBS.get(out[i + 2].lemma) or lx.CONSUME_VERBS.get(out[i + 2].raw)
        thing = out[i].raw.isalpha() and out[i].lemma not in lx.PERSON_DEST | lx.PREPOSITIONS
        if thing and out[i + 1].lemma == "to" and what is not None:  # "something / a bite to eat"
            return [*out[:i], Word(raw=what, lemma=what), *out[i + 3 :]]
    return out


def act_of(seg: Segment, verb_at: int) -> Act:
    verb = seg.words[verb_at].lemma
    need = lx.NEEDS.get(verb) or lx.NEEDS.get(seg.words[verb_at].raw)
    needy = next(
        (lx.OBJECTS[w.lemma] for w in seg.words[:verb_at] if lx.OBJECTS.get(w.lemma) in lx.ANIMALS), None
    )
    if need is not None and needy is not None:  # "the cat is hungry": its food (or water), to the cat
        meal = "water" if need == "water" else "food"
        return Act(meal, [Target(label=needy, kind=TargetKind.OBJECT)], None, False, seg.text)
    if need is not None:  # "I'm parched": what meets the need, to the person
        return Act(need, [Target(label="person waving", kind=TargetKind.PERSON)], None, False, seg.text)
    after = _consumed(seg.words[verb_at + 1 :])
    if verb == "water" and (not after or after[0].lemma not in lx.PERSON_DEST):  # "water the plants / it"
        if extract_criteria(
            after
        ).pairs:  # "water the plant in the driest spot": find the spot, then water it
            sense = sense_of(Segment(words=list(after)))
            sense.generic = not sense.places
            return Act("water", [], sense, False, seg.text)
        if after and after[0].lemma in lx.REFERENCES:
            return Act("water", [], None, True, seg.text)
        places = places_in([w for w in after if w.lemma not in lx.PURPOSES])
        plants = [Target(label="plant", kind=TargetKind.PLACE)]
        return Act("water", places or plants, None, False, seg.text)
    person = False
    payload_words: list[Word] = []
    dest: list[Word] | None = None
    lead = next((i for i, w in enumerate(after) if w.lemma not in lx.DETERMINERS), len(after))
    animal = lx.OBJECTS.get(after[lead].lemma) if lead < len(after) else None
    rest = after[lead + 1 :]
    if animal in lx.ANIMALS and not any(w.lemma in lx.PREPOSITIONS - {"with"} for w in rest):
        # "give the cat some food", "feed the dog (with its pellets)": the animal receives it ("bring the cat
        # food to the kitchen" is cat food to a place)
        payload = payload_of([w for w in rest if w.lemma != "with"]) or ("food" if verb == "feed" else None)
        if payload is not None:
            return Act(payload, [Target(label=animal, kind=TargetKind.OBJECT)], None, False, seg.text)
    if verb == "feed":
        raise PlanError('whom should I feed? name the animal, e.g. "feed the cat"')
    for i, w in enumerate(after):
        nxt = after[i + 1].lemma if i + 1 < len(after) else ""
        if not payload_words and w.lemma in lx.PERSON_DEST and (w.lemma != "her" or nxt in lx.DETERMINERS):
            person = True
        elif w.lemma in lx.REFERENCES and w.lemma != "it" and payload_words:
            dest = [w]
            break
        elif payload_words and (w.lemma in {"somewhere", "anywhere"} or w.lemma in lx.CRITERIA):
            dest = list(after[i:])  # "put the plant somewhere warm"
            break
        elif w.lemma in lx.PREPOSITIONS and payload_words:
            dest = [] if w.lemma == "for" else list(after[i + 1 :])
            break
        else:
            payload_words.append(w)
    payload = payload_of(payload_words)
    text = seg.text
    if verb in lx.LIFT_VERBS and payload is not None and payload not in lx.PAYLOADS.values():
        raise PlanError(  # "carry the laundry upstairs"
            f"I cannot {verb} the {payload}: the drone picks nothing up, it only drops what its ground station "
            f"loads into its payload hatch. {CAN_DO}."
        )
    if payload is None:  # "bring me something", "fetch it": ask what, with options
        return Act(None, [], None, False, text)
    if dest:
        dest_lemmas = {w.lemma for w in dest}
        c = extract_criteria(dest)
        if c.pairs or c.vague or c.unsupported:
            sense = sense_of(Segment(words=dest))
            sense.generic = not sense.places
            return Act(payload, [], sense, False, text)
        if dest_lemmas & lx.REFERENCES:
            return Act(payload, [], None, True, text)
        if dest_lemmas & (lx.PERSON_DEST | lx.PEOPLE):
            return Act(payload, [Target(label="person waving", kind=TargetKind.PERSON)], None, False, text)
        places = places_in(dest)
        if not places:
            noun = noun_phrase(dest)
            places = [Target(label=noun, kind=TargetKind.PLACE)] if noun else []
        if places:
            return Act(payload, places, None, False, text)
    if verb in lx.PUT_VERBS and not person:
        return Act(payload, [Target(label=p) for p in lx.GENERIC_PLACES], None, False, text)
    return Act(payload, [Target(label="person waving", kind=TargetKind.PERSON)], None, False, text)


def _state_object_is_a_place(words: Sequence[Word]) -> bool:
    """ "is there a cup in the sink?", "are there dishes on the stove?": the sink is where to look, not whether
    it runs (a thing is asked about "there", and the state object follows a preposition)."""
    if "there" not in {w.lemma for w in words}:
        return False
    content = [w for w in words if w.lemma not in lx.DETERMINERS]
    return any(
        w.lemma in lx.STATE_OBJECTS and i > 0 and content[i - 1].lemma in lx.PREPOSITIONS
        for i, w in enumerate(content)
    )


def _appliance_meant(
    words: Sequence[Word], event: lx.Condition | None, task: TaskClass
) -> lx.Condition | None:
    """The event, unless a check means a heating appliance's state: "is the gas ring burning?" (the appliance is
    what burns: it is on), "did I leave the gas on?" (the gas cooker, not a gas leak). A watch keeps its event
    ("watch the oven for smoke")."""
    if event is None or task is not TaskClass.STATE:
        return event
    lemmas = {w.lemma for w in words}
    subject = next(
        (w for w in words if w.lemma not in lx.STATE_STARTS | lx.DETERMINERS | lx.POLITE | {"still"}), None
    )
    heater = subject is not None and subject.lemma in lx.STATE_OBJECTS
    burning = any(w.raw.startswith("burn") for w in words) and not lemmas & lx.WATCHED_FOOD
    if heater and subject is not None and burning and event is lx.EVENTS["burn"]:
        meant = lx.STATE_OBJECTS[subject.lemma]
        if meant.modality is Modality.TEMPERATURE:
            return meant
    leak = {"spill", "leak", "leakgas", "smell", "chemical", "solvent", "fume"}
    if event is lx.EVENTS["gas"] and "gas" in lemmas and lemmas & {"on", "off", "lit"} and not lemmas & leak:
        return lx.STATE_OBJECTS["hob"]
    return event


def condition_leg(seg: Segment, task: TaskClass) -> Leg | None:
    """A state or surveillance leg: an event, a state object, a criterion, or a camera check; None when the
    segment names nothing to check or watch ("keep an eye on the lab")."""
    words = seg.words
    if task is TaskClass.SURVEILLANCE:
        verb = next((i for i, w in enumerate(words) if w.lemma in lx.WATCH_VERBS), None)
        words = words if verb is None else words[:verb] + words[verb + 1 :]
    named = places_in(words)
    watch = watch_s(words) if task is TaskClass.SURVEILLANCE else None
    cond = next((lx.EVENTS[w.lemma] for w in words if w.lemma in lx.EVENTS), None)
    cond = _appliance_meant(words, cond, task)
    if cond is None and not _state_object_is_a_place(words):
        cond = next((lx.STATE_OBJECTS[w.lemma] for w in words if w.lemma in lx.STATE_OBJECTS), None)
    lemmas = {w.lemma for w in words}
    if cond is None and "water" in lemmas and lemmas & lx.RUNNING_WORDS:  # "is the water running?": the tap
        cond = lx.STATE_OBJECTS["faucet"]
    if cond is None and task is TaskClass.SURVEILLANCE and lemmas & lx.WATCHED_FOOD:
        cond = lx.EVENTS["burn"]  # "keep an eye on the dinner": that it does not burn
    if (
        cond is not None
        and task is TaskClass.SURVEILLANCE
        and cond in lx.STATE_OBJECTS.values()
        and "off" in {w.raw for w in words}
        and cond.decision in FLIP
    ):  # "tell me if the lights go off": the reading drops
        cond = lx.Condition(cond.modality, FLIP[cond.decision], "off", cond.targets)
    if cond is not None:
        targets = [Target(label=t) for t in cond.targets]
        if cond in lx.EVENTS.values() and named:
            targets = named  # "tell me if chemicals spill on the table": watch the table only
        elif named:
            targets = targets + named
        return Leg(
            task_class=task,
            modality=cond.modality,
            decision=cond.decision,
            targets=dedupe(targets),
            threshold_above_ambient=lx.THRESHOLDS_ABOVE_AMBIENT[cond.modality],
            event=cond.event,
            watch_s=watch,
            text=seg.text,
        )
    c = extract_criteria(words)
    rooms = rooms_named(words)
    room_words = {t.label for t in rooms}
    furniture = places_in([w for w in words if lx.ROOMS.get(w.lemma, lx.ROOMS.get(w.raw)) not in room_words])
    if c.pairs and task is TaskClass.STATE and rooms and not furniture:
        # "is it dark in the bedroom?", "is it warm in the kitchen?": the room's reading answers it
        return Leg(
            task_class=task, modality=c.pairs[0][0], decision=Decision.MEASURE, targets=rooms, text=seg.text
        )
    if c.pairs:
        modality, decision = c.pairs[0]
        said = {w.raw for w in words}
        if decision is Decision.MAXIMUM and said & lx.FALLING_WORDS and not said & lx.RISING_WORDS:
            decision = Decision.MINIMUM  # "tell me if the temperature drops below 18"
        elif decision is Decision.MINIMUM and said & lx.RISING_WORDS and not said & lx.FALLING_WORDS:
            decision = Decision.MAXIMUM  # "tell me if the cold goes above ..." (rare, but as said)
        updown = Decision.ABOVE_AMBIENT if decision is Decision.MAXIMUM else Decision.BELOW_AMBIENT
        hints = [Target(label=t) for t in lx.MODALITY_HINTS[modality]]
        return Leg(
            task_class=task,
            modality=modality,
            decision=updown,
            targets=named or hints,
            threshold_above_ambient=lx.THRESHOLDS_ABOVE_AMBIENT[modality],
            event=lx.CRITERION_WORDS[(modality, decision)].replace("est", "er", 1).replace("most ", "more "),
            watch_s=watch,
            text=seg.text,
        )
    if c.unsupported:
        word, what = c.unsupported
        raise PlanError(f'no FlexiFly module measures {what} ("{word}"); the drone can sense {SUPPORTED}')
    occupied = next((lx.OCCUPANCY[x] for w in words for x in (w.raw, w.lemma) if x in lx.OCCUPANCY), None)
    rooms_or_seats = rooms + furniture
    if occupied is not None and rooms_or_seats:  # "is the sofa free?", "is the meeting room taken?"
        return Leg(
            task_class=task,
            modality=Modality.CAMERA,
            decision=Decision.PRESENT if occupied else Decision.ABSENT,
            targets=dedupe([Target(label="person", kind=TargetKind.PERSON), *rooms_or_seats]),
            watch_s=watch,
            event="taken" if occupied else "free",
            text=seg.text,
        )
    thing = thing_of(
        [
            w
            for w in words
            if w.lemma not in lx.STATE_WORDS | lx.ABSENCE | lx.UNSENSED_STATES
            and w.raw not in lx.OCCUPANCY
            and lx.ROOMS.get(w.lemma, lx.ROOMS.get(w.raw))
            not in room_words  # "watch the hall": where, not what
        ]
    )
    if thing is not None and thing.kind is TargetKind.PERSON:  # "is anyone in the kitchen?": the room itself
        named = rooms + furniture
    unsensed = [w.raw for w in words if w.lemma in lx.UNSENSED_STATES]
    if thing is None and unsensed and task is TaskClass.SURVEILLANCE and not lemmas & lx.STATE_WORDS:
        return (
            None  # "watch the front door (and tell me if somebody shows up)": where to watch, not its state
        )
    if thing is None and unsensed:
        locks = {"lock", "locked"}
        what = next((u for u in unsensed if u not in locks), unsensed[0])  # "the door", not "the lock"
        state = "locked" if locks & set(unsensed) and what not in locks else "open"
        raise PlanError(
            f"I cannot tell whether the {what} is {state}: no module senses that (the drone can sense "
            f'{SUPPORTED}). A reading by it may help: "what is the temperature by the {what}?"'
        )
    if thing is None:
        return None
    absent = bool(set(seg.lemmas) & lx.ABSENCE) or "not" in seg.lemmas
    return Leg(
        task_class=task,
        modality=Modality.CAMERA,
        decision=Decision.ABSENT if absent else Decision.PRESENT,
        targets=dedupe([thing, *named]),
        watch_s=watch,
        event="gone" if absent else "there",
        text=seg.text,
    )


def find_leg(seg: Segment) -> Leg | None:
    """A find leg for the object the segment names; None when it names none ("help me find my stuff")."""
    thing = thing_of(seg.words)
    if thing is None:
        return None
    return Leg(
        task_class=TaskClass.ID,
        modality=Modality.CAMERA,
        decision=Decision.PRESENT,
        # places the person names; not a purpose's ("where is my plant?" is not a search of plant spots only)
        targets=dedupe([thing, *places_in([w for w in seg.words if w.lemma not in lx.PURPOSES])]),
        text=seg.text,
    )
