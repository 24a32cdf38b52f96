"""The typed plan a command becomes: legs (what to sense or do, where, how to decide) and pending questions.

The plan is a pydantic model so that a language model can be asked for it by JSON schema
(:func:`plan_json_schema`) and its answer validated, and so that it is stored and sent over the wire as JSON.
Every numeric field carries its unit in its name: ``_s`` seconds, ``_m`` metres (world frame, x east, y north),
thresholds in the unit of the leg's modality (°C, % RH, lux, µg/m³, ppm; see :data:`~flexifly.world.quantities.MODALITY_UNITS`).
"""

from __future__ import annotations

from enum import StrEnum
from typing import Literal

from pydantic import BaseModel, ConfigDict, Field, model_validator

from flexifly.errors import FlexiFlyError
from flexifly.world.points import FloorPoint
from flexifly.world.quantities import Modality as Modality  # re-exported: the plan names its modality


class PlanError(FlexiFlyError):
    """A command cannot be turned into a plan (empty, too long, not understood, needs a module that does not exist)."""


class NotUnderstoodError(PlanError):
    """A command in which the planner found nothing to find, check, watch, read or deliver."""


class ClarificationError(PlanError):
    """An answer to a clarification question matches none of its options."""


class TaskClass(StrEnum):
    """The seed's four task classes ("Types of Tasks")."""

    ID = "id"  # identify an object or the location that best fits a criterion
    STATE = "state"  # yes/no about the condition of an object or place, or its readings (decision "measure")
    SURVEILLANCE = "surveillance"  # watch until an event happens or the watch ends
    ACTUATION = "actuation"  # deliver a payload


class Decision(StrEnum):
    """How a leg's readings or images decide its answer."""

    MAXIMUM = "maximum"  # the candidate with the highest reading
    MINIMUM = "minimum"  # the candidate with the lowest reading
    ABOVE_AMBIENT = "above_ambient"  # yes where a reading exceeds the ambient baseline by the threshold
    BELOW_AMBIENT = "below_ambient"  # yes where a reading is under the ambient baseline by the threshold
    MEASURE = "measure"  # report the readings at the targets (a state leg: "how warm is the kitchen?")
    PRESENT = "present"  # the camera confirms the target is there
    ABSENT = "absent"  # the camera confirms the target is gone
    DESCRIBE = "describe"  # the camera says what is on the targets (a state leg: "what's on the counter?")
    DELIVER_TO = "deliver_to"  # drop the payload at the destination


SENSOR_DECISIONS = frozenset(
    {Decision.MAXIMUM, Decision.MINIMUM, Decision.ABOVE_AMBIENT, Decision.BELOW_AMBIENT, Decision.MEASURE}
)
CAMERA_DECISIONS = frozenset({Decision.PRESENT, Decision.ABSENT, Decision.DESCRIBE})


class TargetKind(StrEnum):
    """What a camera target is: the thing asked about, a place where the answer can be, or a person."""

    OBJECT = "object"
    PLACE = "place"
    PERSON = "person"


class Target(BaseModel):
    """Something the ceiling cameras and the detector look for (a prompt such as "Is there a {label}?")."""

    model_config = ConfigDict(frozen=True)

    label: str = Field(
        min_length=1, max_length=60, description="what to look for, e.g. 'phone', 'chair', 'stove'"
    )
    kind: TargetKind = Field(TargetKind.PLACE, description="object asked about, candidate place, or person")


class Spot(BaseModel, FloorPoint):
    """A labelled floor location, metres in the world frame (x east, y north)."""

    model_config = ConfigDict(frozen=True)

    label: str = Field(min_length=1, max_length=80)  # the floor point's label, bounded in a plan


class Criterion(BaseModel):
    """A concrete sensing criterion: which quantity and which way (e.g. temperature maximum = "warmest")."""

    model_config = ConfigDict(frozen=True)

    modality: Modality
    decision: Decision
    word: str = Field(description="the plain word for it, e.g. 'warmest'")


