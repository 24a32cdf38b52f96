"""Is the lamp on? The ambient reference is read beside the lamp, where the daylight is what it is at the lamp."""

from __future__ import annotations

import math
from types import SimpleNamespace

from flexifly.assistant.perception import Place
from flexifly.assistant.session import Session
from flexifly.assistant.tasks.context import LegContext
from flexifly.assistant.tasks.places import LIGHT_REFERENCE_M, light_references
from flexifly.assistant.tasks.state import SUNBEAM_RATIO, ambient_of
from flexifly.sim.session import open_session
from flexifly.world import World
from flexifly.world.generator import Trial, Truth


def _ask(lamp_on: bool) -> tuple[Session, object]:
    sc = World.load("home").scenario
    sources = sc.sources if lamp_on else [s for s in sc.sources if s.id != "lamp1_light"]
    world = World(sc.model_copy(update={"sources": sources}))
    lamp = next(o for o in sc.objects if o.id == "lamp1")
    truth = Truth("lamp", "is the lamp on?", ("lamp1",), (lamp.at,), state=lamp_on)
    session = open_session("home", seed=1, trial=Trial(world=world, truth=truth, seed=1))
    return session, session.ask(truth.command)


def test_a_lamp_on_and_off_against_references_beside_it() -> None:
    for on in (True, False):
        _, result = _ask(on)
        (leg,) = result.legs
        assert leg.state is on and result.ground_truth["correct"], leg.summary
        assert "beside it" in leg.summary


def test_references_are_either_side_of_the_lamp_in_its_room() -> None:
    session = open_session("home", seed=1, stage=False)
    world = session.stager.world
    ctx = LegContext(session.space, None, "flexifly", lambda *a: None, lambda: False, lambda n, i: n)  # type: ignore[arg-type]
    lamp = next(o for o in world.scenario.objects if o.id == "lamp1")
    corner = Place("lamp", lamp.at[0], lamp.at[1], world.surface_height_m(*lamp.at), 1.0, (0, 0, 0, 0))
    (one,) = light_references(ctx, corner, corner.z_m + 0.15)  # a desk lamp near two walls: one side is free
    office = open_session("office", seed=1, stage=False)
    octx = LegContext(office.space, None, "flexifly", lambda *a: None, lambda: False, lambda n, i: n)  # type: ignore[arg-type]
    middle = Place("lamp", 5.0, 4.0, 0.0, 1.0, (0, 0, 0, 0))  # a floor lamp in the middle of the office
    pair = light_references(octx, middle, 0.9)
    assert len(pair) == 2
    for w, place, t in [
        (world, corner, one),
        (office.stager.world, middle, pair[0]),
        (office.stager.world, middle, pair[1]),
    ]:
        assert math.isclose(math.hypot(t.x_m - place.x_m, t.y_m - place.y_m), LIGHT_REFERENCE_M)
        assert w.scenario.room_of(t.x_m, t.y_m) is w.scenario.room_of(place.x_m, place.y_m)
        assert t.z_m >= w.surface_height_m(t.x_m, t.y_m) + 0.3 - 1e-9
    # opposite sides: a linear daylight gradient cancels in their mean
    assert math.isclose((pair[0].x_m + pair[1].x_m) / 2, middle.x_m, abs_tol=1e-9)
    assert math.isclose((pair[0].y_m + pair[1].y_m) / 2, middle.y_m, abs_tol=1e-9)


def test_office_lamp_by_the_window_is_not_compared_with_a_sunbeam() -> None:
    result = open_session("office", seed=0, stage=False).ask("is the lamp on?")
    (leg,) = result.legs
    assert leg.state is False and "beside it" in leg.summary  # the office's lamp has no light source
    assert leg.ambient is not None and leg.ambient < 5000.0  # direct sun is ~30 000 lux


def test_two_references_far_apart_use_the_lower_one() -> None:
    def r(v: float) -> SimpleNamespace:
        return SimpleNamespace(value=v, uncertainty=2.0)

    assert ambient_of([r(300.0), r(320.0)]).value == 310.0
    assert ambient_of([r(300.0), r(300.0 * SUNBEAM_RATIO + 1)]).value == 300.0
    assert ambient_of([]) is None
    assert math.isclose(ambient_of([r(300.0), r(320.0)]).uncertainty, math.sqrt(8.0) / 2)
    assert LIGHT_REFERENCE_M >= 1.0
