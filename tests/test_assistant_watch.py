"""A drone watch stops patrolling when another patrol would end after the watch (no charging past its end)."""

from __future__ import annotations

from flexifly.assistant.session import Session
from flexifly.world.generator import make_trial


def test_watch_without_event_ends_within_the_watch() -> None:
    trial = make_trial("chemical_spill", 358795012, "office")  # a trial where nothing spills
    assert trial.truth.event_s is None
    session = Session("office", seed=1, trial=trial)
    result = session.ask(trial.truth.command)
    (leg,) = result.legs
    assert leg.event_s is None and "Nothing happened" in leg.summary
    # three patrols of ~150 s fit in the 600 s watch; a fourth would have needed a 25-minute charge
    assert session.space.drone.clock.now_s() <= 600.0 + 30.0
    assert session.space.drone.battery().soc > 0.0


def test_spill_alert_goes_out_mid_patrol_as_soon_as_a_point_reads_high() -> None:
    trial = make_trial("chemical_spill", 99, "office")  # spills at 107.4 s
    assert trial.truth.event_s is not None
    session = Session("office", seed=1, trial=trial)
    (leg,) = session.ask(trial.truth.command).legs
    assert leg.event_s is not None and leg.event_s >= trial.truth.event_s
    # the alert's time is the reading's, before the drone was back on its pad
    assert leg.event_s < session.space.drone.clock.now_s()
    assert leg.locations and leg.ambient is not None
