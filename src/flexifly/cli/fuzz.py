"""``flexifly bench fuzz``: property-based fuzzing of where input enters (issue 24), with hypothesis.

It lives in the cli layer, not in bench/, because one of its surfaces is the ``flexifly`` command itself.

Five surfaces, each fed ``cases`` generated inputs (1,000 by default, 100 with ``--quick``):

- ``api``: requests to the real app on the simulator (ASGI, no network): any endpoint, random query parameters
  (huge and non-numeric integers included), bodies (any JSON, commands with any characters), headers
  (``Last-Event-ID``, ``Origin``, ``Host``, ``Authorization``).
- ``cli``: ``flexifly plan`` and ``flexifly scenario validate``-style input: commands and answers of any characters.
- ``floor_plans``: the built-in office with one value replaced by something else (any type, nan, inf, huge).
- ``model_replies``: what a vision model or a planner model may send back, parsed as the backends parse it.
- ``images``: image files that are random bytes, truncated or with headers claiming any size.

A case passes when the input is accepted or refused with a one-line reason (a typed error, a 4xx with
``{"error", "detail"}``); it fails on a traceback (any other exception) or a 5xx. The report counts both per surface
and lists the first failures. The same checks run in the test suite at a size CI can afford
(``tests/test_fuzz.py``).
"""

from __future__ import annotations

import copy
import json
import math
import tempfile
import time
from collections.abc import Callable, Iterator
from contextlib import ExitStack, contextmanager
from dataclasses import dataclass, field
from pathlib import Path
from types import SimpleNamespace
from typing import Any

from flexifly.errors import FlexiFlyError, MissingExtraError
from flexifly.progress import meter

QUICK_CASES = 100
FULL_CASES = 1000


@dataclass
class Tally:
    """What one surface's cases came to."""

    cases: int = 0
    accepted: int = 0
    rejected: int = 0
    failures: list[str] = field(default_factory=list)
    seconds: float = 0.0

    def record(self, outcome: str | None, failure: str | None = None) -> None:
        """``outcome``: 'accepted', 'rejected', or None with ``failure`` (a traceback or a 5xx)."""
        self.cases += 1
        if failure is not None:
            self.failures.append(failure)
        elif outcome == "accepted":
            self.accepted += 1
        else:
            self.rejected += 1

    def report(self) -> dict[str, Any]:
        return {
            "cases": self.cases,
            "accepted": self.accepted,
            "rejected_with_reason": self.rejected,
            "tracebacks_or_5xx": len(self.failures),
            "first_failures": self.failures[:5],
            "seconds": round(self.seconds, 2),
        }


def one_line(reason: str) -> bool:
    """A refusal's reason is usable: non-empty, one line."""
    return bool(reason.strip()) and "\n" not in reason.strip()


# -- the checks (shared with tests/test_fuzz.py) -----------------------------------------------------------------
def check_response(status: int, body: bytes, content_type: str) -> str | None:
    """The failure in an API answer, or None: no 5xx, and a 4xx says ``{"error", "detail"}`` in one line."""
    if status >= 500:
        return f"HTTP {status}: {body[:200]!r}"
    if status >= 400:
        if not content_type.startswith("application/json"):
            return f"HTTP {status} without a JSON reason"
        try:
            doc = json.loads(body)
        except ValueError:
            return f"HTTP {status} with a body that is not JSON"
        if not isinstance(doc, dict) or not doc.get("error") or not one_line(str(doc.get("detail", ""))):
            return f"HTTP {status} without a one-line reason: {body[:200]!r}"
    return None


def check_call(fn: Callable[[], Any], single_line: bool = True) -> tuple[str | None, str | None]:
    """Run ``fn``: ('accepted', None), ('rejected', None) for a typed error with a one-line reason (or one reason per
    line, without ``single_line``), or (None, failure) for anything else."""
    try:
        fn()
    except FlexiFlyError as exc:
        text = str(exc)
        if not (one_line(text) if single_line else bool(text.strip())):
            return None, f"{type(exc).__name__} without a one-line reason: {text[:200]!r}"
        return "rejected", None
    except Exception as exc:
        return None, f"{type(exc).__name__}: {str(exc)[:200]}"
    return "accepted", None


def check_scenario(doc: Any) -> tuple[str | None, str | None]:
    """A floor-plan document: validated, or refused with a :class:`ScenarioError` (one reason per line)."""
    import yaml

    from flexifly.errors import ScenarioError
    from flexifly.world.scenario import parse_scenario

    try:
        text = yaml.safe_dump(doc, allow_unicode=True)
    except (yaml.YAMLError, ValueError, TypeError):  # not representable as YAML: nobody can write this file
        return "rejected", None
    try:
        parse_scenario(text, "fuzzed.yaml")
    except ScenarioError as exc:
        lines = str(exc).splitlines()
        if not lines or not all(line.startswith("fuzzed.yaml") for line in lines):
            return None, f"a reason without its place: {str(exc)[:200]!r}"
        return "rejected", None
    except Exception as exc:
        return None, f"{type(exc).__name__}: {str(exc)[:200]}"
    return "accepted", None


