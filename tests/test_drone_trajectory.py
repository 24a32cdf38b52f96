"""Rest-to-rest trajectories for the Crazyflie's trajectory memory: limits, continuity, and the simulator's pace."""

from __future__ import annotations

import itertools
import math
from dataclasses import replace

import numpy as np
import pytest

from flexifly.drone.base import PadPose
from flexifly.drone.crazyflie import CrazyflieParams
from flexifly.drone.params import DEFAULT_PARAMS
from flexifly.drone.sim import SimDrone
from flexifly.drone.trajectory import (
    POLY7_PEAK_SPEED_FACTOR,
    MoveLimits,
    duration_s,
    evaluate,
    path_profile,
    poly7_duration_s,
    rest_to_rest,
)
from flexifly.errors import ConfigError

LIMITS = MoveLimits(
    speed_xy_m_s=0.6, speed_z_m_s=0.4, accel_m_s2=1.5, yaw_rate_deg_s=90.0, min_duration_s=1.0
)


def sampled(pieces, derivative: int, n: int = 2000) -> np.ndarray:
    ts = np.linspace(0.0, duration_s(pieces), n)
    return np.array([evaluate(pieces, t, derivative) for t in ts])


def test_long_hop_ramps_cruises_at_the_limit_and_stops_at_the_goal() -> None:
    pieces = rest_to_rest((1.0, 1.0, 1.0), (4.0, 3.0, 1.0), 0.0, 0.0, LIMITS)
    assert len(pieces) == 3
    assert all(len(axis) == 8 for p in pieces for axis in p.axes())  # the firmware's poly4d: degree <= 7
    assert evaluate(pieces, 0.0)[:3] == pytest.approx([1.0, 1.0, 1.0])
    assert evaluate(pieces, duration_s(pieces))[:3] == pytest.approx([4.0, 3.0, 1.0], abs=1e-9)
    v = sampled(pieces, 1)
    a = sampled(pieces, 2)
    speed_xy = np.hypot(v[:, 0], v[:, 1])
    assert speed_xy.max() == pytest.approx(0.6, abs=1e-9)  # cruises at, never above, the limit
    assert np.hypot(a[:, 0], a[:, 1]).max() <= 1.5 + 1e-9
    for derivative in (1, 2):  # at rest at both ends, acceleration included
        assert np.abs(evaluate(pieces, 0.0, derivative)).max() == pytest.approx(0.0, abs=1e-9)
        assert np.abs(evaluate(pieces, duration_s(pieces), derivative)).max() == pytest.approx(0.0, abs=1e-9)
    # position, speed and acceleration continuous where the pieces meet
    for before, after in itertools.pairwise(pieces):
        for derivative in (0, 1, 2):
            left = evaluate([before], before.duration_s, derivative)
            right = evaluate([after], 0.0, derivative)
            assert left == pytest.approx(right, abs=1e-9)
    distance = math.hypot(3.0, 2.0)
    assert duration_s(pieces) == pytest.approx(distance / 0.6 + 1.875 * 0.6 / 1.5)


def test_climb_is_limited_by_the_vertical_speed_and_a_turn_by_the_yaw_rate() -> None:
    climb = rest_to_rest((0.0, 0.0, 0.5), (0.2, 0.0, 2.5), 0.0, 0.0, LIMITS)
    v = sampled(climb, 1)
    assert np.abs(v[:, 2]).max() == pytest.approx(0.4, abs=1e-9)
    assert np.hypot(v[:, 0], v[:, 1]).max() < 0.6
    # 170° -> -170° turns the short way (+20°), at most 90 °/s
    turn = rest_to_rest((0.0, 0.0, 1.0), (0.0, 0.0, 1.0), math.radians(170), math.radians(-170), LIMITS)
    end = evaluate(turn, duration_s(turn))
    assert math.degrees(end[3]) == pytest.approx(190.0, abs=1e-6)
    assert end[:3] == pytest.approx([0.0, 0.0, 1.0])
    assert np.degrees(np.abs(sampled(turn, 1)[:, 3])).max() <= 90.0 + 1e-6


def test_short_hops_peak_lower_and_last_at_least_the_minimum() -> None:
    hop = rest_to_rest((0.0, 0.0, 1.0), (0.3, 0.0, 1.0), 0.0, 0.0, replace(LIMITS, min_duration_s=0.0))
    assert len(hop) == 2  # the ramps meet: no cruise
    v, a = sampled(hop, 1), sampled(hop, 2)
    assert 0.3 < np.abs(v[:, 0]).max() < 0.6
    assert np.abs(a[:, 0]).max() == pytest.approx(1.5, rel=1e-3)
    tiny = rest_to_rest((0.0, 0.0, 1.0), (0.02, 0.0, 1.0), 0.0, 0.0, LIMITS)
    assert duration_s(tiny) == pytest.approx(1.0)
    assert evaluate(tiny, 1.0)[0] == pytest.approx(0.02)
    still = rest_to_rest((1.0, 2.0, 1.0), (1.0, 2.0, 1.0), 0.5, 0.5, LIMITS)
    assert len(still) == 1 and duration_s(still) == pytest.approx(1.0)
    assert evaluate(still, 0.7) == pytest.approx([1.0, 2.0, 1.0, 0.5])


