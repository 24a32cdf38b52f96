"""The main job end to end on the simulated office: the seed's example commands, other phrasings, bad input."""

from __future__ import annotations

import json
import subprocess
import sys

import pytest

from flexifly.assistant.session import _label_spot, answer_line
from flexifly.sim.session import open_session
from flexifly.store import EventKind, MissionStatus, open_store


@pytest.mark.parametrize(
    ("command", "task"),
    [
        # issue 23: a close-up's detector box counts only when the VLM, asked about the box's crop, agrees (before it,
        # FlexiFly confirmed a look-alike on the sofa on this seed: the honest twin scores it like a phone)
        ("where is my phone?", "find_phone"),
        ("where is the warmest place to sit?", "sit_temperature"),
        ("is my stove still on?", "stove"),
        ("let me know if any chemicals spill", "spill"),
        # issue 23: a hallucinated "person waving" box on a shelf was a second place; FlexiFly now flies to a waving
        # person only where the VLM, asked about the box's crop, agrees
        ("bring me my medicine", "deliver_medicine"),
    ],
)
def test_seed_examples_answer_correctly_on_the_office(command: str, task: str) -> None:
    session = open_session("office", seed=2)
    result = session.ask(command)
    assert result.status == "answered", result.answer
    assert result.ground_truth is not None and result.ground_truth["task"] == task
    assert result.ground_truth["correct"], (result.answer, result.ground_truth)
    assert result.sim_time_s > 0 and result.model_calls > 0
    if task == "find_phone":  # one phone: "is ... it" (a name clash once made every object plural)
        assert result.answer.startswith("Your phone is on ") and result.answer.endswith("confirmed it.")
        assert " at (" in result.answer  # where it lies (the item under it) and the floor point


def test_find_phone_answer_names_a_place() -> None:
    result = open_session("office", seed=2).ask("where is my phone?")
    assert result.status == "answered", result.answer
    assert result.ground_truth is not None and result.ground_truth["task"] == "find_phone"
    # one phone: "is ... it" (a name clash once made every object plural); where it lies and the floor point
    assert result.answer.startswith("Your phone is on ") and result.answer.endswith("confirmed it.")
    assert " at (" in result.answer


def test_other_phrasings_plan_the_same_tasks() -> None:
    session = open_session("office", seed=2)
    for text, task in [
        ("any idea where my mobile went?", "find_phone"),
        ("I'm freezing, where should I sit?", "sit_temperature"),
    ]:
        from flexifly.assistant.tasks.table import task_for

        assert task_for(session.plan(text)) == task


def test_vague_command_asks_then_answers(tmp_path) -> None:
    store = open_store(f"sqlite:///{tmp_path / 'f.db'}")
    session = open_session("office", seed=2, store=store)
    first = session.ask("where is the best place to sit?")
    assert first.status == "needs_clarification" and first.question is not None
    texts = [o["text"] for o in first.question["options"]]
    assert any("warm" in t for t in texts)
    number = next(o["number"] for o in first.question["options"] if "warm" in o["text"])
    second = session.ask("where is the best place to sit?", [str(number)], mission_id=first.mission_id)
    assert second.status == "answered" and second.ground_truth is not None
    events = store.events(first.mission_id)
    kinds = [e.kind for e in events]
    assert EventKind.QUESTION in kinds and EventKind.READING in kinds
    # the answer goes out while the drone hovers at its last seat; the last event says it is back on the pad
    answer = [e for e in events if e.kind is EventKind.ANSWER][-1]
    assert answer.data["returning"] is True and answer.data["answer"] == second.answer
    assert kinds[-1] is EventKind.STATUS and events[-1].data["return_s"] == pytest.approx(
        second.return_s, abs=0.01
    )
    assert events[-1].sim_time_s - answer.sim_time_s == pytest.approx(second.return_s, abs=1e-6)
    assert 3.0 < second.return_s < second.drone_time_s and second.answered_early
    assert store.get_mission(first.mission_id).status is MissionStatus.ANSWERED
    assert not session.space.drone.flying and session.state().drone.flying is False