def check_vlm_reply(text: str) -> tuple[str | None, str | None]:
    from flexifly.models.types import VlmAnswer

    return check_call(lambda: VlmAnswer.from_json_text(text, "fuzz://vlm"))


class ReplyingLlm:
    """A language model that sends back the given text (the reply under test), as a server would."""

    address = "fuzz://llm"

    def __init__(self, reply: str) -> None:
        self.reply = reply

    def complete(self, messages: Any, *, json_schema: dict[str, Any] | None = None) -> str:
        return self.reply


def check_plan_reply(text: str) -> tuple[str | None, str | None]:
    from flexifly.assistant.planning.plan import TaskPlan
    from flexifly.models.llm import generate

    return check_call(lambda: generate(ReplyingLlm(text), [], TaskPlan, max_repairs=0))


def check_image(data: bytes) -> tuple[str | None, str | None]:
    import cv2

    from flexifly.vision.segmentation import read_image

    cv2.utils.logging.setLogLevel(
        cv2.utils.logging.LOG_LEVEL_SILENT
    )  # OpenCV's own complaints about the broken files are the point, not news

    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "fuzz.png"
        path.write_bytes(data)
        return check_call(lambda: read_image(path))


# -- the live app, for the API surface ----------------------------------------------------------------------------
@contextmanager
def served_app() -> Iterator[tuple[Any, dict[str, str], Callable[[], None]]]:
    """The real app over a session on the simulated office and a throw-away store: (client, auth, settle)."""
    from fastapi.testclient import TestClient

    from flexifly.sim.session import open_session
    from flexifly.store import open_store
    from flexifly.web.app import create_app

    with tempfile.TemporaryDirectory() as tmp:
        store = open_store(f"sqlite:///{Path(tmp) / 'fuzz.db'}")
        app = create_app(open_session("office", seed=0, store=store), store)
        _, token = app.state.tokens.create("fuzz")
        client = TestClient(
            app, client=("127.0.0.1", 1), base_url="http://localhost", raise_server_exceptions=False
        )

        def settle() -> None:
            app.state.runner.wait_idle(120)

        try:
            yield client, {"Authorization": f"Bearer {token}"}, settle
        finally:
            settle()
            store.close()


def send(client: Any, auth: dict[str, str], req: dict[str, Any]) -> tuple[int, str | None]:
    """Send one generated request: (HTTP status, its failure or None)."""
    headers = {k: v for k, v in req.get("headers", {}).items()}
    if req.get("auth"):
        headers.update(auth)
    kwargs: dict[str, Any] = {"params": req.get("params") or None, "headers": headers}
    if req["method"] == "POST":
        kwargs["content"] = req.get("body", b"")
        headers.setdefault("Content-Type", "application/json")
    if req["path"].endswith("/stream"):
        kwargs.setdefault("params", {})
        kwargs["params"] = {**(kwargs["params"] or {}), "follow": "false"}
    r = client.request(req["method"], req["path"], **kwargs)
    return r.status_code, check_response(r.status_code, r.content, r.headers.get("content-type", ""))


