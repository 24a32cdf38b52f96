"""Drone watches: patrols end within the watch, rest on the pad between them, and the docked drone's sentinel
watches the places whose air reaches the station."""

from __future__ import annotations

import itertools

from flexifly.sim.session import open_session
from flexifly.world.generator import Trial, make_trial


def _answers(trial: Trial) -> list[str]:
    """A vague watch command ("keep an eye on things") is answered with what the person meant."""
    return [trial.truth.meant] if trial.truth.meant else []


def test_watch_without_event_ends_within_the_watch() -> None:
    trial = make_trial("chemical_spill", 358795012, "office")  # a trial where nothing spills
    assert trial.truth.event_s is None
    session = open_session("office", seed=1, trial=trial)
    result = session.ask(trial.truth.command, _answers(trial))
    (leg,) = result.legs
    assert leg.event_s is None and "Nothing happened" in leg.summary
    # three patrols of ~150 s fit in the 600 s watch; a fourth would have needed a 25-minute charge
    assert session.space.drone.clock.now_s() <= 600.0 + 30.0
    assert session.space.drone.battery().soc > 0.0


def test_spill_alert_goes_out_mid_patrol_as_soon_as_a_point_reads_high() -> None:
    trial = make_trial("chemical_spill", 99, "office")  # spills at 107.4 s
    assert trial.truth.event_s is not None
    session = open_session("office", seed=1, trial=trial)
    (leg,) = session.ask(trial.truth.command, _answers(trial)).legs
    assert leg.event_s is not None and leg.event_s >= trial.truth.event_s
    # the alert's time is the reading's, before the drone was back on its pad
    assert leg.event_s < session.space.drone.clock.now_s()
    assert leg.locations and leg.ambient is not None


def test_cameras_see_the_puddle_and_the_drone_flies_straight_there_to_confirm() -> None:
    trial = make_trial(
        "chemical_spill", 103, "office"
    )  # spills at 46.3 s, while the MQ-3 warms up on the pad
    assert trial.truth.event_s is not None and trial.truth.event_s < 60.0
    session = open_session("office", seed=1, trial=trial)
    events: list = []
    result = session.ask(trial.truth.command, _answers(trial), on_event=events.append)
    (leg,) = result.legs
    planned = [e.data["stages"][0]["targets"] for e in events if e.kind.value == "mission_planned"]
    # one sortie, to the puddle the cameras saw and an ambient reference, not a patrol of every surface
    assert len(planned) == 1 and len(planned[0]) == 2
    (spot,) = trial.truth.target_xy_m
    (loc,) = leg.locations
    assert ((loc.x_m - spot[0]) ** 2 + (loc.y_m - spot[1]) ** 2) ** 0.5 < 0.6
    # seen at the next 30 s look, confirmed by the sensor: well under one patrol's time
    assert leg.event_s is not None and 0.0 <= leg.event_s - trial.truth.event_s < 60.0


def test_a_short_patrol_rests_on_the_pad_as_long_as_the_alert_bound_allows() -> None:
    """A watched place the sentinel cannot watch (the home's living-room table: no door between the living room
    and the hall, where the station is) is patrolled; back to back the patrols drew a battery per watch: they now
    start ALERT_BOUND_S minus a patrol apart, so an event just after a visit is still alerted in time, and the
    drone rests on the pad in between. The patrols fly to that table only, never to the kitchen's."""
    from flexifly.assistant.tasks.watch import ALERT_BOUND_S, patrol_gap_s

    assert patrol_gap_s(40.0) == ALERT_BOUND_S - 40.0
    assert patrol_gap_s(150.0) == 150.0  # a patrol longer than half the bound: back to back
    trial = make_trial("chemical_spill", 2, "home", "natural", False)  # nothing spills
    session = open_session("home", seed=1, trial=trial)
    events: list = []
    result = session.ask(trial.truth.command, _answers(trial), on_event=events.append)
    (leg,) = result.legs
    assert leg.event_s is None and "Nothing happened" in leg.summary
    planned = [e for e in events if e.kind.value == "mission_planned"]
    starts = [e.sim_time_s for e in planned]
    assert len(starts) >= 3
    gaps = [b - a for a, b in itertools.pairwise(starts)]
    assert min(gaps) > ALERT_BOUND_S / 2 and max(gaps) <= ALERT_BOUND_S
    plan = session.space.plan
    rooms = {
        plan.room_of(x, y).id  # type: ignore[union-attr]
        for e in planned
        for x, y in e.data["stages"][0]["targets"]
        if (x, y) != (0, 0)
    }
    assert "living" in rooms and "kitchen" not in rooms


def test_a_quiet_food_watch_rests_on_the_pad_and_flies_no_patrol() -> None:
    """The home's stove is in the kitchen, which shares a door with the hall where the station is: the docked
    drone's PM2.5 module watches the air at the pad (smoke fills the kitchen's air and the hall's next to it), so a
    watch where nothing burns flies no sortie at all and draws under 1 % of a pack (it flew five to six ~40 s
    patrols, about a pack, before)."""
    trial = make_trial("food_burning", 5, "home", "natural", False)  # nothing burns
    session = open_session("home", seed=1, trial=trial)
    events: list = []
    e0 = session.space.drone.energy_used_j()
    (leg,) = session.ask(trial.truth.command, _answers(trial), on_event=events.append).legs
    assert leg.event_s is None and "Nothing happened" in leg.summary
    assert not [e for e in events if e.kind.value == "mission_planned"]
    drone = session.space.drone
    pack_j = drone.params.battery.reference_power_w * drone.params.battery.reference_flight_time_s
    assert (drone.energy_used_j() - e0) / pack_j < 0.01


def test_burning_food_lifts_the_air_at_the_pad_and_one_sortie_alerts_at_the_stove() -> None:
    """The event trial of the same kitchen: the air at the pad rises, the drone flies once, reads the stove (every
    watched place, the highest hit wins: the whole kitchen's air is up) and alerts there within the bound."""
    from flexifly.assistant.tasks.watch import ALERT_BOUND_S

    trial = make_trial("food_burning", 5, "home", "natural", True)
    assert trial.truth.event_s is not None
    session = open_session("home", seed=1, trial=trial)
    events: list = []
    (leg,) = session.ask(trial.truth.command, _answers(trial), on_event=events.append).legs
    assert len([e for e in events if e.kind.value == "mission_planned"]) == 1
    assert leg.event_s is not None and 0.0 <= leg.event_s - trial.truth.event_s <= ALERT_BOUND_S
    (spot,) = trial.truth.target_xy_m
    (loc,) = leg.locations
    assert ((loc.x_m - spot[0]) ** 2 + (loc.y_m - spot[1]) ** 2) ** 0.5 < 1.0
