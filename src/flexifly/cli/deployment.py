"""Deployment files (``--config``): which backends and devices to use, for ``flexifly serve`` and ``flexifly ask``.

The file is parsed by one pydantic model (:class:`DeploymentFile`); every address in it can be overridden by an
environment variable (:data:`ENV`, e.g. ``FLEXIFLY_VLM=ollama://gpu-box:11434/llava:7b``), so one file serves a
test bench and a deployment. A bad value is one line naming the setting.
"""

from __future__ import annotations

import math
import os
from collections.abc import Mapping
from pathlib import Path
from typing import Any

from pydantic import BaseModel, ConfigDict, Field, ValidationError, field_validator

from flexifly.errors import ConfigError

#: deployment-file keys read by ``flexifly serve`` only (the bridges; see :func:`load_integrations`)
INTEGRATION_KEYS = ("mqtt", "webhook")

Address = str


class DeploymentFile(BaseModel):
    """The deployment file: :class:`~flexifly.assistant.session.DeploymentConfig`'s fields, the floor plan and seed,
    and the server's bridges. Strict: ``k: "5"`` or ``vlm: 3`` is refused, not coerced."""

    model_config = ConfigDict(extra="forbid", strict=True)

    scenario: str | None = Field(None, min_length=1, description="floor plan: built-in name or YAML file")
    seed: int | None = Field(None, ge=0, description="simulator seed")
    llm: Address | None = None
    vlm: Address | None = None
    detector: Address | None = None
    segmenter: Address | None = None
    k: int | None = Field(None, ge=1, description="crops per view")
    sim_pace: float | None = Field(
        None, ge=0, description="simulated seconds per wall-clock second (0: fastest)"
    )
    drone: Address | None = None
    ground_station: Address | None = None
    cameras: list[Address] = []
    carrier: Address | None = None
    mqtt: Address | None = Field(None, min_length=1)
    webhook: Address | None = Field(None, min_length=1)

    @field_validator("sim_pace", mode="before")
    @classmethod
    def _pace(cls, v: Any) -> Any:
        if isinstance(v, int) and not isinstance(v, bool):
            return float(v)  # "sim_pace: 4" is a number too (strict mode takes no int for a float otherwise)
        if isinstance(v, float) and not math.isfinite(v):
            raise ValueError("must be a finite number")
        return v


#: the environment variable that overrides each address of the file (set and non-empty: it wins)
ENV: dict[str, str] = {
    "llm": "FLEXIFLY_LLM",
    "vlm": "FLEXIFLY_VLM",
    "detector": "FLEXIFLY_DETECTOR",
    "segmenter": "FLEXIFLY_SEGMENTER",
    "drone": "FLEXIFLY_DRONE",
    "ground_station": "FLEXIFLY_GROUND_STATION",
    "cameras": "FLEXIFLY_CAMERAS",  # comma-separated addresses
    "carrier": "FLEXIFLY_CARRIER",
    "mqtt": "FLEXIFLY_MQTT",
    "webhook": "FLEXIFLY_WEBHOOK",
}

_WHAT = {
    "seed": "a non-negative integer",
    "k": "a positive integer",
    "sim_pace": "a number >= 0",
    "cameras": "a list of address strings",
    "scenario": "a floor plan name or file",
}


def _problem(path: Path, exc: ValidationError) -> str:
    """The first error as one line naming the setting."""
    err = exc.errors()[0]
    field = str(err["loc"][0]) if err["loc"] else "the file"
    if err["type"] == "extra_forbidden":
        unknown = sorted({str(e["loc"][0]) for e in exc.errors() if e["type"] == "extra_forbidden"})
        known = ", ".join(DeploymentFile.model_fields)
        return f"--config {path}: unknown setting(s) {', '.join(unknown)}; known: {known}"
    what = _WHAT.get(field, "an address string")
    got = err.get("input")
    return f"--config {path}: {field} must be {what}, got {got!r}"


def read_deployment(path: Path, environ: Mapping[str, str] | None = None) -> DeploymentFile:
    """The file parsed and checked, then the :data:`ENV` overrides applied (``environ``: ``os.environ``)."""
    import yaml

    from flexifly.world.scenario import compose_yaml

    try:
        text = path.read_text(encoding="utf-8")
        compose_yaml(text, f"--config {path}", yaml.SafeLoader)  # size, depth and alias limits
        doc = yaml.safe_load(text) or {}
    except OSError as exc:
        raise ConfigError(f"cannot read --config {path}: {exc.strerror}") from None
    except UnicodeDecodeError as exc:
        raise ConfigError(f"--config {path} is not UTF-8 text ({exc.reason} at byte {exc.start})") from None
    except yaml.YAMLError as exc:
        raise ConfigError(f"--config {path} is not valid YAML: {exc}") from None
    if not isinstance(doc, dict):
        raise ConfigError(f"--config {path} must be a mapping of settings")
    env = os.environ if environ is None else environ
    for field, var in ENV.items():
        value = env.get(var, "").strip()
        if value:
            doc[field] = [v.strip() for v in value.split(",") if v.strip()] if field == "cameras" else value
    try:
        return DeploymentFile.model_validate(doc)
    except ValidationError as exc:
        raise ConfigError(_problem(path, exc)) from None


def load_deployment(path: Path, scenario: str, seed: int, sim_pace: float) -> tuple[Any, str, int]:
    """Read a deployment file (:func:`read_deployment`) as a :class:`~flexifly.assistant.session.DeploymentConfig`
    with its ``scenario`` and ``seed`` (the arguments where the file sets none; ``sim_pace`` likewise). Returns
    (config, scenario, seed)."""
    from flexifly.assistant.session import DeploymentConfig

    f = read_deployment(path)
    given = f.model_dump(exclude_none=True, exclude={"scenario", "seed", "cameras", *INTEGRATION_KEYS})
    given.setdefault("sim_pace", sim_pace)
    config = DeploymentConfig(**given, cameras=tuple(f.cameras))
    config.devices()  # a half-simulated mix or simulated models on devices: said now, before anything opens
    return config, f.scenario or scenario, seed if f.seed is None else f.seed


def load_integrations(path: Path) -> dict[str, str]:
    """The ``mqtt:`` (``mqtt[s]://user:password@host:port``) and ``webhook:`` (URL) addresses of a deployment file
    (or their :data:`ENV` overrides), those it sets."""
    f = read_deployment(path)
    return {k: v for k in INTEGRATION_KEYS if (v := getattr(f, k)) is not None}
