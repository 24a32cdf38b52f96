"""`flexifly serve --config FILE`: the deployment file's settings, its simulator pace, and clear errors."""

from __future__ import annotations

from pathlib import Path

import pytest

from flexifly.cli.serve import WATCHABLE_SIM_PACE, _deployment
from flexifly.errors import ConfigError


def test_config_pace_and_addresses(tmp_path: Path) -> None:
    f = tmp_path / "deploy.yaml"
    f.write_text("scenario: home\nseed: 3\nvlm: ollama://localhost:11434/llava:7b\nsim_pace: 0\n")
    cfg, scenario, seed = _deployment(f, "office", 0)
    assert (scenario, seed, cfg.vlm, cfg.sim_pace) == ("home", 3, "ollama://localhost:11434/llava:7b", 0)
    f.write_text("k: 4\n")
    cfg, scenario, _ = _deployment(f, "office", 0)
    assert cfg.k == 4 and cfg.sim_pace == WATCHABLE_SIM_PACE and scenario == "office"


@pytest.mark.parametrize(
    ("text", "match"),
    [
        ("sim_pace: -1\n", "sim_pace"),
        ("sim_pace: fast\n", "sim_pace"),
        ("vlm: 3\n", "address"),
        ("bogus: 1\n", "unknown"),
    ],
)
def test_bad_config_names_the_setting(tmp_path: Path, text: str, match: str) -> None:
    f = tmp_path / "deploy.yaml"
    f.write_text(text)
    with pytest.raises(ConfigError, match=match):
        _deployment(f, "office", 0)
