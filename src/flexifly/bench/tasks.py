"""``flexifly bench tasks``: the seed's end-to-end evaluation reproduced on randomised simulated trials.

Each trial is a freshly generated world (:func:`flexifly.world.generator.make_trial`) with its truth; every system
under test answers the trial's command on its own session of that same world, the sessions sharing the trial's
camera snapshots (renders, masks, crops). A question from the assistant is answered by a simulated user who knows the
truth (the delivery spot nearest the true target; the criterion the command meant), and counts as one more prompt.

One unit of work is one trial with all its systems, so a worker process runs a whole trial and the snapshot cache is
shared. A trial's seed is derived from (seed, scenario, index) only and the records are sorted before they are
aggregated, so the report is the same whatever the number of workers (except measured wall-clock times).

Sensing scenarios run every requested system; actuation and mid-mission tasks need the drone, so they run FlexiFly
only (the camera-only systems cannot deliver anything).
"""

from __future__ import annotations

import json
import math
import statistics
import sys
import time
import zlib
from collections.abc import Sequence
from contextlib import ExitStack
from dataclasses import asdict, dataclass, replace
from pathlib import Path
from typing import Any

from flexifly.bench.metrics import (
    LegScore,
    Performance,
    Scores,
    TrialRecord,
    aggregate,
    leg_success,
    macro,
    macro_performance,
    offsets_m,
    performance,
)
from flexifly.bench.report import write_all
from flexifly.bench.segmentation_sim import DEFAULT_MOSAICS, QUICK_MOSAICS, figure_jobs, measure_mosaic
from flexifly.bench.segmentation_sim import run as run_segmentation
from flexifly.bench.trials import ACTUATION, MIDMISSION, SENSING, default_workers, kit_seed, trial_seed
from flexifly.errors import ConfigError, FlexiFlyError
from flexifly.progress import meter
from flexifly.sim.truth import DROP_RADIUS_M
from flexifly.world.generator import BINARY_TASKS, PROTOCOLS

#: every scenario name the harness knows, in report order
SCENARIOS: tuple[str, ...] = (*SENSING, *ACTUATION, *MIDMISSION)
#: the systems, in the order they run on a trial (fixed, so that the shared snapshot cache fills the same way);
#: ``trivial`` runs nothing: it always gives the most frequent true answer of its scenario in its space (the
#: majority state, the usual seat, "no event" or the usual place of one), scored by that answer's category
SYSTEMS: tuple[str, ...] = ("flexifly", "camera", "arck", "sensor", "trivial")
TRIVIAL = "trivial"
#: the built-in spaces the benchmark stages its trials in, in report order
SPACES: tuple[str, ...] = ("office", "home", "lab")
DEFAULT_PROTOCOL = "natural"
CLASSES: tuple[str, ...] = ("ID", "State", "Surveillance")
#: scenario groups accepted by ``--scenarios``
GROUPS: dict[str, tuple[str, ...]] = {
    "sensing": tuple(SENSING),
    "actuation": ACTUATION,
    "midmission": tuple(MIDMISSION),
    "all": SCENARIOS,
}
DEFAULT_TRIALS = 70  # the seed: "For each task, we issued 70 different trials"
QUICK_TRIALS = 3
#: a run with at least this many trials per scenario also runs the full segmentation figure (else its quick form)
SEGMENTATION_FULL_TRIALS = 20
MAX_PROMPTS = 4  # the command plus at most three answers from the simulated user
#: rough relative cost of one trial (all systems), used only to start the slow ones first (better load balance)
_COST = {"food_burning": 10.0, "chemical_spill": 4.0, **{t: 2.0 for t in MIDMISSION}}
#: fields measured in wall-clock time (the only ones that differ between two runs with the same seed)
WALL_CLOCK_FIELDS = frozenset(
    {"wall_time_s", "cpu_time_s", "model_time_s", "execution_time_s", "until_docked_s", "overlap_s"}
)


@dataclass(frozen=True)
class Unit:
    """One trial to run: scenario, index (0..trials-1), derived trial seed, the systems to run on it."""

    scenario: str
    index: int
    seed: int
    systems: tuple[str, ...]
    #: the run seed when this trial's first mosaic is one of the segmentation figure's (measured in the worker)
    figure_seed: int | None = None
    space: str = "office"
    protocol: str = DEFAULT_PROTOCOL
    #: a yes/no scenario's outcome (on / the event happens), balanced in pairs under the natural protocol
    outcome: bool | None = None
    #: the run's sensor kit (:func:`flexifly.bench.trials.kit_seed` of the run seed)
    unit_seed: int = 0

    @property
    def task(self) -> str:
        return MIDMISSION.get(self.scenario, self.scenario)


