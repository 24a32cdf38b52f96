"""LiPo battery with an open-circuit-voltage curve and internal resistance (voltage sag under load).

At power P the pack delivers current I with P = (OCV - I R) I; the terminal voltage OCV - I R falls with both the
state of charge and the load, so a heavier module both draws more and reaches the cut-off a little earlier.
"""

from __future__ import annotations

import itertools
import math
from bisect import bisect_right
from dataclasses import dataclass
from functools import lru_cache

import numpy as np

from flexifly.accel import HAVE_NUMBA, njit
from flexifly.drone.params import DEFAULT_PARAMS, BatteryParams
from flexifly.errors import ConfigError


@dataclass(frozen=True)
class BatteryState:
    """A snapshot of the pack: state of charge (0..1), terminal voltage under the present load (V), current (A)."""

    soc: float
    voltage_v: float
    current_a: float
    low: bool  # under-load voltage below the low-battery warning
    depleted: bool  # under-load voltage at or below the cut-off


def _ocv_v(params: BatteryParams, soc: float) -> float:
    """Pack open-circuit voltage (V) at ``soc``: linear between the curve's points (as ``np.interp``), held
    constant beyond its ends. Plain Python: the simulated drone calls this every step."""
    xs, ys = params.ocv_soc, params.ocv_cell_v
    if soc <= xs[0]:
        return params.cells * ys[0]
    if soc >= xs[-1]:
        return params.cells * ys[-1]
    j = bisect_right(xs, soc) - 1
    slope = (ys[j + 1] - ys[j]) / (xs[j + 1] - xs[j])
    return params.cells * (slope * (soc - xs[j]) + ys[j])


def _current_a(params: BatteryParams, ocv_v: float, power_w: float) -> float | None:
    """Current that delivers ``power_w`` at the terminals, or None when the pack cannot deliver it."""
    r = params.internal_resistance_ohm
    disc = ocv_v * ocv_v - 4.0 * r * power_w
    if disc < 0.0:
        return None
    return (ocv_v - math.sqrt(disc)) / (2.0 * r)


def simulate_constant_power(
    params: BatteryParams,
    capacity_ah: float,
    power_w: float,
    dt_s: float = 0.05,
    until_s: float = math.inf,
) -> float:
    """Seconds a full pack of ``capacity_ah`` supplies ``power_w`` before the under-load cut-off (stopped at the
    first step at or past ``until_s``, when the caller only asks whether the pack lasts that long).

    :func:`_ocv_v` and :func:`_current_a` written out in the loop (the same operations in the same order: the same
    numbers), as the capacity calibration runs this loop some hundred thousand steps at start-up."""
    cells, r = params.cells, params.internal_resistance_ohm
    cutoff = cells * params.cutoff_cell_v
    xs, ys = params.ocv_soc, params.ocv_cell_v
    if HAVE_NUMBA:  # the same loop compiled (the bisection at start-up runs it some 100 000 steps)
        args = (float(cells), float(r), float(cutoff), np.array(xs, np.float64), np.array(ys, np.float64))
        return float(_constant_power_kernel(*args, capacity_ah, power_w, dt_s, until_s))
    charge_ah = capacity_ah
    t = 0.0
    x_first, x_last, y_first, y_last = xs[0], xs[-1], ys[0], ys[-1]
    four_rp = 4.0 * r * power_w
    two_r = 2.0 * r
    while t < until_s:
        soc = charge_ah / capacity_ah
        if soc <= x_first:
            ocv = cells * y_first
        elif soc >= x_last:
            ocv = cells * y_last
        else:
            j = bisect_right(xs, soc) - 1
            slope = (ys[j + 1] - ys[j]) / (xs[j + 1] - xs[j])
            ocv = cells * (slope * (soc - xs[j]) + ys[j])
        disc = ocv * ocv - four_rp
        if disc < 0.0:
            return t
        current = (ocv - math.sqrt(disc)) / two_r
        if ocv - current * r <= cutoff:
            return t
        charge_ah -= current * dt_s / 3600.0
        t += dt_s
    return t


@njit
def _constant_power_kernel(
    cells: float,
    r: float,
    cutoff: float,
    xs: np.ndarray,
    ys: np.ndarray,
    capacity_ah: float,
    power_w: float,
    dt_s: float,
    until_s: float,
) -> float:  # pragma: no cover - compiled
    """:func:`simulate_constant_power`'s loop, the same float operations in the same order (the same numbers); the
    OCV segment found by a linear scan, which gives bisect_right's index."""
    n = xs.shape[0]
    charge_ah = capacity_ah
    t = 0.0
    four_rp = 4.0 * r * power_w
    two_r = 2.0 * r
    while t < until_s:
        soc = charge_ah / capacity_ah
        if soc <= xs[0]:
            ocv = cells * ys[0]
        elif soc >= xs[n - 1]:
            ocv = cells * ys[n - 1]
        else:
            j = 0
            while j + 1 < n and xs[j + 1] <= soc:
                j += 1
            slope = (ys[j + 1] - ys[j]) / (xs[j + 1] - xs[j])
            ocv = cells * (slope * (soc - xs[j]) + ys[j])
        disc = ocv * ocv - four_rp
        if disc < 0.0:
            return t
        current = (ocv - math.sqrt(disc)) / two_r
        if ocv - current * r <= cutoff:
            return t
        charge_ah -= current * dt_s / 3600.0
        t += dt_s
    return t