# -- hypothesis strategies -----------------------------------------------------------------------------------------
def strategies() -> Any:
    """The generators of each surface's inputs (a namespace; needs hypothesis)."""
    try:
        from hypothesis import strategies as st
    except ImportError:
        raise MissingExtraError("flexifly bench fuzz", "test", "hypothesis") from None

    s = SimpleNamespace()
    odd_numbers = st.sampled_from(
        ["99999999999999999999", str(2**63), "1e20", "-1", "nan", "inf", "²", "0x10", " 5", "", "1.5", "٣"]
    )
    ints = st.one_of(st.integers(min_value=-(2**70), max_value=2**70).map(str), odd_numbers)
    texts = st.text(max_size=40)
    header_text = st.text(alphabet=st.characters(min_codepoint=32, max_codepoint=126), max_size=40)
    json_values = st.recursive(
        st.none() | st.booleans() | st.integers() | st.floats(allow_nan=False) | texts,
        lambda inner: st.lists(inner, max_size=4) | st.dictionaries(texts, inner, max_size=4),
        max_leaves=12,
    )
    commands = st.one_of(
        texts,
        st.sampled_from(["where is my phone?", "is the stove on?", "how humid is the office?"]),
        st.text(alphabet=st.characters(max_codepoint=0x3000), min_size=1, max_size=600),
    )
    bodies = st.one_of(
        st.fixed_dictionaries({"command": commands}),
        st.fixed_dictionaries({"command": commands, "system": texts}),
        st.fixed_dictionaries({"answer": commands}),
        json_values,
    ).map(lambda v: json.dumps(v).encode())
    raw_bodies = st.one_of(bodies, st.binary(max_size=200))
    mission_ids = st.one_of(st.just("nope"), st.text(alphabet="0123456789abcdef", min_size=1, max_size=12))
    gets = st.sampled_from(
        [
            "/api/health",
            "/api/state",
            "/api/missions",
            "/api/events",
            "/api/events/stream",
            "/api/cameras",
            "/api/map",
            "/openapi.json",
            "/",
            "/docs",
            "/api/missions/{id}",
            "/api/missions/{id}/events",
            "/api/images/{id}",
            "/api/cameras/{id}.png",
            "/api/plan.png",
        ]
    )
    posts = st.sampled_from(["/api/commands", "/api/missions/{id}/answer", "/api/missions/{id}/cancel"])
    params = st.dictionaries(
        st.sampled_from(["offset", "limit", "after", "mission_id", "follow", "token", "x"]),
        st.one_of(ints, texts),
        max_size=3,
    )
    headers = st.dictionaries(
        st.sampled_from(
            ["Last-Event-ID", "Origin", "Host", "Authorization", "Sec-Fetch-Site", "Content-Length"]
        ),
        st.one_of(
            header_text,
            odd_numbers.filter(str.isascii),
            st.sampled_from(["localhost", "https://evil.example"]),
        ),
        max_size=2,
    )

    def request(
        method: str, path: str, mid: str, p: dict, h: dict, body: bytes, auth: bool
    ) -> dict[str, Any]:
        return {
            "method": method,
            "path": path.replace("{id}", mid),
            "params": p,
            "headers": h,
            "body": body,
            "auth": auth,
        }

    s.api = st.one_of(
        st.builds(request, st.just("GET"), gets, mission_ids, params, headers, st.just(b""), st.booleans()),
        st.builds(request, st.just("POST"), posts, mission_ids, params, headers, raw_bodies, st.booleans()),
    )
    s.cli = st.one_of(
        st.tuples(st.just("plan"), commands),
        st.tuples(st.just("plan"), commands, st.just("--answer"), commands),
        st.tuples(st.just("plan"), commands, st.just("--llm"), texts),
    )
    leaf_values = st.one_of(
        json_values,
        st.floats(),
        st.sampled_from([math.nan, math.inf, -math.inf, 1e300, -1e300, 0.0, 1e-300, 2**64]),
        st.lists(st.floats(), min_size=2, max_size=4),
    )
    s.floor_plan_edits = st.lists(st.tuples(st.integers(min_value=0), leaf_values), min_size=1, max_size=3)
    s.vlm_replies = st.one_of(
        texts,
        json_values.map(json.dumps),
        st.fixed_dictionaries(
            {"present": json_values, "objects": json_values, "description": json_values}
        ).map(json.dumps),
    )
    s.plan_replies = st.one_of(
        texts,
        json_values.map(json.dumps),
        st.fixed_dictionaries({"command": texts, "legs": st.lists(json_values, max_size=3)}).map(json.dumps),
    )
    png = b"\x89PNG\r\n\x1a\n"
    s.images = st.one_of(
        st.binary(max_size=300),
        st.tuples(st.integers(0, 2**32 - 1), st.integers(0, 2**32 - 1), st.binary(max_size=64)).map(
            lambda t: (
                png
                + (13).to_bytes(4, "big")
                + b"IHDR"
                + t[0].to_bytes(4, "big")
                + t[1].to_bytes(4, "big")
                + t[2]
            )
        ),
        st.binary(max_size=200).map(lambda b: b"\xff\xd8\xff\xc0" + b),
        _valid_png_prefixes(st),
    )
    return s


def _valid_png_prefixes(st: Any) -> Any:
    """A real small PNG cut anywhere (a truncated download)."""
    import cv2
    import numpy as np

    ok, buf = cv2.imencode(".png", np.full((20, 30, 3), 127, np.uint8))
    data = buf.tobytes() if ok else b""
    return st.integers(0, len(data)).map(lambda n: data[:n])


def leaves(doc: Any, path: tuple = ()) -> list[tuple]:
    """Paths to every value of a JSON-like document (what a floor-plan edit may replace)."""
    out: list[tuple] = [path] if path else []
    if isinstance(doc, dict):
        for k, v in doc.items():
            out += leaves(v, (*path, k))
    elif isinstance(doc, list):
        for i, v in enumerate(doc):
            out += leaves(v, (*path, i))
    return out