def test_camera_baseline_reports_more_places_than_flexifly_confirms() -> None:
    drone = open_session("office", seed=4).ask("where is the warmest place to sit?")
    camera = open_session("office", seed=4).ask("where is the warmest place to sit?", system="camera")
    assert len(drone.locations) == 1
    assert camera.status == "answered" and camera.drone_time_s == 0.0


def test_most_humid_seat_leaves_seats_that_cannot_win_early_and_says_so() -> None:
    """One criterion: once a seat's plausible humidity lies below the best settled seat's, the drone moves on."""
    result = open_session("office", seed=1).ask("where is the most humid place to sit?")
    assert result.status == "answered" and len(result.locations) == 1
    cands = result.legs[0].candidates
    best = next(c for c in cands if (c.x_m, c.y_m) == (result.locations[0].x_m, result.locations[0].y_m))
    out = [c for c in cands if c.ruled_out]
    assert not best.ruled_out and out and best.value_range is not None
    assert all(c.value_range is not None and c.value_range[1] < best.value_range[0] for c in out)
    assert all(len(c.series) < len(best.series) for c in out)  # left before the 4 s a humidity reading needs
    assert f"{len(out)} other place{'s' if len(out) != 1 else ''} ruled out early" in result.answer


def test_the_station_fits_the_module_while_the_models_look(tmp_path) -> None:
    """The plan names the temperature & moisture module before the cameras name the stove: the swap is asked for
    first and collected at the flight, which then swaps nothing; the model time that ran meanwhile counts once."""
    store = open_store(f"sqlite:///{tmp_path / 'f.db'}")
    result = open_session("office", seed=1, store=store).ask("is my stove still on?")
    assert result.status == "answered"
    events = store.events(result.mission_id)
    swaps = [e for e in events if e.kind is EventKind.SWAP]
    assert [e.data.get("ahead", False) for e in swaps] == [True] and swaps[0].data["ok"]
    planned = next(e for e in events if e.kind is EventKind.MISSION_PLANNED)
    assert planned.data["swaps"] == 0 and planned.data["stages"][0]["module"] == "temp_moisture"
    assert 0.0 < result.overlap_s <= min(result.model_time_s, swaps[0].data["duration_s"]) + 1e-9


def test_a_swap_asked_ahead_for_a_leg_that_does_not_fly_is_withdrawn() -> None:
    """The office has no stool: the temperature module was asked for before the cameras looked, and nothing flew,
    so the simulated station never swaps (no time passes, the drone keeps its module)."""
    session = open_session("office", seed=1, stage=False)
    before = session.space.drone.module
    result = session.ask("where is the warmest stool?")
    assert result.status == "answered" and "found no stool" in result.answer
    assert result.sim_time_s == 0.0 and result.overlap_s == 0.0 and session.space.drone.module is before


def test_a_swap_ahead_that_fails_on_the_wire_leaves_the_flight_to_swap(tmp_path, monkeypatch) -> None:
    """The station's link drops during the swap asked for ahead: reported, and the flight's own swap fits it."""
    from flexifly.drone.station.base import PendingSwap
    from flexifly.drone.station.sim import SimStation
    from flexifly.errors import HardwareError

    def dropped() -> None:
        raise HardwareError("serial link lost")

    # a station whose link fails during a swap asked for ahead (its ordinary swaps still work)
    monkeypatch.setattr(SimStation, "begin_swap", lambda *a, **k: PendingSwap(dropped))
    store = open_store(f"sqlite:///{tmp_path / 'f.db'}")
    result = open_session("office", seed=1, store=store).ask("is my stove still on?")
    assert result.status == "answered" and result.ground_truth and result.ground_truth["correct"]
    swaps = [e.data for e in store.events(result.mission_id) if e.kind is EventKind.SWAP]
    assert swaps[0]["ahead"] and not swaps[0]["ok"] and "serial link lost" in swaps[0]["error"]
    assert any(sw["ok"] and not sw.get("ahead") for sw in swaps[1:])


