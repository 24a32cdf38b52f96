"""The information barrier (issue 21): the system under test gets a floor plan and device streams, never the world.

Two checks that fail if the barrier is broken: no module of the assistant, mission or vision layers imports (even
through another module) a module that holds or reads simulator truth (pyproject.toml's import contract, run here
with import-linter's own engine), and the objects a session holds, walked attribute by attribute, contain no world,
scenario, trial or simulated part except behind a device interface (the simulated drone, station and cameras read
the world; the session sees them only as a Drone, a GroundStation and Cameras).
"""

from __future__ import annotations

import dataclasses
import subprocess
import sys
import types
from collections.abc import Iterator
from pathlib import Path

import numpy as np
import pytest

from flexifly.assistant.perception import Perception
from flexifly.assistant.session import Session, Stager
from flexifly.assistant.space import SimChannel
from flexifly.cameras.base import Camera
from flexifly.cameras.render import CameraRenderer
from flexifly.cameras.sim import SimScene
from flexifly.drone.base import Drone
from flexifly.drone.station.base import GroundStation
from flexifly.sim.session import open_session
from flexifly.world.fields import FieldModel
from flexifly.world.generator import Trial, Truth
from flexifly.world.model import Person, Scenario, Source, WorldObject
from flexifly.world.plan import FloorPlan
from flexifly.world.world import World

ROOT = Path(__file__).resolve().parents[1]

#: what the system under test must never hold: the world, its fields, a whole scenario (objects, people, sources),
#: a staged trial or its truth, a simulated part reached other than through a device interface
TRUTH = (World, FieldModel, Scenario, WorldObject, Person, Source, Trial, Truth, SimScene, CameraRenderer)
#: the interfaces the system reads streams through: a simulated device or model behind one of these may read the
#: world (it is the simulator's side); the walk does not go inside them
BOUNDARY = (Drone, GroundStation, Camera, SimChannel, Stager)


def _children(obj: object) -> Iterator[tuple[str, object]]:
    if isinstance(obj, dict):
        for k, v in obj.items():
            yield f"[{k!r}]", k
            yield f"[{k!r}]", v
    elif isinstance(obj, list | tuple | set | frozenset):
        for i, v in enumerate(obj):
            yield f"[{i}]", v
    else:
        for name, v in getattr(obj, "__dict__", {}).items():
            yield f".{name}", v
        for name in getattr(type(obj), "__slots__", ()):
            if hasattr(obj, name):
                yield f".{name}", getattr(obj, name)
        if isinstance(obj, types.FunctionType | types.MethodType):
            yield ".__self__", getattr(obj, "__self__", None)
            for i, cell in enumerate(getattr(obj, "__closure__", None) or ()):
                yield f".__closure__[{i}]", cell.cell_contents


def truth_reachable(root: object, max_objects: int = 200_000) -> list[str]:
    """Paths from ``root`` to every truth object reachable outside the device interfaces (bounded walk)."""
    found: list[str] = []
    seen: set[int] = set()
    stack: list[tuple[str, object]] = [("session", root)]
    while stack and len(seen) < max_objects:
        path, obj = stack.pop()
        if (
            id(obj) in seen
            or obj is None
            or isinstance(obj, str | bytes | int | float | bool | np.ndarray | type)
        ):
            continue
        if isinstance(obj, types.ModuleType):
            continue
        seen.add(id(obj))
        if isinstance(obj, TRUTH):
            found.append(f"{path}: {type(obj).__name__}")
            continue
        if isinstance(obj, BOUNDARY):
            continue
        stack.extend((path + step, child) for step, child in _children(obj))
    assert len(seen) < max_objects, "the walk did not finish: raise the bound"
    return found


def test_no_module_of_the_system_under_test_can_import_simulator_truth() -> None:
    done = subprocess.run(
        [str(Path(sys.executable).with_name("lint-imports")), "--contract", "information_barrier"],
        cwd=ROOT,
        capture_output=True,
        text=True,
        check=False,
    )
    assert "Information barrier" in done.stdout and "KEPT" in done.stdout, done.stdout[-3000:]
    assert done.returncode == 0, done.stdout[-3000:]