class Leg(BaseModel):
    """One step of a task, done with one drone module.

    ``modality`` and ``decision`` are None only while a pending :class:`Question` for this leg (``Question.leg``) asks
    which criterion the person means; :func:`flexifly.assistant.planning.clarify.resolve` fills them in.
    """

    task_class: TaskClass
    modality: Modality | None = Field(
        description="drone module; null only while a question about this leg is pending"
    )
    decision: Decision | None = Field(description="how to decide; null only while a question is pending")
    targets: list[Target] = Field(
        default_factory=list,
        max_length=12,
        description="what the cameras look for: the object, or the places where the answer can be; for "
        "'measure': rooms, furniture or objects to read at (none: every room)",
    )
    threshold_above_ambient: float | None = Field(
        None,
        ge=0.0,
        description="for above/below_ambient: the margin over (or under) the ambient baseline, in the modality's unit "
        "(°C, % RH, lux, µg/m³, ppm)",
    )
    payload: str | None = Field(
        None, max_length=60, description="actuation: what the hatch carries, e.g. 'medicine'"
    )
    deliver_to_leg: int | None = Field(
        None,
        ge=0,
        description="actuation: index of an earlier sensing leg whose chosen location is the destination",
    )
    destination: Spot | None = Field(
        None, description="actuation: an explicit destination chosen by the person"
    )
    watch_s: float | None = Field(
        None, gt=0.0, le=86400.0, description="surveillance: how long to watch, seconds"
    )
    event: str | None = Field(
        None,
        max_length=80,
        description="surveillance: the event watched for; state: the condition asked about",
    )
    text: str = Field("", max_length=200, description="the part of the command this leg comes from")

    @property
    def pending(self) -> bool:
        """True while the leg waits for a clarification answer."""
        return self.modality is None or self.decision is None

    @model_validator(mode="after")
    def _consistent(self) -> Leg:
        if (self.modality is None) != (self.decision is None):
            raise ValueError(
                "modality and decision must both be set, or both be null while a question is pending"
            )
        if self.task_class is TaskClass.ACTUATION:
            if self.modality not in (Modality.ACTUATOR, None) or self.decision not in (
                Decision.DELIVER_TO,
                None,
            ):
                raise ValueError("an actuation leg uses modality 'actuator' and decision 'deliver_to'")
            if not self.payload and self.modality is not None:
                raise ValueError("an actuation leg needs a payload")
        else:
            if self.modality is Modality.ACTUATOR or self.decision is Decision.DELIVER_TO:
                raise ValueError(f"a {self.task_class.value} leg cannot use the actuator or 'deliver_to'")
            if self.payload is not None or self.deliver_to_leg is not None or self.destination is not None:
                raise ValueError("only actuation legs have a payload or a destination")
            if self.modality is Modality.CAMERA and self.decision not in CAMERA_DECISIONS:
                raise ValueError("a camera leg decides by 'present', 'absent' or 'describe'")
            if self.modality not in (Modality.CAMERA, None) and self.decision not in SENSOR_DECISIONS:
                raise ValueError(
                    f"a {self.modality.value} leg decides by maximum, minimum, above_ambient, below_ambient or "
                    "measure"
                )
            if self.decision is Decision.MEASURE and self.task_class is not TaskClass.STATE:
                raise ValueError("a 'measure' leg is a state leg (it reports readings)")
            if self.decision is Decision.DESCRIBE and self.task_class is not TaskClass.STATE:
                raise ValueError("a 'describe' leg is a state leg (it says what is there)")
            if (
                self.decision in (Decision.ABOVE_AMBIENT, Decision.BELOW_AMBIENT)
                and self.threshold_above_ambient is None
            ):
                raise ValueError("above_ambient/below_ambient needs threshold_above_ambient")
        if self.task_class is TaskClass.SURVEILLANCE and self.watch_s is None:
            raise ValueError("a surveillance leg needs watch_s (seconds)")
        if self.task_class is not TaskClass.SURVEILLANCE and self.watch_s is not None:
            raise ValueError("only surveillance legs have watch_s")
        return self


class Option(BaseModel):
    """One answer a person can give to a :class:`Question`: a concrete criterion, a delivery spot, or (for a command
    that named nothing to find, check or watch) the complete leg the answer makes."""

    number: int = Field(ge=1, description="1-based; the person may answer with this number")
    text: str = Field(min_length=1)
    criterion: Criterion | None = None
    spot: Spot | None = None
    leg: Leg | None = Field(None, description="target questions: the leg this answer makes")

    @model_validator(mode="after")
    def _one_value(self) -> Option:
        if sum(v is not None for v in (self.criterion, self.spot, self.leg)) != 1:
            raise ValueError("an option carries exactly one of criterion, spot or leg")
        if self.leg is not None and self.leg.pending:
            raise ValueError("an option's leg must be complete")
        return self


