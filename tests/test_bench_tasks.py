"""``flexifly bench tasks``: metric definitions on hand-made records, determinism across workers, the CLI document."""

from __future__ import annotations

import json
from dataclasses import replace

import pytest
from typer.testing import CliRunner

from flexifly.assistant.result import LegOutcome, Location
from flexifly.bench import seed_values as paper
from flexifly.bench.metrics import LegScore, TrialRecord, aggregate, macro, performance, prf
from flexifly.bench.tasks import (
    SYSTEMS,
    answer_mode_share,
    answer_question,
    parse_names,
    plan_units,
    report_journal,
    run,
    score_trivial,
    strip_wall_clock,
    summarize,
    trial_seed,
    unstageable,
)
from flexifly.errors import ConfigError
from flexifly.sim.truth import ALERT_WITHIN_S, EVENT_RADIUS_M, score_leg
from flexifly.world.generator import Truth


def rec(scenario: str, i: int, system: str, tp: int, fp: int, fn: int, correct: bool, **kw) -> TrialRecord:
    return TrialRecord(scenario, i, i, system, "answered", correct, (LegScore(tp, fp, fn, correct),), **kw)


def test_precision_recall_f1_from_summed_counts() -> None:
    # 4 trials: found alone, found with one extra point, missed with one extra point, missed (nothing reported)
    records = [
        rec("find_phone", 0, "camera", 1, 0, 0, True),
        rec("find_phone", 1, "camera", 1, 1, 0, False),
        rec("find_phone", 2, "camera", 0, 1, 1, False),
        rec("find_phone", 3, "camera", 0, 0, 1, False),
    ]
    s = aggregate(records)
    assert (s.tp, s.fp, s.fn, s.n) == (2, 2, 2, 4)
    assert s.precision == pytest.approx(0.5) and s.recall == pytest.approx(0.5)
    assert s.f1 == pytest.approx(0.5) and s.accuracy == pytest.approx(0.25)
    p, r, f1 = prf(3, 1, 2)
    assert (p, r) == pytest.approx((0.75, 0.6)) and f1 == pytest.approx(2 * 0.75 * 0.6 / 1.35)
    assert prf(0, 0, 3) == (0.0, 0.0, 0.0)  # no prediction: precision undefined -> 0, like zero_division=0


def test_macro_average_reproduces_the_seeds_average_rows() -> None:
    from flexifly.bench.metrics import Scores

    ids = ("find_phone", "find_key", "sit_temperature", "sit_humidity", "sit_light")
    per = [Scores(*paper.END_TO_END[s]["flexifly"]) for s in ids]
    m = macro(per)
    want = paper.END_TO_END_AVERAGES["flexifly"]["ID"]
    assert (m.precision, m.recall, m.f1, m.accuracy) == pytest.approx(want, abs=1e-4)
    every = [Scores(*paper.END_TO_END[s]["flexifly"]) for s in paper.END_TO_END]
    assert macro(every).accuracy == pytest.approx(0.9080, abs=1e-4)


def test_summary_midmission_actuation_and_performance() -> None:
    two = (LegScore(1, 0, 0, True), LegScore(0, 1, 1, False))
    records = [
        TrialRecord(
            "T1", 0, 0, "flexifly", "answered", False, two, prompts=1, drone_time_s=50, soc_used=0.25
        ),
        TrialRecord(
            "T1",
            1,
            1,
            "flexifly",
            "answered",
            True,
            (two[0], two[0]),
            prompts=2,
            drone_time_s=70,
            soc_used=0.25,
        ),
        TrialRecord("medicine", 0, 0, "flexifly", "answered", True, (LegScore(1, 0, 0, True, 0.08),)),
        TrialRecord("medicine", 1, 1, "flexifly", "answered", False, (LegScore(0, 1, 1, False, 0.9),)),
        TrialRecord("medicine", 2, 2, "flexifly", "answered", True, (LegScore(1, 0, 0, True, 0.12),)),
    ]
    doc = summarize(records, 2, ["medicine", "T1"], ["flexifly"])
    assert doc["midmission"]["T1"] == {"task": "medicine_snack", "n": 2, "p1": 1.0, "p2": 0.5, "total": 0.5}
    act = doc["actuation"]["medicine"]
    assert act["success"] == pytest.approx(2 / 3, abs=1e-4) and act["median_offset_m"] == pytest.approx(0.12)
    perf = performance(records[:2])
    assert perf.prompts_per_execution == 1.5 and perf.executions_per_battery == pytest.approx(4.0)
    assert perf.drone_time_s == 60.0