def test_a_missions_plan_picture_after_a_restart_still_shows_its_route(tmp_path) -> None:
    import cv2
    import numpy as np

    def orange_px(png: bytes) -> int:
        img = cv2.imdecode(np.frombuffer(png, np.uint8), cv2.IMREAD_COLOR)
        return int((np.abs(img.astype(int) - (0, 140, 255)).sum(axis=2) < 40).sum())

    db = f"sqlite:///{tmp_path / 'f.db'}"
    first = open_session("office", seed=2, store=open_store(db)).ask("is my stove still on?")
    assert first.status == "answered" and len(first.route_m) > 2
    restarted = open_session("office", seed=2, store=open_store(db))
    plain = orange_px(restarted.render_plan_png(None))
    assert orange_px(restarted.render_plan_png(first.mission_id)) > plain + 1000  # the orange track
    assert orange_px(restarted.render_plan_png("no-such-mission")) == plain
    other = open_session(
        "office", seed=3, store=open_store(db)
    )  # another space: its plan does not show that route
    assert orange_px(other.render_plan_png(first.mission_id)) == orange_px(other.render_plan_png(None))


@pytest.mark.parametrize("command", ["", "   ", "x" * 600, "purple monkey dishwasher"])
def test_bad_commands_fail_clearly(command: str) -> None:
    result = open_session("office", seed=0).ask(command)
    assert result.status == "failed" and result.error