def parse_names(
    value: str | Sequence[str] | None, known: Sequence[str], what: str, groups: dict | None = None
) -> tuple[str, ...]:
    """Comma-separated (or listed) names, validated against ``known`` (with group names expanded), in known order."""
    if value is None:
        return tuple(known)
    items = value.split(",") if isinstance(value, str) else [p for v in value for p in str(v).split(",")]
    wanted: set[str] = set()
    aliases = {v: k for k, v in MIDMISSION.items()}
    for raw in items:
        name = raw.strip()
        if not name:
            continue
        if groups and name in groups:
            wanted.update(groups[name])
        elif name in known:
            wanted.add(name)
        elif name in aliases and aliases[name] in known:
            wanted.add(aliases[name])
        else:
            extra = f"; groups: {', '.join(groups)}" if groups else ""
            raise ConfigError(f"unknown {what} '{name}'; known: {', '.join(known)}{extra}")
    if not wanted:
        raise ConfigError(f"no {what} given; known: {', '.join(known)}")
    return tuple(n for n in known if n in wanted)


#: the payloads a delivery scenario needs from the station's rack
PAYLOADS_NEEDED: dict[str, tuple[str, ...]] = {
    "medicine": ("medicine",),
    "poison": ("poison",),
    "T1": ("medicine", "snack"),
    "T2": ("poison",),
}


def rack_payloads(space: str) -> list[str]:
    """What the simulated station's actuators in ``space`` hold: the floor plan's ``actuator:PAYLOAD`` slots, and
    the simulator's default loads for the others (as :class:`flexifly.sim.space.SimSpace` loads them)."""
    from flexifly.drone.station.base import slot_content
    from flexifly.sim.space import DEFAULT_PAYLOADS
    from flexifly.world.scenario import load_scenario

    st = load_scenario(space).station
    if st is None:
        return []
    defaults = iter(DEFAULT_PAYLOADS * 4)
    out = []
    for c in map(slot_content, st.slots):
        if c.module == "actuator":
            out.append(c.payload if c.payload is not None else next(defaults))
    return out


def unstageable(spaces: Sequence[str], scenarios: Sequence[str]) -> dict[tuple[str, str], str]:
    """(space, scenario) -> why that space cannot stage it, for what is known before any trial: a delivery whose
    payload no actuator in the space's rack holds (a trial's own staging errors are found as it runs)."""
    out: dict[tuple[str, str], str] = {}
    for space in spaces:
        held: list[str] | None = None
        for sc in scenarios:
            need = PAYLOADS_NEEDED.get(sc)
            if not need:
                continue
            held = rack_payloads(space) if held is None else held
            missing = [p for p in need if p not in held]
            if missing:
                holds = ", ".join(held) or "nothing"
                out[(space, sc)] = (
                    f"the station's rack in '{space}' has no actuator with {' or '.join(missing)} (its actuators "
                    f"hold {holds})"
                )
    return out


def balanced_outcome(seed: int, space: str, scenario: str, index: int) -> bool:
    """A yes/no trial's outcome, balanced in pairs: trials 2k and 2k+1 get one yes and one no, which one is a coin
    flip per pair; so any even number of trials is half yes, half no (a constant answer gets half of them)."""
    first = bool(zlib.crc32(f"flexifly-bench/{seed}/{space}/{scenario}/pair{index // 2}".encode()) & 1)
    return first if index % 2 == 0 else not first


def plan_units(
    trials: int,
    scenarios: Sequence[str],
    systems: Sequence[str],
    seed: int,
    spaces: Sequence[str] = ("office",),
    protocol: str = DEFAULT_PROTOCOL,
) -> list[Unit]:
    """Every trial of the run in the order to run them (the order never changes the results)."""
    units: list[Unit] = []
    for space in spaces:
        for sc in scenarios:
            run_systems = tuple(systems) if sc in SENSING else tuple(s for s in systems if s == "flexifly")
            if not run_systems:
                continue
            task = MIDMISSION.get(sc, sc)
            units.extend(
                Unit(
                    sc,
                    i,
                    trial_seed(seed, sc, i),
                    run_systems,
                    space=space,
                    protocol=protocol,
                    outcome=balanced_outcome(seed, space, sc, i)
                    if protocol == "natural" and task in BINARY_TASKS
                    else None,
                    unit_seed=kit_seed(seed),
                )
                for i in range(trials)
            )
    # trial by trial across scenarios (a stopped run has the first trials of every scenario), slowest first
    return sorted(
        units,
        key=lambda u: (
            u.index,
            -_COST.get(u.scenario, 1.0),
            SCENARIOS.index(u.scenario),
            SPACES.index(u.space) if u.space in SPACES else len(SPACES),
        ),
    )


