"""Language-model backends chosen by address: ``ollama://host:port/model`` and ``openai://model?base_url=...``.

``create_llm(address)`` builds one; :func:`generate` asks it for a pydantic model with validation and repair.
The offline ``rules://`` planner lives in :mod:`flexifly.assistant.planning` (it is not a language model).
"""

from __future__ import annotations

from flexifly.models.llm.base import Llm, Message
from flexifly.models.llm.structured import DEFAULT_MAX_REPAIRS, describe_error, generate
from flexifly.registry import Address, Registry

LLMS: Registry[Llm] = Registry(
    "language model",
    {
        "ollama": "flexifly.models.llm.ollama_llm:from_address",
        "openai": "flexifly.models.llm.openai_llm:from_address",
    },
)


def create_llm(address: str | Address) -> Llm:
    """The language model named by ``address``."""
    return LLMS.create(address)


__all__ = ["DEFAULT_MAX_REPAIRS", "LLMS", "Llm", "Message", "create_llm", "describe_error", "generate"]