def test_names_seeds_and_simulated_user() -> None:
    assert parse_names(
        "T1,sensing", ("find_phone", "T1", "T2"), "scenario", {"sensing": ("find_phone",)}
    ) == (
        "find_phone",
        "T1",
    )
    assert parse_names(["medicine_snack"], ("T1", "T2"), "scenario") == ("T1",)
    with pytest.raises(ConfigError, match="unknown system 'drone'"):
        parse_names("drone", ("flexifly", "camera"), "system")
    assert trial_seed(0, "find_phone", 3) == trial_seed(0, "find_phone", 3) != trial_seed(0, "find_key", 3)
    units = plan_units(2, ["find_phone", "medicine"], ["camera", "flexifly"], 0)
    assert {u.scenario: u.systems for u in units} == {
        "find_phone": ("camera", "flexifly"),
        "medicine": ("flexifly",),
    }

    class T:
        legs = ()
        target_xy_m = ((4.0, 1.0),)
        quantity = None
        direction = None

    q = {
        "kind": "spot",
        "leg": 0,
        "options": [
            {"number": 1, "spot": {"x_m": 0.0, "y_m": 0.0}},
            {"number": 2, "spot": {"x_m": 4.2, "y_m": 1.1}},
        ],
    }
    assert answer_question(q, T()) == "2"


def test_small_run_is_the_same_with_one_or_two_workers(tmp_path) -> None:
    kw = dict(
        seed=3,
        trials=2,
        scenarios="find_phone,faucet",
        systems="flexifly,camera",
        spaces="office",
        progress=False,
    )
    one = run(workers=1, **kw)
    two = run(workers=2, out=tmp_path, **kw)
    assert strip_wall_clock(one) == strip_wall_clock(two)
    assert set(one["systems"]) == {"flexifly", "camera"}
    for system in one["systems"].values():
        assert set(system["scenarios"]) == {"find_phone", "faucet"}
        for s in system["scenarios"].values():
            assert s["n"] == 2 and 0.0 <= s["accuracy"] <= 1.0
    assert one["performance"]["scenarios"]["faucet"]["drone_time_s"] > 0
    md = (tmp_path / "results.md").read_text()
    assert (
        "Find Phone" in md and "Disagreements with the seed" in md and "37.00%" in md
    )  # the seed's own value
    assert (tmp_path / "accuracy.png").read_bytes()[:4] == b"\x89PNG"
    assert "find_phone" in (tmp_path / "results.csv").read_text()
    again = report_journal(tmp_path / "trials.jsonl")  # the journal written as the trials finished
    assert again["trials"] == 2 and strip_wall_clock(again["systems"]) == strip_wall_clock(two["systems"])


def test_cli_prints_one_json_document() -> None:
    from flexifly.cli.main import app

    res = CliRunner().invoke(
        app,
        [
            "bench",
            "tasks",
            "--trials",
            "1",
            "--scenarios",
            "stove",
            "--systems",
            "sensor",
            "--workers",
            "1",
            "--spaces",
            "office",
            "--json",
        ],
    )
    assert res.exit_code == 0, res.output
    doc = json.loads(res.stdout)
    assert doc["trials"] == 1 and set(doc["systems"]) == {"sensor"}
    assert doc["protocol"] == "natural" and doc["spaces"] == ["office"]
    assert set(doc["systems"]["sensor"]["scenarios"]["stove"]) >= {"precision", "recall", "f1", "accuracy"}
    assert doc["midmission"] == {} and doc["performance"] == {}


# --- issue 21: the strict score, the trivial system, spaces, protocols, bad input ------------------------------
def _leg(**kw) -> LegOutcome:
    base = dict(index=0, task_class="state", modality="temperature", status="done", summary="")
    return LegOutcome(**{**base, **kw})


