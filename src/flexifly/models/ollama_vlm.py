"""``ollama://host:port/model``: a vision model served by Ollama (LLaVA, llama3.2-vision, qwen2.5-vl, ...).

Images go as PNG bytes; the reply is constrained to :class:`VlmAnswer`'s JSON schema (Ollama structured outputs) at
temperature 0. Options: ``?timeout=60`` seconds.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from flexifly.errors import BackendError, ConfigError, MissingExtraError
from flexifly.models.types import VlmAnswer
from flexifly.models.vision import LabelLayer, parse_with_retry, png_bytes
from flexifly.registry import Address

SYSTEM = "Answer only with JSON matching the schema. 'present' is true only if the object is clearly visible."


@dataclass
class OllamaVlm:
    host: str
    model: str
    timeout_s: float = 60.0
    calls: int = 0

    @property
    def name(self) -> str:
        return f"ollama://{self.host}/{self.model}"

    def _client(self) -> Any:
        try:
            import ollama
        except ImportError as exc:
            raise MissingExtraError("the ollama:// backend", "ollama", "ollama") from exc
        return ollama.Client(host=f"http://{self.host}", timeout=self.timeout_s)

    def ask(
        self, image: np.ndarray, question: str, target: str, labels: LabelLayer | None = None
    ) -> VlmAnswer:
        import ollama

        client = self._client()
        img = png_bytes(image)

        def call() -> str:
            self.calls += 1
            try:
                resp = client.chat(
                    model=self.model,
                    messages=[
                        {"role": "system", "content": SYSTEM},
                        {"role": "user", "content": question, "images": [img]},
                    ],
                    format=VlmAnswer.model_json_schema(),
                    options={"temperature": 0},
                )
            except ollama.ResponseError as exc:
                raise BackendError(f"{self.name} answered HTTP {exc.status_code}: {exc.error}") from exc
            except (ConnectionError, OSError) as exc:
                raise BackendError(f"cannot reach Ollama at http://{self.host} ({exc})") from exc
            except Exception as exc:  # httpx transport errors, timeouts
                raise BackendError(f"{self.name} failed: {exc.__class__.__name__}: {exc}") from exc
            return resp.message.content or ""

        return parse_with_retry(call, self.name)


def create(address: Address) -> OllamaVlm:
    model = address.path.lstrip("/")
    if not address.netloc or not model:
        raise ConfigError(f"an Ollama address is ollama://host:port/model, got {address.raw!r}")
    try:
        timeout = float(address.query.get("timeout", 60))
    except ValueError as exc:
        raise ConfigError(f"bad timeout in {address.raw!r}") from exc
    return OllamaVlm(host=address.netloc, model=model, timeout_s=timeout)
