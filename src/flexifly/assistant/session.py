"""The assistant's session: one space (simulated by default), its drone and station, a store; ``ask`` runs commands.

command -> plan (``rules://`` or a language model) -> clarification -> per leg: cameras -> crops -> VLM/detector ->
candidates -> mission (module, route, swaps) -> measurements -> decision -> answer with evidence. Every step is stored
and streamed as an :class:`~flexifly.store.base.Event`. On the simulator a command stages a matching seeded trial
(a phone to find, a heater near a seat, ...) so that the answer can be scored against the truth: the session is
handed a :class:`Stager` for that (``flexifly.sim.staging``), and holds only its floor plan and device handles
(:func:`flexifly.sim.session.open_session` builds one on the simulator or on devices).
"""

from __future__ import annotations

import threading
import time
from abc import ABC, abstractmethod
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import cv2
import numpy as np

from flexifly.assistant import picture
from flexifly.assistant.degraded import degrade
from flexifly.assistant.perception import MOSAIC_SEGMENTER, Perception, Snapshot
from flexifly.assistant.planning import PlanError, TaskPlan, create_planner, floor_items, resolve
from flexifly.assistant.planning.plan import Modality
from flexifly.assistant.result import AskResult, DroneState, LegOutcome, System, SystemState
from flexifly.assistant.space import Devices, SceneMarks, Space
from flexifly.assistant.status import Facts, rack_modalities, topic_of
from flexifly.assistant.status import answer as answer_status
from flexifly.assistant.tasks import table
from flexifly.assistant.tasks.context import SYSTEMS, Job, LegContext
from flexifly.assistant.tasks.deliver import missing_payload
from flexifly.drone.station.base import slot_content
from flexifly.errors import ConfigError, FlexiFlyError
from flexifly.mission.result import FinalState, simplify_track
from flexifly.models.wire import waiting_reports
from flexifly.store.base import Event, EventKind, MissionStatus, Store
from flexifly.world.plan import FloorPlan
from flexifly.world.planview import PlanView, render_floor_plan

MAX_COMMAND_CHARS = 500


@dataclass(frozen=True)
class DeploymentConfig:
    """Which backends to use, by address (see the README); the defaults are the embedded offline ones.

    ``drone``, ``ground_station``, ``cameras`` and ``carrier`` choose the devices: all ``sim://`` (the default:
    the built-in simulator on the scenario) or all real (a Crazyflie, a Marlin station, OpenCV cameras, see
    :class:`~flexifly.assistant.space.Devices`), with the scenario as the floor plan."""

    llm: str = "rules://"
    vlm: str = "sim://"
    detector: str = "sim://"
    segmenter: str = MOSAIC_SEGMENTER
    k: int = 5
    sim_pace: float = 0.0  # simulator: simulated seconds per wall-clock second (0: as fast as possible)
    drone: str = "sim://"
    ground_station: str = "sim://"
    cameras: tuple[str, ...] = ()
    carrier: str | None = None

    def devices(self) -> Devices | None:
        """The real devices to open, or None for the simulator; ConfigError for a half-simulated mix."""
        sim = {
            "drone": self.drone.startswith("sim://"),
            "ground_station": self.ground_station.startswith("sim://"),
            "cameras": not self.cameras or all(c.startswith("sim://") for c in self.cameras),
        }
        if all(sim.values()):
            if self.carrier:
                raise ConfigError("carrier is the real drone's board: the simulated drone has its own")
            for name in ("drone", "ground_station"):
                address = getattr(self, name)
                if address != "sim://":
                    raise ConfigError(
                        f"{name} '{address}': the simulated {name.replace('_', ' ')} is set up by the scenario (its"
                        " station, pad and rack) and the seed, and takes no options: write sim://"
                    )
            return None
        if any(sim.values()):
            real = ", ".join(k for k, v in sim.items() if not v)
            fake = ", ".join(k for k, v in sim.items() if v)
            raise ConfigError(
                f"{real} real but {fake} simulated: a deployment is all simulated or all devices (the "
                "simulated drone is localised by simulated cameras, a real one by the real cameras)"
            )
        for name in ("vlm", "detector"):
            if getattr(self, name).startswith("sim://"):
                raise ConfigError(
                    f"{name} sim:// reads the simulator's label layer, which real cameras do not have: choose a "
                    "real model (ollama://, openai://, hf://)"
                )
        return Devices(self.drone, self.ground_station, tuple(self.cameras), self.carrier)


