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

from flexifly.drone.base import Drone, DroneEventKind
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


def sense_until_settled(
    drone: Drone,
    quantities: Sequence[Quantity],
    tolerances: dict[Quantity, Tolerance] | None = None,
    max_dwell_s: float = 90.0,
    step_s: float = 0.5,
) -> tuple[tuple[SettledReading, ...], DroneEventKind | None]:
    """Hover and read ``quantities`` until each has settled (or ``max_dwell_s``); returns readings and any interrupt.

    The dwell is bounded below by three readings and half a time constant per channel, and above by
    min(``max_dwell_s``, 5 tau + 2 s).
    """
    tolerances = tolerances or DEFAULT_TOLERANCES
    carrier = drone.carrier
    t0 = drone.clock.now_s()
    taus = {q: carrier.response_time_s(q) for q in quantities}
    limit = min(max_dwell_s, 5.0 * max(taus.values()) + 2.0)
    fits: dict[Quantity, FitResult | None] = dict.fromkeys(quantities)
    settled_at: dict[Quantity, float] = {}
    interrupt: DroneEventKind | None = None
    while True:
        res = drone.hover(step_s)
        now = drone.clock.now_s()
        if res.interrupted_by is not None:
            interrupt = res.interrupted_by
            break
        for q in quantities:
            if q in settled_at:
                continue
            series = carrier.series(q, since_s=t0)
            fit = fit_settled(series, t0, taus[q])
            fits[q] = fit
            # At least half a time constant of data, so the curvature of the response constrains the fit.
            long_enough = now - t0 >= 0.5 * taus[q]
            if fit is not None and long_enough and fit.stderr <= tolerances[q].of(fit.value):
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
