"""The route benchmark's candidate sets of the built-in scenarios (:func:`flexifly.mission.layouts.plan_layouts` on
each scenario's floor plan, with the seats its people sit on taken and the planning lexicon's spill surfaces)."""

from __future__ import annotations

from flexifly.assistant.planning.lexicon import SPILL_SURFACES
from flexifly.mission.layouts import CRUISE_Z_M, TaskLayout, plan_layouts
from flexifly.world.model import Scenario
from flexifly.world.plan import FloorPlan
from flexifly.world.scenario import builtin_names, load_scenario


def scenario_layouts(scenario: str | Scenario, cruise_z_m: float = CRUISE_Z_M) -> list[TaskLayout]:
    """The seats, surfaces and patrol candidate sets of one scenario (a built-in name, a YAML path or a model)."""
    sc = scenario if isinstance(scenario, Scenario) else load_scenario(scenario)
    taken = [p.at for p in sc.people if p.posture == "sitting"]
    return plan_layouts(FloorPlan.from_scenario(sc), SPILL_SURFACES, taken, cruise_z_m)


def builtin_layouts(cruise_z_m: float = CRUISE_Z_M) -> list[TaskLayout]:
    """Every built-in scenario's candidate sets (office, home, lab)."""
    return [lay for name in builtin_names() for lay in scenario_layouts(name, cruise_z_m)]
