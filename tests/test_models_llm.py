"""Language-model backends against a local HTTP server speaking Ollama's and OpenAI's chat wire formats."""

from __future__ import annotations

import json
from collections.abc import Iterator

import pytest

from flexifly.assistant.planning import Modality, PlanError, TaskClass, TaskPlan, create_planner
from flexifly.assistant.planning.llm_planner import LlmPlanner
from flexifly.errors import BackendError, ConfigError, UnknownBackendError
from flexifly.models.llm import Message, create_llm, generate
from wire import Request, WireServer, chat_reply, encode, free_port

VALID = json.dumps(
    {
        "legs": [
            {
                "task_class": "id",
                "modality": "temperature",
                "decision": "maximum",
                "targets": [{"label": "chair", "kind": "place"}],
            }
        ]
    }
)
SCHEMA_INVALID = json.dumps({"legs": [{"task_class": "id", "modality": "sonar", "decision": "maximum"}]})
NOT_JSON = "Sure! The warmest place is probably the sofa."


class FakeServer(WireServer):
    """Answers /api/chat (Ollama) and /v1/chat/completions (OpenAI) with scripted contents; records requests."""

    def __init__(self) -> None:
        self.replies: list[str] = []
        self.status = 200
        super().__init__(self._answer)

    def _answer(self, request: Request) -> tuple[int, bytes]:
        if self.status != 200:
            error = (
                {"error": {"message": "model not found"}}
                if "v1" in request.path
                else {"error": "model not found"}
            )
            return self.status, encode(error)
        return chat_reply(request, self.replies.pop(0) if len(self.replies) > 1 else self.replies[0])


@pytest.fixture()
def server() -> Iterator[FakeServer]:
    with FakeServer() as s:
        yield s


def addresses(port: int) -> dict[str, str]:
    return {
        "ollama": f"ollama://127.0.0.1:{port}/llama3.1:8b?timeout=5",
        "openai": f"openai://gpt-4o?base_url=http://127.0.0.1:{port}/v1&timeout=5",
    }


@pytest.mark.parametrize("backend", ["ollama", "openai"])
def test_valid_answer_with_schema_on_the_wire(server: FakeServer, backend: str) -> None:
    server.replies = [VALID]
    plan = create_planner(addresses(server.port)[backend]).plan("where is the warmest seat?")
    assert plan.command == "where is the warmest seat?"
    assert (plan.legs[0].task_class, plan.legs[0].modality) == (TaskClass.ID, Modality.TEMPERATURE)
    assert len(server.requests) == 1
    body = server.requests[0].json()
    assert (
        body["messages"][0]["role"] == "system"
        and body["messages"][-1]["content"] == "where is the warmest seat?"
    )
    if backend == "ollama":
        assert body["format"]["title"] == "TaskPlan" and body["options"]["temperature"] == 0
        assert body["model"] == "llama3.1:8b"
    else:
        assert body["response_format"]["type"] == "json_schema"
        assert body["response_format"]["json_schema"]["schema"]["title"] == "TaskPlan"
        assert body["model"] == "gpt-4o" and body["temperature"] == 0


@pytest.mark.parametrize("backend", ["ollama", "openai"])
def test_invalid_then_repaired(server: FakeServer, backend: str) -> None:
    server.replies = [NOT_JSON, SCHEMA_INVALID, VALID]
    plan = create_planner(addresses(server.port)[backend]).plan("warmest seat")
    assert plan.legs[0].modality is Modality.TEMPERATURE
    assert len(server.requests) == 3
    second = server.requests[1].json()["messages"]
    assert second[-2] == {"role": "assistant", "content": NOT_JSON}
    assert "not valid" in second[-1]["content"] and "JSON" in second[-1]["content"]
    third = server.requests[2].json()["messages"]
    assert "modality" in third[-1]["content"]  # the validation error names the bad field


@pytest.mark.parametrize("backend", ["ollama", "openai"])
def test_always_invalid_fails_clearly(server: FakeServer, backend: str) -> None:
    server.replies = [SCHEMA_INVALID]
    with pytest.raises(BackendError, match=r"no valid TaskPlan in 3 attempts; last problem: .*modality"):
        create_planner(addresses(server.port)[backend]).plan("warmest seat")
    assert len(server.requests) == 3
    server.requests.clear()
    with pytest.raises(BackendError, match="in 1 attempts"):
        create_planner(addresses(server.port)[backend].replace("timeout=5", "timeout=5&repairs=0")).plan(
            "x y"
        )
    assert len(server.requests) == 1


@pytest.mark.parametrize("backend", ["ollama", "openai"])
def test_server_down_fails_clearly(backend: str) -> None:
    with pytest.raises(BackendError, match="cannot reach"):
        create_planner(addresses(free_port())[backend]).plan("where is my phone")


@pytest.mark.parametrize("backend", ["ollama", "openai"])
def test_server_refusal_fails_clearly(server: FakeServer, backend: str) -> None:
    server.status = 404
    with pytest.raises(BackendError, match="404"):
        create_llm(addresses(server.port)[backend]).complete([Message("user", "hi")])


