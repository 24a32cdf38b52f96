"""Environmental quantities the world carries as fields, with their units."""

from __future__ import annotations

from enum import StrEnum
from typing import Protocol

import numpy as np
from numpy.typing import NDArray


class Quantity(StrEnum):
    """A scalar environmental field. Units: see :data:`UNITS`."""

    TEMPERATURE = "temperature"
    HUMIDITY = "humidity"
    LIGHT = "light"
    PM25 = "pm25"
    CO2 = "co2"
    ALCOHOL = "alcohol"


UNITS: dict[Quantity, str] = {
    Quantity.TEMPERATURE: "°C",
    Quantity.HUMIDITY: "% RH",
    Quantity.LIGHT: "lux",
    Quantity.PM25: "µg/m³",
    Quantity.CO2: "ppm",
    Quantity.ALCOHOL: "ppm",
}


class FieldSampler(Protocol):
    """Anything that gives the value of a field at points and a time.

    ``points_m`` is an (N, 3) array of world-frame positions in metres (x east, y north, z up); ``t_s`` is simulated
    seconds since the scenario start. Returns an (N,) float array in the quantity's unit (:data:`UNITS`).
    """

    def sample(
        self, quantity: Quantity, points_m: NDArray[np.float64], t_s: float
    ) -> NDArray[np.float64]: ...
