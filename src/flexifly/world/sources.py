"""Source presets: what each kind of physical source emits, in physical units.

Emission rates are the *transported* amounts the field model carries (see ``fields.py``):

- temperature: heat in W, turned into K·m³/s by dividing by the volumetric heat capacity of air (1206 J/(m³·K));
- humidity: water vapour in g/s;
- PM2.5: particle mass in µg/s;
- CO2 and alcohol: gas volume in ppm·m³/s (1 L/s of CO2 is 1000 ppm·m³/s; ethanol vapour 1 ppm = 1.88 mg/m³ at 25 °C);
- light: luminous flux in lumen (not transported; see ``fields.py``).

Every number is a typical value for the real appliance; the comment names where it comes from.
"""

from __future__ import annotations

from dataclasses import dataclass

from flexifly.world.quantities import Quantity

AIR_HEAT_CAPACITY_J_PER_M3K = 1206.0  # rho * c_p of air at 20 °C: 1.204 kg/m³ x 1005 J/(kg K)
ETHANOL_MG_PER_M3_PER_PPM = 1.88  # 46.07 g/mol / 24.45 L/mol at 25 °C


def watts(power_w: float) -> float:
    """Heat in W as the temperature-excess rate in K·m³/s."""
    return power_w / AIR_HEAT_CAPACITY_J_PER_M3K


@dataclass(frozen=True)
class SourceKind:
    """A kind of source: its emissions per quantity at strength 1, default height (m) and radius (m)."""

    name: str
    emissions: tuple[tuple[Quantity, float], ...]
    height_m: float
    radius_m: float = 0.15
    light_lm: float = 0.0
    #: for evaporating sources (spills): the e-folding time of the emission in s, else 0 (constant while on)
    decay_s: float = 0.0
    doc: str = ""


_KINDS = [
    SourceKind(
        "heater",
        ((Quantity.TEMPERATURE, watts(1500.0)),),
        0.4,
        0.2,
        doc="1.5 kW portable space heater (common EU/US rating)",
    ),
    SourceKind(
        "cooler",
        ((Quantity.TEMPERATURE, watts(-600.0)),),
        0.8,
        0.2,
        doc="portable air cooler / fan blowing cooled air: extracts about 600 W (small portable AC class)",
    ),
    SourceKind(
        "stove",
        ((Quantity.TEMPERATURE, watts(1200.0)), (Quantity.HUMIDITY, 0.05)),
        1.0,
        0.2,
        doc="one 2 kW hob on medium: about 1.2 kW reaches the air; a pan of food evaporates ~0.05 g/s",
    ),
    SourceKind(
        "kettle",
        ((Quantity.TEMPERATURE, watts(300.0)), (Quantity.HUMIDITY, 0.4)),
        0.3,
        0.1,
        doc="boiling kettle: 2 kW element, ~0.4 g/s steam when boiling (2 kW / 2260 J/g minus losses), 300 W to air",
    ),
    SourceKind(
        "faucet",
        ((Quantity.HUMIDITY, 0.1), (Quantity.TEMPERATURE, watts(150.0))),
        0.25,
        0.15,
        doc="hot tap left running: ~0.1 g/s evaporation from the basin and splash, 150 W sensible heat",
    ),
    SourceKind(
        "humidifier",
        ((Quantity.HUMIDITY, 0.08),),
        0.3,
        0.1,
        doc="ultrasonic humidifier at 300 mL/h = 0.083 g/s",
    ),
    SourceKind("plant", ((Quantity.HUMIDITY, 0.002),), 0.4, 0.2, doc="potted plant transpiring ~170 g/day"),
    SourceKind(
        "lamp",
        ((Quantity.TEMPERATURE, watts(8.0)),),
        0.45,
        0.1,
        light_lm=800.0,
        doc="8 W LED desk lamp, 800 lm",
    ),
    SourceKind(
        "floor_lamp",
        ((Quantity.TEMPERATURE, watts(20.0)),),
        1.7,
        0.15,
        light_lm=2000.0,
        doc="20 W LED floor lamp, 2000 lm",
    ),
    SourceKind(
        "soldering_iron",
        ((Quantity.TEMPERATURE, watts(40.0)),),
        0.1,
        0.05,
        doc="idle soldering station at 350 °C: ~40 W",
    ),
    SourceKind(
        "3d_printer",
        ((Quantity.TEMPERATURE, watts(150.0)), (Quantity.PM25, 0.5)),
        0.3,
        0.2,
        doc="FDM printer printing PLA: ~150 W heated bed and hot end; PM2.5 emission ~0.5 µg/s (PLA, literature 1e8-1e10 "
        "particles/min, mostly ultrafine)",
    ),
    SourceKind(
        "burning_food",
        ((Quantity.PM25, 300.0), (Quantity.TEMPERATURE, watts(300.0)), (Quantity.HUMIDITY, 0.02)),
        0.15,
        0.15,
        doc="food burning in a pan: PM2.5 emission of a few hundred µg/s (burnt-toast / frying experiments)",
    ),
    SourceKind(
        "spill",
        ((Quantity.ALCOHOL, 16000.0 / 300.0 / ETHANOL_MG_PER_M3_PER_PPM),),
        0.01,
        0.2,
        decay_s=300.0,
        doc="20 mL ethanol (16 g) spilled; evaporates with an e-folding time of ~5 min: initial rate 53 mg/s",
    ),
    SourceKind(
        "person",
        (
            (Quantity.CO2, 5.2),
            (Quantity.TEMPERATURE, watts(75.0)),
            (Quantity.HUMIDITY, 0.015),
        ),
        1.1,
        0.25,
        doc="seated adult: 0.0052 L/s CO2 (ASHRAE 62.1), ~75 W sensible heat, ~55 g/h water vapour",
    ),
]

SOURCE_KINDS: dict[str, SourceKind] = {k.name: k for k in _KINDS}