# --- running one trial -------------------------------------------------------------------------------------------
def _truth_for_leg(truth: Any, leg: int) -> Any:
    legs = list(truth.legs)
    return legs[leg] if leg < len(legs) else truth


def answer_question(question: dict[str, Any], truth: Any, scenario: Any = None) -> str:
    """What a person who knows the truth answers: one of the offered options (the spot nearest the true target, the
    criterion or event meant), or, when no offered spot is within the delivery radius of the target, the place in
    the words a person would use ("next to the sofa": the furniture nearest the target in ``scenario``), never
    coordinates."""
    options = question.get("options") or []
    if not options:
        return "1"
    t = _truth_for_leg(truth, int(question.get("leg", 0)))
    if question.get("kind") == "target":  # "What should I watch for?": what the person meant, in their words
        return t.meant or truth.meant or str(options[0]["number"])
    if question.get("kind") == "spot":
        targets = list(t.target_xy_m) or list(truth.target_xy_m)
        if not targets:
            return str(options[0]["number"])

        def dist(o: dict[str, Any]) -> float:
            s = o.get("spot") or {}
            return min(math.hypot(s.get("x_m", 0.0) - x, s.get("y_m", 0.0) - y) for x, y in targets)

        best = min(options, key=dist)
        if dist(best) > DROP_RADIUS_M and scenario is not None and scenario.furniture:
            # none of the offered spots is right: name the place as a person would
            x, y = targets[0]
            near = min(scenario.furniture, key=lambda f: _off_footprint_m(f, x, y))
            return f"next to the {near.kind.replace('_', ' ')}"
        return str(best["number"])
    quantity = getattr(getattr(t, "quantity", None), "value", None)
    direction = {"max": "maximum", "min": "minimum"}.get(getattr(t, "direction", None) or "")
    for o in options:
        c = o.get("criterion") or {}
        if c.get("modality") == quantity and (direction is None or c.get("decision") == direction):
            return str(o["number"])
    return str(options[0]["number"])


def _off_footprint_m(f: Any, x_m: float, y_m: float) -> float:
    """Distance (m) from a floor point to a furniture item's footprint (0 on it)."""
    r = f.rect
    return math.hypot(max(r.x0 - x_m, 0.0, x_m - r.x1), max(r.y0 - y_m, 0.0, y_m - r.y1))


def _run_system(trial: Any, seed: int, system: str, cache: dict) -> TrialRecord:
    from flexifly.sim.session import open_session

    truth = trial.truth
    answers: list[str] = []
    wall = 0.0
    while True:
        session = open_session(trial=trial, seed=seed, snapshots=cache)
        drone = session.space.drone
        e0 = drone.energy_used_j()
        result = session.ask(truth.command, answers, system=system)
        soc_used = (drone.energy_used_j() - e0) / _pack_energy_j(drone)
        wall += result.wall_time_s
        if (
            result.status != "needs_clarification"
            or result.question is None
            or len(answers) + 1 >= MAX_PROMPTS
        ):
            break
        answers.append(answer_question(result.question, truth, trial.world.scenario))
    gt = result.ground_truth
    n_legs = max(1, len(truth.legs))
    if gt is None:
        legs = tuple(LegScore(0, 0, 1, False) for _ in range(n_legs))
        correct = False
    else:
        legs = tuple(LegScore.from_truth(leg) for leg in gt["legs"])
        correct = bool(gt["correct"])
    return TrialRecord(
        scenario="",
        index=0,
        seed=seed,
        system=system,
        answer=truth.answer,
        accepted=tuple(truth.accepted),
        status=result.status,
        correct=correct,
        legs=legs,
        prompts=result.prompts,
        model_time_s=result.model_time_s,
        drone_time_s=result.drone_time_s,
        sim_time_s=result.sim_time_s,
        wall_time_s=wall,
        soc_used=soc_used,
        error=result.error,
        response_s=_response_s(result.legs, truth),
        return_s=result.return_s,
        overlap_s=result.overlap_s,
    )


def _pack_energy_j(drone: Any) -> float:
    """What one full pack delivers (J): the drone-only reference its capacity is derived from (seed: 227 s of
    flight at 195 W), so that battery swaps in a mission count as the packs they are."""
    b = drone.params.battery
    return b.reference_power_w * b.reference_flight_time_s


