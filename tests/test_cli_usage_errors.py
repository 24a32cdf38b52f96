"""Usage mistakes end with click's one-line error and exit status 2, never a traceback (the real entry point)."""

from __future__ import annotations

import sys

import pytest

from flexifly.cli.main import main


@pytest.mark.parametrize(
    ("argv", "needle"),
    [
        (["ask", "--bogus", "x"], "No such option: --bogus"),
        (["cameras", "list", "--bogus"], "No such option: --bogus"),
        (["nosuchcmd"], "No such command"),
        (["bench", "tasks", "--trials", "abc"], "Invalid value for '--trials'"),
        # an option another benchmark takes (was a TypeError traceback)
        (["bench", "drone", "--quick", "--trials", "5"], "benchmark 'drone' takes no --trials"),
        (
            ["bench", "regions", "--workers", "2"],
            "takes no --workers (its own options: --images, --annotations)",
        ),
        # an --out that cannot be written is refused before the run (the results were lost after it)
        (
            ["bench", "drone", "--quick", "--out", "/proc/no-such-folder"],
            "--out /proc/no-such-folder: cannot create",
        ),
        # a picture into a folder that is not there is refused before the mission (was a traceback after it)
        (
            ["ask", "where is my phone?", "--out", "/proc/no-such-folder/m.png"],
            "--out /proc/no-such-folder/m.png: folder /proc/no-such-folder does not exist",
        ),
        (
            ["ask", "where is my phone?", "--out", "/tmp"],
            "--out /tmp is a folder: give the picture's file name",
        ),
        (
            ["ask", "where is my phone?", "--seed", "-5"],
            "Invalid value for '--seed'",
        ),  # was a numpy traceback
        (
            ["scenario", "render", "office", "--task", "find_phone", "--seed", "-1"],
            "Invalid value for '--seed'",
        ),
    ],
)
def test_usage_errors_are_one_line(
    argv: list[str], needle: str, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    monkeypatch.setattr(sys, "argv", ["flexifly", *argv])
    with pytest.raises(SystemExit) as exc:
        main()
    assert exc.value.code == 2
    err = capsys.readouterr().err
    assert needle in err and "Traceback" not in err


def test_a_session_refuses_a_negative_seed() -> None:
    from flexifly.errors import ConfigError
    from flexifly.sim.session import open_session

    with pytest.raises(ConfigError, match="non-negative"):
        open_session("office", seed=-1)


def test_bench_refuses_an_out_that_is_a_file(
    tmp_path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    f = tmp_path / "results"
    f.write_text("keep me")
    monkeypatch.setattr(sys, "argv", ["flexifly", "bench", "drone", "--quick", "--out", str(f)])
    with pytest.raises(SystemExit) as exc:
        main()
    assert exc.value.code == 2 and "exists and is not a folder" in capsys.readouterr().err
    assert f.read_text() == "keep me"
