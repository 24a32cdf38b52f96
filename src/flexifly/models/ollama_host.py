"""Which Ollama server an ``ollama://`` address means: its own ``host:port``, else ``OLLAMA_HOST`` (read as the
ollama command reads it: ``host``, ``host:port``, ``:port``, ``http://host:port``), else ``127.0.0.1:11434``."""

from __future__ import annotations

import os
from collections.abc import Mapping

from flexifly.errors import ConfigError

DEFAULT_PORT = 11434
DEFAULT_HOST = f"127.0.0.1:{DEFAULT_PORT}"


def ollama_host(netloc: str, environ: Mapping[str, str] | None = None) -> str:
    """``host:port`` for an ``ollama://`` address whose host part is ``netloc`` (empty: ``ollama:///llava:7b``)."""
    if netloc:
        return netloc
    raw = (os.environ if environ is None else environ).get("OLLAMA_HOST", "").strip()
    if not raw:
        return DEFAULT_HOST
    hostport = raw.split("://", 1)[1] if "://" in raw else raw
    hostport = hostport.rstrip("/")
    if "/" in hostport or not hostport:
        raise ConfigError(f"OLLAMA_HOST={raw!r} is not host:port (e.g. 127.0.0.1:11434)")
    host, sep, port = hostport.rpartition(":") if not hostport.endswith("]") else (hostport, "", "")
    if not sep:
        host, port = hostport, str(DEFAULT_PORT)
    if not port.isdigit() or not 0 < int(port) < 65536:
        raise ConfigError(f"OLLAMA_HOST={raw!r}: port {port!r} is not a TCP port")
    if host in ("", "0.0.0.0"):  # the server's 'listen everywhere'; a client reaches it on this machine
        host = "127.0.0.1"
    return f"{host}:{port}"
