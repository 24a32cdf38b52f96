"""What the assistant answers with, and the live state it reports: typed, JSON-able, units in the names."""

from __future__ import annotations

from typing import Any, Literal, Protocol

from pydantic import BaseModel, Field

from flexifly.store.base import Event
from flexifly.world.points import FloorPoint

AskStatus = Literal["answered", "needs_clarification", "failed", "cancelled"]
System = Literal["flexifly", "camera", "arck", "sensor"]
ModelRole = Literal["vision-language model", "detector"]


class Location(BaseModel, FloorPoint):
    """A place in the answer: world frame metres, with a label ("chair3", "phone on desk5")."""

    z_m: float = 0.0
    score: float | None = None


class SeriesPoint(BaseModel):
    """One sensor sample: simulated/mission time (s) and value in the leg's unit."""

    t_s: float
    value: float


class CandidateEvidence(BaseModel, FloorPoint):
    """What was found or measured at one candidate spot."""

    z_m: float = 0.0
    source: str = Field("", description="why it was a candidate: the crop/detector that proposed it")
    score: float | None = None
    value: float | None = Field(None, description="settled reading in `unit` (sensing legs)")
    value_range: tuple[float, float] | None = Field(
        None,
        description="where the settled value lies (lowest, highest in `unit`): fit noise and an uncertain tau",
    )
    ruled_out: bool = Field(
        False,
        description="sensing stopped before the reading settled: its range showed it could not be the answer",
    )
    unit: str = ""
    series: list[SeriesPoint] = []
    image_ids: list[str] = []
    verdict: bool | None = Field(None, description="confirmed (True) / rejected (False) / not checked (None)")


class LegOutcome(BaseModel):
    """The result of one leg of the plan."""

    index: int
    task_class: str
    modality: str
    status: Literal["done", "failed", "skipped"]
    summary: str
    locations: list[Location] = []
    candidates: list[CandidateEvidence] = []
    state: bool | None = Field(None, description="state legs: on/open (True) or off (False)")
    event_s: float | None = Field(None, description="surveillance legs: when the event was detected (s)")
    ambient: float | None = Field(None, description="ambient reference value in the leg's unit")
    value: float | None = Field(None, description="measure legs: the mean reading, in `unit`")
    unit: str = ""


class Unseen(BaseModel):
    """Something a model could not look at during a command (a degraded answer says so instead of failing)."""

    model: str = Field(description="the model's address, e.g. ollama://127.0.0.1:11434/llava")
    role: ModelRole
    what: str = Field(
        description="what it was asked about: a ceiling-camera crop (camera, floor area), a close-up"
    )
    target: str = Field(description="what it was to look for")
    why: str = Field(description="timeout, server error, unreachable, refused, malformed reply, or not asked")
    detail: str = Field("", description="the failure as one line")


class AskResult(BaseModel):
    """The answer to one command."""

    mission_id: str | None = None
    command: str
    system: System = "flexifly"
    status: AskStatus
    answer: str
    question: dict[str, Any] | None = None
    locations: list[Location] = []
    legs: list[LegOutcome] = []
    plan: dict[str, Any] | None = None
    ground_truth: dict[str, Any] | None = None
    sim_time_s: float = 0.0
    wall_time_s: float = 0.0
    model_time_s: float = 0.0
    drone_time_s: float = 0.0
    #: simulated seconds of drone_time_s flown after the answer went out (the flight back and the landing)
    return_s: float = 0.0
    #: the answer was sent while the drone still hovered at its last point (it then flew back)
    answered_early: bool = False
    #: seconds of model_time_s that ran while the station fitted the flight's module (inside drone_time_s too):
    #: the time to the answer counts them once
    overlap_s: float = 0.0
    model_calls: int = 0
    #: the drone's estimated track over the command, (x, y) in metres, world frame (drawn on the plan), simplified
    #: to within 1 cm (``mission.result.simplify_track``)
    route_m: list[tuple[float, float]] = []
    prompts: int = 1
    images: list[str] = []
    map_image: str | None = None
    error: str | None = None
    #: what the vision models could not look at (a model failed mid-command): the answer is degraded and says so;
    #: empty when everything was seen. The status stays ``answered`` (store.base.LIFE has no other final answer).
    degraded: list[Unseen] = []


class DroneState(BaseModel):
    """The drone as the localisation and the carrier board report it."""

    x_m: float | None
    y_m: float | None
    z_m: float | None
    yaw_deg: float | None
    localized: bool
    flying: bool
    battery_pct: float
    battery_v: float
    module: str | None


class SystemState(BaseModel):
    """Live state for the web app: drone, station rack, simulated time."""

    scenario: str
    sim_time_s: float
    drone: DroneState
    station_slots: list[str | None]
    station_pad: str
    busy_mission: str | None = None


class EventSink(Protocol):
    """Receives every event as it happens (the store, a WebSocket fan-out)."""

    def __call__(self, event: Event) -> None: ...
