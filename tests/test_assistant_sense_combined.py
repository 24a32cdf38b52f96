"""Issue 23: "the most humid and brightest place" when no place is both. The z-score compromise used to be every
leg's answer, so a humid counter and a sunlit bench gave the bench for "most humid" too (T3 on the honest twin).
A place counts as best on all criteria only when it is within the module's stated accuracy of the best on each;
otherwise each criterion keeps its own place and the answer says none is both, naming the best balance."""

from __future__ import annotations

from flexifly.assistant.tasks.sense import near_best_on_all, stated_accuracy
from flexifly.world.quantities import Quantity

H, L = Quantity.HUMIDITY, Quantity.LIGHT


def test_a_place_within_the_accuracy_of_both_bests_is_best_on_all() -> None:
    # humidity: 70.0 and 69.0 % RH are within ±2 % RH; light: 800 and 900 lux within BH1750's ±20 % (±180 lux)
    humid = [70.0, 69.0, 50.0]
    light = [800.0, 900.0, 300.0]
    assert near_best_on_all([humid, light], [True, True], [H, L]) == [0, 1]
    # a brighter third place puts the first two behind by more than the accuracy: none is both
    assert near_best_on_all([humid, [800.0, 900.0, 2000.0]], [True, True], [H, L]) == []


def test_no_place_is_both_when_each_best_is_far_behind_on_the_other() -> None:
    # the humid counter is dark; the sunlit bench is dry (each gap far beyond the stated accuracy)
    humid = [94.0, 60.0]
    light = [300.0, 18000.0]
    assert stated_accuracy(H, 94.0) < 94.0 - 60.0 and stated_accuracy(L, 18000.0) < 18000.0 - 300.0
    assert near_best_on_all([humid, light], [True, True], [H, L]) == []


def test_a_minimum_criterion_counts_from_the_lowest() -> None:
    darkest_and_dry = near_best_on_all([[40.0, 41.0], [20.0, 500.0]], [False, False], [H, L])
    assert darkest_and_dry == [0]
