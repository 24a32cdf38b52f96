"""``bench planning``'s corpus: written for the benchmark, kept apart from the tests, every class covered, and
scored by what the plan is (legs, question kind, target, payload) or by a plain refusal."""

from __future__ import annotations

from pathlib import Path

import pytest

from flexifly.assistant.planning.bench import CAN_DO_WORDS, Phrasing, corpus, floor_plan, run_planner, score
from flexifly.assistant.planning.rules import RulesPlanner
from wire import Request, WireServer, chat_reply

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
LATER_CLASSES = CLASSES | {
    "floor"
}  # the later held-out sets add names from a made-up floor plan of their own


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
    assert len({p.command for p in phrasings}) == len(phrasings)  # all files: no command twice


@pytest.mark.parametrize(("split", "name"), [("held-out2", "heldout2"), ("held-out3", "heldout3")])
def test_later_held_out_sets_cover_every_class_and_their_own_floor_plan(split: str, name: str) -> None:
    later = [p for p in corpus() if p.split == split]
    assert len(later) >= 120
    assert {p.group for p in later} == LATER_CLASSES
    assert {"typo", "colloquial", "indirect", "direction", "lookafter", "floor"} <= {
        t for p in later for t in p.tags
    }
    floored = [p for p in later if p.floor]
    assert floored and all(p.group == "floor" and name in p.source for p in floored)
    kinds = {i.kind for i in floor_plan(floored[0].source)}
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
    assert result["splits"]["held-out3"]["commands"] > 0
    assert result["correct"] + len(result["failures"]) == len(phrasings)
    assert result["per_class"]["bad_input"]["accuracy"] == 1.0  # every bad input is a plain answer
    assert "colloquial" in result["per_tag"]
    assert set(CAN_DO_WORDS) >= {"find", "deliver"}


class _RulesBehindTheWire(WireServer):
    """A local server speaking Ollama's and OpenAI's chat formats whose "model" is the rules planner: the LLM
    planners are scored on the benchmark through the real wire path (request, schema, parsing, repair)."""

    def __init__(self) -> None:
        self.rules = RulesPlanner()
        self.commands: list[str] = []
        super().__init__(self._answer)

    def _answer(self, request: Request) -> tuple[int, bytes]:
        command = next(m["content"] for m in request.json()["messages"] if m["role"] == "user")
        self.commands.append(command)
        try:
            content = self.rules.plan(command).model_dump_json()
        except Exception:  # the "model" answers anything; the planner must cope
            content = "I cannot help with that."
        return chat_reply(request, content)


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