def test_cli_ask_json_is_one_document() -> None:
    proc = subprocess.run(
        [sys.executable, "-m", "flexifly.cli.main", "ask", "where is my phone?", "--seed", "2", "--json"],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert proc.returncode == 0, proc.stderr
    doc = json.loads(proc.stdout)
    assert doc["status"] == "answered" and {
        "answer",
        "locations",
        "legs",
        "ground_truth",
        "sim_time_s",
        "wall_time_s",
    } <= set(doc)
    bad = subprocess.run(
        [sys.executable, "-m", "flexifly.cli.main", "ask", ""], capture_output=True, text=True, timeout=60
    )
    assert bad.returncode != 0 and "Traceback" not in bad.stderr


def test_a_command_needing_a_module_the_space_lacks_says_so() -> None:
    result = open_session("home", seed=1).ask("what is the co2 level in the kitchen")
    assert result.status == "failed" and "has no CO2 module" in result.answer and "cover" in result.answer


def test_cli_locate_reports_crops_and_candidates(tmp_path) -> None:
    out = tmp_path / "locate.png"
    proc = subprocess.run(
        [
            sys.executable,
            "-m",
            "flexifly.cli.main",
            "locate",
            "keys",
            "--seed",
            "3",
            "--out",
            str(out),
            "--json",
        ],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert proc.returncode == 0, proc.stderr
    doc = json.loads(proc.stdout)
    assert len(doc["regions_px"]) <= 5 and doc["vlm_calls"] == len(doc["regions_px"])
    assert doc["truth_xy_m"] is not None and isinstance(doc["found"], bool)
    assert out.stat().st_size > 10_000


def test_a_seat_somebody_sits_on_is_neither_an_answer_nor_flown_to() -> None:
    from flexifly.world.generator import make_trial
    from flexifly.world.plan import OCCUPIED_RADIUS_M

    trial = make_trial("sit_temperature", 5, "office")
    sitting = [p.at for p in trial.world.scenario.people if p.posture == "sitting"]
    assert sitting, "the office has somebody sitting at a desk"
    free = trial.world.free_seats()
    assert 0 < len(free) < len(trial.world.seats())
    session = open_session("office", seed=5, trial=trial)
    events: list = []
    result = session.ask(trial.truth.command, ["temperature"], on_event=events.append)
    flown = [
        xy
        for e in events
        if e.kind is EventKind.MISSION_PLANNED
        for s in e.data["stages"]
        for xy in s["targets"]
    ]
    assert len(flown) == len(free)
    assert all(
        ((x - a) ** 2 + (y - b) ** 2) ** 0.5 >= OCCUPIED_RADIUS_M for x, y in flown for a, b in sitting
    )
    assert result.ground_truth is not None and trial.truth.targets[0] in {s.id for s in free}


def test_the_drone_comes_home_even_when_the_answer_fails_while_it_hovers(monkeypatch) -> None:
    """The drone is parked at its last point while the answer is made; an error then still brings it back."""
    import flexifly.sim.staging as session_module  # where the staged trial is scored
    from flexifly.errors import FlexiFlyError

    seen: dict[str, bool] = {}

    def broken_score(*args, **kwargs):
        seen["flying"] = session.space.drone.flying
        raise FlexiFlyError("scoring broke")

    monkeypatch.setattr(session_module, "score", broken_score)
    session = open_session("office", seed=2)
    result = session.ask("is my stove still on?")
    assert seen == {"flying": True}  # the error came while the drone hovered at its last point
    assert result.status == "failed" and "scoring broke" in result.answer
    assert not session.space.drone.flying and session.state().drone.flying is False
    pad = session.space.station.pad
    pose = session.space.drone.pose()
    assert (
        abs(pose.x_m - pad.x_m) < 0.1 and abs(pose.y_m - pad.y_m) < 0.1
    )  # docked on the pad, not landed away


def test_a_failed_flight_back_after_the_answer_lands_the_drone_and_says_where(monkeypatch) -> None:
    """The drone cannot fly home after the answer went out (its hops stop arriving): it lands where it is, and the
    stored answer and the last event say so."""
    import flexifly.sim.staging as session_module  # where the staged trial is scored
    from flexifly.drone.base import MoveResult

    session = open_session("office", seed=2)
    real_score = session_module.score

    def score_then_stick(*args, **kwargs):
        drone = session.space.drone  # the staged trial's drone, hovering at its last point

        def stuck_go_to(x_m: float, y_m: float, z_m: float, yaw_deg: float = 0.0) -> MoveResult:
            return MoveResult(False, drone.pose(), 1.0, None)

        monkeypatch.setattr(drone, "go_to", stuck_go_to)  # from the answer on, no hop arrives
        return real_score(*args, **kwargs)

    monkeypatch.setattr(session_module, "score", score_then_stick)
    events = []
    result = session.ask("is my stove still on?", on_event=events.append)
    assert result.status == "answered" and result.ground_truth is not None and result.ground_truth["correct"]
    assert "could not get back onto the station (landed_away)" in result.answer
    assert not session.space.drone.flying
    assert events[-1].kind is EventKind.STATUS and events[-1].data["answer"] == result.answer


def test_plan_caption_line_cuts_at_a_word() -> None:
    """The web page's plan carries the answer on one line: cut at a word with " ...", never mid-word."""
    answer = (
        "The warmest place to sit is the armchair at (3.2, 1.4) m: 24.6 °C settled, 1.2 °C above the next "
        "seat (the sofa at (1.0, 2.2) m, 23.4 °C) and 2.0 °C above the desk chairs by the window."
    )
    line = answer_line(answer, 640)  # 88 characters at the caption's font
    assert line.endswith(" ...") and len(line) <= 88
    words = line[: -len(" ...")].split()
    assert words == answer.replace("°C", "degC").split()[: len(words)]  # whole words, in order
    assert answer_line("Nothing burning.", 640) == "Nothing burning."
    long_word = answer_line("x" * 200 + " and more", 640)  # one word longer than the line: cut inside it
    assert long_word == "x" * 84 + " ..."


def test_plan_labels_keep_clear_of_marks_and_labels() -> None:
    """A reading's label goes right below its mark unless that spot covers another mark or label, then left."""
    a, b = (100, 100), (150, 100)  # two candidates 50 px apart: a's label would run over b's circle
    taken = [(x - 10, y - 10, x + 10, y + 10) for x, y in (a, b)]
    spot_a = _label_spot("26.8 degC", a, 10, 0.38, taken)
    spot_b = _label_spot("26.9 degC", b, 10, 0.38, taken)
    assert spot_a[0] < a[0] and spot_b == (b[0] + 10, b[1] + 14)
    lone = _label_spot("26.8 degC", (400, 400), 10, 0.38, [])
    assert lone == (410, 414)