def _response_s(legs: Sequence[Any], truth: Any) -> float | None:
    """Simulated seconds from a watched event to its alert (None: no event, or not reported after it)."""
    truths = list(truth.legs) or [truth]
    for leg, t in zip(legs, truths, strict=False):
        if t.event_s is not None and leg.event_s is not None and leg.event_s >= t.event_s - 1e-6:
            return round(float(leg.event_s) - float(t.event_s), 3)
    return None


@dataclass(frozen=True)
class UnitResult:
    """A trial's records, and its segmentation-figure mosaic when the unit asked for one (else None)."""

    records: list[TrialRecord]
    mosaic: Any = None
    #: why the trial could not be staged in its space (then ``records`` is empty)
    skipped: str | None = None
    #: CPU seconds the process running the unit spent on it (``time.process_time``; this machine's clock)
    cpu_s: float = 0.0


def run_unit(unit: Unit) -> UnitResult:
    """:func:`_run_unit` with the CPU time it took (``UnitResult.cpu_s``)."""
    c0 = time.process_time()
    res = _run_unit(unit)
    return replace(res, cpu_s=time.process_time() - c0)


def _run_unit(unit: Unit) -> UnitResult:
    """One trial: generate its world, run each system on it (sharing snapshots), score against the truth; then, for
    a unit with ``figure_seed``, measure the segmentation figure on the mosaic its systems shared at t = 0.

    An unexpected exception in a system is recorded as that system's failed trial (status ``error``) so that one
    bug does not lose a long run; the report counts and lists them.
    """
    from flexifly.world.generator import make_trial

    try:
        trial = make_trial(unit.task, unit.seed, unit.space, unit.protocol, unit.outcome, unit.unit_seed)
    except ConfigError as exc:  # this space cannot stage this task (no stove in a lab): skipped, not failed
        return UnitResult([], None, str(exc))
    cache: dict = {}
    out = []
    if TRIVIAL in unit.systems:  # scored once every trial's answer is known (score_trivial)
        out.append(_with_place(_trivial_placeholder(trial, unit), unit))
    for system in (s for s in unit.systems if s != TRIVIAL):
        try:
            rec = _run_system(trial, unit.seed, system, cache)
        except Exception as exc:
            n_legs = max(1, len(trial.truth.legs))
            rec = TrialRecord(
                "", 0, unit.seed, system, "error", False,
                tuple(LegScore(0, 0, 1, False) for _ in range(n_legs)),
                error=f"{type(exc).__name__}: {exc}",
                answer=trial.truth.answer, accepted=tuple(trial.truth.accepted),
            )  # fmt: skip
        out.append(_with_place(rec, unit))
    mosaic = None
    snap = cache.get(0.0)
    if unit.figure_seed is not None and snap is not None and snap.own_masks is not None:
        # a failure here keeps the trial's records; the figure then measures this mosaic afresh (its error, if it
        # is one, is raised there)
        try:
            mosaic = measure_mosaic(unit.task, unit.index, unit.figure_seed, trial=trial, snapshot=snap)
        except Exception as exc:
            sys.stderr.write(
                f"\nsegmentation figure: {unit.task} #{unit.index} from the trial failed "
                f"({type(exc).__name__}: {exc}); measured afresh\n"
            )
            mosaic = None
    return UnitResult(out, mosaic)


def _with_place(rec: TrialRecord, unit: Unit) -> TrialRecord:
    return replace(rec, scenario=unit.scenario, index=unit.index, space=unit.space)


def _trivial_placeholder(trial: Any, unit: Unit) -> TrialRecord:
    """The trivial system's record of a trial before the scenario's most frequent answer is known."""
    return TrialRecord(
        "", 0, unit.seed, TRIVIAL, "pending", False, (LegScore(0, 0, 1, False),),
        answer=trial.truth.answer, accepted=tuple(trial.truth.accepted),
    )  # fmt: skip


def _mode(answers: Sequence[str]) -> tuple[str, int]:
    """The most frequent answer and its count (ties: the alphabetically first, so the result is deterministic)."""
    counts: dict[str, int] = {}
    for a in answers:
        counts[a] = counts.get(a, 0) + 1
    best = min(counts, key=lambda a: (-counts[a], a))
    return best, counts[best]


