"""``flexifly ask "<command>"``: the main job, on the built-in simulated office by default."""

from __future__ import annotations

import sys
from pathlib import Path
from typing import TYPE_CHECKING

import typer

from flexifly.cli.options import DB_HELP, db_path
from flexifly.cli.output import emit, log
from flexifly.errors import ConfigError
from flexifly.inputs import bad_character, check_text
from flexifly.store.base import Event, EventKind
from flexifly.store.narrate import narrate, option_line

if TYPE_CHECKING:  # the assistant is imported when a command runs (the CLI starts fast)
    from flexifly.assistant.result import AskResult
    from flexifly.assistant.session import Session


def ask(
    command: str = typer.Argument(..., help='what to do, e.g. "where is my phone?"'),
    scenario: str = typer.Option("office", help="built-in scenario name or YAML file"),
    seed: int = typer.Option(0, min=0, help="seed of the simulated trial"),
    answer: list[str] = typer.Option(
        [], "--answer", help="answer to a clarification (an option number or text); repeatable"
    ),
    system: str = typer.Option("flexifly", help="flexifly | camera | arck | sensor"),
    llm: str = typer.Option("rules://", help="planner: rules:// | ollama://host:port/model | openai://model"),
    vlm: str = typer.Option("sim://", help="vision-language model address"),
    detector: str = typer.Option("sim://", help="open-vocabulary detector address"),
    db: str | None = typer.Option(None, "--db", help=f"{DB_HELP} (default: none, nothing kept)"),
    stage: bool = typer.Option(True, help="on the simulator, stage a seeded trial that matches the command"),
    out: Path | None = typer.Option(
        None, help="PNG of the plan with the answer (default: mission.png without --json)"
    ),
    as_json: bool = typer.Option(False, "--json", help="print one JSON document"),
    config_file: Path | None = typer.Option(
        None,
        "--config",
        help="deployment file (models and devices by address; replaces --scenario, --llm, --vlm, --detector)",
    ),
) -> None:
    """Ask the space something; it plans, looks, flies the drone and answers with evidence."""
    check_text(command, "the command")
    for a in answer:
        check_text(a, "--answer")
    if out is not None and not out.parent.is_dir():
        raise ConfigError(f"--out {out}: folder {out.parent} does not exist")
    if out is not None and out.is_dir():
        raise ConfigError(
            f"--out {out} is a folder: give the picture's file name, e.g. {out / 'mission.png'}"
        )
    from flexifly.assistant.session import DeploymentConfig
    from flexifly.sim.session import open_session
    from flexifly.store.base import open_store

    store = open_store(f"sqlite:///{db_path(db, memory_ok=True)}") if db else None
    if config_file is not None:
        # the deployment file's model (pydantic) is imported only then
        from flexifly.cli.deployment import load_deployment

        config, scenario, seed = load_deployment(config_file, scenario, seed, 0.0)
    else:
        config = DeploymentConfig(llm=llm, vlm=vlm, detector=detector)
    session = open_session(scenario=scenario, seed=seed, store=store, config=config, stage=stage)
    try:
        _ask(session, command, list(answer), system, out, as_json)
    finally:
        session.close()  # on devices: the drone lands, stops and disarms whatever happened


def _ask(
    session: Session, command: str, answers: list[str], system: str, out: Path | None, as_json: bool
) -> None:
    """Ask, take answers at the terminal while the assistant asks, write the picture, print the result."""

    last_error: list[str] = []  # the error the progress said last

    def progress(event: Event) -> None:
        if as_json:
            return
        data = event.data or {}
        if event.kind is EventKind.ERROR:
            last_error[:] = [str(data.get("error") or data.get("message") or "")]
        elif (
            event.kind is EventKind.ANSWER
            and data.get("status") == "failed"
            and [str(data.get("answer"))] == last_error
        ):
            return  # the mission failed with the error just said (the final line says it once more)
        log(f"[t={event.sim_time_s:6.1f} s] {narrate(event)}")

    while True:
        result = session.ask(command, answers, system=system, on_event=progress)
        if result.status != "needs_clarification" or as_json or not sys.stdin.isatty():
            break
        q = result.question or {}
        log(q.get("text", "?"))
        for opt in q.get("options", []):
            log(f"  {option_line(opt)}")
        from flexifly.assistant.answer_check import answer_problem

        while True:  # an answer that matches no option gets another try, not a failed mission
            reply = typer.prompt("your answer").strip()
            if not reply:
                raise ConfigError("no answer given")
            problem = bad_character(reply) or answer_problem(result.plan, result.question, reply)
            if problem is None:
                break
            log(f"answer: {problem}")
        answers.append(reply)
    picture = (
        out if out is not None else (None if as_json or result.status == "failed" else Path("mission.png"))
    )
    emit(result, as_json, lambda r: _text(r))  # the answer first: the picture takes a second or two to draw
    if picture is not None:
        sys.stdout.flush()
        picture.write_bytes(session.render_plan_png(result.mission_id, caption=True))
        log(f"wrote {picture}")
    if result.status == "failed":
        raise typer.Exit(1)


def _text(r: AskResult) -> str:
    lines = [r.answer]
    if r.status == "needs_clarification" and r.question:
        lines += [f"  {option_line(o)}" for o in r.question.get("options", [])]
        lines.append("answer with --answer N")
    if r.ground_truth is not None:
        lines.append(f"(simulated truth: {'correct' if r.ground_truth['correct'] else 'wrong'})")
    sim = f"sim time {r.sim_time_s:.1f} s"
    if r.answered_early:
        sim += f" (answered at {r.sim_time_s - r.return_s:.1f} s, then {r.return_s:.1f} s flying home)"
    lines.append(f"{sim}, wall {r.wall_time_s:.1f} s, {r.model_calls} model calls")
    return "\n".join(lines)
