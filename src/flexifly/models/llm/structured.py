"""Structured output with repair: ask for a pydantic model, send invalid answers back with the error.

This replaces the seed's separate "validation LLM": the reply is validated against the model's schema (and an
optional semantic ``check``); a malformed or invalid reply is returned to the model with the validation error, at
most ``max_repairs`` times, then :class:`~flexifly.errors.BackendError` says what was wrong with the last one.
"""

from __future__ import annotations

import json
import re
from collections.abc import Callable, Sequence
from typing import TypeVar

from pydantic import BaseModel, ValidationError

from flexifly.errors import BackendError
from flexifly.models.llm.base import Llm, Message

M = TypeVar("M", bound=BaseModel)

DEFAULT_MAX_REPAIRS = 2
REPAIR_PROMPT = (
    "Your answer was not valid: {error}\n"
    "Answer again with only one JSON object that follows the schema exactly, no other text."
)
_FENCE = re.compile(r"^\s*```(?:json)?\s*(.*?)\s*```\s*$", re.DOTALL)


def describe_error(exc: Exception, limit: int = 6) -> str:
    """A short, model-readable account of why a reply was rejected."""
    if isinstance(exc, ValidationError):
        parts = []
        for err in exc.errors()[:limit]:
            loc = ".".join(str(p) for p in err["loc"]) or "(root)"
            parts.append(
                f"{loc}: {err['msg']}" if err["type"] != "json_invalid" else f"not valid JSON: {err['msg']}"
            )
        more = exc.error_count() - limit
        return "; ".join(parts) + (f"; and {more} more" if more > 0 else "")
    return str(exc)


def _unfence(text: str) -> str:
    m = _FENCE.match(text)
    return m.group(1) if m else text.strip()


def generate(
    llm: Llm,
    messages: Sequence[Message],
    model: type[M],
    *,
    max_repairs: int = DEFAULT_MAX_REPAIRS,
    check: Callable[[M], None] | None = None,
) -> M:
    """Ask ``llm`` for a ``model`` instance; repair up to ``max_repairs`` times; :class:`BackendError` after that.

    ``check`` may raise ``ValueError`` for a reply that fits the schema but not the task; that error is sent back too.
    """
    if max_repairs < 0:
        raise ValueError("max_repairs must be >= 0")
    schema = model.model_json_schema()
    convo = list(messages)
    error = ""
    for _ in range(max_repairs + 1):
        raw = llm.complete(convo, json_schema=schema)
        try:
            value = model.model_validate_json(_unfence(raw))
            if check is not None:
                check(value)
            return value
        except ValueError as exc:  # ValidationError is a ValueError
            error = describe_error(exc)
            convo += [Message("assistant", raw), Message("user", REPAIR_PROMPT.format(error=error))]
    raise BackendError(
        f"{llm.address} gave no valid {model.__name__} in {max_repairs + 1} attempts; last problem: {error}"
    )


def schema_text(model: type[BaseModel]) -> str:
    """The model's JSON schema as compact text, for prompts of servers without schema-constrained output."""
    return json.dumps(model.model_json_schema(), separators=(",", ":"))
