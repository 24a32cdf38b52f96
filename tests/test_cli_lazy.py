"""The ``flexifly`` command imports only the sub-command it runs, and a one-shot ask takes accel's numpy paths.

``flexifly ask`` must not pay for the benchmarks, the web server, the trainers or numba's start-up before it
answers; the full app (help, ``flexifly.cli.main.app``) still has every sub-command, in the same order.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys

from flexifly.cli import main as cli_main

_PROBE = """
import json, os, sys
sys.argv = ["flexifly", *sys.argv[1:]]
from flexifly.cli.main import main
try:
    main()
except SystemExit:
    pass
accel = sys.modules.get("flexifly.accel")
print(json.dumps({
    "modules": sorted(m for m in sys.modules if m.startswith(("flexifly", "numba", "matplotlib"))),
    "have_numba": None if accel is None else accel.HAVE_NUMBA,
    "env": os.environ.get("FLEXIFLY_NUMBA"),
}))
"""


def _probe(*argv: str, env: dict[str, str] | None = None) -> dict[str, object]:
    base = {k: v for k, v in os.environ.items() if k != "FLEXIFLY_NUMBA"}
    proc = subprocess.run(
        [sys.executable, "-c", _PROBE, *argv],
        capture_output=True,
        text=True,
        timeout=120,
        env={**base, **(env or {})},
    )
    assert proc.returncode == 0, proc.stderr
    out: dict[str, object] = json.loads(proc.stdout.strip().splitlines()[-1])
    return out


def test_ask_imports_only_its_own_command() -> None:
    got = _probe("ask", "--help")
    modules = set(got["modules"])  # type: ignore[call-overload]
    assert "flexifly.cli.ask" in modules
    for other in (
        "flexifly.cli.bench",
        "flexifly.cli.serve",
        "flexifly.cli.train",
        "flexifly.bench",
        "flexifly.web",
    ):
        assert other not in modules
    assert not any(m.startswith(("numba", "matplotlib")) for m in modules)


def test_a_one_shot_ask_takes_the_numpy_paths_without_leaking_the_choice() -> None:
    got = _probe("ask", "")  # an empty command: refused, after the choice was made
    assert got["have_numba"] is False and got["env"] is None  # chosen, and not left for child processes
    assert not any(str(m).startswith("numba") for m in got["modules"])  # type: ignore[attr-defined]
    told = _probe("ask", "", env={"FLEXIFLY_NUMBA": "1"})  # an explicit setting wins
    assert told["env"] == "1"
    deployed = _probe("ask", "", "--config", "no-such-file.toml")  # a deployment may name impl=numba: kept
    assert deployed["have_numba"] is not False


def test_other_commands_keep_numba() -> None:
    got = _probe("plan", "where is my phone?")
    assert got["have_numba"] in (None, True)  # not turned off (None: plan imports no kernel module)


def test_the_full_app_has_every_command_in_order() -> None:
    app = cli_main.app
    names = [c.name for c in app.registered_commands] + [g.name for g in app.registered_groups]
    want = [n for n, _, _, group in cli_main.COMMANDS if not group] + [
        n for n, _, _, g in cli_main.COMMANDS if g
    ]
    assert names == want
    assert cli_main.build_app("ask").registered_commands[0].name == "ask"
    assert len(cli_main.build_app("ask").registered_commands) == 1
