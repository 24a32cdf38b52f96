"""Searches that end when the target is found: ordered by least expected time, with a Bayesian prior."""

from __future__ import annotations

import itertools

import numpy as np
import pytest

from flexifly.assistant.tasks import find
from flexifly.assistant.tasks.words import is_plural
from flexifly.drone.base import PadPose
from flexifly.errors import ConfigError
from flexifly.mission.plan import plan_mission
from flexifly.mission.result import Leg, LegKind, Target
from flexifly.mission.route import distance_matrix, expected_search_cost, search_order, solve_tour


def test_a_likely_far_point_comes_before_an_unlikely_near_one() -> None:
    # start at 0; A 5 m east (95 %), B 1 m west (5 %): both tour directions are 12 m long
    d = distance_matrix([(0.0, 0.0, 1.0), (5.0, 0.0, 1.0), (-1.0, 0.0, 1.0)])
    w = np.array([0.95, 0.05])
    seq, method = search_order(d, w)
    assert seq == [0, 1, 2, 0] and method.startswith("search")
    # found at A: 5 out + 5 back; else 12 m in all: 0.95 * 10 + 0.05 * 12
    assert expected_search_cost(d, w, seq) == pytest.approx(10.1)
    assert expected_search_cost(d, w, [0, 2, 1, 0]) == pytest.approx(0.05 * 2 + 0.95 * 12)
    flipped, _ = search_order(d, w[::-1].copy())
    assert flipped == [0, 2, 1, 0]


def test_search_order_is_optimal_on_small_random_sets() -> None:
    rng = np.random.default_rng(3)
    for _ in range(15):
        n = 6
        pts = [
            (0.0, 0.0, 1.0),
            *((float(rng.uniform(-4, 4)), float(rng.uniform(-4, 4)), 1.0) for _ in range(n)),
        ]
        d = distance_matrix(pts)
        w = rng.dirichlet(np.ones(n)) * rng.uniform(0.5, 1.0)
        seq, _ = search_order(d, w, service=0.8)
        best = min(
            expected_search_cost(d, w, [0, *p, 0], 0.8) for p in itertools.permutations(range(1, n + 1))
        )
        assert expected_search_cost(d, w, seq, 0.8) == pytest.approx(best, rel=1e-9)
        assert sorted(seq[1:-1]) == list(range(1, n + 1))


def test_without_weights_it_is_the_shortest_tour() -> None:
    rng = np.random.default_rng(1)
    pts = [(0.0, 0.0, 1.0), *((float(x), float(y), 1.0) for x, y in rng.uniform(0, 5, (8, 2)))]
    d = distance_matrix(pts)
    seq, method = search_order(d, np.zeros(8))
    assert method == "shortest" and seq == solve_tour(d)[0]


def test_bad_search_weights_are_refused() -> None:
    d = distance_matrix([(0.0, 0.0, 1.0), (1.0, 0.0, 1.0), (2.0, 0.0, 1.0)])
    for w in ([0.7, 0.7], [-0.1, 0.5], [float("nan"), 0.1], [0.5]):
        with pytest.raises(ConfigError):
            search_order(d, w)
    for p in (1.5, -0.1, float("nan")):
        with pytest.raises(ConfigError, match="find_probability"):
            Target("t", 0.0, 0.0, 1.0, find_probability=p)


def test_plan_flies_a_search_in_expected_time_order() -> None:
    pad = PadPose(0.0, 0.0, 0.3)
    near = [Target(f"n{i}", -1.0 - 0.5 * i, 0.0, 1.2, find_probability=0.02) for i in range(4)]
    far = Target("far", 4.0, 0.0, 1.2, find_probability=0.9)
    leg = Leg("find", LegKind.IMAGE, (*near, far))
    order = [t.id for s in plan_mission([leg], pad, "camera").stages[0].sorties for t in s.targets]
    assert order[0] == "far"
    plain = Leg("find", LegKind.IMAGE, tuple(Target(t.id, t.x_m, t.y_m, t.z_m) for t in (*near, far)))
    order = [t.id for s in plan_mission([plain], pad, "camera").stages[0].sorties for t in s.targets]
    assert order[0] != "far"  # the shortest tour goes round the near points first or last, not out and back


def test_prior_weighs_crops_the_vlm_said_yes_for_and_camera_detections() -> None:
    tiles = [(Target(f"tile{i}", float(i), 0.0, 1.9), 0.8) for i in range(4)]
    cand = [(Target("phone@0.20,0.00", 0.2, 0.0, 1.7), 0.8)]
    yes = [(2.5, -1.0, 4.0, 1.0)]  # holds tile3 only
    out = {t.id: t.find_probability for t in find.search_prior(cand, tiles, yes)}
    assert sum(out.values()) == pytest.approx(1.0)
    assert out["tile3"] == pytest.approx(find.VLM_YES_LR * out["tile0"])
    assert out["tile1"] == pytest.approx(out["tile0"]) == pytest.approx(out["tile2"])
    assert out["phone@0.20,0.00"] == pytest.approx(find.DETECTION_LR * out["tile0"])
    flat = find.search_prior([], tiles, [])
    assert [t.find_probability for t in flat] == pytest.approx([0.25] * 4)


def test_bench_search_order_finds_sooner_on_the_built_in_surfaces() -> None:
    from flexifly.bench.drone import search_layouts

    doc = search_layouts(seed=0, quick=True)
    assert set(doc["by_layout"]) == {"office/surfaces", "home/surfaces", "lab/surfaces"}
    for row in doc["by_layout"].values():
        assert row["uniform_search_s"] <= row["uniform_shortest_s"] + 0.05  # it starts from the shortest tour
        assert row["yes_search_s"] < row["yes_shortest_s"]
    assert doc["yes_vs_shortest"] < 0.9  # a yes from the VLM is worth flying to first


def test_a_search_split_into_sorties_flies_the_likely_spots_in_the_first() -> None:
    from flexifly.mission.layouts import LayoutFamily
    from flexifly.sim.layouts import scenario_layouts

    lay = next(x for x in scenario_layouts("office") if x.family is LayoutFamily.SURFACES)
    pad = PadPose(lay.start_m[0], lay.start_m[1], 0.3)
    heavy = set(range(0, len(lay.points_m), 4))  # every fourth tile: spread over the office
    raw = [8.0 if i in heavy else 1.0 for i in range(len(lay.points_m))]
    ts = tuple(
        Target(f"t{i}", x, y, z, find_probability=w / sum(raw))
        for i, ((x, y, z), w) in enumerate(zip(lay.points_m, raw, strict=True))
    )
    sorties = (
        plan_mission([Leg("search", LegKind.IMAGE, ts)], pad, "camera", no_fly=lay.no_fly).stages[0].sorties
    )
    assert len(sorties) >= 2
    assert sorted(t.id for s in sorties for t in s.targets) == sorted(t.id for t in ts)
    assert {f"t{i}" for i in heavy} <= {t.id for t in sorties[0].targets}


def test_answers_say_are_for_plural_things() -> None:
    assert is_plural("keys") and is_plural("glasses") and is_plural("car keys")
    assert not is_plural("phone") and not is_plural("glass") and not is_plural("")
