"""``ollama://host:port/model``: a vision model served by Ollama (LLaVA, llama3.2-vision, qwen2.5-vl, ...).

Images go as PNG bytes; the reply is constrained to :class:`VlmAnswer`'s JSON schema (Ollama structured outputs) at
temperature 0. Options: ``?timeout=60`` seconds per request, and the retry policy of
:class:`~flexifly.models.wire.CallPolicy` (``deadline``, ``attempts``, ``backoff``).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np

from flexifly.errors import BackendError, ConfigError, MissingExtraError
from flexifly.models.ollama_host import ollama_host
from flexifly.models.types import VlmAnswer
from flexifly.models.vision import LabelLayer, parse_with_retry, png_bytes
from flexifly.models.wire import (
    CallPolicy,
    Failure,
    ModelCallError,
    TransientBackendError,
    brief,
    call_with_retries,
    http_status_error,
    transport_failure,
)
from flexifly.registry import Address

SYSTEM = "Answer only with JSON matching the schema. 'present' is true only if the object is clearly visible."


@dataclass
class OllamaVlm:
    host: str
    model: str
    timeout_s: float = 60.0
    calls: int = 0
    policy: CallPolicy = field(default_factory=CallPolicy)

    @property
    def name(self) -> str:
        return f"ollama://{self.host}/{self.model}"

    def _client(self, timeout_s: float | None = None) -> Any:
        try:
            import ollama
        except ImportError as exc:
            raise MissingExtraError("the ollama:// backend", "ollama", "ollama") from exc
        return ollama.Client(host=f"http://{self.host}", timeout=timeout_s or self.timeout_s)

    def ask(
        self, image: np.ndarray, question: str, target: str, labels: LabelLayer | None = None
    ) -> VlmAnswer:
        import ollama

        self._client()  # (names the extra when ollama is missing)
        img = png_bytes(image)

        def once(timeout_s: float) -> str:
            self.calls += 1
            try:
                resp = self._client(timeout_s).chat(
                    model=self.model,
                    messages=[
                        {"role": "system", "content": SYSTEM},
                        {"role": "user", "content": question, "images": [img]},
                    ],
                    format=VlmAnswer.model_json_schema(),
                    options={"temperature": 0},
                )
                return resp.message.content or ""
            except ollama.ResponseError as exc:
                raise http_status_error(
                    exc.status_code,
                    f"{self.name} answered HTTP {exc.status_code}: {' '.join(str(exc.error).split())[:160]}",
                ) from None
            except (ConnectionError, OSError) as exc:
                raise TransientBackendError(
                    f"cannot reach Ollama at http://{self.host} ({brief(exc)})", transport_failure(exc)
                ) from None
            except Exception as exc:  # a body that is not Ollama's reply; httpx errors
                raise _failure(self.name, exc) from None

        return parse_with_retry(lambda: call_with_retries(once, self.name, self.policy), self.name)


def create(address: Address) -> OllamaVlm:
    model = address.path.lstrip("/")
    if not model:
        raise ConfigError(f"an Ollama address is ollama://host:port/model, got {address.raw!r}")
    policy = CallPolicy.from_address(address)
    host = ollama_host(address.netloc)  # ollama:///model: OLLAMA_HOST, else 127.0.0.1:11434
    return OllamaVlm(host=host, model=model, timeout_s=policy.timeout_s, policy=policy)


def _failure(name: str, exc: Exception) -> BackendError:
    """One line for a failed request: transport errors and timeouts are transient, a malformed reply is not."""
    try:
        import httpx
    except ImportError:  # pragma: no cover - ollama needs httpx
        httpx = None  # type: ignore[assignment]
    if httpx is not None and isinstance(exc, httpx.TransportError):
        return TransientBackendError(f"{name} failed: {brief(exc)}", transport_failure(exc))
    return ModelCallError(
        f"{name} sent a reply that is not Ollama's format ({brief(exc)})", Failure.MALFORMED
    )
