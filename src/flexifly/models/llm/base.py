"""The language-model interface: chat messages in, text out, optionally constrained by a JSON schema."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any, Literal, Protocol, runtime_checkable

Role = Literal["system", "user", "assistant"]


@dataclass(frozen=True)
class Message:
    """One chat message."""

    role: Role
    content: str

    def wire(self) -> dict[str, str]:
        """The message as both Ollama's and OpenAI's chat APIs take it."""
        return {"role": self.role, "content": self.content}


@runtime_checkable
class Llm(Protocol):
    """A chat language model reached by address (``ollama://host:port/model``, ``openai://model?base_url=...``)."""

    address: str

    def complete(self, messages: Sequence[Message], *, json_schema: dict[str, Any] | None = None) -> str:
        """The model's reply to ``messages`` (temperature 0).

        With ``json_schema`` the server is asked for structured output that follows the schema (Ollama ``format``,
        OpenAI ``response_format``); the reply is still only text: validate it (see :func:`generate`).
        Raises :class:`flexifly.errors.BackendError` when the server cannot be reached or refuses.
        """
        ...
