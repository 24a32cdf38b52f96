"""The README's Python example (``from flexifly import open_session``) runs as written and says what it promises."""

from __future__ import annotations

import re
from pathlib import Path

import pytest

README = Path(__file__).resolve().parents[1] / "README.md"


def test_the_readme_python_example_runs(
    capsys: pytest.CaptureFixture[str], tmp_path: Path, monkeypatch
) -> None:
    found = re.search(r"<!-- example: python-api -->\n```python\n(.*?)```", README.read_text(), re.S)
    assert found, "the README lost its Python example"
    monkeypatch.chdir(tmp_path)
    exec(compile(found.group(1), "README.md", "exec"), {})
    out = capsys.readouterr().out.splitlines()
    assert out[0].startswith("answered ") and "°C" in out[0]
    assert re.fullmatch(r"\S.* at \(\d+\.\d, \d+\.\d\) m", out[1])
    assert re.fullmatch(r"battery \d+ %, module \S+", out[-1])


def test_version_and_lazy_names() -> None:
    import flexifly
    from flexifly import AskResult, DeploymentConfig, Session, open_session
    from flexifly.assistant.session import Session as Real
    from flexifly.sim.session import open_session as real_open

    assert (
        Session is Real
        and open_session is real_open
        and DeploymentConfig().sim_pace == 0.0
        and AskResult.__name__ == "AskResult"
    )
    assert re.fullmatch(r"\d+\.\d+\.\d+", flexifly.__version__)
    with pytest.raises(AttributeError):
        _ = flexifly.NoSuchThing  # type: ignore[attr-defined]


def test_flexifly_version(monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]) -> None:
    import sys

    import flexifly
    from flexifly.cli.main import main

    monkeypatch.setattr(sys, "argv", ["flexifly", "--version"])
    main()  # exit status 0: main() returns
    assert capsys.readouterr().out.strip() == f"flexifly {flexifly.__version__}"
