"""Sense until the reading has settled, from the sensor's response time and the observed series.

After arrival the sensor approaches the new air value as a first-order lag, y(t) = A + B exp(-t / tau), with tau
the part's datasheet response time. Fitting A and B by linear least squares on the readings since arrival gives the
settled value A and its standard error; the drone stops hovering as soon as that error is below the quantity's
tolerance. Fast sensors settle in a few readings; slow ones (SCD4x, humidity) are extrapolated instead of waited
out for 5 tau.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from flexifly.drone.base import CarrierBoard, Drone, DroneEventKind
from flexifly.drone.sensors import Series
from flexifly.mission.result import SettledReading
from flexifly.world.quantities import UNITS, Quantity


@dataclass(frozen=True)
class Tolerance:
    """Settled when the fitted value's standard error <= max(absolute, relative * |value|)."""

    absolute: float
    relative: float = 0.0

    def of(self, value: float) -> float:
        return max(self.absolute, self.relative * abs(value))


DEFAULT_TOLERANCES: dict[Quantity, Tolerance] = {
    Quantity.TEMPERATURE: Tolerance(0.1),
    Quantity.HUMIDITY: Tolerance(0.5),
    Quantity.LIGHT: Tolerance(3.0, 0.02),
    Quantity.PM25: Tolerance(2.0, 0.03),
    Quantity.CO2: Tolerance(15.0, 0.02),
    Quantity.ALCOHOL: Tolerance(2.0, 0.05),
}


@dataclass(frozen=True)
class FitResult:
    value: float
    stderr: float
    n: int


def fit_settled(series: Series, t0_s: float, tau_s: float, floor_sigma: float = 0.0) -> FitResult | None:
    """Fit y = A + B exp(-(t - t0) / tau) to ``series``; None with fewer than 3 readings."""
    t, y = series.arrays()
    n = len(t)
    if n < 3:
        return None
    if tau_s <= 0 or (t[-1] - t0_s) > 8.0 * tau_s:
        x = np.ones((n, 1))
    else:
        x = np.column_stack([np.ones(n), np.exp(-(t - t0_s) / tau_s)])
    coef, *_ = np.linalg.lstsq(x, y, rcond=None)
    resid = y - x @ coef
    dof = max(n - x.shape[1], 1)
    s2 = max(float(resid @ resid) / dof, floor_sigma**2)
    try:
        cov = s2 * np.linalg.inv(x.T @ x)
    except np.linalg.LinAlgError:
        return None
    return FitResult(float(coef[0]), math.sqrt(max(float(cov[0, 0]), 0.0)), n)


@dataclass(frozen=True)
class SettleRule:
    """When the hover at a point may stop (see :func:`sense_until_settled`).

    ``min_readings``: readings since arrival before any fit counts (a two-parameter fit needs three);
    ``min_tau_fraction``: data over at least this fraction of the part's tau63 (so the curvature of the response
    constrains the extrapolated asymptote); ``stable_fits``: this many consecutive fits whose asymptotes agree
    within the tolerance (the prediction has stopped moving); ``max_step_s``: the longest hover between fits (the
    hover step is the part's reading period, at most this).
    """

    min_readings: int = 3
    min_tau_fraction: float = 0.5
    stable_fits: int = 1
    max_step_s: float = 0.5

    def earliest_s(self, tau_s: float, period_s: float) -> float:
        """The earliest the rule can stop for a part (s after arrival), before noise is considered."""
        step = min(self.max_step_s, period_s)
        t = max(self.min_readings * period_s, self.min_tau_fraction * tau_s) + (self.stable_fits - 1) * step
        return math.ceil(t / step - 1e-9) * step


DEFAULT_RULE = SettleRule()

#: the shortest hover between checks (s): one step of the simulated drone
MIN_CHECK_STEP_S = 0.02