def edited(doc: Any, edits: list[tuple[int, Any]]) -> Any:
    """``doc`` with each edit (leaf index, new value) applied."""
    out = copy.deepcopy(doc)
    for index, value in edits:
        paths = leaves(out)
        if not paths:
            return value
        path = paths[index % len(paths)]
        node = out
        for key in path[:-1]:
            node = node[key]
        node[path[-1]] = value
    return out


def office_doc() -> dict[str, Any]:
    import yaml

    from flexifly.world.scenario import _Yaml12Loader, builtin_path

    return yaml.load(builtin_path("office").read_text(), Loader=_Yaml12Loader)


# -- the benchmark -------------------------------------------------------------------------------------------------
def _drive(
    strategy: Any,
    cases: int,
    seed: int,
    check: Callable[[Any], tuple[str | None, str | None]],
    label: str = "cases",
) -> Tally:
    from hypothesis import HealthCheck, Phase, given, settings
    from hypothesis import seed as hseed

    tally = Tally()
    t0 = time.perf_counter()
    bar = ExitStack()
    step = bar.enter_context(meter(cases, f"bench fuzz: {label}"))

    @hseed(seed)
    @settings(
        max_examples=cases,
        deadline=None,
        database=None,
        suppress_health_check=list(HealthCheck),
        phases=(Phase.explicit, Phase.reuse, Phase.generate),
    )
    @given(strategy)
    def run(case: Any) -> None:
        outcome, failure = check(case)
        tally.record(outcome, failure)
        step.advance()

    with bar:
        run()
    tally.seconds = time.perf_counter() - t0
    return tally


def run(
    seed: int = 0, quick: bool = False, out: Path | None = None, trials: int | None = None
) -> dict[str, Any]:
    """Fuzz every surface with ``trials`` cases each (default 1,000; ``--quick`` 100); see the module docstring."""
    cases = trials or (QUICK_CASES if quick else FULL_CASES)
    s = strategies()
    from typer.testing import CliRunner

    from flexifly.cli.main import app

    runner = CliRunner()

    def cli_case(args: tuple[str, ...]) -> tuple[str | None, str | None]:
        result = runner.invoke(app, list(args))
        exc = result.exception
        if exc is None or isinstance(exc, SystemExit):
            return ("accepted" if result.exit_code == 0 else "rejected"), None
        if isinstance(exc, FlexiFlyError):
            return (
                ("rejected", None)
                if one_line(str(exc).splitlines()[0])
                else (None, "a typed error without reason")
            )
        if type(exc).__module__.startswith("click") and hasattr(exc, "show"):  # a usage error: click says why
            return "rejected", None
        return None, f"{type(exc).__name__}: {str(exc)[:200]}"

    office = office_doc()
    report: dict[str, Any] = {"seed": seed, "cases_per_surface": cases, "surfaces": {}}
    with served_app() as (client, auth, settle):
        report["surfaces"]["api"] = _drive(
            s.api, cases, seed, lambda req: _api_case(client, auth, req), "API requests"
        ).report()
        settle()
    report["surfaces"]["cli"] = _drive(s.cli, cases, seed, cli_case, "command lines").report()
    report["surfaces"]["floor_plans"] = _drive(
        s.floor_plan_edits, cases, seed, lambda e: check_scenario(edited(office, e)), "floor plans"
    ).report()
    replies = _drive(s.vlm_replies, cases, seed, check_vlm_reply, "VLM replies").report()
    plans = _drive(s.plan_replies, cases, seed, check_plan_reply, "planner replies").report()
    report["surfaces"]["model_replies"] = {"vlm": replies, "planner": plans}
    report["surfaces"]["images"] = _drive(s.images, cases, seed, check_image, "images").report()
    flat = [v for v in report["surfaces"].values() if "cases" in v] + [replies, plans]
    report["total_cases"] = sum(v["cases"] for v in flat)
    report["total_failures"] = sum(v["tracebacks_or_5xx"] for v in flat)
    if out is not None:
        (out / "fuzz.json").write_text(json.dumps(report, indent=2))
    return report


def _api_case(client: Any, auth: dict[str, str], req: dict[str, Any]) -> tuple[str | None, str | None]:
    try:
        status, failure = send(client, auth, req)
    except Exception as exc:
        return None, f"{type(exc).__name__}: {str(exc)[:200]}"
    if failure is not None:
        return None, f"{req['method']} {req['path']}: {failure}"
    return ("accepted" if status < 400 else "rejected"), None
