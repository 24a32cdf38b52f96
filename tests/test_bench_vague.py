"""Half the sitting commands are vague, as the seed's users were: the planner asks, the simulated user answers the
criterion the trial was staged for."""

from __future__ import annotations

from flexifly.assistant.planning.clarify import resolve
from flexifly.assistant.planning.rules import RulesPlanner
from flexifly.bench.tasks import answer_question, trial_seed
from flexifly.world.generator import VAGUE_SEAT_COMMANDS, make_trial


def test_vague_sitting_commands_are_asked_about_and_answered_with_the_staged_criterion() -> None:
    planner = RulesPlanner()
    vague = 0
    for task in ("sit_temperature", "sit_humidity", "sit_light"):
        for i in range(8):
            trial = make_trial(task, trial_seed(0, task, i), "office")
            truth = trial.truth
            plan = planner.plan(truth.command)
            if truth.command not in VAGUE_SEAT_COMMANDS:
                assert not plan.needs_clarification, truth.command
                continue
            vague += 1
            assert plan.needs_clarification
            q = plan.clarifications[0].model_dump(mode="json")
            answered = resolve(plan, [answer_question(q, truth)])
            leg = answered.legs[0]
            assert leg.modality.value == truth.quantity.value
            assert leg.decision.value == {"max": "maximum", "min": "minimum"}[truth.direction]
    assert 6 <= vague <= 18  # about half of 24
