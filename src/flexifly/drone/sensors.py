"""Sensor readings (typed, timestamped time series) and simulated sensor parts.

A :class:`SimSensor` behaves like its datasheet (:data:`flexifly.drone.params.SENSOR_PARTS`): it sees the air it is
exposed to through a first-order lag (tau63), reads at its own period, adds repeatability noise, clips to its range,
quantises to its resolution and flags readings taken before its warm-up is over. The MQ-3 goes through its
resistance curve, a voltage divider and an ADS1115 conversion (:class:`MQ3Chain`), so a cold heater reads high.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from flexifly.drone.params import MQ3Params, SensorPart
from flexifly.world.quantities import UNITS, Quantity


@dataclass(frozen=True)
class Reading:
    """One sensor reading: ``value`` in ``unit`` at simulated time ``t_s``; ``valid`` is False during warm-up."""

    quantity: Quantity
    value: float
    unit: str
    t_s: float
    part: str
    valid: bool = True


@dataclass(frozen=True)
class Series:
    """A time series of one quantity from one part: ``t_s`` (seconds) and ``values`` (in ``unit``), same length."""

    quantity: Quantity
    unit: str
    part: str
    t_s: tuple[float, ...]
    values: tuple[float, ...]

    @classmethod
    def from_readings(cls, quantity: Quantity, part: str, readings: Sequence[Reading]) -> Series:
        return cls(
            quantity=quantity,
            unit=UNITS[quantity],
            part=part,
            t_s=tuple(r.t_s for r in readings),
            values=tuple(r.value for r in readings),
        )

    def __len__(self) -> int:
        return len(self.t_s)

    def arrays(self) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        return np.asarray(self.t_s, dtype=float), np.asarray(self.values, dtype=float)

    def head(self, n: int) -> Series:
        """The first ``n`` readings."""
        return Series(self.quantity, self.unit, self.part, self.t_s[:n], self.values[:n])

    def since(self, t0_s: float) -> Series:
        """The part of the series at or after ``t0_s``."""
        keep = [i for i, t in enumerate(self.t_s) if t >= t0_s]
        return Series(
            self.quantity,
            self.unit,
            self.part,
            tuple(self.t_s[i] for i in keep),
            tuple(self.values[i] for i in keep),
        )


class MQ3Chain:
    """MQ-3 tin-oxide sensor -> load resistor divider -> ADS1115 -> ppm, with the heater warm-up transient."""

    def __init__(self, params: MQ3Params, warmup_tau_s: float) -> None:
        self.p = params
        self.warmup_tau_s = warmup_tau_s

    def ratio(self, ppm: float) -> float:
        """Rs/R0 at ``ppm`` (power-law curve, clean-air ceiling)."""
        if ppm <= 0.0:
            return self.p.clean_air_ratio
        return min(self.p.clean_air_ratio, self.p.curve_a * ppm**self.p.curve_b)

    def ppm_from_ratio(self, ratio: float) -> float:
        if ratio >= self.p.clean_air_ratio:
            return 0.0
        return (ratio / self.p.curve_a) ** (1.0 / self.p.curve_b)

    def measure(self, ppm: float, since_power_s: float, rng: np.random.Generator) -> float:
        """The ppm the host computes from one ADC conversion (with the warm resistance R0 as calibration)."""
        warm = 1.0
        if self.warmup_tau_s > 0:
            warm = 1.0 - (1.0 - self.p.warmup_rs_factor) * math.exp(-since_power_s / self.warmup_tau_s)
        rs = self.p.r0_ohm * self.ratio(ppm) * warm
        v = self.p.supply_v * self.p.load_ohm / (self.p.load_ohm + rs)
        counts = round(v / self.p.adc_lsb_v + rng.normal(0.0, self.p.adc_noise_counts))
        v_meas = min(max(counts, 1), 32767) * self.p.adc_lsb_v
        if v_meas >= self.p.supply_v:
            return self.ppm_from_ratio(0.0)
        rs_meas = self.p.load_ohm * (self.p.supply_v - v_meas) / v_meas
        return self.ppm_from_ratio(rs_meas / self.p.r0_ohm)


class SimSensor:
    """One simulated channel of a sensor part.

    Call :meth:`expose` as simulated time passes with the value of the air at the sensor; it returns a
    :class:`Reading` whenever the part produces one (every ``period_s``).
    """

    def __init__(
        self, part: SensorPart, rng: np.random.Generator, powered_at_s: float, mq3: MQ3Params | None = None
    ) -> None:
        self.part = part
        self.rng = rng
        self.powered_at_s = powered_at_s
        self._lagged: float | None = None
        self._last_t: float | None = None
        self._next_read_s = powered_at_s + min(part.period_s, part.warmup_s or part.period_s)
        self._chain = MQ3Chain(mq3, part.warmup_tau_s) if mq3 is not None else None

    @property
    def lagged_value(self) -> float | None:
        """The value the sensing element has reached (no noise) - for tests and diagnostics."""
        return self._lagged

    @property
    def next_read_s(self) -> float:
        """When the next reading is due (s): :meth:`expose` returns one at or after this time."""
        return self._next_read_s

    @property
    def last_exposed_s(self) -> float | None:
        """The time the element was last brought forward to (None before the first exposure)."""
        return self._last_t

    def advance(self, t_s: float, air_value: float) -> None:
        """Bring the element forward to ``t_s`` exposed to ``air_value`` (first-order lag), without reading."""
        if self._lagged is None or self._last_t is None:
            self._lagged = air_value
        else:
            dt = max(t_s - self._last_t, 0.0)
            k = 1.0 - math.exp(-dt / self.part.tau_s) if self.part.tau_s > 0 else 1.0
            self._lagged += (air_value - self._lagged) * k
        self._last_t = t_s

    def expose(self, t_s: float, air_value: float) -> Reading | None:
        """Advance the element to ``t_s`` exposed to ``air_value``; return a reading if one is due."""
        self.advance(t_s, air_value)
        if t_s + 1e-9 < self._next_read_s:
            return None
        self._next_read_s += self.part.period_s
        if self._next_read_s <= t_s:
            self._next_read_s = t_s + self.part.period_s
        return self._read(t_s)

    def _read(self, t_s: float) -> Reading:
        p = self.part
        true = float(self._lagged if self._lagged is not None else 0.0)
        since = t_s - self.powered_at_s
        if self._chain is not None:
            value = self._chain.measure(true, since, self.rng)
        else:
            sigma = math.hypot(p.noise_sigma, p.relative_noise * abs(true))
            value = true + (self.rng.normal(0.0, sigma) if sigma > 0 else 0.0)
        value = min(max(value, p.range_min), p.range_max)
        if p.resolution > 0:
            value = round(value / p.resolution) * p.resolution
        return Reading(p.quantity, float(value), UNITS[p.quantity], t_s, p.part, valid=since >= p.warmup_s)
