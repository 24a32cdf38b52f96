"""The rules:// planner on many phrasings, most of them not in its lexicon verbatim."""

from __future__ import annotations

import pytest

from flexifly.assistant.planning import Decision, Modality, PlanError, TaskClass, create_planner
from flexifly.assistant.planning.rules import RulesPlanner

ID, STATE, SURV, ACT = TaskClass.ID, TaskClass.STATE, TaskClass.SURVEILLANCE, TaskClass.ACTUATION
CAM, T, H, L, PM, CO2, ALC, A = (
    Modality.CAMERA,
    Modality.TEMPERATURE,
    Modality.HUMIDITY,
    Modality.LIGHT,
    Modality.PM25,
    Modality.CO2,
    Modality.ALCOHOL,
    Modality.ACTUATOR,
)
MEASURE = Decision.MEASURE
MAX, MIN, UP, DOWN, HERE, GONE, DROP = (
    Decision.MAXIMUM,
    Decision.MINIMUM,
    Decision.ABOVE_AMBIENT,
    Decision.BELOW_AMBIENT,
    Decision.PRESENT,
    Decision.ABSENT,
    Decision.DELIVER_TO,
)

CASES: list[tuple[str, list[tuple[TaskClass, Modality | None, Decision | None]]]] = [
    # the seed's five example commands
    ("where is my phone?", [(ID, CAM, HERE)]),
    ("where is the warmest place to sit?", [(ID, T, MAX)]),
    ("is my stove still on?", [(STATE, T, UP)]),
    ("let me know if any chemicals spill", [(SURV, ALC, UP)]),
    ("bring me my medicine", [(ACT, A, DROP)]),
    # ID by camera, synonyms and typos
    ("Where did I leave my mobile?", [(ID, CAM, HERE)]),
    ("have you seen my cellphone", [(ID, CAM, HERE)]),
    ("I can't find my car keys", [(ID, CAM, HERE)]),
    ("wheres my walet", [(ID, CAM, HERE)]),
    ("where r my kyes", [(ID, CAM, HERE)]),
    ("find my specs please", [(ID, CAM, HERE)]),
    ("where is my umbrella", [(ID, CAM, HERE)]),
    # ID by sensor: synonyms, inflections, negations
    ("somewhere toasty to sit?", [(ID, T, MAX)]),
    ("which chair is the hottest", [(ID, T, MAX)]),
    ("where's the wamrest seat", [(ID, T, MAX)]),
    ("I want a chilly spot to sit", [(ID, T, MIN)]),
    ("find me the coolest bench", [(ID, T, MIN)]),
    ("where is the dampest corner", [(ID, H, MAX)]),
    ("where is it moist", [(ID, H, MAX)]),
    ("where's the driest shelf", [(ID, H, MIN)]),
    ("the spot with the least humidity", [(ID, H, MIN)]),
    ("a seat out of the sunlight", [(ID, L, MIN)]),
    ("a seat that is not too bright", [(ID, L, MIN)]),
    ("where is the dimmest place to read", [(ID, L, MIN)]),
    ("what's the sunniest spot for my plant", [(ID, L, MAX)]),
    ("brightest place to work", [(ID, L, MAX)]),
    ("where is the room with the freshest air", [(ID, CO2, MIN)]),
    ("where's the stuffiest part of the office", [(ID, CO2, MAX)]),
    ("where is the air cleanest", [(ID, PM, MIN)]),
    # sense + sense
    ("find me the coolest place to sit out of the sunlight", [(ID, T, MIN), (ID, L, MIN)]),
    ("What is the most humid and brightest location for placing a plant", [(ID, H, MAX), (ID, L, MAX)]),
    ("a warm and dry place to sit", [(ID, T, MAX), (ID, H, MIN)]),
    # state
    ("is the faucet running?", [(STATE, H, UP)]),
    ("did I leave the oven on?", [(STATE, T, UP)]),
    ("is the tap still dripping", [(STATE, H, UP)]),
    ("check if the kettle is on", [(STATE, T, UP)]),
    ("is the fridge open", [(STATE, T, DOWN)]),
    ("are the lights still on in the kitchen", [(STATE, L, UP)]),
    ("is it humid near the window", [(STATE, H, UP)]),
    ("is my food burning?", [(STATE, PM, UP)]),
    ("is there a cat on the sofa", [(STATE, CAM, HERE)]),
    ("is the coffee machine still on?", [(STATE, T, UP)]),  # appliances that heat the air while on
    ("did I leave the hair dryer on?", [(STATE, T, UP)]),
    ("is there water on the floor?", [(STATE, H, UP)]),  # a leak, checked like a running tap
    ("is it warmer in the bedroom than in the living room?", [(ID, T, MAX)]),  # which is (was: a reading)
    ("is the sofa more humid than the armchair?", [(ID, H, MAX)]),
    ("who is in the kitchen?", [(STATE, CAM, HERE)]),  # anyone there (was: what should I look for?)
    ("where is my alarm clock?", [(ID, CAM, HERE)]),  # a thing to find, though alarms are not FlexiFly's job
    # found by a probe of 150 requests written for it (none of them in this file before)
    ("I think I left the faucet on, can you check?", [(STATE, H, UP)]),  # a worry is a check (was an error)
    ("maybe the tap is still running?", [(STATE, H, UP)]),
    ("what temp is it in here", [(STATE, T, MEASURE)]),  # "temp" (was a search for a "temp")
    ("can you tell me how dry the air is in the nursery", [(STATE, H, MEASURE)]),  # not + PM2.5 + CO2
    ("how is the air in the kitchen?", [(STATE, PM, MEASURE), (STATE, CO2, MEASURE)]),
    ("give me the temperature and humidity of the kitchen", [(STATE, T, MEASURE), (STATE, H, MEASURE)]),
    ("let me know if the lights get left on in the office", [(SURV, L, UP)]),  # a change: watched
    ("tell me if the heater comes on", [(SURV, T, UP)]),
    ("tell me if the kettle is on", [(STATE, T, UP)]),  # now: checked
    ("I'm boiling, where can I sit?", [(ID, T, MIN)]),  # a feeling, not the boiling event
    ("is the hot plate on in the lab", [(STATE, T, UP)]),
    ("where is my plant?", [(ID, CAM, HERE)]),  # finds it; "where should I put my plant?" chooses a place
    ("where should I put the orchid", [(ID, None, None)]),
    ("are there any dirty dishes in the sink?", [(STATE, CAM, HERE)]),  # the sink is where (was: tap running)
    ("is there a pan on the stove?", [(STATE, CAM, HERE)]),
    ("tell me if the ethanol bottle leaks", [(SURV, ALC, UP)]),  # a chemical leaks: a spill (was: water)
    ("where is the ethanol?", [(ID, CAM, HERE)]),  # its bottle (was: the most alcohol vapour, 154 s)
    # from a second, held-out probe of 100 (88 as expected on first run)
    ("anything lying on my bed?", [(STATE, CAM, Decision.DESCRIBE)]),
    ("tell me what's on the lab bench", [(STATE, CAM, Decision.DESCRIBE)]),
    (
        "I put my thermos down somewhere and now it's gone",
        [(ID, CAM, HERE)],
    ),  # the person put it (no delivery)
    ("can I have my vitamins please", [(ACT, A, DROP)]),
    ("I'm sweating, which chair is coolest", [(ID, T, MIN)]),  # a feeling, then the choice (was a check)
    ("is the hair straightener still on?", [(STATE, T, UP)]),
    ("is the fridge door open?", [(STATE, T, DOWN)]),
    # surveillance
    ("let me know when my food is burning", [(SURV, PM, UP)]),
    ("tell me if anything starts smoking in the kitchen", [(SURV, PM, UP)]),
    ("alert me if the sink overflows", [(SURV, H, UP)]),
    ("warn me when something spills on the bench", [(SURV, ALC, UP)]),
    ("keep an eye on the oven", [(SURV, T, UP)]),
    ("notify me when someone comes in", [(SURV, CAM, HERE)]),
    ("tell me when the kettle boils", [(SURV, H, UP)]),
    ("let me know if it gets too hot in here", [(SURV, T, UP)]),
    ("tell me if there is a gas leak", [(SURV, ALC, UP)]),
    # actuation, multi-leg
    ("can you please bring me a snack", [(ACT, A, DROP)]),
    ("I need my pills", [(ACT, A, DROP)]),
    ("bring me my medicine and a snack", [(ACT, A, DROP), (ACT, A, DROP)]),
    ("drone, fetch my meds and some chocolate", [(ACT, A, DROP), (ACT, A, DROP)]),
    ("give grandma her pills", [(ACT, A, DROP)]),
    ("bring my medicine to the kitchen table", [(ACT, A, DROP)]),
    ("put poison in the warmest area", [(ID, T, MAX), (ACT, A, DROP)]),
    ("place rat poison in dark areas", [(ID, L, MIN), (ACT, A, DROP)]),
    ("put bait in the darkest and warmest corner", [(ID, L, MIN), (ID, T, MAX), (ACT, A, DROP)]),
    ("find the warmest area and put poison there", [(ID, T, MAX), (ACT, A, DROP)]),
    ("is my stove still on and tell me if my food burns", [(STATE, T, UP), (SURV, PM, UP)]),
    # found by the held-out benchmark on its first run, fixed since
    ("any idea where my phone went?", [(ID, CAM, HERE)]),
    ("I'm freezing, where should I sit?", [(ID, T, MAX)]),
    ("watch the pan and tell me if there is smoke", [(SURV, PM, UP)]),
    ("bring me a snack, then my pills", [(ACT, A, DROP), (ACT, A, DROP)]),
    ("my keys?", [(ID, CAM, HERE)]),
    # words of English are not typos of lexicon words ("stapler" was "staler": stale air, a CO2 search; "idea" was
    # "ideal", a vague word), and a "where" inside a sentence is a find
    ("where is the stapler?", [(ID, CAM, HERE)]),
    ("any idea where Bob is?", [(ID, CAM, HERE)]),
    ("do you know where my keys are?", [(ID, CAM, HERE)]),
    ("I have no idea where my phone is", [(ID, CAM, HERE)]),
    ("is there a place where I can sit in the sun?", [(ID, L, MAX)]),
    # vague: a pending leg
    ("where is the best place to sit?", [(ID, None, None)]),
    ("find me a nice spot for my plant", [(ID, None, None)]),
    ("where should I put my plant?", [(ID, None, None)]),
    ("put the plant somewhere good", [(ID, None, None), (ACT, A, DROP)]),
]