class Question(BaseModel):
    """A question the assistant must ask before it can act, with concrete options.

    ``kind`` "criterion": the command used a vague word ("best"); the answer fixes ``legs[leg]``'s modality and
    decision. ``kind`` "spot": several delivery spots fit; the answer sets ``legs[leg].destination``. ``kind``
    "target": the command named nothing to find, check or watch ("keep an eye on the lab"); the answer replaces
    ``legs[leg]`` with the leg it makes (an option's, or one planned from the person's words). ``kind`` "payload": a
    delivery named nothing to deliver ("bring me something"); the options are the deliveries the station can load.
    """

    kind: Literal["criterion", "spot", "target", "payload"]
    leg: int = Field(ge=0, description="index of the leg the answer completes")
    text: str = Field(min_length=1)
    options: list[Option] = Field(min_length=1)
    vague_word: str | None = Field(None, description="criterion questions: the vague word that caused it")

    @model_validator(mode="after")
    def _options_match_kind(self) -> Question:
        numbers = [o.number for o in self.options]
        if numbers != list(range(1, len(numbers) + 1)):
            raise ValueError("options are numbered 1, 2, 3, ... in order")
        field = {"criterion": "criterion", "spot": "spot", "target": "leg", "payload": "leg"}[self.kind]
        for option in self.options:
            if getattr(option, field) is None:
                raise ValueError(f"a {self.kind} question has only {self.kind} options")
        return self


class TaskPlan(BaseModel):
    """A command as legs, done in order (the drone swaps modules between legs), plus any questions still open."""

    command: str = Field("", max_length=500, description="the command as the person gave it")
    legs: list[Leg] = Field(min_length=1, max_length=6)
    clarifications: list[Question] = Field(default_factory=list, description="questions still to be answered")
    notes: list[str] = Field(
        default_factory=list, max_length=4, description="what the plan will not do, said with the answer"
    )

    @property
    def needs_clarification(self) -> bool:
        return bool(self.clarifications)

    @property
    def question(self) -> Question | None:
        """The next question to ask, or None."""
        return self.clarifications[0] if self.clarifications else None

    def require_ready(self) -> TaskPlan:
        """Return the plan if it can run; raise :class:`PlanError` naming the open question otherwise."""
        if self.clarifications:
            raise PlanError(f"the plan needs an answer first: {self.clarifications[0].text}")
        return self

    def report(self) -> dict[str, object]:
        """The plan as the ``flexifly plan --json`` document: clarify flag, next question and options, legs."""
        q = self.question
        return {
            "command": self.command,
            "clarify": q is not None,
            "question": q.text if q else None,
            "options": [o.model_dump(mode="json") for o in q.options] if q else [],
            "legs": [leg.model_dump(mode="json") for leg in self.legs],
            "notes": list(self.notes),
            "clarifications": [c.model_dump(mode="json") for c in self.clarifications],
        }

    @model_validator(mode="after")
    def _consistent(self) -> TaskPlan:
        for i, leg in enumerate(self.legs):
            if leg.deliver_to_leg is not None:
                if leg.deliver_to_leg >= i:
                    raise ValueError(f"legs[{i}].deliver_to_leg must name an earlier leg")
                source = self.legs[leg.deliver_to_leg]
                if source.task_class is TaskClass.ACTUATION:
                    raise ValueError(f"legs[{i}].deliver_to_leg must name a sensing leg, not an actuation")
        asked = set()
        for q in self.clarifications:
            if q.leg >= len(self.legs):
                raise ValueError(f"a question refers to leg {q.leg}, but the plan has {len(self.legs)} legs")
            if q.kind == "spot" and self.legs[q.leg].task_class is not TaskClass.ACTUATION:
                raise ValueError("a delivery-spot question must refer to an actuation leg")
            if q.kind == "target" and self.legs[q.leg].task_class is TaskClass.ACTUATION:
                raise ValueError("a target question must refer to a find, state or surveillance leg")
            if q.kind == "payload" and self.legs[q.leg].task_class is not TaskClass.ACTUATION:
                raise ValueError("a payload question must refer to an actuation leg")
            if q.kind in ("criterion", "target", "payload"):
                asked.add(q.leg)
        for i, leg in enumerate(self.legs):
            if leg.pending and i not in asked:
                raise ValueError(f"legs[{i}] has no modality/decision and no question asks for it")
            if not leg.pending and i in asked:
                raise ValueError(f"legs[{i}] is complete but a criterion question asks about it")
        return self


def plan_json_schema() -> dict[str, object]:
    """JSON schema of :class:`TaskPlan`, for structured output from a language model."""
    return TaskPlan.model_json_schema()
