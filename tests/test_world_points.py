"""One floor-point type (world.points.FloorPoint): every layer's point on the floor is it plus its own fields, the
JSON forms stay flat with their field names, and a point moves between layers through its fields."""

from __future__ import annotations

import dataclasses
import json

import pytest

from flexifly.assistant.perception import Place
from flexifly.assistant.planning.plan import Spot
from flexifly.assistant.result import CandidateEvidence, Location
from flexifly.errors import ConfigError
from flexifly.mission.layouts import surface_tile_views
from flexifly.mission.result import Target
from flexifly.vision.grounding import Candidate
from flexifly.world.plan import FloorPlan
from flexifly.world.points import FloorPoint
from flexifly.world.scenario import load_scenario


def test_every_floor_point_type_is_a_floor_point() -> None:
    assert {f.name for f in dataclasses.fields(FloorPoint)} == {"label", "x_m", "y_m"}
    for kind in (Target, Place, Location, CandidateEvidence, Spot):
        assert issubclass(kind, FloorPoint), kind
    assert Candidate.__dataclass_fields__["floor"].type == "FloorPoint | None"


def test_json_forms_keep_their_flat_field_names() -> None:
    loc = Location(label="sofa", x_m=8.0, y_m=1.2, z_m=0.45)
    assert json.loads(loc.model_dump_json()) == {
        "label": "sofa",
        "x_m": 8.0,
        "y_m": 1.2,
        "z_m": 0.45,
        "score": None,
    }
    assert Location.model_validate_json('{"x_m": 1, "y_m": 2, "label": "desk"}') == Location(
        label="desk", x_m=1.0, y_m=2.0
    )
    ev = CandidateEvidence(label="chair", x_m=1.0, y_m=2.0, value=21.5, unit="°C")
    assert list(ev.model_dump())[:4] == ["label", "x_m", "y_m", "z_m"]
    assert Spot.model_json_schema()["properties"]["label"]["maxLength"] == 80
    with pytest.raises(ValueError):
        Spot(label="", x_m=0.0, y_m=0.0)
    assert hash(Spot(label="a", x_m=1.0, y_m=2.0)) == hash(Spot(label="a", x_m=1.0, y_m=2.0))


def test_a_point_moves_between_layers_through_its_fields() -> None:
    place = Place("sofa", 8.0, 1.2, 0.45, 0.7, (1.0, 2.0, 3.0, 4.0), from_detector=False)
    loc = Location(**place.point_fields(), z_m=place.z_m, score=place.score)
    assert (loc.label, loc.x_m, loc.y_m, loc.z_m, loc.score) == ("sofa", 8.0, 1.2, 0.45, 0.7)
    target = Target(**place.point_fields(label="sofa@8.00,1.20"), z_m=1.05)
    assert (target.id, target.xy, target.xyz()) == ("sofa@8.00,1.20", (8.0, 1.2), (8.0, 1.2, 1.05))
    moved = dataclasses.replace(target, x_m=9.0)
    assert moved.id == target.id and moved.distance_m(target) == pytest.approx(1.0)
    assert dataclasses.replace(target, label="ambient0").id == "ambient0"
    with pytest.raises(ConfigError, match="finite"):
        dataclasses.replace(target, y_m=float("nan"))


def test_surface_tiles_carry_their_target() -> None:
    tiles = surface_tile_views(FloorPlan.from_scenario(load_scenario("office")))
    assert tiles and all(t.target.id.startswith("search:") and t.area_m2 > 0 for t in tiles)
    assert all(isinstance(t.target, Target) for t in tiles)
