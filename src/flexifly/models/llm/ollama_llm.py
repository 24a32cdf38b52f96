"""``ollama://host:port/model``: a model served by Ollama (the seed ran Llama 3.1 8B this way).

Structured output uses Ollama's ``format`` parameter with the JSON schema; temperature 0 for repeatable plans.
Address query: ``timeout`` (seconds, default 60).
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

from flexifly.errors import BackendError, ConfigError, MissingExtraError
from flexifly.models.llm.base import Message
from flexifly.registry import Address

DEFAULT_HOST = "127.0.0.1:11434"
DEFAULT_TIMEOUT_S = 60.0


class OllamaLlm:
    """A chat model on an Ollama server."""

    def __init__(self, host: str, model: str, timeout_s: float = DEFAULT_TIMEOUT_S) -> None:
        try:
            import ollama
        except ImportError as exc:
            raise MissingExtraError("the ollama:// language model", "ollama", "ollama") from exc
        if not model:
            raise ConfigError("ollama:// needs a model name: ollama://host:port/llama3.1:8b")
        self.host = host if "://" in host else f"http://{host}"
        self.model = model
        self.address = f"ollama://{host}/{model}"
        self._ollama = ollama
        self._client = ollama.Client(host=self.host, timeout=timeout_s)

    def complete(self, messages: Sequence[Message], *, json_schema: dict[str, Any] | None = None) -> str:
        try:
            response = self._client.chat(
                model=self.model,
                messages=[m.wire() for m in messages],
                format=json_schema,
                options={"temperature": 0},
            )
        except self._ollama.ResponseError as exc:
            raise BackendError(
                f"the Ollama server at {self.host} refused ({exc.status_code}): {exc.error}"
            ) from exc
        except (ConnectionError, OSError) as exc:
            raise BackendError(f"cannot reach the Ollama server at {self.host}: {exc}") from exc
        except Exception as exc:  # httpx timeouts and protocol errors surface as their own types
            import httpx

            if isinstance(exc, httpx.HTTPError):
                raise BackendError(
                    f"the Ollama server at {self.host} failed: {type(exc).__name__}: {exc}"
                ) from exc
            raise
        content = response.message.content if response.message else None
        if content is None:
            raise BackendError(f"the Ollama server at {self.host} sent a reply without content")
        return content


def from_address(address: Address, **_: object) -> OllamaLlm:
    """Registry factory: ``ollama://host:port/model?timeout=60``."""
    try:
        timeout_s = float(address.query.get("timeout", DEFAULT_TIMEOUT_S))
    except ValueError as exc:
        raise ConfigError(f"{address.raw}: timeout must be a number of seconds") from exc
    return OllamaLlm(address.netloc or DEFAULT_HOST, address.path.lstrip("/"), timeout_s=timeout_s)
