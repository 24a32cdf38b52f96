"""Model servers that misbehave (issue 24), against a local HTTP server: a body that is not JSON, JSON that is not
the server's reply format, 503s that pass, a refusal, a server that is down; bad options refused when the address
is loaded. Every failure is one BackendError line; transient ones are retried with back-off inside a deadline."""

from __future__ import annotations

import json
from collections.abc import Iterator

import numpy as np
import pytest

from flexifly.errors import BackendError, ConfigError, MissingExtraError
from flexifly.models.llm import Message, create_llm
from flexifly.models.vision import create_vlm
from flexifly.models.wire import CallPolicy, TransientBackendError, call_with_retries
from flexifly.registry import Address
from wire import WireServer, chat_reply

pytest.importorskip("ollama")
pytest.importorskip("openai")

VLM_JSON = json.dumps({"present": True, "objects": ["cup"], "description": "A cup."})


class Misbehaving(WireServer):
    """Answers each POST with the next queued (status, body bytes); then a good Ollama/OpenAI reply."""

    def __init__(self) -> None:
        self.queue: list[tuple[int, bytes]] = []
        super().__init__(lambda request: self.queue.pop(0) if self.queue else chat_reply(request, VLM_JSON))


@pytest.fixture()
def server() -> Iterator[Misbehaving]:
    with Misbehaving() as s:
        yield s


def _vlm(kind: str, port: int, extra: str = "") -> object:
    if kind == "ollama":
        return create_vlm(f"ollama://127.0.0.1:{port}/llava?timeout=5&backoff=0.01{extra}")
    return create_vlm(f"openai://m?base_url=http://127.0.0.1:{port}/v1&timeout=5&backoff=0.01{extra}")


def _llm(kind: str, port: int, extra: str = "") -> object:
    if kind == "ollama":
        return create_llm(f"ollama://127.0.0.1:{port}/llama3.1:8b?timeout=5&backoff=0.01{extra}")
    return create_llm(f"openai://m?base_url=http://127.0.0.1:{port}/v1&timeout=5&backoff=0.01{extra}")


IMAGE = np.zeros((32, 32, 3), np.uint8)


@pytest.mark.parametrize("kind", ["ollama", "openai"])
@pytest.mark.parametrize(
    "body",
    [b"<html>502 Bad Gateway</html>", b'{"unexpected": "shape"}', b"\xff\xfe not json", b'{"message": 5}'],
)
def test_a_reply_that_is_not_the_format_is_one_line(server: Misbehaving, kind: str, body: bytes) -> None:
    server.queue = [(200, body)] * 4
    with pytest.raises(BackendError) as failed:
        _llm(kind, server.port).complete([Message("user", "hi")])  # type: ignore[attr-defined]
    assert "\n" not in str(failed.value) and "127.0.0.1" in str(failed.value)
    with pytest.raises(BackendError) as failed:
        _vlm(kind, server.port).ask(IMAGE, "is there a cup?", "cup")  # type: ignore[attr-defined]
    assert "\n" not in str(failed.value)


@pytest.mark.parametrize("kind", ["ollama", "openai"])
def test_5xx_is_retried_with_back_off_then_answers(server: Misbehaving, kind: str) -> None:
    err = json.dumps({"error": "model is loading"}).encode()
    server.queue = [(503, err), (502, err)]
    answer = _vlm(kind, server.port).ask(IMAGE, "is there a cup?", "cup")  # type: ignore[attr-defined]
    assert answer.present and server.hits == 3
    server.requests.clear()
    server.queue = [(503, err)] * 5
    with pytest.raises(BackendError, match="gave up after 3 tries"):
        _llm(kind, server.port).complete([Message("user", "hi")])  # type: ignore[attr-defined]
    assert server.hits == 3


@pytest.mark.parametrize("kind", ["ollama", "openai"])
def test_a_refusal_is_not_retried(server: Misbehaving, kind: str) -> None:
    server.queue = [(400, json.dumps({"error": "bad model"}).encode())]
    with pytest.raises(BackendError, match="400"):
        _llm(kind, server.port).complete([Message("user", "hi")])  # type: ignore[attr-defined]
    assert server.hits == 1


def test_the_deadline_stops_the_retries() -> None:
    """No new try starts once the deadline is near: a fake clock of sleeps, no waiting."""
    slept: list[float] = []

    def down(timeout_s: float) -> str:
        raise TransientBackendError("the server is down")

    policy = CallPolicy(timeout_s=5.0, deadline_s=0.05, attempts=10, backoff_s=0.1)
    with pytest.raises(BackendError, match="gave up after 1 try"):
        call_with_retries(down, "m", policy, sleep=slept.append)
    assert slept == []
    policy = CallPolicy(timeout_s=5.0, deadline_s=1000.0, attempts=4, backoff_s=0.5)
    with pytest.raises(BackendError, match="gave up after 4 tries"):
        call_with_retries(down, "m", policy, sleep=slept.append)
    assert slept == [0.5, 1.0, 2.0]


@pytest.mark.parametrize("value", ["nan", "-5", "0", "inf", "1e9", "soon"])
@pytest.mark.parametrize(
    "address",
    [
        "ollama://127.0.0.1:1/llava?timeout={v}",
        "openai://m?base_url=http://127.0.0.1:1/v1&timeout={v}",
        "ollama://127.0.0.1:1/llama3.1:8b?deadline={v}",
    ],
)
def test_bad_timeouts_are_refused_when_loaded(address: str, value: str) -> None:
    text = address.format(v=value)
    factory = create_llm if "llama3.1" in text else create_vlm
    with pytest.raises(ConfigError, match="must be a number of seconds"):
        factory(text)


def test_sam_without_torch_names_the_extra() -> None:
    try:
        import torch  # noqa: F401
    except ImportError:
        pass
    else:
        pytest.skip("torch is installed here")
    from flexifly.vision.segmentation import create_segmenter

    seg = create_segmenter("sam:///models/sam-vit-base")
    with pytest.raises(MissingExtraError, match=r"flexifly\[transformers\]"):
        seg.segment(IMAGE)  # type: ignore[attr-defined]


def test_a_bare_device_path_takes_options() -> None:
    a = Address.parse("/dev/video2?id=cam1&fps=15")
    assert (a.scheme, a.path, a.query) == ("device", "/dev/video2", {"id": "cam1", "fps": "15"})
    assert Address.parse("0").path == "0"
    from flexifly.cameras.opencv import create

    with pytest.raises(ConfigError, match=r"fps must be a number in \(0, 1000\]"):
        create(Address.parse("/dev/video2?id=cam1&fps=nan"))
