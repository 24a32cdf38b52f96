"""``ollama://host:port/model``: a model served by Ollama (the seed ran Llama 3.1 8B this way).

Structured output uses Ollama's ``format`` parameter with the JSON schema; temperature 0 for repeatable plans.
Address query: ``timeout`` (seconds, default 60).
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

from flexifly.errors import BackendError, ConfigError, MissingExtraError
from flexifly.models.llm.base import Message
from flexifly.models.ollama_host import ollama_host
from flexifly.models.wire import (
    CallPolicy,
    TransientBackendError,
    brief,
    call_with_retries,
    http_status_error,
    transport_failure,
)
from flexifly.registry import Address

DEFAULT_TIMEOUT_S = 60.0


class OllamaLlm:
    """A chat model on an Ollama server."""

    def __init__(
        self, host: str, model: str, timeout_s: float = DEFAULT_TIMEOUT_S, policy: CallPolicy | None = None
    ) -> None:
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
        self.policy = policy or CallPolicy(timeout_s=timeout_s)

    def complete(self, messages: Sequence[Message], *, json_schema: dict[str, Any] | None = None) -> str:
        def once(timeout_s: float) -> Any:
            try:
                return self._ollama.Client(host=self.host, timeout=timeout_s).chat(
                    model=self.model,
                    messages=[m.wire() for m in messages],
                    format=json_schema,
                    options={"temperature": 0},
                )
            except self._ollama.ResponseError as exc:
                msg = f"the Ollama server at {self.host} refused ({exc.status_code}): {' '.join(str(exc.error).split())[:160]}"
                raise http_status_error(exc.status_code, msg) from None
            except (ConnectionError, OSError) as exc:
                raise TransientBackendError(
                    f"cannot reach the Ollama server at {self.host}: {brief(exc)}"
                ) from None
            except (
                Exception
            ) as exc:  # httpx timeouts; a body that is not Ollama's reply (bad JSON, other fields)
                import httpx

                if isinstance(exc, httpx.TransportError):
                    raise TransientBackendError(
                        f"the Ollama server at {self.host} failed: {brief(exc)}", transport_failure(exc)
                    ) from None
                raise BackendError(
                    f"the Ollama server at {self.host} sent a reply that is not Ollama's format "
                    f"({brief(exc)})"
                ) from None

        response = call_with_retries(once, self.address, self.policy)
        message = getattr(response, "message", None)
        content = getattr(message, "content", None)
        if content is None:
            raise BackendError(f"the Ollama server at {self.host} sent a reply without content")
        return content


def from_address(address: Address, **_: object) -> OllamaLlm:
    """Registry factory: ``ollama://host:port/model?timeout=60`` (and ``deadline``, ``attempts``, ``backoff``:
    :class:`~flexifly.models.wire.CallPolicy`)."""
    policy = CallPolicy.from_address(address, DEFAULT_TIMEOUT_S)
    return OllamaLlm(ollama_host(address.netloc), address.path.lstrip("/"), policy.timeout_s, policy)
