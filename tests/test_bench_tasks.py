"""``flexifly bench tasks``: metric definitions on hand-made records, determinism across workers, the CLI document."""

from __future__ import annotations

import json

import pytest
from typer.testing import CliRunner

from flexifly.bench import seed_values as paper
from flexifly.bench.metrics import LegScore, TrialRecord, aggregate, macro, performance, prf
from flexifly.bench.tasks import (
    answer_question,
    parse_names,
    plan_units,
    report_journal,
    run,
    strip_wall_clock,
    summarize,
    trial_seed,
)
from flexifly.errors import ConfigError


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
    kw = dict(seed=3, trials=2, scenarios="find_phone,faucet", systems="flexifly,camera", progress=False)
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
            "--json",
        ],
    )
    assert res.exit_code == 0, res.output
    doc = json.loads(res.stdout)
    assert doc["trials"] == 1 and set(doc["systems"]) == {"sensor"}
    assert set(doc["systems"]["sensor"]["scenarios"]["stove"]) >= {"precision", "recall", "f1", "accuracy"}
    assert doc["midmission"] == {} and doc["performance"] == {}
