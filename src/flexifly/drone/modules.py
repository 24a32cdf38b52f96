"""The module catalogue: the seed's table of sensing and actuation modules, plus the camera module.

Numbers are the seed's (table "supported sensors/actuators and their mass, power consumption, and cost"): module
mass, measured flight time, drone electrical power while flying, module power and cost. The drone alone weighs
344.7 g; total mass = 344.7 g + module mass. The camera module is not in the table; its numbers are estimates
(see :data:`CAMERA`).

Each module carries an identity (``module_id``): the 16-bit value stored in the module's ID EEPROM that the carrier
board reads when the magnetic connector closes. The ground station verifies a swap by comparing it.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from enum import StrEnum
from types import MappingProxyType

from flexifly.errors import ConfigError
from flexifly.world.quantities import Quantity

DRONE_MASS_G = 344.7


class ModuleKind(StrEnum):
    SENSOR = "sensor"
    ACTUATOR = "actuator"
    CAMERA = "camera"


@dataclass(frozen=True)
class ModuleSpec:
    """One attachable module (or the bare drone, ``name == "drone_only"``)."""

    name: str
    label: str
    module_id: int  # identity in the module's EEPROM; 0 for the bare drone
    kind: ModuleKind
    module_mass_g: float
    flight_time_s: float  # the seed's measured flight time with this module
    drone_power_w: float  # the seed's drone electrical power in flight with this module
    module_power_w: float  # the module's own electrical draw
    cost_usd: float
    quantities: tuple[Quantity, ...] = ()
    part: str = ""  # the sensor part the module carries (key of flexifly.drone.params.SENSOR_PARTS)
    source: str = "seed table"

    @property
    def total_mass_g(self) -> float:
        return DRONE_MASS_G + self.module_mass_g

    def measures(self, quantity: Quantity) -> bool:
        return quantity in self.quantities


DRONE_ONLY = ModuleSpec("drone_only", "Drone only", 0x0000, ModuleKind.SENSOR, 0.0, 227.0, 195.4, 0.0, 344.0)

PM25 = ModuleSpec(
    "pm25", "PM2.5", 0x0101, ModuleKind.SENSOR, 67.2, 196.0, 226.0, 0.29, 40.0, (Quantity.PM25,), "PMS5003"
)
TEMP_MOISTURE = ModuleSpec(
    "temp_moisture",
    "Temperature & moisture",
    0x0102,
    ModuleKind.SENSOR,
    27.6,
    223.0,
    198.8,
    3.3e-6,
    12.0,
    (Quantity.TEMPERATURE, Quantity.HUMIDITY),
    "SHT3x",
)
LIGHT = ModuleSpec(
    "light", "Light", 0x0103, ModuleKind.SENSOR, 28.1, 223.0, 199.3, 0.010, 10.0, (Quantity.LIGHT,), "BH1750"
)
CO2 = ModuleSpec(
    "co2", "CO2", 0x0104, ModuleKind.SENSOR, 28.1, 222.0, 199.8, 0.086, 16.0, (Quantity.CO2,), "SCD4x"
)
ALCOHOL = ModuleSpec(
    "alcohol",
    "Alcohol",
    0x0105,
    ModuleKind.SENSOR,
    31.5,
    219.0,
    201.7,
    0.75,
    8.0,
    (Quantity.ALCOHOL,),
    "MQ-3",
)
ACTUATOR = ModuleSpec(
    "actuator", "Actuator (payload hatch)", 0x0201, ModuleKind.ACTUATOR, 50.1, 188.0, 235.1, 1.22, 7.0
)
# Camera module (estimate, not in the seed's table): OV5647 board (~3 g) + 3D-printed holder and ribbon (~22 g),
# 25 g in all; drone power interpolated on the table's light modules (~0.74 W per gram around 28 g:
# 198.8 W - 2.6 g * 0.74 W/g = 196.9 W); flight time = 44.3 kJ usable / (196.9 W + 0.3 W) ~ 225 s; OV5647 active
# ~0.3 W; cost ~$15 for a clone Pi camera plus the holder.
CAMERA = ModuleSpec(
    "camera",
    "Camera (close-up)",
    0x0301,
    ModuleKind.CAMERA,
    25.0,
    225.0,
    196.9,
    0.30,
    15.0,
    (),
    "OV5647",
    "estimate (not in the seed's table)",
)

CATALOGUE: Mapping[str, ModuleSpec] = MappingProxyType(
    {m.name: m for m in (PM25, TEMP_MOISTURE, LIGHT, CO2, ALCOHOL, ACTUATOR, CAMERA)}
)
"""Attachable modules by name (the bare drone is :data:`DRONE_ONLY`)."""


def get_module(name: str) -> ModuleSpec:
    """The module called ``name`` (``"drone_only"`` gives the bare drone)."""
    if name == DRONE_ONLY.name:
        return DRONE_ONLY
    spec = CATALOGUE.get(name)
    if spec is None:
        raise ConfigError(f"unknown module '{name}'; known: {', '.join(sorted(CATALOGUE))}")
    return spec


def module_by_id(module_id: int) -> ModuleSpec | None:
    """The module whose EEPROM identity is ``module_id`` (None when no module has it)."""
    for spec in CATALOGUE.values():
        if spec.module_id == module_id:
            return spec
    return None


def module_for_quantity(quantity: Quantity) -> ModuleSpec:
    """The module that measures ``quantity`` (the temperature & moisture module serves two quantities)."""
    for spec in CATALOGUE.values():
        if spec.measures(quantity):
            return spec
    raise ConfigError(f"no module measures {quantity}")