def _next_check_s(
    carrier: CarrierBoard,
    pending: Sequence[Quantity],
    periods: dict[Quantity, float],
    taus: dict[Quantity, float],
    t0: float,
    now: float,
    rule: SettleRule,
) -> float:
    """How long to hover until the rule may next change its mind on a ``pending`` channel (see
    :func:`sense_until_settled`). A reading stamped on another clock than ``now``'s (its next one not due within a
    period) falls back to waiting one period."""
    waits = []
    for q in pending:
        latest = carrier.latest(q)
        due = latest.t_s + periods[q] - now if latest is not None else periods[q]
        waits.append(due if -1e-6 < due <= periods[q] + 1e-9 else periods[q])
        enough = t0 + rule.min_tau_fraction * taus[q] - now
        if enough > 1e-9:
            waits.append(enough)
    step = min(waits) if waits else min(periods.values())
    return min(max(step, MIN_CHECK_STEP_S), rule.max_step_s)


def sense_until_settled(
    drone: Drone,
    quantities: Sequence[Quantity],
    tolerances: dict[Quantity, Tolerance] | None = None,
    max_dwell_s: float = 90.0,
    step_s: float | None = None,
    rule: SettleRule = DEFAULT_RULE,
) -> tuple[tuple[SettledReading, ...], DroneEventKind | None]:
    """Hover and read ``quantities`` until each has settled (or ``max_dwell_s``); returns readings and any interrupt.

    A channel has settled when its fit's standard error is within tolerance, the last ``rule.stable_fits`` fits
    agree within tolerance, and ``rule`` says there is enough data. The hover advances by ``step_s`` when given;
    by default it lasts until the next moment the rule can change its mind: the next reading due on a channel not
    yet settled (its latest reading + its period) or the instant a channel has ``min_tau_fraction`` of its tau,
    whichever is first, at least one simulation step and at most ``rule.max_step_s`` (a fixed grid of reading
    periods from arrival checked up to a period late). The dwell is capped at min(``max_dwell_s``, 5 tau + 2 s).
    """
    tolerances = tolerances or DEFAULT_TOLERANCES
    carrier = drone.carrier
    t0 = drone.clock.now_s()
    taus = {q: carrier.response_time_s(q) for q in quantities}
    periods = {q: carrier.sensor_period_s(q) for q in quantities}
    limit = min(max_dwell_s, 5.0 * max(taus.values()) + 2.0)
    fits: dict[Quantity, FitResult | None] = dict.fromkeys(quantities)
    history: dict[Quantity, list[float]] = {q: [] for q in quantities}
    settled_at: dict[Quantity, float] = {}
    interrupt: DroneEventKind | None = None
    while True:
        if step_s is not None:
            step = step_s
        else:
            pending = [q for q in quantities if q not in settled_at]
            now = drone.clock.now_s()
            step = _next_check_s(carrier, pending, periods, taus, t0, now, rule)
        res = drone.hover(step)
        now = drone.clock.now_s()
        if res.interrupted_by is not None:
            interrupt = res.interrupted_by
            break
        for q in quantities:
            if q in settled_at:
                continue
            series = carrier.series(q, since_s=t0)
            previous = fits[q]
            if previous is None or len(series) != previous.n:  # a new reading: fit again
                fits[q] = fit_settled(series, t0, taus[q])
                if fits[q] is not None and fits[q].n >= rule.min_readings:
                    history[q].append(fits[q].value)
            fit = fits[q]  # (without a new reading, the last fit, checked again as time passes)
            if fit is None or fit.n < rule.min_readings:
                continue
            tol = tolerances[q].of(fit.value)
            recent = history[q][-rule.stable_fits :]
            stable = len(recent) == rule.stable_fits and max(recent) - min(recent) <= tol
            long_enough = now - t0 >= rule.min_tau_fraction * taus[q] - 1e-9
            if long_enough and stable and fit.stderr <= tol:
                settled_at[q] = now
        if len(settled_at) == len(quantities) or now - t0 >= limit:
            break
    out = []
    for q in quantities:
        series = carrier.series(q, since_s=t0)
        fit = fits[q]
        if fit is None:
            last = series.values[-1] if len(series) else math.nan
            fit = FitResult(float(last), math.inf, len(series))
        out.append(
            SettledReading(
                q,
                fit.value,
                UNITS[q],
                fit.stderr,
                q in settled_at,
                settled_at.get(q, drone.clock.now_s()) - t0,
                series,
            )
        )
    return tuple(out), interrupt