@pytest.fixture(scope="module")
def planner() -> RulesPlanner:
    return RulesPlanner()


@pytest.mark.parametrize(("command", "expected"), CASES, ids=[c for c, _ in CASES])
def test_phrasings(planner: RulesPlanner, command: str, expected: list) -> None:
    plan = planner.plan(command)
    got = [(leg.task_class, leg.modality, leg.decision) for leg in plan.legs]
    assert got == expected
    assert plan.needs_clarification == any(m is None for _, m, _ in expected)


def test_payloads_and_destinations(planner: RulesPlanner) -> None:
    plan = planner.plan("bring me my medicine and a snack")
    assert [leg.payload for leg in plan.legs] == ["medicine", "snack"]
    assert all(
        leg.targets[0].label == "person waving" and leg.targets[0].kind == "person" for leg in plan.legs
    )
    plan = planner.plan("bring my medicine to the kitchen table")
    assert [t.label for t in plan.legs[0].targets] == ["kitchen table"]
    plan = planner.plan("place rat poison in dark areas")
    assert plan.legs[1].payload == "poison" and plan.legs[1].deliver_to_leg == 0
    plan = planner.plan("put bait in the darkest and warmest corner")
    assert plan.legs[2].deliver_to_leg == 1
    assert all([t.label for t in leg.targets] == ["corner"] for leg in plan.legs[:2])


