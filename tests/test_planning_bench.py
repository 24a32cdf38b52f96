"""``bench planning``'s corpus: written for the benchmark, kept apart from the tests, every class covered, and
scored by what the plan is (legs, question kind, target, payload) or by a plain refusal."""

from __future__ import annotations

from pathlib import Path

from flexifly.assistant.planning.bench import CAN_DO_WORDS, Phrasing, corpus, floor_plan, run_planner, score
from flexifly.assistant.planning.rules import RulesPlanner

CLASSES = {
    "find",
    "person",
    "place",
    "compare",
    "state",
    "measure",
    "watch",
    "deliver",
    "sense_act",
    "multi",
    "describe",
    "clarify",
    "refuse",
    "bad_input",
}
HELD_OUT2_CLASSES = CLASSES | {"floor"}  # the second held-out set adds names from a made-up floor plan


def test_corpus_has_300_phrasings_in_every_class_split_in_halves() -> None:
    phrasings = corpus()
    first = [p for p in phrasings if p.split in ("dev", "held-out")]
    assert len(first) >= 300
    assert {p.group for p in first} == CLASSES
    for group in CLASSES:
        splits = [p.split for p in first if p.group == group]
        assert abs(splits.count("dev") - splits.count("held-out")) <= 1
    tags = {t for p in phrasings for t in p.tags}
    assert {"typo", "colloquial", "indirect", "direction", "lookafter"} <= tags
    assert any(len(p.command) >= 10_000 for p in phrasings)  # 10 KB of text
    assert len({p.command for p in phrasings}) == len(phrasings)  # both files: no command twice


def test_second_held_out_set_covers_every_class_and_the_floor_plan() -> None:
    second = [p for p in corpus() if p.split == "held-out2"]
    assert len(second) >= 120
    assert {p.group for p in second} == HELD_OUT2_CLASSES
    assert {"typo", "colloquial", "indirect", "direction", "lookafter", "floor"} <= {
        t for p in second for t in p.tags
    }
    floored = [p for p in second if p.floor]
    assert floored and all(p.group == "floor" for p in floored)
    kinds = {i.kind for i in floor_plan()}
    assert {"desk", "armchair", "window"} <= kinds


def test_no_benchmark_phrasing_is_a_test_example() -> None:
    tests = "\n".join(
        path.read_text(encoding="utf-8").lower()
        for path in Path(__file__).parent.glob("*.py")
        if path.name != Path(__file__).name
    )
    quoted = ('"{}"', "'{}'", '"{}?"', '"{}."')
    shared = [p.command for p in corpus() if any(q.format(p.command.lower()) in tests for q in quoted)]
    assert shared == []


def test_scoring_checks_legs_question_target_payload_and_refusals() -> None:
    plan = RulesPlanner().plan("gimme my pills now")
    deliver = Phrasing(
        "deliver", "gimme my pills now", "dev", ("actuation:actuator:deliver_to",), payload="medicine"
    )
    assert score(deliver, plan, None)[0]
    wrong_payload = Phrasing("deliver", "x", "dev", ("actuation:actuator:deliver_to",), payload="snack")
    assert not score(wrong_payload, plan, None)[0]
    assert not score(Phrasing("refuse", "x", "dev", refuse=True), plan, None)[0]
    refusal = Phrasing("refuse", "x", "dev", refuse=True)
    assert score(refusal, None, "I cannot play music: FlexiFly finds things")[0]
    assert not score(refusal, None, "no")[0]  # a refusal says what FlexiFly can do instead
    assert not score(deliver, None, "I cannot deliver")[0]
    asked = RulesPlanner().plan("fetch me something")
    assert score(Phrasing("clarify", "x", "dev", ("actuation:?:?",), ask="payload"), asked, None)[0]
    assert not score(Phrasing("clarify", "x", "dev", ("actuation:?:?",), ask="target"), asked, None)[0]


