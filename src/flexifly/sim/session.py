"""A session on the built-in simulator (or on devices, with the scenario YAML as their floor plan), wired up: the
world is loaded here, the simulated devices built on it, and the session handed its floor plan, the device handles
and the trial stager."""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

from flexifly.assistant.perception import Snapshot
from flexifly.assistant.session import DeploymentConfig, Session
from flexifly.assistant.tasks import table
from flexifly.errors import ConfigError
from flexifly.sim.space import SimSpace, build_space
from flexifly.sim.staging import TrialStager
from flexifly.store.base import Store
from flexifly.world.generator import Trial
from flexifly.world.world import World


def open_session(
    scenario: str = "office",
    seed: int = 0,
    store: Store | None = None,
    config: DeploymentConfig | None = None,
    stage: bool = True,
    trial: Trial | None = None,
    snapshots: dict[float, Snapshot] | None = None,
    tasks: Sequence[table.TaskHandler[Any]] = table.TASKS,
) -> Session:
    """A session on ``scenario`` (a built-in name or a YAML path): the simulator by default, else the devices of
    ``config`` on its floor plan. ``trial``: run on this generated world and score against its truth (instead of
    staging one per command); ``stage``: stage a trial per command (and score it); ``snapshots``: a cache shared
    by sessions on the same trial so they share camera renders and crops."""
    if seed < 0:
        raise ConfigError(f"seed must be a non-negative integer, got {seed}")
    config = config or DeploymentConfig()
    world = trial.world if trial is not None else World.load(scenario)  # loaded once for all below
    space = build_space(world, config.devices(), seed, pace=config.sim_pace)
    stager = (
        TrialStager(scenario, space, world, seed, config.sim_pace, trial)
        if isinstance(space, SimSpace)
        else None
    )
    return Session(space, seed, store, config, stager, snapshots, tasks, scenario=scenario, stage=stage)