@pytest.mark.parametrize("backend", ["ollama", "openai"])
def test_complete_returns_text(server: FakeServer, backend: str) -> None:
    server.replies = ["Your phone is on the sofa."]
    llm = create_llm(addresses(server.port)[backend])
    assert llm.complete([Message("user", "phrase it")]) == "Your phone is on the sofa."
    assert "format" not in server.requests[0].json() or server.requests[0].json()["format"] in (None, "")
    assert "response_format" not in server.requests[0].json()


def test_semantic_check_is_repaired_too(server: FakeServer) -> None:
    """A reply that fits the schema but needs a module the space lacks goes back with that error."""
    humid = json.dumps({"legs": [{"task_class": "id", "modality": "humidity", "decision": "maximum"}]})
    server.replies = [humid, VALID]
    planner = create_planner(
        addresses(server.port)["ollama"], modules=[Modality.TEMPERATURE, Modality.CAMERA]
    )
    assert isinstance(planner, LlmPlanner)
    assert planner.plan("a nice seat").legs[0].modality is Modality.TEMPERATURE
    assert "humidity module" in server.requests[1].json()["messages"][-1]["content"]


def test_code_fences_are_accepted(server: FakeServer) -> None:
    server.replies = [f"```json\n{VALID}\n```"]
    llm = create_llm(addresses(server.port)["openai"])
    assert isinstance(generate(llm, [Message("user", "x")], TaskPlan), TaskPlan)


def test_bad_addresses() -> None:
    with pytest.raises(UnknownBackendError, match="rules://"):
        create_planner("gpt://x")
    with pytest.raises(ConfigError, match="model name"):
        create_llm("ollama://127.0.0.1:11434/")
    with pytest.raises(ConfigError, match="repairs"):
        create_planner("ollama://127.0.0.1:11434/m?repairs=lots")
    with pytest.raises(PlanError, match="empty"):
        create_planner("ollama://127.0.0.1:1/m").plan("  ")


def test_openai_needs_key_or_base_url(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.delenv("OPENAI_API_KEY", raising=False)
    with pytest.raises(ConfigError, match="OPENAI_API_KEY"):
        create_llm("openai://gpt-4o")


def test_a_model_can_plan_readings_and_descriptions(server: FakeServer) -> None:
    """The schema and the prompt carry 'measure' and 'describe'; a measure leg that is not a state leg is sent
    back for repair."""
    wrong = json.dumps(
        {
            "command": "how warm is the kitchen?",
            "legs": [{"task_class": "id", "modality": "temperature", "decision": "measure"}],
        }
    )
    right = json.dumps(
        {
            "command": "how warm is the kitchen?",
            "legs": [
                {
                    "task_class": "state",
                    "modality": "temperature",
                    "decision": "measure",
                    "targets": [{"label": "kitchen", "kind": "place"}],
                },
                {"task_class": "state", "modality": "camera", "decision": "describe", "targets": []},
            ],
        }
    )
    server.replies = [wrong, right]
    plan = create_planner(addresses(server.port)["ollama"]).plan("how warm is the kitchen?")
    assert [leg.decision.value for leg in plan.legs] == ["measure", "describe"]
    first = server.requests[0].json()
    decisions = first["format"]["$defs"]["Decision"]["enum"]
    assert "measure" in decisions and "describe" in decisions
    assert "measure (report the readings" in first["messages"][0]["content"]
    assert "state leg" in server.requests[1].json()["messages"][-1]["content"]


@pytest.mark.parametrize("form", ["127.0.0.1:{port}", "http://127.0.0.1:{port}", ":{port}", "0.0.0.0:{port}"])
def test_ollama_host_is_honoured_when_the_address_names_no_host(
    server: FakeServer, monkeypatch: pytest.MonkeyPatch, form: str
) -> None:
    """``ollama:///model`` reaches the server OLLAMA_HOST names (as the ollama command reads it); an address with
    its own host ignores the variable."""
    server.replies = [VALID, VALID]
    monkeypatch.setenv("OLLAMA_HOST", form.format(port=server.port))
    plan = create_planner("ollama:///llama3.1:8b?timeout=5").plan("where is the warmest seat?")
    assert plan.legs[0].modality is Modality.TEMPERATURE and len(server.requests) == 1
    monkeypatch.setenv("OLLAMA_HOST", f"127.0.0.1:{free_port()}")  # nobody there: the address's own host wins
    create_planner(addresses(server.port)["ollama"]).plan("where is the warmest seat?")
    assert len(server.requests) == 2


def test_a_bad_ollama_host_is_one_line(monkeypatch: pytest.MonkeyPatch) -> None:
    from flexifly.models.ollama_host import ollama_host

    assert ollama_host("", {}) == "127.0.0.1:11434" and ollama_host("", {"OLLAMA_HOST": "gpu"}) == "gpu:11434"
    for bad in ("host:99999", "http://host:11434/api/x"):
        with pytest.raises(ConfigError, match="OLLAMA_HOST"):
            ollama_host("", {"OLLAMA_HOST": bad})