def test_a_failed_or_refused_state_answer_is_wrong_not_off() -> None:
    off = Truth("stove", "is my stove still on?", ("stove1",), ((1.0, 1.0),), state=False)
    on = Truth("stove", "is my stove still on?", ("stove1",), ((1.0, 1.0),), state=True)
    failed = _leg(status="failed", state=None)
    assert score_leg(failed, off) == {"tp": 0, "fp": 0, "fn": 0, "correct": False}
    assert score_leg(failed, on) == {"tp": 0, "fp": 0, "fn": 1, "correct": False}
    assert score_leg(_leg(state=None), off)["correct"] is False  # done but no state said: no answer
    assert score_leg(_leg(state=False), off)["correct"] is True
    assert score_leg(_leg(state=True), on) == {"tp": 1, "fp": 0, "fn": 0, "correct": True}


def test_an_alert_counts_only_at_the_place_of_the_event_and_in_time() -> None:
    spill = Truth("spill", "tell me if any chemicals spill", ("bench1",), ((2.0, 3.0),), event_s=60.0)
    quiet = Truth("spill", "tell me if any chemicals spill", ("bench1",), ((2.0, 3.0),), event_s=None)

    def alert(t_s: float | None, xy: tuple[float, float] | None) -> LegOutcome:
        locs = [Location(x_m=xy[0], y_m=xy[1], label="bench")] if xy else []
        return _leg(task_class="surveillance", modality="alcohol", event_s=t_s, locations=locs)

    right = score_leg(alert(75.0, (2.6, 3.5)), spill)
    assert right == {"tp": 1, "fp": 0, "fn": 0, "correct": True}
    for wrong in (
        alert(75.0, (4.0, 3.0)),  # 2 m away: another bench
        alert(75.0, None),  # no place named
        alert(60.0 + ALERT_WITHIN_S + 1.0, (2.0, 3.0)),  # too late
        alert(40.0, (2.0, 3.0)),  # a false alert before the event
    ):
        assert score_leg(wrong, spill) == {"tp": 0, "fp": 1, "fn": 1, "correct": False}
    assert score_leg(alert(60.0 + ALERT_WITHIN_S, (2.0, 3.0)), spill)["correct"]  # the bound itself counts
    assert score_leg(alert(None, None), quiet)["correct"]
    assert score_leg(alert(None, None), spill) == {"tp": 0, "fp": 0, "fn": 1, "correct": False}
    assert score_leg(alert(30.0, (2.0, 3.0)), quiet) == {"tp": 0, "fp": 1, "fn": 0, "correct": False}
    assert not score_leg(_leg(task_class="surveillance", status="failed"), quiet)["correct"]
    assert EVENT_RADIUS_M == 1.0


def test_trivial_system_answers_each_scenarios_most_frequent_answer_per_space() -> None:
    def t(sc: str, i: int, answer: str, accepted: tuple[str, ...] = (), space: str = "office") -> TrialRecord:
        return replace(rec(sc, i, "trivial", 0, 0, 1, False), answer=answer, accepted=accepted, space=space)

    records = [
        t("sit_light", 0, "sofa1", ("sofa1",)),
        t("sit_light", 1, "sofa1", ("sofa1", "chair4")),
        t("sit_light", 2, "chair4", ("chair4", "sofa1")),  # sofa1 ties with the best: right for every system
        t("sit_light", 3, "chair5", ("chair5",)),
        t("sit_light", 0, "chair1", ("chair1",), space="home"),
        t("stove", 0, "on"),
        t("stove", 1, "off"),
        t("stove", 2, "off"),
        t("chemical_spill", 0, "none"),
        t("chemical_spill", 1, "bench1"),
        t("chemical_spill", 2, "none"),
    ]
    scored = {(r.space, r.scenario, r.index): r for r in score_trivial(records)}
    assert [scored[("office", "sit_light", i)].correct for i in range(4)] == [True, True, True, False]
    assert scored[("home", "sit_light", 0)].correct  # its own space's mode
    assert [scored[("office", "stove", i)].correct for i in range(3)] == [False, True, True]
    assert scored[("office", "stove", 0)].legs[0] == LegScore(0, 0, 1, False)  # says "off" when it is on
    assert [scored[("office", "chemical_spill", i)].correct for i in range(3)] == [True, False, True]
    share = answer_mode_share(records)
    assert share["sit_light"] == {"office": 0.5, "home": 1.0}
    assert share["stove"] == {"office": pytest.approx(2 / 3, abs=1e-4)}
    doc = summarize(
        score_trivial(records), 4, ["sit_light", "stove", "chemical_spill"], ["trivial"], ["office", "home"]
    )
    assert doc["systems"]["trivial"]["scenarios"]["sit_light"]["accuracy"] == pytest.approx(0.8)
    assert doc["per_space"]["office"]["systems"]["trivial"]["scenarios"]["sit_light"]["accuracy"] == 0.75
    assert doc["answer_mode_share"] == share and "trivial" in SYSTEMS