def test_targets(planner: RulesPlanner) -> None:
    seats = {t.label for t in planner.plan("where is the warmest place to sit?").legs[0].targets}
    assert {"chair", "sofa", "armchair"} <= seats and "bench" not in seats  # benches here are work benches
    assert [t.label for t in planner.plan("is my stove still on?").legs[0].targets] == ["stove"]
    assert "sink" in {t.label for t in planner.plan("is the faucet running?").legs[0].targets}
    phone = planner.plan("where is my cellphone").legs[0].targets[0]
    assert (phone.label, phone.kind) == ("phone", "object")
    assert [t.label for t in planner.plan("warn me when something spills on the bench").legs[0].targets] == [
        "bench"
    ]


def test_thresholds_and_watch(planner: RulesPlanner) -> None:
    stove = planner.plan("is my stove still on?").legs[0]
    assert stove.threshold_above_ambient == pytest.approx(5.0) and stove.event == "on"
    spill = planner.plan("let me know if any chemicals spill").legs[0]
    assert spill.watch_s == pytest.approx(600.0) and spill.event == "chemical spill"
    assert planner.plan("watch the stove for 20 minutes").legs[0].watch_s == pytest.approx(1200.0)
    assert planner.plan("alert me if the sink overflows in the next hour").legs[0].watch_s == pytest.approx(
        3600.0
    )
    assert planner.plan("tell me if my food burns for half an hour").legs[0].watch_s == pytest.approx(1800.0)


