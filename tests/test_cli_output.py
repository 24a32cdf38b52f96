"""Output people read: ``flexifly ask``'s lines round every number to what its unit means, ``bench`` prints JSON
only with ``--json`` (a readable summary otherwise), long benchmarks count their progress, and ``--db`` takes one
form in every command."""

from __future__ import annotations

import json
import re
import subprocess
import sys
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any

import pytest

from flexifly import progress
from flexifly.cli.options import db_path
from flexifly.cli.summary import number_text, summary
from flexifly.errors import ConfigError
from flexifly.store.narrate import UNIT_DECIMALS
from wire import free_port

#: decimals a number may show before its unit: the sensors' accuracy (store/narrate.UNIT_DECIMALS; a whole-number
#: unit keeps one decimal below 10); metres to the centimetre (localisation p95 1.9 cm), seconds to 0.1 s, volts 0.01
DECIMALS = {**UNIT_DECIMALS, "s": 1, "m": 2, "V": 2}
NUMBER = re.compile(r"(?<![\w.])[-+±]?(\d+)\.(\d+)(?:\)|,|\s)*\s*(°C|% RH|lux|µg/m³|ppm|V|m|s)?(?![\w/])")


def too_precise(line: str) -> list[str]:
    """The numbers in ``line`` that show more decimals than their unit means (2 at most without a unit)."""
    bad = []
    for m in NUMBER.finditer(line):
        whole, decimals, unit = int(m.group(1)), len(m.group(2)), m.group(3)
        allowed = DECIMALS.get(unit or "", 2)
        if allowed == 0 and whole < 10:
            allowed = 1
        if decimals > allowed:
            bad.append(m.group(0).strip())
    return bad


def test_the_rule_itself_catches_long_floats() -> None:
    assert (
        too_precise("duration_s=4.329999999999998")
        and too_precise("28.95 °C")
        and too_precise("(1.234, 2) m")
    )
    assert not too_precise("28.9 °C at (8.0, 1.2) m, 20.3 s, 0.9 ppm, 3.71 V, 1.9 °C lower (±0.2 °C)")


def _ask(*args: str, tmp: Path) -> subprocess.CompletedProcess[str]:
    proc = subprocess.run(
        [sys.executable, "-m", "flexifly.cli.main", "ask", *args, "--out", str(tmp / "m.png")],
        capture_output=True,
        text=True,
        timeout=240,
    )
    assert proc.returncode == 0, proc.stderr
    return proc


def _strings(doc: Any) -> Iterator[str]:
    if isinstance(doc, str):
        yield doc
    elif isinstance(doc, dict):
        for v in doc.values():
            yield from _strings(v)
    elif isinstance(doc, list):
        for v in doc:
            yield from _strings(v)


@pytest.mark.parametrize(
    ("command", "space", "seed"),
    [
        ("where is the warmest place to sit?", "office", 4),
        ("is the stove on?", "office", 1),
        ("bring the medicine to me", "office", 1),
        ("where is the brightest seat?", "home", 1),  # was 23954.2 lux (±4790.8 lux)
        ("is the faucet running?", "home", 1),  # was 44.2 % RH ... (-2.5): no unit
    ],
)
def test_no_line_of_ask_shows_more_digits_than_its_unit_means(
    command: str, space: str, seed: int, tmp_path: Path
) -> None:
    proc = _ask(command, "--scenario", space, "--seed", str(seed), tmp=tmp_path)
    lines = (proc.stdout + proc.stderr).splitlines()
    assert len(lines) >= 5
    assert [(line, too_precise(line)) for line in lines if too_precise(line)] == []


def test_the_json_documents_sentences_are_rounded_too(tmp_path: Path) -> None:
    doc = json.loads(_ask("where is the warmest place to sit?", "--seed", "4", "--json", tmp=tmp_path).stdout)
    sentences = [s for s in _strings(doc) if " " in s]  # the human strings: answers, summaries, questions
    assert any("°C" in s for s in sentences)
    assert [(s, too_precise(s)) for s in sentences if too_precise(s)] == []


def _bench(*args: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [sys.executable, "-m", "flexifly.cli.main", "bench", *args],
        capture_output=True,
        text=True,
        timeout=240,
    )


def test_bench_prints_json_only_when_asked() -> None:
    text = _bench("perception-audit", "--quick")
    assert text.returncode == 0, text.stderr
    with pytest.raises(json.JSONDecodeError):
        json.loads(text.stdout)
    assert "auc:" in text.stdout and "seed: 0" in text.stdout
    assert not re.search(r"\d\.\d{8,}", text.stdout)  # four significant digits, never 0.8199404761904762
    doc = json.loads(_bench("perception-audit", "--quick", "--json").stdout)
    assert doc["bench"] == "perception-audit" and f"auc: {number_text(doc['detector']['auc'])}" in text.stdout
    # not a terminal: no progress bar drawn on stderr
    assert "━" not in text.stderr