class Stager(ABC):
    """The simulator's trial harness, behind one interface (the simulator's side: :mod:`flexifly.sim.staging`): for a
    command, a space where it has a true answer (a staged, seeded trial); after the answer, its score against that
    truth. The session puts the score in the result after the answer is decided and never reads it."""

    @abstractmethod
    def stage(self, task: str, direction: str | None) -> Space | None:
        """A space with a trial of the generator task ``task`` staged, asking the way ``direction`` says ("max",
        "min", None: either); None when this space cannot stage it (the command runs unscored on the current one)."""

    @abstractmethod
    def score(self, outcomes: Sequence[LegOutcome]) -> dict[str, Any] | None:
        """The answer's legs scored against the staged trial's truth (None when no trial is staged)."""


class Session:
    """One space and its devices; ``ask`` is thread-safe against ``cancel``/``state`` (one command at a time)."""

    def __init__(
        self,
        space: Space,
        seed: int = 0,
        store: Store | None = None,
        config: DeploymentConfig | None = None,
        stager: Stager | None = None,
        snapshots: dict[float, Snapshot] | None = None,
        tasks: Sequence[table.TaskHandler[Any]] = table.TASKS,
        scenario: str | None = None,
        stage: bool = True,
    ) -> None:
        """``space`` the floor plan and devices (never the simulated world); ``stager``: the simulator's trial
        harness (stages a trial per command when ``stage``, and scores the answers; None on devices);
        ``snapshots``: a cache shared by sessions on the same trial so they share camera renders and crops;
        ``tasks``: the table of task handlers that runs the plans' legs; ``scenario``: the name the store records
        the space by (default the plan's)."""
        if seed < 0:
            raise ConfigError(f"seed must be a non-negative integer, got {seed}")
        self.scenario_name = scenario if scenario is not None else space.plan.name
        self.seed = seed
        self.store = store
        self.config = config or DeploymentConfig()
        self.stage = stage
        self.stager = stager
        self.tasks = tuple(tasks)
        self.modalities = self._modalities(space.plan)
        self.planner = create_planner(
            self.config.llm,
            modules=self.modalities,
            people=list(space.plan.people),
            floor=floor_items(space.plan.furniture, space.plan.rooms),  # "Anna's desk"
        )
        self._lock = threading.Lock()
        self._cancel: set[str] = set()
        self._committed: set[str] = set()  # missions whose outcome is settled: a cancel now is refused
        self._busy: str | None = None
        self.snapshots = snapshots
        self.space: Space = space
        self._results: dict[str, AskResult] = {}

    @staticmethod
    def _modalities(plan: FloorPlan) -> set[Modality] | None:
        """What the station's rack lets the drone do (a command needing another module fails clearly)."""
        if plan.station is None:
            return None
        return rack_modalities(slot_content(entry).module for entry in plan.station.slots)

    # -- live state ------------------------------------------------------------------------------------------------
    @property
    def camera_ids(self) -> list[str]:
        return [c.id for c in self.space.cameras]

    def state(self) -> SystemState:
        d = self.space.drone
        p = d.pose()
        b = d.battery()
        return SystemState(
            scenario=self.space.plan.name,
            sim_time_s=d.clock.now_s(),
            drone=DroneState(
                x_m=p.x_m if p.localised else None,
                y_m=p.y_m if p.localised else None,
                z_m=p.z_m if p.localised else None,
                yaw_deg=p.yaw_deg if p.localised else None,
                localized=bool(p.localised),
                flying=d.flying,
                battery_pct=100.0 * b.soc,
                battery_v=b.voltage_v,
                module=d.module.name if d.module is not None else None,
            ),
            station_slots=[s.module for s in self.space.station.rack()],
            station_pad=self.space.station.pad_kind.value,
            busy_mission=self._busy,
        )

    def close(self) -> None:
        """Release the devices (on hardware: land, stop and disarm the drone, close the station and cameras)."""
        self.space.close()

    def cancel(self, mission_id: str) -> bool:
        """Ask the running mission ``mission_id`` to stop; the drone returns and lands. False if it is not running
        or its outcome is already settled (the answer is out, the drone flies home): a cancel wins or is refused."""
        with self._lock:
            if self._busy != mission_id or mission_id in self._committed:
                return False
            self._cancel.add(mission_id)
            return True

    def _commit(self, mission_id: str) -> bool:
        """Settle the outcome under the lock ``cancel`` takes: True when a cancel came first, else later cancels
        are refused."""
        with self._lock:
            if mission_id in self._cancel:
                return True
            self._committed.add(mission_id)
            return False

    def recover(self) -> list[str]:
        """At start-up: missions left running by a stopped process become interrupted; the drone is on its pad."""
        return self.store.mark_interrupted() if self.store is not None else []

    def _result_of(self, mission_id: str) -> AskResult | None:
        """A mission's result: this process's, else the store's (a mission answered before a restart)."""
        result = self._results.get(mission_id)
        if result is None and self.store is not None:
            try:
                record = self.store.get_mission(mission_id)
            except ConfigError:  # no such mission
                return None
            config = record.config or {}
            same_space = config.get("scenario") == self.scenario_name and config.get("seed") == self.seed
            if record.result and same_space:  # (another space's route would be drawn on this plan)
                result = AskResult.model_validate(record.result)
        return result

    def render_plan_png(self, mission_id: str | None = None, caption: bool = False) -> bytes:
        """The floor plan (with the mission's answer locations when given) as PNG bytes; ``caption``: the whole
        answer in a band below the plan (the web page overlays the plan at its own size, so it gets one line)."""
        t_s = self.space.drone.clock.now_s()
        sim = self.space.sim  # the simulator draws its own picture; on devices, the floor plan alone
        result = self._result_of(mission_id) if mission_id else None
        if caption and result is not None and picture.available():  # Unicode text, legend, readings panel
            if sim is not None:
                base, marks = sim.plan_image(t_s, annotate=False), sim.scene_marks(t_s)
            else:
                base, marks = render_floor_plan(self.space.plan, t_s, annotate=False), SceneMarks()
            return picture.mission_png(self.space.plan, base, marks, t_s, result)
        img = sim.plan_image(t_s) if sim is not None else render_floor_plan(self.space.plan, t_s)
        if result is not None:
            _mark(img, self.space.plan, result)
            if caption:
                img = _with_answer(img, result.answer)
            else:
                cv2.putText(
                    img,
                    answer_line(result.answer, img.shape[1]),
                    (10, img.shape[0] - 12),
                    cv2.FONT_HERSHEY_SIMPLEX,
                    0.42,
                    (0, 0, 0),
                    1,
                    cv2.LINE_AA,
                )
        return _png(img)

    def snapshot_png(self, camera_id: str) -> bytes:
        cams = {c.id: c for c in self.space.cameras}
        if camera_id not in cams:
            raise FlexiFlyError(f"no camera '{camera_id}'; cameras: {', '.join(cams)}")
        cam = cams[camera_id]
        cam.connect()
        return _png(cam.read().image)

    # -- the main job ---------------------------------------------------------------------------------------------
    def plan(self, command: str, answers: Sequence[str] = ()) -> TaskPlan:
        text = command.strip()
        if not text:
            raise PlanError("the command is empty; ask something like 'where is my phone?'")
        if len(text) > MAX_COMMAND_CHARS:
            raise PlanError(f"the command is {len(text)} characters long; the limit is {MAX_COMMAND_CHARS}")
        return resolve(self.planner.plan(text), list(answers), planner=self.planner.plan)

    def ask(
        self,
        command: str,
        answers: Sequence[str] = (),
        system: str = "flexifly",
        mission_id: str | None = None,
        on_event: Any = None,
    ) -> AskResult:
        """Run ``command`` end to end; never raises for a user's mistake (the result says what is wrong)."""
        chosen = next((s for s in SYSTEMS if s == system), None)  # the name as the typed literal
        if chosen is None:
            raise FlexiFlyError(f"unknown system '{system}'; known: {', '.join(SYSTEMS)}")
        wall0 = time.perf_counter()
        record = None
        if self.store is not None:
            record = (
                self.store.get_mission(mission_id)
                if mission_id
                else self.store.create_mission(
                    command, {"scenario": self.scenario_name, "seed": self.seed, "system": system}
                )
            )
        mid = record.id if record else (mission_id or f"local-{int(wall0 * 1000) % 10**9}")

        def emit(kind: EventKind, data: dict[str, Any]) -> None:
            event = Event(mid, kind, data, self.space.drone.clock.now_s())
            if self.store is not None:
                event = self.store.add_event(event)
            if on_event is not None:
                on_event(event)

        with self._lock:
            if self._busy is not None:
                raise FlexiFlyError(f"busy with mission {self._busy}; wait for it or cancel it")
            self._busy = mid
        try:  # claim the mission: refused when it was cancelled meanwhile or another process runs it
            if self.store is not None:
                self.store.update_mission(mid, MissionStatus.RUNNING)
        except FlexiFlyError:
            with self._lock:
                self._busy = None
            raise
        try:
            emit(EventKind.COMMAND, {"command": command, "answers": list(answers), "system": system})
            with waiting_reports(lambda w: emit(EventKind.WAITING, w.data())):  # a slow model: say so
                result = self._run(command, list(answers), chosen, mid, emit)
            if self._commit(mid) and result.status in ("answered", "needs_clarification"):
                # a cancel before anything flew (a question; an answer from the system's state) wins too
                result = AskResult(
                    mission_id=mid,
                    command=command,
                    system=system,
                    status="cancelled",
                    answer="Cancelled.",
                    plan=result.plan,
                )
        except FlexiFlyError as exc:
            result = AskResult(
                mission_id=mid,
                command=command,
                system=system,
                status="failed",
                answer=str(exc),
                error=str(exc),
            )
            emit(EventKind.ERROR, {"error": str(exc)})
        finally:
            with self._lock:
                self._busy = None
                self._cancel.discard(mid)
                self._committed.discard(mid)
        result.wall_time_s = time.perf_counter() - wall0
        result.prompts = 1 + len(answers)
        self._results[mid] = result
        if self.store is not None:
            status = (
                MissionStatus(result.status)
                if result.status != "needs_clarification"
                else MissionStatus.NEEDS_CLARIFICATION
            )
            self.store.update_mission(mid, status, plan=result.plan, result=result.model_dump(mode="json"))
        if result.answered_early:  # the answer went out before the flight back: now say the drone is home
            emit(
                EventKind.STATUS,
                {"status": result.status, "return_s": round(result.return_s, 2), "answer": result.answer},
            )
        else:
            emit(EventKind.ANSWER, {"status": result.status, "answer": result.answer, **_unseen(result)})
        return result

    def facts(self, mission_id: str | None = None) -> Facts:
        """What answers about the system are made of (live drone and station state)."""
        drone = self.space.drone
        power = drone.flight_power_w()
        return Facts(
            state=self.state(),
            rack=self.space.station.rack(),
            flight_left_s=drone.usable_energy_j(power) / power,
            modalities=self.modalities,
            current_mission=mission_id,
        )

    def _run(self, command: str, answers: list[str], system: System, mid: str, emit: Any) -> AskResult:
        topic = topic_of(command)
        if topic is not None and not answers:  # about the system: answered from its state, nothing flies
            return AskResult(
                mission_id=mid,
                command=command,
                system=system,
                status="answered",
                answer=answer_status(topic, self.facts(mid)),
            )
        plan = self.plan(command, answers)
        emit(EventKind.PLAN, plan.report())
        q = plan.question  # None when the plan needs no clarification
        if q is not None:
            emit(EventKind.QUESTION, q.model_dump(mode="json"))
            return AskResult(
                mission_id=mid,
                command=command,
                system=system,
                status="needs_clarification",
                answer=q.text,
                question=q.model_dump(mode="json"),
                plan=plan.model_dump(mode="json"),
            )
        self._stage(plan)
        space = self.space
        if system == "sensor" and not space.simulated:
            raise FlexiFlyError(
                "the static sensor baseline exists only in the simulator (its 3 x 3 sensor grid)"
            )
        perception = Perception(
            space.plan,
            space.cameras,
            sim=space.sim,
            segmenter=self.config.segmenter,
            vlm=self.config.vlm,
            detector=self.config.detector,
            k=self.config.k,
            seed=self.seed,
            cache=self.snapshots,
        )

        def image_sink(name: str, rgb: np.ndarray) -> str:
            if self.store is None:
                return name
            return self.store.add_image(mid, name, _png(np.ascontiguousarray(rgb[:, :, ::-1])))

        def emit_at(kind: EventKind, data: dict[str, Any]) -> None:
            """``emit``, noting where the drone reached a point: a close-up a model fails on was taken there."""
            if kind is EventKind.DRONE:
                x, y = data.get("x_m"), data.get("y_m")
                at = f"({x:.1f}, {y:.1f}) m" if isinstance(x, float) and isinstance(y, float) else None
                perception.blind.at = at if data.get("target") else None
            emit(kind, data)

        ctx = LegContext(space, perception, system, emit_at, lambda: mid in self._cancel, image_sink)
        missing = missing_payload(
            ctx, plan
        )  # a payload the station does not hold: say so before flying anything
        if missing is not None:
            raise FlexiFlyError(missing)
        t0 = space.drone.clock.now_s()
        try:
            outcomes: list[LegOutcome] = []
            legs = list(plan.legs)
            i = 0
            while i < len(legs):
                if ctx.cancelled():
                    break
                end = table.group_end(legs, i, self.tasks)  # sensing legs read in one flight run together
                ctx.last_leg = end == len(legs) - 1
                job = Job(tuple((j, legs[j]) for j in range(i, end + 1)), plan, outcomes, answers)
                unseen0 = len(perception.blind.log)
                got = table.handler_for(legs[i], self.tasks)(ctx, job)
                if isinstance(got, AskResult):  # a question to the person (which spot to deliver to)
                    got.mission_id, got.command, got.system = mid, command, system
                    emit(EventKind.QUESTION, got.question or {})
                    return got
                degrade(got, perception.blind.log[unseen0:], lambda k: _target_of(plan, k))
                outcomes.extend(got)
                i = end + 1
            cancelled = self._commit(mid)
            locations = [loc for o in outcomes for loc in o.locations]
            answer = " ".join([*(o.summary for o in outcomes), *plan.notes])
            result = AskResult(
                mission_id=mid,
                command=command,
                system=system,
                status="cancelled" if cancelled else "answered",
                answer=("Cancelled; the drone returned to the station. " if cancelled else "") + answer,
                locations=locations,
                legs=outcomes,
                plan=plan.model_dump(mode="json"),
                sim_time_s=space.drone.clock.now_s() - t0,
                drone_time_s=ctx.drone_time_s,
                model_time_s=perception.stats.total_s,
                model_calls=perception.stats.vlm_calls + perception.stats.detector_calls,
                degraded=list(perception.blind.log),
            )
            if self.stager is not None and self.stage:  # the simulator's score; nothing reads it here
                result.ground_truth = self.stager.score(outcomes)
            if ctx.parked is not None:  # the answer goes out now; the drone flies back after it
                answered_drone_s = ctx.drone_time_s
                if self.store is not None:
                    self.store.update_mission(
                        mid, MissionStatus.RUNNING, plan=result.plan, result=result.model_dump(mode="json")
                    )
                emit(
                    EventKind.ANSWER,
                    {"status": result.status, "answer": result.answer, "returning": True, **_unseen(result)},
                )
                result.answered_early = True
        finally:
            ctx.drop_prefit()  # a swap asked for ahead that no flight collected (nothing flew after all)
            ctx.home()
        result.overlap_s = ctx.overlap_s
        if result.answered_early:
            result.return_s = ctx.drone_time_s - answered_drone_s
            last = ctx.missions[-1]
            if last.final_state is not FinalState.DOCKED:  # the flight back failed: say where the drone is
                pose = space.drone.pose()
                result.answer += (
                    f" The drone could not get back onto the station ({last.final_state.value}); it is at "
                    f"({pose.x_m:.1f}, {pose.y_m:.1f}) m."
                )
        result.drone_time_s = ctx.drone_time_s
        result.sim_time_s = space.drone.clock.now_s() - t0
        result.route_m = simplify_track(
            [(round(x, 3), round(y, 3)) for m in ctx.missions for _, x, y, _ in m.path]
        )
        return result

    def _stage(self, plan: TaskPlan) -> None:
        """On the simulator, put a world behind the command: the stager's space with a trial of the matching task."""
        if not self.stage or self.stager is None:
            return
        task = table.task_for(plan, self.tasks)
        if task is None:
            return
        space = self.stager.stage(task, _direction(plan))
        if space is not None:
            self.space = space


