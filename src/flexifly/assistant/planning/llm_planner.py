"""Planning with a language model (``ollama://``, ``openai://``): the plan's JSON schema as structured output.

The model is told the task classes, modalities and decisions, shown worked examples (made by the rules planner, so
they always fit the schema), and asked for one :class:`TaskPlan`. Replies are validated against the schema and
against the space's modules; invalid ones go back with the error (bounded repairs, see
:func:`flexifly.models.llm.generate`).
"""

from __future__ import annotations

import json
from collections.abc import Collection
from functools import lru_cache

from flexifly.assistant.planning import lexicon as lx
from flexifly.assistant.planning.clarify import check_modules
from flexifly.assistant.planning.plan import Modality, PlanError, TaskPlan
from flexifly.assistant.planning.refusals import validate_command
from flexifly.assistant.planning.rules import RulesPlanner
from flexifly.assistant.tasks.table import planner_description
from flexifly.errors import ConfigError
from flexifly.models.llm import DEFAULT_MAX_REPAIRS, Llm, Message, create_llm, generate
from flexifly.registry import Address

EXAMPLE_COMMANDS = (
    "where is my phone?",
    "where is the best place to sit?",
    "is my stove still on?",
    "let me know if any chemicals spill",
    "put poison in the warmest area",
    "how warm is the kitchen?",
)

SYSTEM_PROMPT = """You plan tasks for FlexiFly, a smart space with ceiling cameras and a drone that swaps modules.
Turn the person's command into one JSON object that follows the given JSON schema (a TaskPlan).

{tasks}
Modalities: camera, temperature (°C), humidity (% RH), light (lux), pm25 (µg/m³), co2 (ppm), alcohol (ppm),
actuator. Decisions: maximum, minimum, above_ambient / below_ambient (need threshold_above_ambient in the
modality's unit), measure (report the readings: "how warm is the kitchen?"; targets are rooms, furniture or things
to read at, none for every room; "air quality" is a pm25 and a co2 leg), present / absent (camera), deliver_to
(actuation), describe (camera, a state leg: say what is on the targets, "what's on my desk?"; no targets: the
whole view).
Targets are what the cameras look for: the object itself, or the places where the answer can be (seats for a place
to sit, the stove, the bench, a person waving for a delivery to the person).
One leg per module: "the most humid and brightest place" is two legs; "put poison in the warmest area" is a
temperature leg then an actuation leg with deliver_to_leg pointing at it.
If the command uses a vague word ("best", "nice", "good", "comfortable") leave that leg's modality and decision
null and add a clarification question of kind "criterion" for that leg with concrete options. If it names nothing
to find, check or watch ("keep an eye on the lab", "I lost something"), leave that leg's modality and decision null
and add a question of kind "target" whose options each carry the complete leg ("leg") they stand for.
Default thresholds above ambient: {thresholds}.
Answer with the JSON object only.

Examples:
{examples}"""


@lru_cache(maxsize=1)
def system_prompt() -> str:
    """The system prompt with worked examples from the rules planner."""
    rules = RulesPlanner()
    examples = []
    for command in EXAMPLE_COMMANDS:
        plan = rules.plan(command)
        body = plan.model_dump(mode="json", exclude_defaults=True)
        examples.append(
            f"Command: {command}\nPlan: {json.dumps(body, ensure_ascii=False, separators=(',', ':'))}"
        )
    thresholds = ", ".join(f"{m.value} {v:g}" for m, v in lx.THRESHOLDS_ABOVE_AMBIENT.items())
    return SYSTEM_PROMPT.format(
        tasks=planner_description(), thresholds=thresholds, examples="\n\n".join(examples)
    )


class LlmPlanner:
    """A planner backed by a chat language model with structured output."""

    def __init__(
        self, llm: Llm, max_repairs: int = DEFAULT_MAX_REPAIRS, modules: Collection[Modality] | None = None
    ) -> None:
        self.llm = llm
        self.address = llm.address
        self.max_repairs = max_repairs
        self.modules = frozenset(modules) if modules is not None else None

    def _check(self, plan: TaskPlan) -> None:
        if self.modules is None:
            return
        try:
            check_modules(plan, self.modules)
        except PlanError as exc:
            raise ValueError(str(exc)) from exc

    def plan(self, command: str) -> TaskPlan:
        """Ask the model for the plan of ``command``; :class:`BackendError` when it cannot give a valid one."""
        text = validate_command(command)
        messages = [Message("system", system_prompt()), Message("user", text)]
        plan = generate(self.llm, messages, TaskPlan, max_repairs=self.max_repairs, check=self._check)
        return plan.model_copy(update={"command": text})


def from_address(address: Address, **kwargs: object) -> LlmPlanner:
    """Registry factory: the address names the model (``ollama://...``, ``openai://...``); ``repairs=N`` in the query."""
    try:
        repairs = int(address.query.get("repairs", DEFAULT_MAX_REPAIRS))
    except ValueError as exc:
        raise ConfigError(f"{address.raw}: repairs must be an integer") from exc
    if repairs < 0:
        raise ConfigError(f"{address.raw}: repairs must be >= 0")
    modules = kwargs.get("modules")
    return LlmPlanner(create_llm(address), max_repairs=repairs, modules=modules)  # type: ignore[arg-type]