@lru_cache(maxsize=8)
def calibrated_capacity_ah(params: BatteryParams) -> float:
    """Effective capacity such that ``reference_power_w`` lasts ``reference_flight_time_s`` (bisection).

    With the seed's drone-only numbers (195.4 W for 227 s = 44.4 kJ at the terminals) this lands close to the
    label 850 mAh, which is a check on the OCV curve and resistance.
    """
    lo, hi = 0.2 * params.label_capacity_ah, 3.0 * params.label_capacity_ah
    for _ in range(40):
        mid = 0.5 * (lo + hi)
        ref_s = params.reference_flight_time_s
        if simulate_constant_power(params, mid, params.reference_power_w, until_s=ref_s) < ref_s:
            lo = mid
        else:
            hi = mid
    return 0.5 * (lo + hi)


class Battery:
    """The flight pack: drained by :meth:`draw`, refilled by :meth:`charge` or replaced at the station."""

    def __init__(self, params: BatteryParams = DEFAULT_PARAMS.battery, soc: float = 1.0) -> None:
        if not 0.0 <= soc <= 1.0:
            raise ConfigError(f"battery state of charge must be in [0, 1], got {soc}")
        self.params = params
        self.capacity_ah = calibrated_capacity_ah(params)
        self._charge_ah = soc * self.capacity_ah
        self._current_a = 0.0

    @property
    def soc(self) -> float:
        return self._charge_ah / self.capacity_ah

    def state(self) -> BatteryState:
        return self._state(_ocv_v(self.params, self.soc))

    def _state(self, ocv_v: float) -> BatteryState:
        soc = self.soc
        v = ocv_v - self._current_a * self.params.internal_resistance_ohm
        return BatteryState(
            soc=soc,
            voltage_v=v,
            current_a=self._current_a,
            low=v < self.params.cells * self.params.low_cell_v,
            depleted=v <= self.params.cells * self.params.cutoff_cell_v,
        )

    def draw(self, power_w: float, dt_s: float) -> BatteryState:
        """Deliver ``power_w`` for ``dt_s`` seconds; returns the state under that load."""
        self.drain(power_w, dt_s)
        return self.state()

    def drain(self, power_w: float, dt_s: float) -> float:
        """Deliver ``power_w`` for ``dt_s`` seconds; returns the terminal voltage (V) under that load.

        :meth:`draw` without building a :class:`BatteryState` (the simulated drone drains every step)."""
        p = self.params
        ocv = _ocv_v(p, self._charge_ah / self.capacity_ah)
        current = _current_a(p, ocv, max(power_w, 0.0))
        if current is None or self._charge_ah <= 0.0:
            self._current_a = ocv / (2.0 * p.internal_resistance_ohm)
            self._charge_ah = max(self._charge_ah, 0.0)
        else:
            self._current_a = current
            self._charge_ah = max(self._charge_ah - current * dt_s / 3600.0, 0.0)
        return self.voltage_v()

    def voltage_v(self) -> float:
        """Terminal voltage (V) at the present charge and current."""
        p = self.params
        return _ocv_v(p, self._charge_ah / self.capacity_ah) - self._current_a * p.internal_resistance_ohm

    def rest(self) -> None:
        """No load (motors off): the voltage recovers to the open-circuit value."""
        self._current_a = 0.0

    def charge(self, dt_s: float) -> float:
        """Charge at the station's rate for ``dt_s`` seconds; returns the new state of charge."""
        self._charge_ah = min(
            self.capacity_ah, self._charge_ah + self.params.charge_rate_c * self.capacity_ah * dt_s / 3600.0
        )
        self._current_a = 0.0
        return self.soc

    def usable_energy_j(self, power_w: float) -> float:
        """Energy (J) still deliverable at a steady ``power_w`` before the cut-off, from the present charge."""
        soc = self.soc
        cutoff = self.params.cells * self.params.cutoff_cell_v
        grid = np.linspace(soc, 0.0, 200)
        energy = 0.0
        for a, b in itertools.pairwise(grid):
            ocv = _ocv_v(self.params, a)
            current = _current_a(self.params, ocv, power_w)
            if current is None or ocv - current * self.params.internal_resistance_ohm <= cutoff:
                break
            v_term = ocv - current * self.params.internal_resistance_ohm
            energy += (a - b) * self.capacity_ah * 3600.0 * v_term
        return energy

    def endurance_s(self, power_w: float) -> float:
        """Seconds left at a steady ``power_w``."""
        return self.usable_energy_j(power_w) / power_w if power_w > 0 else math.inf
