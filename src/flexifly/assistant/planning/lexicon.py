"""The rules planner's vocabulary, as tables: every word it knows and what the word means for a plan.

Keys are lemmas (see :func:`flexifly.assistant.planning.text.lemma_candidates`): "warmest" and "warmer" reach
"warm", "keys" reaches "key", "spilled" reaches "spill". A word may play several roles ("light" is a criterion and a
state object; "place" is a generic place and an actuation verb); the planner asks each table in turn.
Numbers (thresholds, durations) and where they come from are documented in ``docs/planning.md``.
"""

from __future__ import annotations

from dataclasses import dataclass
from importlib import resources
from typing import Any

import yaml

from flexifly.assistant.planning.plan import Decision, Modality

MAX, MIN = Decision.MAXIMUM, Decision.MINIMUM
T, H, L, PM, CO2, ALC, CAM = (
    Modality.TEMPERATURE,
    Modality.HUMIDITY,
    Modality.LIGHT,
    Modality.PM25,
    Modality.CO2,
    Modality.ALCOHOL,
    Modality.CAMERA,
)


def _expand(table: dict[str, list[str]]) -> dict[str, str]:
    """{canonical: synonyms} -> {word: canonical}, the canonical word included."""
    out: dict[str, str] = {}
    for canonical, synonyms in table.items():
        out[canonical] = canonical
        for s in synonyms:
            out[s] = canonical
    return out


# --- the tables are data: data/vocabulary.yaml, one line per synonym group ---------------------------------------
def _vocabulary() -> dict[str, Any]:
    """The vocabulary file, parsed by libyaml when PyYAML has it (a twentieth of the pure-Python parser's 0.1 s at
    every start; the same tables) and by the pure-Python safe loader otherwise."""
    text = resources.files("flexifly.assistant.planning").joinpath("data/vocabulary.yaml").read_text("utf-8")
    loader = getattr(yaml, "CSafeLoader", yaml.SafeLoader)
    data: dict[str, Any] = yaml.load(text, Loader=loader)  # a safe loader, C or Python
    return data


_DATA = _vocabulary()


def _words(name: str) -> frozenset[str]:
    """A set of words: ``name: [word, ...]``."""
    return frozenset(str(w) for w in _DATA[name])


def _mapping(name: str) -> dict[str, str]:
    """``name: {word: meaning}``, in the file's order."""
    return {str(k): str(v) for k, v in _DATA[name].items()}


def _groups(name: str) -> dict[str, list[str]]:
    """``name: {key: [word, ...]}``, one line per group, in the file's order."""
    return {str(k): [str(w) for w in (v or [])] for k, v in _DATA[name].items()}


def _inverted(name: str) -> dict[str, str]:
    """{word: key} from ``name: {key: [word, ...]}`` (what the words ask for)."""
    return {w: key for key, words in _groups(name).items() for w in words}


def _numbers(name: str) -> dict[str, float]:
    return {str(k): float(v) for k, v in _DATA[name].items()}


def _criterion_key(key: str) -> tuple[Modality, Decision]:
    """ "temperature maximum" -> (Modality.TEMPERATURE, Decision.MAXIMUM)."""
    modality, decision = key.split()
    return Modality(modality), Decision(decision)


# --- criteria: a word that names a quantity and a direction (before negation) ---------------------------------
_CRITERIA_WORDS: dict[tuple[Modality, Decision], tuple[str, ...]] = {
    _criterion_key(k): tuple(v) for k, v in _groups("criteria").items()
}
CRITERIA: dict[str, tuple[Modality, Decision]] = {
    w: key for key, words in _CRITERIA_WORDS.items() for w in words
}

CRITERION_WORDS: dict[tuple[Modality, Decision], str] = {
    _criterion_key(k): str(v) for k, v in _mapping("criterion_words").items()
}
"""Plain word for each criterion; the first eight, in this order, are the clarification options."""

CLARIFY_OPTIONS: tuple[tuple[Modality, Decision], ...] = (
    (T, MAX),
    (T, MIN),
    (H, MAX),
    (H, MIN),
    (L, MAX),
    (L, MIN),
    (PM, MIN),
    (CO2, MIN),
)

ADJECTIVES = frozenset(w for words in _CRITERIA_WORDS.values() for w in words)
"""Criterion words that take -er/-est (used to add inflected forms for typo matching)."""

UNSUPPORTED: dict[str, str] = _mapping("unsupported")
"""Criteria no FlexiFly module measures: the planner says so instead of guessing."""

