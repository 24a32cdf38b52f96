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


_MODALITY_WORDS = {
    "pm25": "PM2.5",
    "co2": "CO2",
    "alcohol": "alcohol vapour",
    "camera": "close-up camera",
    "actuator": "payload hatch",
}


class Modality(StrEnum):
    """What a drone module does: look (the close-up camera), measure one :class:`Quantity` (a sensor), or drop a
    payload (the actuator). The sensing members are the quantities, by name and value."""

    CAMERA = "camera"
    TEMPERATURE = Quantity.TEMPERATURE.value
    HUMIDITY = Quantity.HUMIDITY.value
    LIGHT = Quantity.LIGHT.value
    PM25 = Quantity.PM25.value
    CO2 = Quantity.CO2.value
    ALCOHOL = Quantity.ALCOHOL.value
    ACTUATOR = "actuator"

    @classmethod
    def of(cls, quantity: Quantity) -> Modality:
        """The sensing modality of ``quantity``."""
        return cls(quantity.value)

    @property
    def words(self) -> str:
        """What a person calls it: "temperature", "PM2.5", "alcohol vapour", "close-up camera", ..."""
        return _MODALITY_WORDS.get(self.value, self.value)

    @property
    def quantity(self) -> Quantity | None:
        """The environmental field this modality measures; None for the camera and the actuator."""
        try:
            return Quantity(self.value)
        except ValueError:
            return None


MODALITY_UNITS: dict[Modality, str] = {Modality.of(q): unit for q, unit in UNITS.items()}
"""Unit of each sensing modality's readings and thresholds."""

READING_DIGITS: dict[Quantity, int] = {
    Quantity.TEMPERATURE: 1,
    Quantity.HUMIDITY: 0,
    Quantity.LIGHT: 0,
    Quantity.PM25: 1,
    Quantity.CO2: 0,
    Quantity.ALCOHOL: 1,
}
"""Decimals an answer gives a reading of each quantity (a measurement's mean and range)."""


def quantity_name(quantity: Quantity) -> str:
    """A quantity's name at the start of a sentence or on a dashboard: "Temperature", "PM2.5", "Alcohol vapour"."""
    words = Modality.of(quantity).words
    return words[:1].upper() + words[1:]


class FieldSampler(Protocol):
    """Anything that gives the value of a field at points and a time.

    ``points_m`` is an (N, 3) array of world-frame positions in metres (x east, y north, z up); ``t_s`` is simulated
    seconds since the scenario start. Returns an (N,) float array in the quantity's unit (:data:`UNITS`).
    """

    def sample(
        self, quantity: Quantity, points_m: NDArray[np.float64], t_s: float
    ) -> NDArray[np.float64]: ...