def test_the_summary_tables_records_and_counts_long_lists() -> None:
    doc = {
        "wall_time_s": 12.3456789,
        "systems": {"flexifly": {"success": 0.94444, "n": 70}, "camera": {"success": 0.431, "n": 70}},
        "offsets_m": [0.1 * i for i in range(20)],
        "ok": True,
    }
    out = summary(doc).splitlines()
    assert out[0] == "wall time s: 12.35"
    assert out[1] == "systems:" and out[2].split() == ["success", "n"]
    assert out[3].split() == ["flexifly", "0.9444", "70"] and out[4].split() == ["camera", "0.431", "70"]
    assert out[5] == "offsets m: 20 values from 0 to 1.9" and out[6] == "ok: yes"


class Recorder:
    """A display that records each meter's total and the steps counted on it."""

    def __init__(self) -> None:
        self.meters: list[list[Any]] = []

    @contextmanager
    def __call__(self, total: int, label: str) -> Iterator[Any]:
        entry: list[Any] = [label, total, 0]
        self.meters.append(entry)

        class M:
            def advance(self, steps: int = 1) -> None:
                entry[2] += steps

        yield M()


def test_long_benchmarks_count_their_progress_on_the_display_installed() -> None:
    from flexifly.bench.perception_audit import run as audit
    from flexifly.bench.tasks import run as tasks

    rec = Recorder()
    with progress.showing(rec):
        audit(quick=True)
        tasks(trials=1, scenarios="sit_temperature", systems="sensor", spaces="office", workers=1)
    labels = [m[0] for m in rec.meters]
    assert labels == [
        "perception-audit: detector, pairs",
        "perception-audit: vlm, pairs",
        "bench tasks: trials",
    ]
    assert all(total == done > 0 for _, total, done in rec.meters)
    silent = Recorder()
    audit(quick=True)  # nothing installed: nothing shown, nothing fails
    assert silent.meters == []


def test_db_takes_one_form_everywhere(tmp_path: Path) -> None:
    assert db_path("flexifly.db") == Path("flexifly.db")
    assert db_path("sqlite:///flexifly.db") == Path("flexifly.db")
    assert db_path(f"sqlite:///{tmp_path}/a.db") == tmp_path / "a.db"
    assert db_path("sqlite:///:memory:", memory_ok=True) == Path(":memory:")
    for bad, says in (("http://x/y.db", "not an SQLite file"), ("sqlite:///", "names no file")):
        with pytest.raises(ConfigError, match=says):
            db_path(bad)
    with pytest.raises(ConfigError, match="keeps nothing"):
        db_path(":memory:")
    # ask and db check read the same two forms
    for form in (str(tmp_path / "a.db"), f"sqlite:///{tmp_path / 'b.db'}"):
        r = subprocess.run(
            [sys.executable, "-m", "flexifly.cli.main", "ask", "what is the battery level?", "--db", form],
            capture_output=True,
            text=True,
            timeout=120,
            cwd=tmp_path,  # its mission.png lands here, not in the checkout
        )
        assert r.returncode == 0, r.stderr
        check = subprocess.run(
            [sys.executable, "-m", "flexifly.cli.main", "db", "check", "--db", form],
            capture_output=True,
            text=True,
            timeout=60,
        )
        assert check.returncode == 0 and "ok" in check.stdout, check.stderr
    bad = subprocess.run(
        [sys.executable, "-m", "flexifly.cli.main", "token", "--db", "postgres://x/y"],
        capture_output=True,
        text=True,
        timeout=60,
    )
    assert bad.returncode != 0 and bad.stderr.strip().count("\n") == 0 and "not an SQLite file" in bad.stderr


def test_bars_are_drawn_for_a_person_only(monkeypatch: pytest.MonkeyPatch) -> None:
    """A terminal on stderr and no --json: rich bars; --json or no terminal: nothing installed, nothing drawn."""
    import io

    from flexifly.cli.output import progress_bars

    class Terminal(io.StringIO):
        def isatty(self) -> bool:
            return True

    term = Terminal()
    monkeypatch.setattr(sys, "stderr", term)
    with progress_bars(as_json=True), progress.meter(3, "bench x: steps") as m:
        m.advance(3)
    assert term.getvalue() == ""
    with progress_bars(as_json=False):
        for _ in progress.track(range(3), "bench x: steps"):
            pass
    assert "bench x: steps" in term.getvalue() and "3/3" in term.getvalue()
    monkeypatch.setattr(sys, "stderr", io.StringIO())  # not a terminal
    with progress_bars(as_json=False), progress.meter(3, "bench y") as m:
        m.advance(3)
    assert sys.stderr.getvalue() == ""


def test_a_failing_ask_says_its_error_once_in_the_progress(tmp_path: Path) -> None:
    """A planner that cannot be reached: the progress says the error once (not as an Error and again as Failed),
    the final line says it again, and the exit status is 1."""
    port = free_port()  # a port nobody listens on
    proc = subprocess.run(
        [
            sys.executable,
            "-m",
            "flexifly.cli.main",
            "ask",
            "find my keys",
            "--llm",
            f"ollama://127.0.0.1:{port}/m",
        ],
        capture_output=True,
        text=True,
        timeout=120,
        cwd=tmp_path,
    )
    assert proc.returncode == 1, proc.stderr
    assert "Traceback" not in proc.stderr
    final = [line for line in proc.stderr.splitlines() if "gave up after" in line]
    assert len(final) == 1 and "] Error: " in final[0], proc.stderr
    assert sum("gave up after" in line for line in proc.stdout.splitlines()) == 1, proc.stdout