def _trivial_score(scenario: str, mode: str, rec: TrialRecord) -> tuple[bool, LegScore]:
    """The constant answer ``mode`` against one trial, by category: identification right when it is an accepted
    seat or surface; state with "on" as the positive class; surveillance "none" (never alerts) or an alert at the
    usual place, right when the event happens there (not charged for timing: an upper bound of any constant)."""
    cls = SENSING.get(scenario)
    if cls == "State":
        said, actual = mode == "on", rec.answer == "on"
        ok = said == actual
        return ok, LegScore(int(said and actual), int(said and not actual), int(actual and not said), ok)
    if cls == "Surveillance":
        happened = rec.answer != "none"
        if mode == "none":
            return not happened, LegScore(0, 0, int(happened), not happened)
        ok = rec.answer == mode
        return ok, LegScore(int(ok), int(not ok), int(happened and not ok), ok)
    ok = mode in (rec.accepted or (rec.answer,))
    return ok, LegScore(int(ok), int(not ok), int(not ok), ok)


def score_trivial(records: Sequence[TrialRecord]) -> list[TrialRecord]:
    """``records`` with the trivial system's placeholders scored: per space and scenario, its constant answer is
    the most frequent true answer of that scenario's trials."""
    groups: dict[tuple[str, str], list[str]] = {}
    for r in records:
        if r.system == TRIVIAL:
            groups.setdefault((r.space, r.scenario), []).append(r.answer)
    modes = {k: _mode(v)[0] for k, v in groups.items()}
    out = []
    for r in records:
        if r.system == TRIVIAL:
            ok, leg = _trivial_score(r.scenario, modes[(r.space, r.scenario)], r)
            r = replace(r, status="answered", correct=ok, legs=(leg,))
        out.append(r)
    return out


def answer_mode_share(records: Sequence[TrialRecord]) -> dict[str, dict[str, float]]:
    """Per sensing scenario and space: the share of trials whose true answer is the scenario's most frequent one."""
    per: dict[str, dict[str, list[str]]] = {}
    seen: set[tuple[str, str, int]] = set()
    for r in records:
        key = (r.space, r.scenario, r.index)
        if r.scenario not in SENSING or key in seen:
            continue
        seen.add(key)
        per.setdefault(r.scenario, {}).setdefault(r.space, []).append(r.answer)
    return {
        sc: {space: round(_mode(a)[1] / len(a), 4) for space, a in by_space.items()}
        for sc, by_space in per.items()
    }


# --- running many ------------------------------------------------------------------------------------------------
def run_units(
    units: Sequence[Unit],
    workers: int,
    progress: bool = True,
    journal: Path | None = None,
    mosaics: list[Any] | None = None,
    skipped: dict[tuple[str, str], str] | None = None,
    cpu_s: list[float] | None = None,
) -> list[TrialRecord]:
    """Run ``units`` in ``workers`` processes (in this process when 1); records sorted by (scenario, index, system).

    With ``journal``, every record is also appended to that JSON-lines file as its trial finishes, so a long run
    that is stopped still leaves its measurements (:func:`load_records` reads them back). The segmentation-figure
    mosaics measured by units with ``figure_seed`` are appended to ``mosaics`` when given; a trial its space cannot
    stage goes into ``skipped`` as (space, scenario) -> the reason (said once on stderr); each unit's CPU seconds
    (in whichever process ran it) are appended to ``cpu_s`` when given.
    """
    stack = ExitStack()  # the progress meter (shown by the command line), closed with the journal
    bar = stack.enter_context(meter(len(units), "bench tasks: trials")) if progress else None
    records: list[TrialRecord] = []
    fh = journal.open("w") if journal is not None else None

    def done(res: UnitResult, unit: Unit | None = None) -> None:
        recs = res.records
        if res.skipped is not None and skipped is not None and unit is not None:
            key = (unit.space, unit.scenario)
            if key not in skipped:
                sys.stderr.write(f"bench tasks: skipping {unit.scenario} in {unit.space}: {res.skipped}\n")
            skipped.setdefault(key, res.skipped)
        if res.mosaic is not None and mosaics is not None:
            mosaics.append(res.mosaic)
        records.extend(recs)
        if cpu_s is not None:
            cpu_s.append(res.cpu_s)
        if fh is not None:
            for r in recs:
                fh.write(json.dumps(asdict(r)) + "\n")
            fh.flush()
        if bar:
            bar.advance()

    try:
        if workers <= 1 or len(units) <= 1:
            for u in units:
                done(run_unit(u), u)
        else:
            from flexifly.bench.pool import process_pool

            with process_pool(min(workers, len(units))) as pool:
                for u, res in pool.imap_unordered(_run_indexed, units, chunksize=1):
                    done(res, u)
    finally:
        stack.close()
        if fh is not None:
            fh.close()
    return sort_records(records)