def test_bad_moves_and_limits_are_config_errors() -> None:
    with pytest.raises(ConfigError, match="finite"):
        rest_to_rest((0.0, 0.0, 1.0), (float("nan"), 0.0, 1.0), 0.0, 0.0, LIMITS)
    with pytest.raises(ConfigError, match="x, y, z"):
        rest_to_rest((0.0, 0.0), (1.0, 0.0, 1.0), 0.0, 0.0, LIMITS)
    with pytest.raises(ConfigError, match="yaw"):
        rest_to_rest((0.0, 0.0, 1.0), (1.0, 0.0, 1.0), 0.0, math.inf, LIMITS)
    with pytest.raises(ConfigError, match="accel_m_s2"):
        MoveLimits(0.6, 0.4, 0.0, 90.0)
    with pytest.raises(ConfigError, match="empty"):
        evaluate([], 0.0)


def test_firmware_go_to_would_peak_at_35_16_of_its_mean_speed() -> None:
    """The factor the fallback uses is the firmware polynomial's own: 35 s^4 - 84 s^5 + 70 s^6 - 20 s^7."""
    s = np.linspace(0.0, 1.0, 10001)
    speed = 140 * s**3 - 420 * s**4 + 420 * s**5 - 140 * s**6
    assert speed.max() == pytest.approx(POLY7_PEAK_SPEED_FACTOR, rel=1e-6)
    assert poly7_duration_s(-2.0, 0.6) == pytest.approx(35 / 16 * 2.0 / 0.6)


@pytest.mark.parametrize("distance_m", [1.0, 2.5, 5.0])
def test_the_real_drone_is_told_to_fly_at_the_simulated_drones_pace(distance_m: float) -> None:
    """The Crazyflie's defaults are the simulator's limits, and its uploaded moves take about as long as the
    simulated drone's go_to over the same hop (which tracks the same profile)."""
    p, dyn = CrazyflieParams(), DEFAULT_PARAMS.dynamics
    assert (p.speed_xy_m_s, p.speed_z_m_s, p.accel_m_s2) == (
        dyn.max_speed_xy_m_s,
        dyn.max_speed_z_m_s,
        dyn.max_accel_m_s2,
    )
    limits = MoveLimits(p.speed_xy_m_s, p.speed_z_m_s, p.accel_m_s2, p.yaw_rate_deg_s, p.min_move_s)
    planned = duration_s(rest_to_rest((1.0, 1.0, 1.0), (1.0 + distance_m, 1.0, 1.0), 0.0, 0.0, limits))
    drone = SimDrone(PadPose(1.0, 1.0, 0.0), seed=1)
    drone.connect()
    drone.take_off(1.0)
    drone.go_to(1.0, 1.0, 1.0)
    flown = drone.go_to(1.0 + distance_m, 1.0, 1.0)
    assert flown.arrived
    assert 0.85 < flown.duration_s / planned < 1.25


@pytest.mark.parametrize("distance_m", [0.4, 3.0])
def test_the_simulated_drone_tracks_the_planned_profile(distance_m: float) -> None:
    """SimDrone.go_to flies the profile a Crazyflie is uploaded: mid-move it is within a few centimetres of the
    reference, and it arrives within a fraction of a second of the planned end (no long settling tail)."""
    dyn = DEFAULT_PARAMS.dynamics
    limits = MoveLimits(dyn.max_speed_xy_m_s, dyn.max_speed_z_m_s, dyn.max_accel_m_s2, dyn.yaw_rate_max_deg_s)
    profile = path_profile((distance_m, 0.0, 0.0, 0.0), limits)
    assert profile is not None
    assert profile.duration_s == pytest.approx(
        duration_s(rest_to_rest((0, 0, 0), (distance_m, 0, 0), 0.0, 0.0, limits))
    )
    drone = SimDrone(PadPose(1.0, 1.0, 0.0), seed=2)
    drone.connect()
    drone.take_off(1.0)
    drone.go_to(1.0, 1.0, 1.0)
    drone.hover(1.0)
    t0, x0 = drone.clock.now_s(), drone.pose().x_m
    errors = []
    flown = drone.go_to(x0 + distance_m, 1.0, 1.0)
    assert flown.arrived
    assert -0.3 < flown.duration_s - profile.duration_s < 0.3
    for t, x, _, _ in drone.path_true:
        if t0 < t < t0 + profile.duration_s:
            errors.append(abs(x - (x0 + distance_m * profile.at(t - t0)[0])))
    assert errors and max(errors) < 0.08


@pytest.mark.parametrize("delta", [(3.0, 1.0, 0.2), (0.1, 0.0, 0.0), (0.0, 0.0, 0.5)])
def test_the_profile_is_the_uploaded_pieces(delta: tuple[float, float, float]) -> None:
    """PathProfile.at (what the simulator tracks) gives the same position, speed and acceleration as the
    polynomial pieces (what a Crazyflie is uploaded), on every piece."""
    limits = MoveLimits(0.6, 0.4, 1.5, 90.0)
    pieces = rest_to_rest((0.0, 0.0, 0.0), delta, 0.0, 0.0, limits)
    profile = path_profile((*delta, 0.0), limits)
    assert profile is not None and profile.duration_s == pytest.approx(duration_s(pieces))
    axis = int(np.argmax(np.abs(delta)))
    for t in np.linspace(0.0, profile.duration_s, 41):
        s, ds, dds = profile.at(float(t))
        for derivative, value in enumerate((s, ds, dds)):
            assert evaluate(pieces, float(t), derivative)[axis] == pytest.approx(
                delta[axis] * value, abs=1e-6
            )
    assert profile.at(-1.0) == (0.0, 0.0, 0.0) and profile.at(profile.duration_s + 1.0) == (1.0, 0.0, 0.0)
    assert path_profile((0.0, 0.0, 0.0, 0.0), limits) is None
