"""``openai://model?base_url=...``: OpenAI's API or any OpenAI-compatible server (vLLM, llama.cpp, LM Studio).

Structured output uses ``response_format`` ``{"type": "json_schema", ...}`` (non-strict, so any pydantic schema
is accepted; the reply is validated locally). The key comes from ``OPENAI_API_KEY``; a local ``base_url`` needs none.
Address query: ``base_url``, ``timeout`` (seconds, default 60), ``retries`` (client retries, default 0: the repair
loop and the caller decide what to retry).
"""

from __future__ import annotations

import os
from collections.abc import Sequence
from typing import Any

from flexifly.errors import BackendError, ConfigError, MissingExtraError
from flexifly.models.llm.base import Message
from flexifly.models.wire import (
    CallPolicy,
    Failure,
    TransientBackendError,
    brief,
    call_with_retries,
    http_status_error,
)
from flexifly.registry import Address

DEFAULT_TIMEOUT_S = 60.0


class OpenAiLlm:
    """A chat model behind the OpenAI chat-completions API."""

    def __init__(
        self,
        model: str,
        base_url: str | None = None,
        timeout_s: float = DEFAULT_TIMEOUT_S,
        retries: int = 0,
        policy: CallPolicy | None = None,
    ) -> None:
        try:
            import openai
        except ImportError as exc:
            raise MissingExtraError("the openai:// language model", "openai", "openai") from exc
        if not model:
            raise ConfigError(
                "openai:// needs a model name: openai://gpt-4o or openai://MODEL?base_url=http://..."
            )
        key = os.environ.get("OPENAI_API_KEY")
        if not key and base_url is None:
            raise ConfigError(
                "openai:// needs OPENAI_API_KEY set, or ?base_url= for a local OpenAI-compatible server"
            )
        self.model = model
        self.base_url = base_url
        self.address = f"openai://{model}" + (f"?base_url={base_url}" if base_url else "")
        self._openai = openai
        self.policy = policy or CallPolicy(timeout_s=timeout_s)
        self._client = openai.OpenAI(
            api_key=key or "unused", base_url=base_url, timeout=timeout_s, max_retries=retries
        )

    def complete(self, messages: Sequence[Message], *, json_schema: dict[str, Any] | None = None) -> str:
        kwargs: dict[str, Any] = {}
        if json_schema is not None:
            name = str(json_schema.get("title", "answer"))[:64] or "answer"
            kwargs["response_format"] = {
                "type": "json_schema",
                "json_schema": {"name": name, "schema": json_schema, "strict": False},
            }
        where = self.base_url or "api.openai.com"

        # {"role", "content"} per message, the shape the API takes (its types name one TypedDict per role)
        wire: list[Any] = [m.wire() for m in messages]

        def once(timeout_s: float) -> Any:
            try:
                response = self._client.with_options(timeout=timeout_s).chat.completions.create(
                    model=self.model, messages=wire, temperature=0, **kwargs
                )
                if not response.choices:
                    raise BackendError(f"the server at {where} sent no choices")
                return response.choices[0].message
            except BackendError:
                raise
            except self._openai.APITimeoutError:
                raise TransientBackendError(
                    f"the OpenAI-compatible server at {where} timed out", Failure.TIMEOUT
                ) from None
            except self._openai.APIConnectionError as exc:
                raise TransientBackendError(
                    f"cannot reach the OpenAI-compatible server at {where}: {brief(exc)}"
                ) from None
            except self._openai.APIStatusError as exc:
                msg = f"the server at {where} refused ({exc.status_code}): {' '.join(str(exc.message).split())[:160]}"
                raise http_status_error(exc.status_code, msg) from None
            except Exception as exc:  # a body that is not the chat-completions format
                raise BackendError(
                    f"the server at {where} sent a reply that is not the OpenAI format ({brief(exc)})"
                ) from None

        message = call_with_retries(once, self.address, self.policy)
        if message.content is None:
            refusal = getattr(message, "refusal", None)
            raise BackendError(
                f"the model at {where} gave no content" + (f" (refusal: {refusal})" if refusal else "")
            )
        return message.content


def from_address(address: Address, **_: object) -> OpenAiLlm:
    """Registry factory: ``openai://MODEL?base_url=URL&timeout=60&retries=0`` (MODEL may contain '/')."""
    model = (address.netloc + address.path).strip("/")
    policy = CallPolicy.from_address(address, DEFAULT_TIMEOUT_S)
    try:
        retries = int(address.query.get("retries", 0))
    except ValueError as exc:
        raise ConfigError(f"{address.raw}: retries must be an integer") from exc
    return OpenAiLlm(
        model,
        base_url=address.query.get("base_url"),
        timeout_s=policy.timeout_s,
        retries=retries,
        policy=policy,
    )