VAGUE = _words("vague")
"""Non-specific adjectives (seed: "best" could mean warmest, coolest, ...): they trigger a clarification question."""

NEGATORS = _words("negators")
"""Words that turn the next criterion around ("out of the sunlight" = darkest, "least humid" = driest)."""

NEGATION_WINDOW = 4
"""A negator applies to a criterion at most this many words after it."""

# --- things the cameras look for -------------------------------------------------------------------------------
OBJECTS: dict[str, str] = _expand(_groups("objects"))
"""Objects to find with the camera: {synonym: canonical name given to the detector}."""

ANIMALS = _words("animals")
"""Objects that can receive a delivery ("give the cat some food"): the cameras find them as the destination."""

PEOPLE = _words("people")

PAYLOADS: dict[str, str] = _expand(_groups("payloads"))
"""Payloads the actuator module carries, canonicalised so the ground station loads the right one."""

SEATS = ("chair", "sofa", "armchair", "stool")  # a "bench" in a lab or office is a work bench, not a seat
PLANT_PLACES = ("windowsill", "table", "desk", "shelf", "counter", "coffee table", "bench")
WORK_PLACES = ("desk", "table", "chair")
GENERIC_PLACES = ("table", "desk", "counter", "shelf", "bench", "coffee table")
"""Surfaces things stand on; "floor" is no candidate spot (the whole floor is not a place to fly to)."""
"""Default candidate places when a command says only "place", "spot" or "area"."""

FURNITURE = _words("furniture")
"""Place nouns passed to the cameras as they are ("the warmest chair" looks at chairs only)."""

PURPOSES: dict[str, tuple[str, ...]] = {
    "sit": SEATS,
    "seat": SEATS,
    "sitting": SEATS,
    "rest": SEATS,
    "relax": SEATS,
    "plant": PLANT_PLACES,
    "flower": PLANT_PLACES,
    "herb": PLANT_PLACES,
    "grow": PLANT_PLACES,
    "work": WORK_PLACES,
    "study": WORK_PLACES,
    "read": WORK_PLACES,
    "sleep": ("bed", "sofa"),
    "nap": ("bed", "sofa"),
}
"""A purpose word -> the places where such a spot can be."""

GENERIC_PLACE_WORDS = _words("generic_place_words")

MODALITY_HINTS: dict[Modality, tuple[str, ...]] = {
    T: ("heater", "radiator", "kettle", "window"),
    H: ("kettle", "sink", "plant"),
    L: ("window", "lamp"),
    PM: ("stove", "candle"),
    CO2: ("desk", "sofa"),
    ALC: ("bench", "bottle"),
}
"""Sources of each quantity worth a look when the command names no place ("the warmest area")."""


# --- state questions and surveillance events ---------------------------------------------------------------------
@dataclass(frozen=True)
class Condition:
    """What a state question or a watched event means for a leg."""

    modality: Modality
    decision: Decision
    event: str
    targets: tuple[str, ...]


UP, DOWN = Decision.ABOVE_AMBIENT, Decision.BELOW_AMBIENT

STATE_OBJECTS: dict[str, Condition] = {
    **{w: Condition(T, UP, "on", (w,)) for w in ("stove", "kettle", "heater", "radiator", "fireplace")},
    # a hob or an oven is what a floor plan calls the stove; a soldering iron is what a camera sees
    **{
        w: Condition(T, UP, "on", ("stove", w))
        for w in ("oven", "hob", "cooker", "burner", "stovetop", "grill")
    },
    "iron": Condition(T, UP, "on", ("soldering iron", "iron")),
    # appliances that heat the air around them while on: the same temperature check at what the cameras find
    "coffeemachine": Condition(T, UP, "on", ("coffee machine",)),
    "boiler": Condition(T, UP, "on", ("boiler",)),
    "hotplate": Condition(T, UP, "on", ("hot plate", "stove")),
    "hairdryer": Condition(T, UP, "on", ("hair dryer",)),
    "straightener": Condition(T, UP, "on", ("hair straightener",)),
    "3dprinter": Condition(T, UP, "on", ("3d printer", "printer")),
    **{w: Condition(H, UP, "running", ("faucet", "sink")) for w in ("faucet", "tap", "sink")},
    "shower": Condition(H, UP, "running", ("shower",)),
    **{w: Condition(H, UP, "running", ("bath", "faucet")) for w in ("bath", "bathtub", "tub")},
    **{w: Condition(PM, UP, "food burning", (w, "stove")) for w in ("pan", "pot", "saucepan", "wok")},
    # a toaster heats the air around it while on, as a kettle does ("is the toaster on?")
    "toaster": Condition(T, UP, "on", ("toaster",)),
    "humidifier": Condition(H, UP, "on", ("humidifier",)),
    **{w: Condition(T, DOWN, "open", ("fridge",)) for w in ("fridge", "refrigerator", "freezer")},
    **{w: Condition(L, UP, "on", ("lamp",)) for w in ("lamp", "lights")},
    "light": Condition(L, UP, "on", ("lamp", "ceiling light")),
}
"""Objects whose state a sensor can tell (seed: stove -> temperature, faucet -> humidity), and how."""

