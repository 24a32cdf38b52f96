"""The station's reference sensors: a thermometer-hygrometer and a light sensor beside the pad, better than the
drone's modules, so that a module can be zeroed against them when it is picked up (mission.calibrate).

Parts (each unit carries its own fixed accuracy error, drawn from its datasheet spec like the modules' units):

- Sensirion SHT45 (SHT4x datasheet, version 6, February 2023): ±0.1 °C and ±1.0 % RH typical accuracy,
  repeatability (high precision) 0.04 °C and 0.08 % RH (3 sigma, as for the SHT3x), long-term drift < 0.03 °C/yr
  and < 0.2 % RH/yr, tau63 2 s (T) and 4 s (RH); polled at 4 Hz like the modules' SHT3x (an 8.3 ms high-precision
  measurement each: 3 % duty, under the 10 % the datasheet advises against self-heating). About US$10 for one (distributor list price,
  order of magnitude; not checked here), ~1 mW while polled.
- Texas Instruments OPT3001 (datasheet SBOS681, electrical characteristics): at 2000 lux input the output is
  1800-2200 lux (min-max), taken as the unit's ±10 % gain band; the 100 ms conversion mode (resolution 0.08 lux in
  its lowest range), read every 0.1 s. Its noise
  is not specified: 0.5 % of the reading plus 0.5 lux (estimate). About US$3 (order of magnitude; not checked).

The interface is :class:`ReferenceSensors` (``recent``: the readings of the last seconds by the reference's own clock).
The simulated station's is :class:`SimReference`: the parts above in the still air at the docked module's inlet
(the reference is mounted in the funnel beside the inlet, under a centimetre from it, so that both read the same air;
the twin's fields can change by 1 °C and 30,000 lux across a sunlit patch's edge within a centimetre, so the twin
samples both at one point). A real
station's is :class:`BoardReference`: a board on the station (its own Raspberry Pi with the two parts on I2C) that
speaks the carrier board's wire protocol (drone.carrier_net, ``tcp://HOST:PORT``), so the same client reads it;
the Pi-side SHT45 / OPT3001 driver is not written.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from types import MappingProxyType
from typing import Protocol

import numpy as np

from flexifly.drone.params import HOURS_PER_YEAR, SensorAccuracy, SensorPart
from flexifly.drone.sensors import Reading, Series, SimSensor
from flexifly.errors import HardwareError
from flexifly.world.quantities import UNITS, FieldSampler, Quantity

#: the reference parts, per quantity (see the module docstring for their sources)
REFERENCE_PARTS: Mapping[Quantity, SensorPart] = MappingProxyType(
    {
        Quantity.TEMPERATURE: SensorPart(
            "SHT45",
            Quantity.TEMPERATURE,
            -40.0,
            125.0,
            0.01,
            0.04 / 3.0,
            2.0,
            0.25,
            accuracy=SensorAccuracy(offset_abs=0.1, drift_abs_per_h=0.03 / HOURS_PER_YEAR),
        ),
        Quantity.HUMIDITY: SensorPart(
            "SHT45",
            Quantity.HUMIDITY,
            0.0,
            100.0,
            0.01,
            0.08 / 3.0,
            4.0,
            0.25,
            accuracy=SensorAccuracy(offset_abs=1.0, drift_abs_per_h=0.2 / HOURS_PER_YEAR),
        ),
        Quantity.LIGHT: SensorPart(
            "OPT3001",
            Quantity.LIGHT,
            0.0,
            83865.0,
            0.08,
            0.5,
            0.1,
            0.1,
            relative_noise=0.005,
            accuracy=SensorAccuracy(gain_rel=0.10),
        ),
    }
)
#: how far back the simulated reference's readings are kept (s): any window a calibration asks for
HISTORY_S = 30.0
#: the reference's unit errors are drawn from the kit's seed and this identity (the modules use their EEPROM ids)
REFERENCE_UNIT_ID = 0x0F00


def reference_accuracy(quantity: Quantity, value: float) -> float:
    """The reference part's stated accuracy (±, in ``quantity``'s unit) at ``value``; inf without a part."""
    part = REFERENCE_PARTS.get(quantity)
    if part is None:
        return math.inf
    acc = part.accuracy
    if acc.larger_of:
        return max(acc.offset_abs, acc.gain_rel * abs(value))
    return acc.offset_abs + acc.gain_rel * abs(value)


class ReferenceSensors(Protocol):
    """What a station's reference gives: its readings of a quantity over the last seconds."""

    def quantities(self) -> frozenset[Quantity]:
        """The quantities it reads."""
        ...

    def recent(self, quantity: Quantity, window_s: float) -> Series:
        """Its readings of ``quantity`` over the last ``window_s`` seconds (by its own clock); a quantity it does
        not read raises :class:`~flexifly.errors.HardwareError`."""
        ...