def _run_indexed(unit: Unit) -> tuple[Unit, UnitResult]:
    return unit, run_unit(unit)


def _space_rank(space: str) -> int:
    return SPACES.index(space) if space in SPACES else len(SPACES)


def sort_records(records: Sequence[TrialRecord]) -> list[TrialRecord]:
    """Records in report order: space, scenario, trial index, system."""
    return sorted(
        records,
        key=lambda r: (_space_rank(r.space), SCENARIOS.index(r.scenario), r.index, SYSTEMS.index(r.system)),
    )


def load_records(path: Path) -> list[TrialRecord]:
    """The records of a journal written by :func:`run_units` (complete or not), sorted."""
    out = []
    for line in Path(path).read_text().splitlines():
        if line.strip():
            d = json.loads(line)
            d["legs"] = tuple(LegScore(**leg) for leg in d["legs"])
            d["accepted"] = tuple(d.get("accepted") or ())
            out.append(TrialRecord(**d))
    return sort_records(out)


# --- the report document -----------------------------------------------------------------------------------------
def _select(records: Sequence[TrialRecord], scenario: str, system: str) -> list[TrialRecord]:
    return [r for r in records if r.scenario == scenario and r.system == system]


def _system_blocks(
    records: Sequence[TrialRecord], sensing: Sequence[str], systems: Sequence[str]
) -> dict[str, Any]:
    """Per system: its scores per sensing scenario, per task class and on average (macro means, like the seed)."""
    out: dict[str, Any] = {}
    for system in systems:
        per: dict[str, Scores] = {}
        for sc in sensing:
            recs = _select(records, sc, system)
            if recs:
                per[sc] = aggregate(recs)
        if not per:
            continue
        classes = {
            c: macro([per[s] for s in per if SENSING[s] == c]).as_dict(counts=False)
            for c in CLASSES
            if any(SENSING[s] == c for s in per)
        }
        out[system] = {
            "scenarios": {s: v.as_dict() for s, v in per.items()},
            "classes": classes,
            "average": macro(list(per.values())).as_dict(counts=False),
        }
    return out


def summarize(
    records: Sequence[TrialRecord],
    trials: int,
    scenarios: Sequence[str],
    systems: Sequence[str],
    spaces: Sequence[str] = ("office",),
    skipped: dict[tuple[str, str], str] | None = None,
) -> dict[str, Any]:
    """The JSON document (without run metadata) from sorted per-trial records (the trivial system's scored).

    ``systems`` pools every space's trials of a scenario; ``per_space`` has the same blocks for each space alone;
    ``answer_mode_share`` is per sensing scenario and space; ``skipped`` lists what a space could not stage."""
    doc: dict[str, Any] = {
        "trials": trials,
        "systems": {},
        "per_space": {},
        "answer_mode_share": {},
        "actuation": {},
        "midmission": {},
        "performance": {},
    }
    sensing = [s for s in scenarios if s in SENSING]
    doc["systems"] = _system_blocks(records, sensing, systems)
    for space in spaces:
        mine = [r for r in records if r.space == space]
        doc["per_space"][space] = {"systems": _system_blocks(mine, sensing, systems)}
    doc["answer_mode_share"] = answer_mode_share(records)
    doc["skipped"] = [
        {"space": space, "scenario": sc, "reason": why}
        for (space, sc), why in sorted((skipped or {}).items())
    ]
    for sc in (s for s in scenarios if s in ACTUATION):
        recs = _select(records, sc, "flexifly")
        if not recs:
            continue
        offs = offsets_m(recs)
        doc["actuation"][sc] = {
            "n": len(recs),
            "success": round(statistics.fmean(r.correct for r in recs), 4),
            "drops": len(offs),
            "median_offset_m": round(statistics.median(offs), 4) if offs else None,
            "mean_offset_m": round(statistics.fmean(offs), 4) if offs else None,
            "p90_offset_m": round(_quantile(offs, 0.9), 4) if offs else None,
            "offsets_m": [round(o, 4) for o in offs],
        }
    for sc in (s for s in scenarios if s in MIDMISSION):
        recs = _select(records, sc, "flexifly")
        if not recs:
            continue
        doc["midmission"][sc] = {
            "task": MIDMISSION[sc],
            "n": len(recs),
            "p1": round(leg_success(recs, 0), 4),
            "p2": round(leg_success(recs, 1), 4),
            "total": round(statistics.fmean(r.correct for r in recs), 4),
        }
    if "flexifly" in systems:
        doc["performance"] = _performance(records, scenarios)
    statuses: dict[str, int] = {}
    for r in (r for r in records if r.system != TRIVIAL):
        statuses[r.status] = statuses.get(r.status, 0) + 1
    doc["statuses"] = dict(sorted(statuses.items()))
    doc["errors"] = [
        {
            "space": r.space,
            "scenario": r.scenario,
            "index": r.index,
            "system": r.system,
            "status": r.status,
            "error": r.error,
        }
        for r in records
        if r.status in ("error", "failed")
    ]
    return doc