def _unseen(result: AskResult) -> dict[str, int]:
    """``{"unseen": n}`` for an answer event when the models could not look at ``n`` things (else nothing)."""
    return {"unseen": len(result.degraded)} if result.degraded else {}


def _target_of(plan: TaskPlan, index: int) -> str:
    """What leg ``index`` of ``plan`` is about, in words ("phone"; "thing" when it names nothing)."""
    leg = plan.legs[index] if 0 <= index < len(plan.legs) else None
    return leg.targets[0].label if leg is not None and leg.targets else "thing"


def _direction(plan: TaskPlan) -> str | None:
    """ "max" / "min" for a command whose first leg asks for the highest / lowest value, else None."""
    decision = plan.legs[0].decision if plan.legs else None
    return {"maximum": "max", "minimum": "min"}.get(decision.value if decision else "")


def _png(img: np.ndarray) -> bytes:
    ok, buf = cv2.imencode(".png", img)
    if not ok:
        raise FlexiFlyError("could not encode a PNG")
    return buf.tobytes()


def _ascii(text: str) -> str:
    """OpenCV's Hershey fonts are ASCII only."""
    for a, b in (("°C", "degC"), ("±", "+-"), ("σ", "sigma"), ("% RH", "%RH"), ("µg/m³", "ug/m3")):
        text = text.replace(a, b)
    return text.encode("ascii", "replace").decode()


