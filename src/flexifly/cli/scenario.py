"""``flexifly scenario list | show NAME | validate FILE | render NAME``."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import typer

from flexifly.cli.output import emit, log
from flexifly.drone.station.base import rack_slots
from flexifly.errors import ConfigError, ScenarioError
from flexifly.world import Quantity, World, builtin_names, load_scenario
from flexifly.world.render import render_plan, save_png

app = typer.Typer(
    help="List, inspect, validate and render scenarios (simulated or real floor plans).", no_args_is_help=True
)


@app.command("list")
def list_(as_json: bool = typer.Option(False, "--json", help="print one JSON document")) -> None:
    """The built-in scenarios."""
    rows = []
    for name in builtin_names():
        sc = load_scenario(name)
        b = sc.bounds
        rows.append(
            {
                "name": name,
                "description": sc.description,
                "size_m": [round(b.x1 - b.x0, 3), round(b.y1 - b.y0, 3)],
                "rooms": [r.id for r in sc.rooms],
                "cameras": len(sc.cameras),
            }
        )
    emit(
        {"scenarios": rows},
        as_json,
        lambda d: "\n".join(f"{r['name']:8s} {r['description']}" for r in d["scenarios"]),
    )


@app.command("show")
def show(
    name: str = typer.Argument(..., help="built-in name or YAML path"),
    seed: int | None = typer.Option(None, min=0, help="a generated trial of this seed (with --task)"),
    task: str | None = typer.Option(None, help="trial task (see `flexifly scenario tasks`)"),
    as_json: bool = typer.Option(False, "--json", help="print one JSON document"),
) -> None:
    """Everything in a scenario, as validated."""
    world = _world(name, task, seed)
    emit(world.scenario, as_json, lambda _: _yaml(world.scenario.model_dump(mode="json", exclude_none=True)))


@app.command("validate")
def validate(
    path: Path = typer.Argument(..., help="scenario YAML file"),
    as_json: bool = typer.Option(False, "--json", help="print one JSON document"),
) -> None:
    """Check a scenario file; errors name the line, the place and what was expected."""
    from flexifly.world.geometry import FLIGHT_HEIGHTS_M, room_coverage

    sc = load_scenario(path)
    if sc.station is not None:  # the rack's modules are the drone layer's to check
        try:
            rack_slots(sc.station.slots)
        except ConfigError as exc:
            raise ScenarioError(f"{path}: {exc}") from None
    coverage = {f"{z:g}": room_coverage(sc, z) for z in FLIGHT_HEIGHTS_M}
    # the drone is localised by the ceiling cameras: a room they do not see at flight height cannot be flown in
    warnings = [
        f"room '{room}' is {100 * (1 - frac):.0f} % out of the cameras' view at {z} m flight height: the drone "
        "cannot be localised there (add or widen cameras)"
        for z, rooms in coverage.items()
        for room, frac in rooms.items()
        if frac < MIN_ROOM_COVERAGE
    ]
    doc = {
        "valid": True,
        "file": str(path),
        "name": sc.name,
        "rooms": len(sc.rooms),
        "objects": len(sc.objects),
        "camera_coverage": {z: {r: round(f, 3) for r, f in rooms.items()} for z, rooms in coverage.items()},
        "warnings": warnings,
    }
    text = "\n".join([f"{path}: valid scenario '{sc.name}'", *(f"warning: {w}" for w in warnings)])
    emit(doc, as_json, text)


#: below this fraction of a room in some camera's view at a flight height, validate warns
MIN_ROOM_COVERAGE = 0.95


@app.command("render")
def render(
    name: str = typer.Argument(..., help="built-in name or YAML path"),
    out: Path = typer.Option(Path("plan.png"), "--out", help="PNG to write"),
    seed: int | None = typer.Option(
        None, min=0, help="render a generated trial of this seed (needs --task, default find_phone)"
    ),
    task: str | None = typer.Option(None, help="trial task for --seed"),
    field: Quantity | None = typer.Option(None, help="overlay this field as a heat map"),
    height: float = typer.Option(1.0, help="height of the field slice, m"),
    t: float = typer.Option(0.0, "--t", help="simulated time, s"),
    as_json: bool = typer.Option(False, "--json", help="print one JSON document"),
) -> None:
    """Top-down plan as PNG: furniture, objects, people, cameras' footprints, and any field as a heat map."""
    world = _world(name, task, seed)
    img = render_plan(world, t_s=t, field=field, field_height_m=height)
    save_png(img, out)
    log(f"wrote {out}")
    emit({"out": str(out), "width_px": img.shape[1], "height_px": img.shape[0]}, as_json, f"wrote {out}")


@app.command("tasks")
def tasks(as_json: bool = typer.Option(False, "--json", help="print one JSON document")) -> None:
    """The trial tasks the scenario generator can place."""
    from flexifly.world.generator import TASKS

    emit(
        {"tasks": {k: v.doc for k, v in TASKS.items()}},
        as_json,
        lambda d: "\n".join(f"{k:16s} {v}" for k, v in d["tasks"].items()),
    )


def _world(name: str, task: str | None, seed: int | None) -> World:
    if task is None and seed is None:
        return World.load(name)
    from flexifly.world.generator import TASKS, make_trial

    task = task or "find_phone"
    if task not in TASKS:
        raise ConfigError(f"unknown task '{task}'; known: {', '.join(TASKS)}")
    return make_trial(task, seed or 0, name).world


def _yaml(doc: dict[str, Any]) -> str:
    """The floor plan as YAML, the form it is written in (``--json`` for JSON)."""
    import yaml

    return yaml.safe_dump(doc, sort_keys=False, allow_unicode=True)