def _performance(records: Sequence[TrialRecord], scenarios: Sequence[str]) -> dict[str, Any]:
    """FlexiFly's performance per scenario, per task class (macro means like the seed), and over sensing tasks."""
    per: dict[str, Performance] = {}
    for sc in scenarios:
        recs = _select(records, sc, "flexifly")
        if recs:
            per[sc] = performance(recs)
    groups = {
        **{c: [s for s in per if SENSING.get(s) == c] for c in CLASSES},
        "Actuation": [s for s in per if s in ACTUATION],
        "Mid-mission": [s for s in per if s in MIDMISSION],
    }
    return {
        "system": "flexifly",
        "scenarios": {s: p.as_dict() for s, p in per.items()},
        "classes": {c: macro_performance([per[s] for s in ss]).as_dict() for c, ss in groups.items() if ss},
        "average": macro_performance([per[s] for s in per if s in SENSING]).as_dict(),
    }


def _quantile(values: Sequence[float], q: float) -> float:
    xs = sorted(values)
    pos = q * (len(xs) - 1)
    lo, hi = math.floor(pos), math.ceil(pos)
    return xs[lo] + (xs[hi] - xs[lo]) * (pos - lo)


def strip_wall_clock(doc: Any) -> Any:
    """``doc`` without the fields measured in wall-clock time (for comparing two runs with the same seed)."""
    if isinstance(doc, dict):
        return {
            k: strip_wall_clock(v) for k, v in doc.items() if k not in WALL_CLOCK_FIELDS and k != "outputs"
        }
    if isinstance(doc, list):
        return [strip_wall_clock(v) for v in doc]
    return doc


def run(
    seed: int = 0,
    quick: bool = False,
    out: Path | None = None,
    trials: int | None = None,
    scenarios: str | Sequence[str] | None = None,
    systems: str | Sequence[str] | None = None,
    workers: int | None = None,
    progress: bool = True,
    spaces: str | Sequence[str] | None = None,
    protocol: str = DEFAULT_PROTOCOL,
) -> dict[str, Any]:
    """Run the benchmark and return its JSON document; with ``out``, also write results.md, CSVs and PNG plots,
    and run ``bench segmentation-sim`` (quick below SEGMENTATION_FULL_TRIALS trials) into the same folder.

    ``trials`` per scenario and space (default 70 like the seed; 3 with ``quick``); ``scenarios``, ``systems`` and
    ``spaces`` as names or comma-separated lists (scenario groups: sensing, actuation, midmission, all; spaces:
    office, home, lab, default all three); ``protocol`` ``natural`` (default: each trial's own scene, staged once)
    or ``restaged`` (the fixed scene, re-staged until resolvable, as before); ``workers`` processes (default: the
    CPUs available). A scenario a space cannot stage is skipped there and listed in ``skipped``.
    """
    n = trials if trials is not None else (QUICK_TRIALS if quick else DEFAULT_TRIALS)
    if isinstance(n, bool) or not isinstance(n, int) or n < 1:
        raise ConfigError(f"--trials must be a positive integer; got {n!r}")
    if protocol not in PROTOCOLS:
        raise ConfigError(f"unknown protocol '{protocol}'; known: {', '.join(PROTOCOLS)}")
    scs = parse_names(scenarios, SCENARIOS, "scenario", GROUPS)
    sys_ = parse_names(systems, SYSTEMS, "system")
    sps = parse_names(spaces, SPACES, "space")
    w = default_workers() if workers is None else workers
    if w < 1:
        raise ConfigError(f"--workers must be at least 1; got {w}")
    skipped = unstageable(sps, scs)
    for (space, sc), why in skipped.items():
        sys.stderr.write(f"bench tasks: skipping {sc} in {space}: {why}\n")
    units = [u for u in plan_units(n, scs, sys_, seed, sps, protocol) if (u.space, u.scenario) not in skipped]
    if not units:
        raise ConfigError("nothing to run: actuation and mid-mission scenarios need the 'flexifly' system")
    seg_quick = n < SEGMENTATION_FULL_TRIALS
    if out is not None:  # the figure's mosaics that are this run's trials are measured in their workers
        wanted = {(t, i) for t, i, _ in figure_jobs(QUICK_MOSAICS if seg_quick else DEFAULT_MOSAICS, seed)}
        # the figure is the office's (its mosaics' worlds are the natural office trials of this seed)
        units = [
            replace(u, figure_seed=seed)
            if (u.scenario, u.index) in wanted and u.space == "office" and u.protocol == "natural"
            else u
            for u in units
        ]
    sys.stderr.write(
        f"bench tasks: {len(units)} trials ({n} per scenario and space, {len(scs)} scenarios, spaces "
        f"{', '.join(sps)}, protocol {protocol}, systems {', '.join(sys_)}) on {w} worker{'s' if w != 1 else ''}\n"
    )
    t0 = time.perf_counter()
    journal = None
    if out is not None:
        Path(out).mkdir(parents=True, exist_ok=True)
        journal = Path(out) / "trials.jsonl"
    mosaics: list[Any] = []
    cpu: list[float] = []
    records = score_trivial(run_units(units, w, progress, journal, mosaics, skipped, cpu))
    wall = time.perf_counter() - t0
    doc = {
        "trials": n,
        "seed": seed,
        "protocol": protocol,
        "spaces": list(sps),
        "scenarios": list(scs),
        "systems_run": list(sys_),
        "wall_time_s": round(wall, 2),
        "cpu_time_s": round(sum(cpu), 2),
        **{k: v for k, v in summarize(records, n, scs, sys_, sps, skipped).items() if k != "trials"},
    }
    if out is not None:
        # the seed's segmentation figure on this seed's mosaics, its files in the same folder
        seg = run_segmentation(seed=seed, quick=seg_quick, out=Path(out), workers=w, measured=mosaics)
        try:
            written = write_all(doc, records, Path(out), segmentation=seg)
        except OSError as exc:
            raise FlexiFlyError(f"could not write the results to {out}: {exc}") from exc
        doc["outputs"] = {k: str(p) for k, p in {**written, **seg.get("outputs", {})}.items()}
    return doc