def _chars_per_line(width_px: int) -> int:
    """Characters of the plan's caption font (Hershey simplex, scale 0.42) that fit ``width_px``."""
    return max(40, int(width_px / 7.2))


def answer_line(answer: str, width_px: int) -> str:
    """``answer`` on one line of a plan ``width_px`` wide: cut at a word and ended with " ..." when too long (mid-word
    only when its first word alone is too long)."""
    import textwrap

    text, width = _ascii(answer), _chars_per_line(width_px)
    line = textwrap.shorten(text, width, placeholder=" ...")
    return line if line != "..." or len(text) <= width else text[: width - 4] + " ..."


def _with_answer(img: np.ndarray, answer: str, max_lines: int = 6) -> np.ndarray:
    """``img`` with a white band below it holding the answer, wrapped to the plan's width."""
    import textwrap

    width = _chars_per_line(img.shape[1])
    lines = textwrap.wrap(_ascii(answer), width) or [""]
    if len(lines) > max_lines:
        rest = textwrap.shorten(" ".join(lines[max_lines - 1 :]), width, placeholder=" ...")
        lines = [*lines[: max_lines - 1], rest]
    band = np.full((18 * len(lines) + 10, img.shape[1], 3), 255, np.uint8)
    for i, line in enumerate(lines):
        cv2.putText(band, line, (10, 18 * (i + 1)), cv2.FONT_HERSHEY_SIMPLEX, 0.42, (0, 0, 0), 1, cv2.LINE_AA)
    return np.vstack([img, band])