OCCUPANCY: dict[str, bool] = {w: key == "occupied" for key, ws in _groups("occupancy").items() for w in ws}
"""Words for whether a seat or a room has somebody in it (True: somebody is)."""

UNSENSED_STATES = _words("unsensed_states")
"""Things whose open/closed state no module tells (a closed window shows no reading of its own, and a camera
seeing a window frame cannot tell whether it is latched)."""

NOT_TASKS: dict[str, str] = _inverted("not_tasks")
"""Requests for an assistant's other jobs (unless something is to be found: "where is my alarm clock?")."""

SWITCH_VERBS: dict[str, str] = _inverted("switch_verbs")
"""Verbs that ask to change a state, and what the drone cannot do (it senses, looks and drops payloads)."""

_BURN = Condition(PM, UP, "food burning", ("stove", "oven", "pan"))
_SPILL = Condition(ALC, UP, "chemical spill", ("bench", "table", "counter", "desk"))
_WATER = Condition(H, UP, "water leak", ("sink", "faucet", "floor"))
_BOIL = Condition(H, UP, "boiling", ("kettle", "stove"))
_BOIL_OVER = Condition(H, UP, "boiling over", ("kettle", "stove"))
EVENTS: dict[str, Condition] = {
    **dict.fromkeys(
        ("burn", "burning", "burnt", "smoke", "smoking", "scorch", "char", "fire", "overcook"), _BURN
    ),
    **dict.fromkeys(
        (
            "spill",
            "chemical",
            "solvent",
            "fume",
            "vapour",
            "vapor",
            "gas",
            "acetone",
            "leakgas",
            "ethanol",
            "ethanolbottle",
        ),
        _SPILL,
    ),
    **dict.fromkeys(("leak", "drip", "flood", "overflow", "puddle", "leaking", "dripping"), _WATER),
    "boil": _BOIL,
    "boilover": _BOIL_OVER,
    "overheat": Condition(T, UP, "overheating", GENERIC_PLACES),
    "freeze": Condition(T, DOWN, "freezing", GENERIC_PLACES),
}
"""Events a sensor sees (seed: food burning -> PM2.5, chemical spill -> alcohol)."""

THRESHOLDS_ABOVE_AMBIENT: dict[Modality, float] = {
    T: 5.0,  # °C: a hob or kettle heats nearby air far more; SHT3x accuracy ±0.2 °C makes 5 °C unmistakable
    H: 10.0,  # % RH: running water raises local RH by tens of points; SHT3x accuracy ±2 % RH
    L: 50.0,  # lux: a lamp at 1-2 m adds 100+ lux; BH1750 resolves 1 lux
    PM: 35.0,  # µg/m³: US EPA 24-h PM2.5 standard; cooking smoke spikes reach hundreds
    CO2: 700.0,  # ppm: ASHRAE 62 indoor-over-outdoor differential for acceptable air
    ALC: 20.0,  # ppm: MQ-3's lower detection bound, 0.04 mg/L ethanol ≈ 21 ppm
}
"""Default margin over the ambient baseline for state and surveillance legs, in the modality's unit."""

DEFAULT_WATCH_S = 600.0
"""Surveillance watch length when the command gives none: 10 minutes (our choice; the seed gives none)."""

TIME_UNITS_S: dict[str, float] = _numbers("time_units_s")

TIME_OF_DAY_S: dict[str, float] = _numbers("time_of_day_s")
"""Watch lengths for a time of day named instead of a duration ("monitor the lab tonight"): a night or a
working day is 8 h, a morning, afternoon or evening 4 h (our estimates). These words are never the thing watched."""

# --- verbs, function words ---------------------------------------------------------------------------------------
ACT_VERBS = _words("act_verbs")
PUT_VERBS = _words("put_verbs")
"""Actuation verbs that name a place rather than a person as the destination."""