class SimReference:
    """The simulated reference: the parts of :data:`REFERENCE_PARTS` in the still air at ``point_m`` (x, y, z m,
    world frame) of ``fields``, read at their periods on the drone's clock ``now_s``. Each unit's fixed error is
    drawn once from ``unit_seed`` (the kit's: the same kit, the same reference units), the noise from ``seed``."""

    def __init__(
        self,
        fields: FieldSampler,
        point_m: tuple[float, float, float],
        now_s: Callable[[], float],
        unit_seed: int = 0,
        seed: int = 0,
    ) -> None:
        self._fields = fields
        self._point = np.asarray([point_m], dtype=float)
        self._now = now_s
        rng = np.random.default_rng([seed, REFERENCE_UNIT_ID])
        self._sensors: dict[Quantity, SimSensor] = {}
        self._readings: dict[Quantity, list[Reading]] = {}
        for k, (q, part) in enumerate(REFERENCE_PARTS.items()):
            unit_rng = np.random.default_rng([unit_seed, REFERENCE_UNIT_ID, k])
            self._sensors[q] = SimSensor(part, rng, -math.inf, unit_rng=unit_rng)
            self._readings[q] = []

    def quantities(self) -> frozenset[Quantity]:
        return frozenset(self._sensors)

    def recent(self, quantity: Quantity, window_s: float) -> Series:
        sensor = self._sensors.get(quantity)
        if sensor is None:
            raise HardwareError(f"the station's reference does not read {quantity.value}")
        now = self._now()
        period = sensor.part.period_s
        kept = [r for r in self._readings[quantity] if now - HISTORY_S <= r.t_s <= now]
        # the reference reads all the time; the readings of the last HISTORY_S seconds are made when asked for
        t = max(kept[-1].t_s + period if kept else -math.inf, now - HISTORY_S)
        while t <= now + 1e-9:
            air = float(self._fields.sample(quantity, self._point, t)[0])
            reading = sensor.expose(t, air)
            if reading is not None:
                kept.append(reading)
            t += period
        self._readings[quantity] = kept
        t0 = now - max(window_s, 0.0)
        return Series.from_readings(quantity, sensor.part.part, [r for r in kept if r.t_s >= t0 - 1e-9])


class SeriesBoard(Protocol):
    """The part of a carrier board a reference needs (a :class:`~flexifly.drone.carrier_net.RemoteCarrier`)."""

    def latest(self, quantity: Quantity) -> Reading | None: ...

    def series(self, quantity: Quantity, since_s: float | None = None) -> Series: ...


@dataclass
class BoardReference:
    """A real station's reference: a board on the station read over the carrier wire protocol (``board``); it
    reads ``reads`` (the SHT45's temperature and humidity and the OPT3001's light by default)."""

    board: SeriesBoard
    reads: frozenset[Quantity] = frozenset(REFERENCE_PARTS)

    def quantities(self) -> frozenset[Quantity]:
        return self.reads

    def recent(self, quantity: Quantity, window_s: float) -> Series:
        if quantity not in self.reads:
            raise HardwareError(f"the station's reference does not read {quantity.value}")
        last = self.board.latest(quantity)
        if last is None:
            return Series(quantity, UNITS[quantity], REFERENCE_PARTS[quantity].part, (), ())
        return self.board.series(quantity, last.t_s - max(window_s, 0.0))
