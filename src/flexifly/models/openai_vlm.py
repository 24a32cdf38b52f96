"""``openai://model?base_url=...``: GPT-4o or any OpenAI-compatible server (vLLM, llama.cpp, LM Studio).

Images go as base64 PNG data URLs; the reply is constrained with a JSON-schema response format for
:class:`VlmAnswer`, temperature 0. The API key comes from ``?api_key=`` or ``OPENAI_API_KEY`` (local servers accept
any value; "none" is sent when neither is set). Options: ``base_url``, ``timeout`` (s per request), and the retry
policy of :class:`~flexifly.models.wire.CallPolicy` (``deadline``, ``attempts``, ``backoff``).
"""

from __future__ import annotations

import base64
import os
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from flexifly.errors import BackendError, ConfigError, MissingExtraError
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


@dataclass
class OpenAiVlm:
    model: str
    base_url: str | None = None
    api_key: str | None = None
    timeout_s: float = 60.0
    calls: int = 0
    policy: CallPolicy = field(default_factory=CallPolicy)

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

        def once(timeout_s: float) -> str:
            self.calls += 1
            try:
                resp = client.with_options(timeout=timeout_s).chat.completions.create(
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
                if not resp.choices:
                    raise ModelCallError(f"{self.name} returned no choices", Failure.MALFORMED)
                return resp.choices[0].message.content or ""
            except BackendError:
                raise
            except openai.APIConnectionError as exc:  # (timeouts too)
                raise TransientBackendError(
                    f"cannot reach the OpenAI-compatible server for {self.name} ({brief(exc)})",
                    transport_failure(exc),
                ) from None
            except openai.APIStatusError as exc:
                msg = (
                    f"{self.name} answered HTTP {exc.status_code}: {' '.join(str(exc.message).split())[:160]}"
                )
                raise http_status_error(exc.status_code, msg) from None
            except Exception as exc:  # a body that is not the chat-completions format
                kind = f"{brief(exc)}"
                raise ModelCallError(
                    f"{self.name} sent a reply that is not the OpenAI format ({kind})", Failure.MALFORMED
                ) from None

        return parse_with_retry(lambda: call_with_retries(once, self.name, self.policy), self.name)


def create(address: Address) -> OpenAiVlm:
    model = (address.netloc + address.path).strip("/")
    if not model:
        raise ConfigError(f"an OpenAI address is openai://model[?base_url=...], got {address.raw!r}")
    policy = CallPolicy.from_address(address)
    return OpenAiVlm(
        model, address.query.get("base_url"), address.query.get("api_key"), policy.timeout_s, policy=policy
    )