WATCH_VERBS = _words("watch_verbs")
NOTIFY_VERBS = _words("notify_verbs")
CONDITIONS = _words("conditions")
ONGOING = _words("ongoing")
CHANGES = _words("changes")
"""After "tell me if": a state about to change ("if the heater comes on") is watched, not checked once."""
FLOOR_KIND_STAND_IN = "flooritem"
"""A furniture word of the lexicon's own that stands for a floor plan's kind the lexicon does not know."""
FEELING = _words("feeling")
"""Before a criterion, these make it the person's feeling: "I'm freezing" asks for warmth."""
NEEDS: dict[str, str] = _mapping("needs")
"""How a person says what they need ("I'm thirsty"): the payload that meets it."""
BODY_PARTS = _words("body_parts")
"""Parts of the body: "my hands are cold" is a feeling, as "I'm cold" is."""
IMPERATIVE_WATCH_VERBS = _words("imperative_watch_verbs")
"""Watch verbs only at the start of a request ("mind the oven")."""
LIFT_VERBS = _words("lift_verbs")
"""Verbs for moving what the station did not load ("carry the laundry upstairs"): refused."""
CONSUME_VERBS: dict[str, str] = _mapping("consume_verbs")
"""What one eats or drinks, by the verb: "something to eat" is a snack."""

STATE_STARTS = _words("state_starts")
NOW_WORDS = _words("now_words")
STATE_WORDS = _words("state_words")
WH = _words("wh")
FIND_WORDS = _words("find_words")
CONJUNCTIONS = _words("conjunctions")
PERSON_DEST = _words("person_dest")
DETERMINERS = _words("determiners")
PREPOSITIONS = _words("prepositions")
FILLER = _words("filler")
"""Words that carry no content for noun extraction and are never typo-corrected."""

PHRASES: dict[str, str] = _mapping("phrases")
"""Multi-word expressions folded into one token before tokenising (longest first)."""

CONTRACTIONS: dict[str, str] = _mapping("contractions")

IRREGULAR: dict[str, str] = _mapping("irregular")
"""Forms the suffix rules would get wrong, or that a table lists as they are."""

NUMBER_WORDS: dict[str, float] = _numbers("number_words")
REFERENCES = _words("references")
"""Destination words that point back at the previous sensing leg ("find the warmest area and put poison there")."""
ABSENCE = _words("absence")
APPEARANCE = _words("appearance")
"""Verbs of a thing coming or going ("tell me if a box appears"): never part of the thing's name."""

COMMON_WORDS = _words("common_words")
"""Everyday words that are never typo-corrected into a lexicon word ("food" must not become "flood")."""

ROOM_PLACES: dict[str, tuple[str, ...]] = {
    "kitchen": ("stove", "counter", "sink"),
    "kitchenette": ("stove", "counter", "sink"),
    "bathroom": ("sink",),
}
"""A room named as a place ("is there smoke in the kitchen?") is the fixtures a floor plan has there."""

# --- measurements: "how warm is the kitchen?", "what's the CO2 in the office?", "check the air quality" ------------
MEASURE_NOUNS: dict[str, tuple[Modality, ...]] = {
    k: tuple(Modality(m) for m in v) for k, v in _groups("measure_nouns").items()
}
"""Nouns that name what to measure (not which way): air quality is fine dust and CO2, the two an indoor air
monitor reports."""

MEASURE_VERBS = _words("measure_verbs")
"""Verbs that ask for a reading ("measure the humidity in the bedroom", "tell me the temperature")."""

COMPARATIVES = _words("comparatives")
"""Words that turn a measurement into a comparison ("the highest temperature" is a place to find)."""

ROOMS: dict[str, str] = _expand(_groups("rooms"))
"""Room names, for measurements ("how warm is the kitchen?"): a room is its air, sensed across it, not its
fixtures. The space's own room ids are matched to these names by the executor."""

ROOMS_TARGET = "room"
"""The one target of an ID leg that compares the space's rooms ("which room is the brightest?")."""

WHOLE_SPACE = _words("whole_space")
"""Words for the whole space ("what's the air quality at home?")."""


# --- vague targets ------------------------------------------------------------------------------------------------
VAGUE_THINGS = _words("vague_things")
"""Words that name no target ("help me find my stuff", "keep an eye on the lab", "tell me if anything goes
wrong"): a command whose only nouns are these asks what it is about instead of looking for the word."""

TARGET_QUESTIONS: dict[str, str] = {
    "id": "What should I look for?",
    "state": "What should I check?",
    "surveillance": "What should I watch for?",
}
"""The question asked, per task class, when a command names nothing to find, check or watch."""

