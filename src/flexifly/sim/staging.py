"""Staging a seeded trial behind a command on the simulator, and scoring the answer against its truth.

:class:`TrialStager` is the simulator's side of :class:`~flexifly.assistant.session.Stager`: it holds the worlds
(the truth) and builds the simulated space of each staged trial; the session gets only that space (a floor plan and
device handles) and, after its answer, the score.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

from flexifly.assistant.result import LegOutcome
from flexifly.assistant.session import Stager
from flexifly.errors import ConfigError
from flexifly.sim.space import SimSpace
from flexifly.sim.truth import score
from flexifly.world.generator import TASKS, Trial, make_find_trial, make_trial
from flexifly.world.world import World

#: seeds tried to stage a trial asking the same way as the command (the generator draws max or min)
STAGE_TRIES = 16


class TrialStager(Stager):
    """Stages the generator's trials of one scenario (``scenario``: a built-in name or a YAML path) on the
    simulator; with a fixed ``trial``, stages nothing and scores every answer against that trial."""

    def __init__(
        self, scenario: str, space: SimSpace, world: World, seed: int, pace: float, trial: Trial | None = None
    ) -> None:
        self.scenario = scenario
        self.space = space
        self.world = world
        self.seed = seed
        self.pace = pace
        self.trial = trial
        self.fixed = trial is not None

    def stage(self, task: str, direction: str | None) -> SimSpace | None:
        if self.fixed:
            return None
        try:
            if task.startswith("find:"):
                trial = make_find_trial(task[5:], self.seed, self.world.scenario)
            elif task in TASKS:
                # "coolest": a trial staged for the coolest seat, not the warmest (none for "darkest": a lamp
                # only adds light, so the generator stages the brightest; then the command runs unscored)
                tries = (make_trial(task, self.seed + 7919 * k, self.scenario) for k in range(STAGE_TRIES))
                found = next(
                    (t for t in tries if direction is None or t.truth.direction in (None, direction)), None
                )
                if found is None:
                    return None
                trial = found
            else:
                return None
        except ConfigError:  # this space cannot stage that trial (a lab has no stove): run on it as it is
            return None
        self.trial = trial
        self.world = trial.world
        self.space = SimSpace.build(trial.world, self.seed, t0_s=0.0, pace=self.pace)
        return self.space

    def score(self, outcomes: Sequence[LegOutcome]) -> dict[str, Any] | None:
        if self.trial is None:
            return None
        drops = list(getattr(self.space.drone.carrier, "drops_true_xy", []))
        return score(list(outcomes), self.trial.truth, drops)
