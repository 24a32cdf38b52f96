"""``openai://model?base_url=...``: GPT-4o or any OpenAI-compatible server (vLLM, llama.cpp, LM Studio).

Images go as base64 PNG data URLs; the reply is constrained with a JSON-schema response format for
:class:`VlmAnswer`, temperature 0. The API key comes from ``?api_key=`` or ``OPENAI_API_KEY`` (local servers accept
any value; "none" is sent when neither is set). Options: ``base_url``, ``timeout`` (s).
"""

from __future__ import annotations

import base64
import os
from dataclasses import dataclass
from typing import Any

import numpy as np

from flexifly.errors import BackendError, ConfigError, MissingExtraError
from flexifly.models.types import VlmAnswer
from flexifly.models.vision import LabelLayer, parse_with_retry, png_bytes
from flexifly.registry import Address


@dataclass
class OpenAiVlm:
    model: str
    base_url: str | None = None
    api_key: str | None = None
    timeout_s: float = 60.0
    calls: int = 0

    @property
    def name(self) -> str:
        return f"openai://{self.model}" + (f"?base_url={self.base_url}" if self.base_url else "")

    def _client(self) -> Any:
        try:
            import openai
        except ImportError as exc:
            raise MissingExtraError("the openai:// backend", "openai", "openai") from exc
        key = self.api_key or os.environ.get("OPENAI_API_KEY") or "none"
        return openai.OpenAI(base_url=self.base_url, api_key=key, timeout=self.timeout_s, max_retries=0)

    def ask(
        self, image: np.ndarray, question: str, target: str, labels: LabelLayer | None = None
    ) -> VlmAnswer:
        import openai

        client = self._client()
        url = "data:image/png;base64," + base64.b64encode(png_bytes(image)).decode()
        fmt = {
            "type": "json_schema",
            "json_schema": {"name": "vlm_answer", "schema": VlmAnswer.model_json_schema()},
        }

        def call() -> str:
            self.calls += 1
            try:
                resp = client.chat.completions.create(
                    model=self.model,
                    temperature=0,
                    response_format=fmt,
                    messages=[
                        {
                            "role": "user",
                            "content": [
                                {"type": "text", "text": question + " Answer as JSON."},
                                {"type": "image_url", "image_url": {"url": url}},
                            ],
                        }
                    ],
                )
            except openai.APIConnectionError as exc:
                raise BackendError(
                    f"cannot reach the OpenAI-compatible server for {self.name} ({exc})"
                ) from exc
            except openai.APIStatusError as exc:
                raise BackendError(f"{self.name} answered HTTP {exc.status_code}: {exc.message}") from exc
            except openai.OpenAIError as exc:
                raise BackendError(f"{self.name} failed: {exc}") from exc
            if not resp.choices:
                raise BackendError(f"{self.name} returned no choices")
            return resp.choices[0].message.content or ""

        return parse_with_retry(call, self.name)


def create(address: Address) -> OpenAiVlm:
    model = (address.netloc + address.path).strip("/")
    if not model:
        raise ConfigError(f"an OpenAI address is openai://model[?base_url=...], got {address.raw!r}")
    try:
        timeout = float(address.query.get("timeout", 60))
    except ValueError as exc:
        raise ConfigError(f"bad timeout in {address.raw!r}") from exc
    return OpenAiVlm(model, address.query.get("base_url"), address.query.get("api_key"), timeout)