def test_the_import_contract_catches_a_truth_import_through_another_module(tmp_path: Path) -> None:
    """The contract is not vacuous: a copy of the package where a vision module imports a module that imports the
    world (one hop) breaks it, and import-linter names the chain."""
    import shutil

    shutil.copytree(
        ROOT / "src" / "flexifly", tmp_path / "flexifly", ignore=shutil.ignore_patterns("__pycache__")
    )
    (tmp_path / "flexifly" / "world" / "leak.py").write_text("from flexifly.world.world import World\n")
    with (tmp_path / "flexifly" / "vision" / "types.py").open("a") as f:
        f.write("\nfrom flexifly.world import leak  # noqa: E402\n")
    shutil.copy(ROOT / "pyproject.toml", tmp_path / "pyproject.toml")
    done = subprocess.run(
        [
            str(Path(sys.executable).with_name("lint-imports")),
            "--contract",
            "information_barrier",
            "--no-cache",
        ],
        cwd=tmp_path,
        capture_output=True,
        text=True,
        check=False,
        env={"PYTHONPATH": str(tmp_path), "PATH": ""},
    )
    assert done.returncode != 0 and "BROKEN" in done.stdout, done.stdout[-3000:]
    assert "flexifly.vision.types -> flexifly.world.leak" in done.stdout


def test_the_barrier_check_finds_a_world_the_session_would_hold() -> None:
    """The walk is not vacuous: a world planted anywhere under the session is found."""
    session = open_session("office", seed=0)
    assert truth_reachable(session) == []
    session.planner.__dict__["leak"] = [{"x": World.load("office")}]
    assert any("leak" in p and "World" in p for p in truth_reachable(session))


@pytest.mark.parametrize("command", ["where is the warmest place to sit?", "where is my phone?"])
def test_a_session_holds_only_the_floor_plan_and_device_handles(command: str) -> None:
    session = open_session("office", seed=2)
    assert isinstance(session.space.plan, FloorPlan)
    result = session.ask(command)  # a trial is staged behind the command: the session gets its space
    assert result.status == "answered" and result.ground_truth is not None
    assert truth_reachable(session) == []
    space = session.space  # the perception a leg runs is built from the same handles
    perception = Perception(space.plan, space.cameras, sim=space.sim, seed=2)
    perception.snapshot()
    assert truth_reachable(perception) == []


def test_the_floor_plan_carries_no_truth() -> None:
    sc = World.load("office").scenario
    plan = FloorPlan.from_scenario(sc)
    names = {f.name for f in dataclasses.fields(FloorPlan)}
    assert names == {"name", "ceiling_m", "rooms", "furniture", "station", "cameras", "no_fly", "people"}
    assert plan.people == tuple(p.id for p in sc.people)  # names only, no positions or postures
    assert all(isinstance(p, str) for p in plan.people)
    assert plan.bounds == sc.bounds and plan.room_of(1.0, 1.0) == sc.room_of(1.0, 1.0)


def test_a_session_is_built_from_a_floor_plan_and_devices_not_a_world() -> None:
    import inspect

    hints = inspect.signature(Session.__init__).parameters
    assert "space" in hints and not any("world" in name or "trial" in name for name in hints)


def test_the_floor_plan_picture_is_the_same_whatever_the_world_holds() -> None:
    """A deployment's plan picture (``render_floor_plan``) draws the plan alone: moving people and objects, or
    adding some, changes no pixel; the simulator's picture (``render_plan``) shows them."""
    from flexifly.world.planview import render_floor_plan
    from flexifly.world.render import render_plan

    sc = World.load("office").scenario
    data = sc.model_dump()
    data["people"] = [{"id": "visitor", "at": [5.0, 2.0], "posture": "standing"}]
    data["objects"] = [o for o in data["objects"] if o["cls"] != "cup"]
    other = Scenario.model_validate(data)
    a, b = render_floor_plan(FloorPlan.from_scenario(sc)), render_floor_plan(FloorPlan.from_scenario(other))
    assert a.shape == b.shape and bool((a == b).all())
    assert not bool((render_plan(World(sc)) == render_plan(World(other))).all())
