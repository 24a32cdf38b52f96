"""The planner's vocabulary is data (``planning/data/vocabulary.yaml``), loaded by the lexicon."""

from __future__ import annotations

import re
from importlib import resources
from pathlib import Path

import yaml

from flexifly.assistant.planning import lexicon as lx


def _data() -> dict:
    text = resources.files("flexifly.assistant.planning").joinpath("data/vocabulary.yaml").read_text("utf-8")
    return yaml.safe_load(text)


def test_every_table_of_the_data_file_is_read_by_the_lexicon() -> None:
    source = Path(lx.__file__).read_text(encoding="utf-8")
    used = set(re.findall(r'_(?:words|mapping|groups|inverted|numbers)\("([a-z_]+)"\)', source))
    used |= set(re.findall(r'_DATA\["([a-z_]+)"\]', source))
    assert set(_data()) == used


def test_tables_come_from_the_data_file() -> None:
    data = _data()
    assert frozenset(data["vague"]) == lx.VAGUE and "comfy" in lx.VAGUE
    assert lx.OBJECTS["fone"] == "phone" and set(data["objects"]["phone"]) <= set(lx.OBJECTS)
    assert lx.NOT_TASKS["timer"] == "set timers, alarms or reminders"
    assert lx.ORDINALS["second"] == 2 and lx.ORDINALS["last"] == -1 and "please" in lx.POLITE
    assert lx.OCCUPANCY["free"] is False and lx.OCCUPANCY["taken"] is True
    assert lx.CRITERION_WORDS[(lx.T, lx.MAX)] == "warmest" and lx.CRITERIA["toasty"] == (lx.T, lx.MAX)


def test_spill_surfaces_are_the_lexicons_only() -> None:
    """The spill surfaces are the spill event's targets in the lexicon; the route benchmark's patrol layout gets
    them from there (the mission layer below has no copy of its own): its watched points are over exactly the
    floor plan's furniture of those kinds."""
    from flexifly.mission import layouts
    from flexifly.world.plan import FloorPlan
    from flexifly.world.scenario import load_scenario

    assert lx.EVENTS["spill"].targets == lx.SPILL_SURFACES
    assert not hasattr(layouts, "SPILL_SURFACES")
    plan = FloorPlan.from_scenario(load_scenario("lab"))
    watched = layouts.patrol_points(plan, lx.SPILL_SURFACES)[:-1]  # the last one is the ambient reference
    kinds = {f.kind for f in plan.furniture for x, y, _ in watched if f.center == (x, y)}
    assert watched and kinds and kinds <= set(lx.SPILL_SURFACES)
    assert layouts.patrol_points(plan, ()) == []


def test_vocabulary_parsed_by_libyaml_equals_the_python_parser() -> None:
    """The vocabulary is parsed by libyaml when PyYAML has it; the pure-Python safe loader gives the same tables."""
    from importlib import resources

    import yaml

    from flexifly.assistant.planning import lexicon

    text = resources.files("flexifly.assistant.planning").joinpath("data/vocabulary.yaml").read_text("utf-8")
    assert lexicon._vocabulary() == yaml.load(text, Loader=yaml.SafeLoader)


def test_english_words_equal_the_spellcheckers() -> None:
    """The English word set read from pyspellchecker's dictionary file equals the words its SpellChecker holds."""
    from spellchecker import SpellChecker

    from flexifly.assistant.planning.text import _english

    assert _english() == frozenset(SpellChecker(language="en", distance=1).word_frequency.keys())
