"""Ollama and OpenAI VLM backends against a local HTTP server speaking their wire format."""

from __future__ import annotations

import json
from collections.abc import Iterator

import numpy as np
import pytest

from flexifly.errors import BackendError, ConfigError, UnknownBackendError
from flexifly.models.vision import create_vlm, question_for
from wire import WireServer, chat_reply, free_port

pytest.importorskip("ollama")
pytest.importorskip("openai")

GOOD = json.dumps({"present": True, "objects": ["cell phone"], "description": "A phone on the desk."})


class _Server(WireServer):
    """Answers /api/chat (Ollama) and /v1/chat/completions (OpenAI) with queued assistant contents."""

    def __init__(self) -> None:
        self.replies: list[str] = []
        super().__init__(lambda request: chat_reply(request, self.replies.pop(0) if self.replies else GOOD))


@pytest.fixture()
def server() -> Iterator[_Server]:
    with _Server() as s:
        yield s


IMG = np.zeros((40, 60, 3), np.uint8)


def _addresses(port: int) -> list[str]:
    return [
        f"ollama://127.0.0.1:{port}/llava:7b",
        f"openai://gpt-4o?base_url=http://127.0.0.1:{port}/v1&api_key=x",
    ]


@pytest.mark.parametrize("which", [0, 1])
def test_success_sends_image_schema_and_temperature(server: _Server, which: int) -> None:
    vlm = create_vlm(_addresses(server.port)[which])
    ans = vlm.ask(IMG, question_for("cell phone"), "cell phone")
    assert ans.present and ans.objects == ["cell phone"]
    body = server.requests[-1].json()
    if which == 0:
        assert body["options"]["temperature"] == 0
        assert body["format"]["properties"]["present"]["type"] == "boolean"
        assert (
            body["messages"][-1]["images"]
            and body["messages"][-1]["content"] == "Is there a cell phone in the image?"
        )
    else:
        assert body["temperature"] == 0
        assert body["response_format"]["type"] == "json_schema"
        parts = body["messages"][0]["content"]
        assert parts[1]["image_url"]["url"].startswith("data:image/png;base64,")


@pytest.mark.parametrize("which", [0, 1])
def test_malformed_then_good_is_retried_once(server: _Server, which: int) -> None:
    server.replies = ["not json at all", GOOD]
    vlm = create_vlm(_addresses(server.port)[which])
    assert vlm.ask(IMG, "q", "cell phone").present
    assert vlm.calls == 2


@pytest.mark.parametrize("which", [0, 1])
def test_malformed_twice_raises_backend_error(server: _Server, which: int) -> None:
    server.replies = ["{oops", json.dumps({"objects": 3})]
    vlm = create_vlm(_addresses(server.port)[which])
    with pytest.raises(BackendError, match="malformed"):
        vlm.ask(IMG, "q", "cell phone")


@pytest.mark.parametrize("which", [0, 1])
def test_server_down_is_a_clear_error(which: int) -> None:
    vlm = create_vlm(_addresses(free_port())[which])
    with pytest.raises(BackendError, match="reach"):
        vlm.ask(IMG, "q", "cell phone")


def test_bad_addresses() -> None:
    with pytest.raises(ConfigError):
        create_vlm("ollama://127.0.0.1:1/")
    with pytest.raises(UnknownBackendError, match="known"):
        create_vlm("nope://x")
    with pytest.raises(ConfigError):
        question_for("  ")