@pytest.mark.parametrize(
    ("command", "needle"),
    [
        ("", "empty"),
        ("   ", "empty"),
        ("x" * 600, "limit"),
        ("purple monkey dishwasher", "could not tell"),
        ("where is the quietest place to sit", "sound"),
        ("set a timer for 10 minutes", "cannot set timers"),  # was a delivery of a "timer"
        ("remind me to take my pills at 8", "cannot set timers"),  # was a search for the pills
        ("play some music", "cannot play music"),
        ("is it raining?", "cannot sense outdoors"),
        ("what's the temperature outside?", "cannot sense outdoors"),
    ],
)
def test_bad_commands(planner: RulesPlanner, command: str, needle: str) -> None:
    with pytest.raises(PlanError, match=f"(?i){needle}"):
        planner.plan(command)


def test_modules_limit() -> None:
    planner = create_planner("rules://?modules=temperature,camera,actuator")
    assert planner.plan("where is the warmest place to sit").legs[0].modality is Modality.TEMPERATURE
    with pytest.raises(PlanError, match="humidity module"):
        planner.plan("is the faucet running?")
    question = planner.plan("where is the best place to sit").question
    assert question is not None and [o.text for o in question.options] == ["warmest", "coolest"]
    with pytest.raises(PlanError, match="unknown module"):
        create_planner("rules://?modules=sonar")


def test_deterministic(planner: RulesPlanner) -> None:
    """Same command, same plan (its speed is `flexifly bench planning`'s mean_latency_ms, not a test's)."""
    commands = [c for c, _ in CASES]
    first = [planner.plan(c).model_dump_json() for c in commands]
    second = [planner.plan(c).model_dump_json() for c in commands]
    assert first == second


def test_state_versus_place_questions(planner: RulesPlanner) -> None:
    assert planner.plan("is the room too dark").legs[0].decision is Decision.BELOW_AMBIENT
    leg = planner.plan("is there a warm place to sit").legs[0]
    assert (leg.task_class, leg.modality, leg.decision) == (ID, T, MAX)


def test_bench_reports_accuracy() -> None:
    from flexifly.assistant.planning.bench import planning

    result = planning(quick=True, planners=["rules://?embeddings=off"])
    (rules,) = result["planners"]
    assert result["commands"] == rules["commands"] == len(rules["failures"]) + rules["correct"]
    assert 0.0 <= rules["accuracy"] <= 1.0 and rules["mean_ms_per_command"] > 0.0
    # every corpus file is a split of its own (the first file's halves, held-out sets, the development set)
    assert {"dev", "held-out", "held-out2", "dev3"} <= set(rules["splits"])
    assert sum(r["commands"] for r in rules["splits"].values()) == rules["commands"]


