"""Zero a sensing module against the station's reference when it is picked up.

On the pad, once the module's warm-up is over, the drone and the station's reference
(:mod:`flexifly.drone.station.reference`) read the same air for :data:`WINDOW_S` seconds side by side. The module's
error is then estimated per quantity: an offset (module - reference, the SHT3x's temperature and humidity error is an
offset) or a gain (module / reference, the BH1750's error is a gain), and that sortie's readings are corrected by it.
What is left is the reference's own accuracy (SHT45 ±0.1 °C, ±1.0 % RH; OPT3001 ±10 %), the calibration's noise,
and whatever changes between the pad and the point (self-heating in flight, which this does not remove).

Cost: :data:`WINDOW_S` seconds on the pad per module picked up (the drone waits with its motors off), and the two
parts (about US$13 together, see the reference module): 2 s on the pad.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Iterable, Sequence

import numpy as np

from flexifly.drone.base import Drone
from flexifly.drone.params import SENSOR_PARTS
from flexifly.drone.sensors import Series
from flexifly.drone.station.reference import ReferenceSensors
from flexifly.errors import HardwareError
from flexifly.mission.result import Calibration, PointResult, SettledReading
from flexifly.world.quantities import Quantity

#: seconds the module and the reference read side by side on the pad: 8 readings of each at 4 Hz (SHT3x, SHT45),
#: 10 and 20 of the light parts, a standard error of ~0.01 °C / 0.02 % RH / 0.5 %, far under the reference's accuracy
WINDOW_S = 2.0
#: below this illuminance at the station (lux) a gain is not estimated: the BH1750's 1 lx resolution and the
#: OPT3001's 5 % low-light linearity (datasheet, under 40 lux) would make it worse than the module's own ±20 %
MIN_LIGHT_LUX = 40.0


def _gain_model(quantity: Quantity, module_part: str) -> bool:
    """Whether the module part's stated error for ``quantity`` is a gain (relative) rather than an offset."""
    part = next((p for p in SENSOR_PARTS.get(module_part, ()) if p.quantity is quantity), None)
    return part is not None and part.accuracy.offset_abs == 0.0 and part.accuracy.gain_rel > 0.0


def _mean_se(series: Series) -> tuple[float, float]:
    v = np.asarray(series.values, dtype=float)
    if len(v) == 0:
        return math.nan, math.inf
    se = float(np.std(v, ddof=1) / math.sqrt(len(v))) if len(v) > 1 else math.inf
    return float(v.mean()), se


def calibrate(
    drone: Drone,
    reference: ReferenceSensors,
    module: str,
    module_part: str,
    quantities: Iterable[Quantity],
    window_s: float = WINDOW_S,
) -> tuple[list[Calibration], list[str]]:
    """On the pad: wait ``window_s`` seconds reading the module and the reference side by side, and return the
    calibrations of the ``quantities`` both read, with a line for each one that could not be calibrated."""
    wanted = [q for q in quantities if q in reference.quantities()]
    if not wanted:
        return [], []
    t0 = drone.clock.now_s()
    drone.wait(window_s)
    out: list[Calibration] = []
    notes: list[str] = []
    for q in wanted:
        try:
            ref_series = reference.recent(q, window_s)
        except HardwareError as exc:
            notes.append(f"{q.value}: the station's reference could not be read ({exc})")
            continue
        mod_mean, mod_se = _mean_se(drone.carrier.series(q, t0))
        ref_mean, ref_se = _mean_se(ref_series)
        if not (math.isfinite(mod_se) and math.isfinite(ref_se)):
            notes.append(f"{q.value}: too few readings in {window_s:.0f} s to calibrate")
            continue
        if _gain_model(q, module_part):
            if ref_mean < MIN_LIGHT_LUX:
                notes.append(
                    f"{q.value}: {ref_mean:.0f} lux at the station is too dark to calibrate the module's gain"
                )
                continue
            gain = mod_mean / ref_mean
            se = math.hypot(mod_se / mod_mean, ref_se / ref_mean) if mod_mean > 0 else math.inf
            out.append(Calibration(q, module, ref_series.part, ref_mean, 0.0, gain, se, window_s, t0, True))
        else:
            se = math.hypot(mod_se, ref_se)
            out.append(
                Calibration(q, module, ref_series.part, ref_mean, mod_mean - ref_mean, 1.0, se, window_s, t0)
            )
    return out, notes


def corrected(point: PointResult, calibrations: Sequence[Calibration]) -> PointResult:
    """``point`` with each reading of a calibrated quantity of its module corrected (value, plausible range,
    uncertainty and series); readings of other modules or quantities are left as they are."""
    by_q = {c.quantity: c for c in calibrations if c.module == point.module}
    if not by_q or not point.readings:
        return point
    readings = []
    for r in point.readings:
        cal = by_q.get(r.quantity)
        readings.append(r if cal is None else _corrected(r, cal))
    return dataclasses.replace(point, readings=tuple(readings))


def _corrected(r: SettledReading, cal: Calibration) -> SettledReading:
    lo, hi = r.plausible
    s = r.series
    series = dataclasses.replace(s, values=tuple(cal.correct(v) for v in s.values))
    return dataclasses.replace(
        r,
        value=cal.correct(r.value),
        uncertainty=r.uncertainty / cal.gain,
        plausible=(cal.correct(lo), cal.correct(hi)),
        series=series,
    )
