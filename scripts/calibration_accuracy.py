"""How far FlexiFly's settled readings are from the air they measured, with and without the station's reference.

For each sensor kit and sitting trial (sit_temperature, sit_humidity, sit_light on the natural protocol), FlexiFly
answers twice on the same world: once with the station's reference (the module zeroed on the pad) and once with
the reference removed. Every settled reading of the sensed quantity is compared with the twin's field at the
module (the target point, the module's hang below the drone) at the reading's last time: the error includes the
unit's accuracy error, self-heating, the rotor wash's mixing and the fit; only the first is what calibration
removes. Prints the mean absolute error and the mean error (bias) per quantity, before and after.

    .venv/bin/python scripts/calibration_accuracy.py --kits 4 --trials 3 --spaces office,home,lab
"""

from __future__ import annotations

import argparse
import math
from collections import defaultdict

import numpy as np

from flexifly.bench.tasks import answer_question
from flexifly.bench.trials import kit_seed, trial_seed
from flexifly.drone.params import DEFAULT_PARAMS
from flexifly.mission.executor import MissionExecutor
from flexifly.mission.result import MissionResult
from flexifly.sim.session import open_session
from flexifly.world.generator import make_trial
from flexifly.world.quantities import Quantity

TASKS = {
    "sit_temperature": Quantity.TEMPERATURE,
    "sit_humidity": Quantity.HUMIDITY,
    "sit_light": Quantity.LIGHT,
}


def errors(task: str, space: str, seed: int, kit: int, reference: bool) -> list[float]:
    """Reading - truth of every settled reading of the task's quantity in one answer (relative for light)."""
    q = TASKS[task]
    trial = make_trial(task, seed, space, "natural", None, unit_seed=kit)
    answers: list[str] = []
    _CAPTURED.clear()
    for _ in range(3):
        session = open_session(trial=trial, seed=seed)
        if not reference:
            session.space.station.reference = None
        result = session.ask(trial.truth.command, answers)
        if result.status != "needs_clarification" or result.question is None:
            break
        answers.append(answer_question(result.question, trial.truth, trial.world.scenario))
    fields = trial.world.fields
    below = DEFAULT_PARAMS.downwash.sensor_below_m
    out = []
    for mission in list(_CAPTURED.values()):
        for p in mission.points:
            for r in p.readings:
                if r.quantity is not q or not r.series.t_s or not math.isfinite(r.value):
                    continue
                t = r.series.t_s[-1]
                pt = np.array([[p.target.x_m, p.target.y_m, p.target.z_m - below]])
                true = float(fields.sample(q, pt, t)[0])
                out.append((r.value - true) / true if q is Quantity.LIGHT else r.value - true)
    return out


#: each executor's last result (a parked mission's is returned again, with the flight back)
_CAPTURED: dict[int, MissionResult] = {}
_result = MissionExecutor._result


def _capture(self: MissionExecutor) -> MissionResult:
    res = _result(self)
    _CAPTURED[id(self)] = res
    return res


MissionExecutor._result = _capture  # type: ignore[method-assign]  # a measuring tap, not a change


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--kits", type=int, default=4)
    ap.add_argument("--trials", type=int, default=3)
    ap.add_argument("--spaces", default="office,home,lab")
    args = ap.parse_args()
    table: dict[tuple[str, bool], list[float]] = defaultdict(list)
    for k in range(args.kits):
        kit = kit_seed(100 + k)
        for space in args.spaces.split(","):
            for task in TASKS:
                for i in range(args.trials):
                    seed = trial_seed(100 + k, task, i)
                    for ref in (False, True):
                        table[(task, ref)].extend(errors(task, space, seed, kit, ref))
    for task, q in TASKS.items():
        unit = "relative" if q is Quantity.LIGHT else q.value
        for ref in (False, True):
            e = np.asarray(table[(task, ref)])
            print(
                f"{task:16s} {'with' if ref else 'without':7s} reference: n={len(e):3d} "
                f"mean |error| {np.mean(np.abs(e)):.3f}  bias {np.mean(e):+.3f}  ({unit})"
            )


if __name__ == "__main__":
    main()