def report_journal(
    journal: Path, out: Path | None = None, seed: int = 0, protocol: str = DEFAULT_PROTOCOL
) -> dict[str, Any]:
    """The document (and, with ``out``, the files) of a run's journal, complete or stopped part-way.

    A stopped run is cut to its complete trial indices (every scenario and system present), so every scenario has the
    same number of trials; ``trials`` says how many and ``wall_time_s`` is None.
    """
    records = load_records(journal)
    if not records:
        raise ConfigError(f"the journal {journal} holds no trials")
    skipped = unstageable(
        sorted({r.space for r in records}, key=_space_rank), [s for s in SCENARIOS if s in PAYLOADS_NEEDED]
    )
    records = [r for r in records if (r.space, r.scenario) not in skipped]
    present: dict[int, set[tuple[str, str, str]]] = {}
    for r in records:
        present.setdefault(r.index, set()).add((r.space, r.scenario, r.system))
    scs = tuple(s for s in SCENARIOS if any(r.scenario == s for r in records))
    sys_ = tuple(s for s in SYSTEMS if any(r.system == s for r in records))
    sps = tuple(sorted({r.space for r in records}, key=_space_rank))
    # what every complete trial index holds (a pair a space could not stage never appears: say why)
    staged = {(r.space, r.scenario) for r in records}
    from flexifly.world.generator import make_trial

    for space in sps:
        for sc in scs:
            if (space, sc) in staged or (space, sc) in skipped:
                continue
            try:
                make_trial(MIDMISSION.get(sc, sc), trial_seed(seed, sc, 0), space, protocol)
            except ConfigError as exc:
                skipped[(space, sc)] = str(exc)
    need = {
        (u.space, u.scenario, s)
        for u in plan_units(1, scs, sys_, seed, sps, protocol)
        if (u.space, u.scenario) in staged
        for s in u.systems
    }
    n = 0
    while need <= present.get(n, set()):
        n += 1
    if n == 0:
        raise ConfigError(f"the journal {journal} has no complete trial yet")
    kept = score_trivial([r for r in records if r.index < n])
    doc = {
        "trials": n,
        "seed": seed,
        "protocol": protocol,
        "spaces": list(sps),
        "scenarios": list(scs),
        "systems_run": list(sys_),
        "wall_time_s": None,
        "cpu_time_s": None,
        **{k: v for k, v in summarize(kept, n, scs, sys_, sps, skipped).items() if k != "trials"},
    }
    if out is not None:
        doc["outputs"] = {k: str(p) for k, p in write_all(doc, kept, Path(out)).items()}
    return doc