TARGET_EXAMPLES: dict[str, tuple[tuple[str, str], ...]] = {
    "id": (
        ("your phone", "where is my phone?"),
        ("your keys", "where are my keys?"),
        ("your wallet", "where is my wallet?"),
        ("your glasses", "where are my glasses?"),
        ("the remote", "where is the remote?"),
    ),
    "state": (
        ("the stove", "is my stove still on?"),
        ("the faucet", "is the faucet still running?"),
        ("the fridge door", "is the fridge open?"),
        ("the lamp", "is the lamp on?"),
    ),
    "surveillance": (
        ("food burning", "tell me if the food burns"),
        ("a chemical spill", "tell me if any chemicals spill"),
        ("a water leak", "tell me if water leaks"),
        ("something boiling over", "tell me if the kettle boils over"),
    ),
}
"""The options of those questions: (what the option says, the command it stands for), commonly lost things and
the states and events the sensor modules can tell."""

FOUND_REFERENCES = _words("found_references")
"""What "bring it / them" may point at after a find: the thing found (which the drone cannot pick up)."""
HERE_WORDS = _words("here_words")
"""Words after a carrying verb that name no item ("bring them here")."""
CARRY_VERBS = _words("carry_verbs")
"""Verbs asking the drone to carry something to the person."""
NEGATIONS = _words("negations")
"""Never part of a thing's name ("I can't find it")."""
RUNNING_WORDS = _words("running_words")
"""With "water": the tap is running ("is the water running?")."""


# --- newer tables (data/vocabulary.yaml) ------------------------------------------------------------------------
POLITE: frozenset[str] = frozenset(str(w) for w in _DATA["polite"])
"""Words that carry no request of their own ("please can you ..."), skipped before a clause's first content word."""
ORDINALS: dict[str, int] = {str(k): int(v) for k, v in _DATA["ordinals"].items()}
"""An answer by position ("the second"); -1 is the last option."""
PAYLOAD_QUESTION: str = str(_DATA["payload_question"])
PAYLOAD_EXAMPLES: tuple[tuple[str, str], ...] = tuple((str(a), str(b)) for a, b in _DATA["payload_examples"])
"""The options of the question a delivery that names nothing asks: (what the option says, its command)."""
AVERSIONS: dict[str, tuple[Modality, Decision]] = {
    str(k): (Modality(v[0]), Decision(v[1])) for k, v in _DATA["aversions"].items()
}
"""What a person suffers from: they want less of it, whatever negator is near ("less glare" = darker)."""
COMPLAINT_INTENSIFIERS = frozenset(str(w) for w in _DATA["complaint_intensifiers"])
"""Before a criterion ("the air is so dry"): a complaint, the person wants the other way."""
WATCHED_FOOD = frozenset(str(w) for w in _DATA["watched_food"])
"""Food a watch is about: watching it is watching for it to burn."""
READING_WORDS = frozenset(str(w) for w in _DATA["reading_words"])
"""After a delivery verb, these ask for a reading ("give me a reading of the temperature")."""
WHILE_PEOPLE = frozenset(str(w) for w in _DATA["while_people"])
"""A clause "while I ..." is context of the request, not a task of its own."""
PAIN_WORDS = frozenset(str(w) for w in _DATA["pain_words"])
"""Words of pain: the criterion they are said of is what the person suffers from ("my eyes hurt from the light")."""
IMPERATIVE_JOBS: dict[str, str] = _inverted("imperative_jobs")
"""Verbs of jobs the drone cannot do, asked as an imperative ("book a taxi", "make me a coffee"): {verb: job}."""
EMOJI: dict[str, str] = _mapping("emoji")
"""Emoji said among words ("where's my 📱"): the word each stands for."""
FALLING_WORDS = frozenset(str(w) for w in _DATA["falling_words"])
RISING_WORDS = frozenset(str(w) for w in _DATA["rising_words"])
"""A watched or checked reading that falls or rises ("... drops below 18", "... goes above 25"): its direction."""
ENSURE_WORDS = frozenset(str(w) for w in _DATA["ensure_words"])
""""make sure ...": a watch for an event ("... the pasta doesn't burn"), a check of a state ("... the oven is off")."""

# --- for other layers: one home for these words (the task handlers and the route benchmark's layouts read them)
SEAT_LABELS: frozenset[str] = frozenset(SEATS)
"""Targets that make a "place to sit" question (the seats of ``PURPOSES["sit"]``)."""
SPILL_SURFACES: tuple[str, ...] = EVENTS["spill"].targets
"""Where a chemical spill is watched (the targets of the spill event)."""
