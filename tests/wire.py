"""One local HTTP server for the tests that talk to models and webhooks at the wire.

:class:`WireServer` is a real ``ThreadingHTTPServer`` on a free loopback port, served from a daemon thread, quiet,
shut down by ``close()`` (or ``with``); each POST is recorded and answered by the test's ``answer(request)``. The
chat documents below are what an Ollama server (``/api/chat``) and an OpenAI-compatible one
(``/v1/chat/completions``) send, so the real client libraries (``ollama``, ``openai``) parse a real reply.
"""

from __future__ import annotations

import json
import socket
import threading
from collections.abc import Callable
from dataclasses import dataclass
from email.message import Message
from http.server import BaseHTTPRequestHandler, ThreadingHTTPServer
from typing import Any

OLLAMA_CHAT = "/api/chat"
OPENAI_CHAT = "/v1/chat/completions"


@dataclass(frozen=True)
class Request:
    """One POST the server got: ``n`` its number (0 first), the path, headers and body bytes."""

    n: int
    path: str
    headers: Message
    body: bytes

    def json(self) -> Any:
        return json.loads(self.body)


#: the test's answer to a request: (HTTP status, body bytes), or None to close the connection unanswered
Answer = Callable[[Request], "tuple[int, bytes] | None"]


class WireServer:
    """A local HTTP server whose POSTs ``answer`` answers; ``requests`` holds every request in arrival order."""

    def __init__(self, answer: Answer) -> None:
        self.requests: list[Request] = []
        lock = threading.Lock()
        outer = self

        class Handler(BaseHTTPRequestHandler):
            def log_message(self, *args: object) -> None:  # keep test output quiet
                pass

            def do_POST(self) -> None:
                body = self.rfile.read(int(self.headers.get("Content-Length", 0)))
                with lock:
                    request = Request(len(outer.requests), self.path, self.headers, body)
                    outer.requests.append(request)
                reply = answer(request)
                if reply is None:
                    return
                status, data = reply
                self.send_response(status)
                self.send_header("Content-Type", "application/json")
                self.send_header("Content-Length", str(len(data)))
                self.end_headers()
                self.wfile.write(data)

        self.httpd = ThreadingHTTPServer(
            ("127.0.0.1", 0), Handler
        )  # daemon threads: a held request never blocks
        self.port: int = self.httpd.server_address[1]
        threading.Thread(target=self.httpd.serve_forever, kwargs={"poll_interval": 0.05}, daemon=True).start()

    @property
    def hits(self) -> int:
        """How many requests arrived."""
        return len(self.requests)

    def url(self, path: str = "") -> str:
        return f"http://127.0.0.1:{self.port}{path}"

    def close(self) -> None:
        self.httpd.shutdown()
        self.httpd.server_close()

    def __enter__(self) -> WireServer:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


def ollama_chat(content: str, model: str = "m") -> dict[str, Any]:
    """An Ollama ``/api/chat`` reply (not streamed) whose assistant message is ``content``."""
    return {
        "model": model,
        "created_at": "2026-01-01T00:00:00Z",
        "message": {"role": "assistant", "content": content},
        "done": True,
        "done_reason": "stop",
    }


def openai_chat(content: str, model: str = "m") -> dict[str, Any]:
    """An OpenAI ``/v1/chat/completions`` reply whose one choice's message is ``content``."""
    return {
        "id": "chatcmpl-1",
        "object": "chat.completion",
        "created": 0,
        "model": model,
        "choices": [
            {"index": 0, "message": {"role": "assistant", "content": content}, "finish_reason": "stop"}
        ],
        "usage": {"prompt_tokens": 1, "completion_tokens": 1, "total_tokens": 2},
    }


def chat_reply(request: Request, content: str) -> tuple[int, bytes]:
    """The chat reply in the format of the path asked (Ollama or OpenAI), echoing the model asked for; 404 for any
    other path."""
    model = str(request.json().get("model", "m")) if request.body else "m"
    if request.path == OLLAMA_CHAT:
        return 200, encode(ollama_chat(content, model))
    if request.path == OPENAI_CHAT:
        return 200, encode(openai_chat(content, model))
    return 404, encode({"error": "no such path"})


def encode(doc: Any) -> bytes:
    return json.dumps(doc).encode()


def free_port() -> int:
    """A loopback port nothing listens on now (for an unreachable address, or a server started later)."""
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])