def _label_spot(
    text: str, at: tuple[int, int], gap_px: int, scale: float, taken: list[tuple[int, int, int, int]]
) -> tuple[int, int]:
    """Where to write ``text`` (its baseline's left end, px) beside the mark at ``at``: right below, left below,
    right above or left above, the first spot whose box misses every box in ``taken`` (x0, y0, x1, y1 px), which
    it joins; the first spot when none is free."""
    (w, h), base = cv2.getTextSize(text, cv2.FONT_HERSHEY_SIMPLEX, scale, 1)
    x, y = at
    spots = [(x + gap_px, y + 14), (x - gap_px - w, y + 14), (x + gap_px, y - 8), (x - gap_px - w, y - 8)]

    def box(o: tuple[int, int]) -> tuple[int, int, int, int]:
        return (o[0], o[1] - h, o[0] + w, o[1] + base)

    def free(b: tuple[int, int, int, int]) -> bool:
        return not any(t[0] < b[2] and b[0] < t[2] and t[1] < b[3] and b[1] < t[3] for t in taken)

    spot = next((o for o in spots if free(box(o))), spots[0])
    taken.append(box(spot))
    return spot


def _mark(img: np.ndarray, plan: FloorPlan, result: AskResult) -> None:
    """Draw the drone's estimated track (orange), the candidates it checked (blue, with readings; grey: left before
    settling, ruled out) and the answer (green) on a plan image made by :func:`render_plan` at its default scale."""
    b = plan.bounds
    view = PlanView(b.x0, b.y1, 80.0, 40)
    font = cv2.FONT_HERSHEY_SIMPLEX
    if len(result.route_m) > 1:
        pts = np.array([view.px(x, y) for x, y in result.route_m], dtype=np.int32)
        cv2.polylines(img, [pts], False, (0, 140, 255), 2, cv2.LINE_AA)
    cands = [(c, view.px(c.x_m, c.y_m)) for leg in result.legs for c in leg.candidates]
    taken = [(p[0] - 10, p[1] - 10, p[0] + 10, p[1] + 10) for _, p in cands]  # labels keep off the circles
    for c, p in cands:
        # a candidate left before its reading settled (it could not be the answer) in grey, its value approximate
        ring, ink = ((150, 150, 150), (110, 110, 110)) if c.ruled_out else ((200, 120, 0), (150, 80, 0))
        cv2.circle(img, p, 9, ring, 2, cv2.LINE_AA)
        if c.value is not None:
            text = _ascii(f"{'~' if c.ruled_out else ''}{c.value:.1f} {c.unit}")
            cv2.putText(img, text, _label_spot(text, p, 10, 0.38, taken), font, 0.38, ink, 1, cv2.LINE_AA)
    for loc in result.locations:
        at = view.px(loc.x_m, loc.y_m)
        cv2.circle(img, at, 16, (0, 200, 0), 3, cv2.LINE_AA)
        cv2.putText(img, loc.label, (at[0] + 18, at[1] - 10), font, 0.5, (0, 120, 0), 1, cv2.LINE_AA)
