"""The space as data: floor plan, furniture, objects, people, sources and environmental fields."""

from flexifly.world.fields import FieldModel
from flexifly.world.model import Scenario
from flexifly.world.quantities import UNITS, FieldSampler, Quantity
from flexifly.world.scenario import builtin_names, load_scenario, parse_scenario
from flexifly.world.world import World

__all__ = [
    "UNITS",
    "FieldModel",
    "FieldSampler",
    "Quantity",
    "Scenario",
    "World",
    "builtin_names",
    "load_scenario",
    "parse_scenario",
]