def test_rules_only_run_reports_each_class_split_and_tag() -> None:
    phrasings = [p for p in corpus() if p.group in ("bad_input", "deliver")]
    result = run_planner("rules://?embeddings=off", phrasings)
    assert result["planner"] == "rules://"
    assert set(result["per_class"]) == {"bad_input", "deliver"}
    assert result["commands"] == len(phrasings) == sum(r["commands"] for r in result["splits"].values())
    assert result["held_out2"]["commands"] > 0 and result["splits"]["held-out2"] == result["held_out2"]
    assert result["correct"] + len(result["failures"]) == len(phrasings)
    assert result["per_class"]["bad_input"]["accuracy"] == 1.0  # every bad input is a plain answer
    assert "colloquial" in result["per_tag"]
    assert set(CAN_DO_WORDS) >= {"find", "deliver"}


class _RulesBehindTheWire:
    """A local server speaking Ollama's and OpenAI's chat formats whose "model" is the rules planner: the LLM
    planners are scored on the benchmark through the real wire path (request, schema, parsing, repair)."""

    def __init__(self) -> None:
        import json
        import threading
        from http.server import BaseHTTPRequestHandler, ThreadingHTTPServer

        rules = RulesPlanner()
        self.commands: list[str] = []
        outer = self

        class Handler(BaseHTTPRequestHandler):
            def log_message(self, *args: object) -> None:
                pass

            def do_POST(self) -> None:
                body = json.loads(self.rfile.read(int(self.headers["Content-Length"])))
                command = next(m["content"] for m in body["messages"] if m["role"] == "user")
                outer.commands.append(command)
                try:
                    content = rules.plan(command).model_dump_json()
                except Exception:  # the "model" answers anything; the planner must cope
                    content = "I cannot help with that."
                message = {"role": "assistant", "content": content}
                if self.path == "/api/chat":
                    payload = {
                        "model": body["model"],
                        "created_at": "2026-01-01T00:00:00Z",
                        "message": message,
                        "done": True,
                        "done_reason": "stop",
                    }
                else:
                    payload = {
                        "id": "c",
                        "object": "chat.completion",
                        "created": 0,
                        "model": body["model"],
                        "choices": [{"index": 0, "finish_reason": "stop", "message": message}],
                        "usage": {"prompt_tokens": 1, "completion_tokens": 1, "total_tokens": 2},
                    }
                data = json.dumps(payload).encode()
                self.send_response(200)
                self.send_header("Content-Type", "application/json")
                self.send_header("Content-Length", str(len(data)))
                self.end_headers()
                self.wfile.write(data)

        self.httpd = ThreadingHTTPServer(("127.0.0.1", 0), Handler)
        self.port = self.httpd.server_address[1]
        threading.Thread(target=self.httpd.serve_forever, kwargs={"poll_interval": 0.05}, daemon=True).start()

    def close(self) -> None:
        self.httpd.shutdown()
        self.httpd.server_close()


def test_llm_planners_are_scored_on_the_benchmark_through_the_wire() -> None:
    server = _RulesBehindTheWire()
    try:
        phrasings = [p for p in corpus() if p.group in ("find", "deliver") and p.split == "dev"]
        rules = run_planner("rules://?embeddings=off", phrasings)
        for address in (
            f"ollama://127.0.0.1:{server.port}/llama3.1:8b?timeout=5&repairs=0",
            f"openai://gpt-4o?base_url=http://127.0.0.1:{server.port}/v1&timeout=5&repairs=0",
        ):
            result = run_planner(address, phrasings)
            assert result["commands"] == len(phrasings)
            assert result["correct"] == rules["correct"]  # the same plans, carried over the wire
        assert set(server.commands) >= {p.command for p in phrasings}
    finally:
        server.close()


def test_a_free_text_answer_is_planned_by_the_active_planner() -> None:
    """clarify re-plans an answer with the planner passed in (an LLM's, here), not always with rules://."""
    from flexifly.assistant.planning import create_planner, resolve

    server = _RulesBehindTheWire()
    try:
        llm = create_planner(f"ollama://127.0.0.1:{server.port}/m?timeout=5&repairs=0")
        asked = RulesPlanner().plan("help me find my bits")
        assert asked.question is not None and asked.question.kind == "target"
        done = resolve(asked, ["my passport"], planner=llm.plan)
        assert [t.label for t in done.legs[0].targets] == ["passport"]
        assert server.commands and "passport" in server.commands[0]
    finally:
        server.close()