def test_simulated_user_names_a_place_never_coordinates() -> None:
    from flexifly.world.scenario import load_scenario

    office = load_scenario("office")
    sofa = next(f for f in office.furniture if f.kind == "sofa")

    class T:
        legs = ()
        target_xy_m = (tuple(sofa.center),)
        quantity = None
        direction = None

    far = {
        "kind": "spot",
        "leg": 0,
        "options": [
            {"number": 1, "spot": {"x_m": 9.0, "y_m": 7.5}},
            {"number": 2, "spot": {"x_m": 0.5, "y_m": 7.5}},
        ],
    }
    said = answer_question(far, T(), office)
    assert said == "next to the sofa" and not any(c.isdigit() for c in said)
    near = {
        **far,
        "options": [
            *far["options"],
            {"number": 3, "spot": {"x_m": T.target_xy_m[0][0], "y_m": T.target_xy_m[0][1]}},
        ],
    }
    assert answer_question(near, T(), office) == "3"


def test_balanced_yes_no_outcomes_and_spaces_in_the_plan() -> None:
    units = plan_units(10, ["faucet", "find_phone"], ["camera"], 0, ("office", "home"), "natural")
    for space in ("office", "home"):
        outcomes = [u.outcome for u in units if u.space == space and u.scenario == "faucet"]
        assert len(outcomes) == 10 and sum(outcomes) == 5  # half on, half off
    assert all(u.outcome is None for u in units if u.scenario == "find_phone")
    assert all(u.outcome is None for u in plan_units(4, ["faucet"], ["camera"], 0, ("office",), "restaged"))


def test_a_space_that_cannot_stage_a_task_is_skipped_and_said() -> None:
    doc = run(
        seed=0,
        trials=2,
        scenarios="stove,faucet",
        systems="trivial",
        spaces="lab,office",
        progress=False,
        workers=1,
    )
    assert doc["spaces"] == ["office", "lab"] and doc["protocol"] == "natural"
    assert doc["skipped"] == [
        {"space": "lab", "scenario": "stove", "reason": "scenario 'lab' has no stove for this task"}
    ]
    assert set(doc["answer_mode_share"]["stove"]) == {"office"}
    assert set(doc["answer_mode_share"]["faucet"]) == {"office", "lab"}
    assert doc["answer_mode_share"]["faucet"]["lab"] == 0.5  # balanced in pairs
    assert "stove" not in doc["per_space"]["lab"]["systems"]["trivial"]["scenarios"]
    assert doc["systems"]["trivial"]["scenarios"]["stove"]["n"] == 2
    # a delivery whose payload the space's rack does not hold is skipped before any trial runs
    why = unstageable(("lab", "office"), ["medicine", "poison", "T1"])
    assert why == {
        (
            "lab",
            "poison",
        ): "the station's rack in 'lab' has no actuator with poison (its actuators hold medicine)",
        ("lab", "T1"): "the station's rack in 'lab' has no actuator with snack (its actuators hold medicine)",
    }
    assert plan_units(1, ["poison"], ["flexifly"], 0, ("lab",))  # the plan has them; run() drops them


@pytest.mark.parametrize(
    ("args", "said"),
    [
        (["--spaces", "moon"], "unknown space 'moon'; known: office, home, lab"),
        (["--protocol", "lenient"], "unknown protocol 'lenient'; known: natural, restaged"),
        (["--trials", "0"], "--trials must be a positive integer; got 0"),
        (["--systems", "oracle"], "unknown system 'oracle'"),
    ],
)
def test_bad_input_is_one_line_naming_it(
    args: list[str], said: str, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    import sys

    from flexifly.cli.main import main

    monkeypatch.setattr(sys, "argv", ["flexifly", "bench", "tasks", *args, "--json"])
    with pytest.raises(SystemExit) as exc:
        main()
    assert exc.value.code != 0
    err = capsys.readouterr().err
    assert said in err and "Traceback" not in err
    assert len([line for line in err.splitlines() if line.startswith("error")]) == 1