@pytest.mark.parametrize(
    ("token", "lemma"),
    [
        ("kyes", "keys"),  # typos are repaired ...
        ("walet", "wallet"),
        ("wamrest", "warm"),
        ("stapler", "stapler"),  # ... words of English are not
        ("idea", "idea"),
        ("other", "other"),
        ("quite", "quite"),
        ("flight", "flight"),
        ("hair", "hair"),
        ("weather", "weather"),
        ("slipper", "slippers"),  # the singular of a plural entry
        ("vitamin", "vitamins"),
    ],
)
def test_typo_repair_leaves_english_words_alone(token: str, lemma: str) -> None:
    from flexifly.assistant.planning.text import lemmatise

    assert lemmatise(token) == lemma


@pytest.mark.parametrize(
    ("command", "labels"),
    [
        ("any idea where the notebook went?", ["notebook"]),  # not "idea", not "notebook went"
        ("find the stapler, I think it's on one of the office desks", ["stapler", "office desk"]),
        ("how dusty is the air in the workshop", ["lab"]),  # a workshop is a lab (was: every room)
        ("what's on the coffee table?", ["coffee table"]),  # a kind of its own (was: any table)
    ],
)
def test_filler_words_are_not_things(planner: RulesPlanner, command: str, labels: list[str]) -> None:
    assert [t.label for t in planner.plan(command).legs[0].targets] == labels


@pytest.mark.parametrize(
    ("command", "legs"),
    [
        # complaints and aversions: the person wants the other way (issue 26)
        ("my lips are so dry, where's a seat with more moisture?", ["id:humidity:maximum"]),
        ("the glare is awful, where can I read?", ["id:light:minimum"]),
        ("it's far too cold here, which chair is best?", ["id:temperature:maximum"]),
        ("is the hall too bright?", ["state:light:measure"]),  # a question (the hall's reading), no complaint
        # watches said as looking after, food watched, things that go off, context clauses
        ("look after the curry while I pop out", ["surveillance:pm25:above_ambient"]),
        ("keep tabs on the lamp", ["surveillance:light:above_ambient"]),
        ("let me know if the lamp goes off", ["surveillance:light:below_ambient"]),
        ("watch the back door and tell me if anyone comes in", ["surveillance:camera:present"]),
        ("babysit the kettle", ["surveillance:temperature:above_ambient"]),
        # feelings before a request are context; colloquial verbs and names
        ("I'm starving, get me a snack", ["actuation:actuator:deliver_to"]),
        ("gimme the pills", ["actuation:actuator:deliver_to"]),
        ("is the gas ring still lit", ["state:temperature:above_ambient"]),
        ("how many degrees in the bedroom", ["state:temperature:measure"]),
        ("water the plant in the sunniest spot", ["id:light:maximum", "actuation:actuator:deliver_to"]),
        ("sow the seeds on the shelf", ["actuation:actuator:deliver_to"]),
        ("give me a reading of the humidity", ["state:humidity:measure"]),
    ],
)
def test_how_people_say_it(planner: RulesPlanner, command: str, legs: list[str]) -> None:
    from flexifly.assistant.planning.bench import signature

    assert list(signature(planner.plan(command))) == legs


@pytest.mark.parametrize(
    ("command", "needle"),
    [
        ("what time is it?", "cannot tell the time"),
        ("make a pot of tea", "cannot make tea"),
        ("e-mail my landlord", "could not tell"),
        ("?! ... !?", "found no words"),
        ("¿dónde está mi teléfono móvil, señor?", "English only"),
        ("where is my wallet " * 40, "the limit is 500"),
    ],
)
def test_what_flexifly_cannot_take_is_a_plain_answer_saying_what_it_can(
    planner: RulesPlanner, command: str, needle: str
) -> None:
    with pytest.raises(PlanError, match=needle) as err:
        planner.plan(command)
    assert "FlexiFly finds things" in str(err.value) or "FlexiFly can find things" in str(err.value)
    assert "\n" not in str(err.value)
