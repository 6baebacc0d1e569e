"""The soccer world's formulas against hand-computed values, and invariants."""

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from intertask.sim import SERVER_9, SERVER_19, make_world, server_params
from intertask.sim.rcss import physics as ph

QUIET9 = SERVER_9._replace(ball_rand=0.0, player_rand=0.0)
QUIET19 = SERVER_19._replace(ball_rand=0.0, player_rand=0.0, kick_rand=0.0)


def one_world(p, n_players=1, seed=0):
    return make_world(p, 1, n_players, seed=seed)


def test_parameter_sets_hold_the_server_values():
    assert SERVER_9.ball_speed_max == 2.7 and SERVER_19.ball_speed_max == 3.0
    assert SERVER_9.player_speed_max == 1.2 and SERVER_19.player_speed_max == 1.05
    assert SERVER_9.kick_rand == 0.0 and SERVER_19.kick_rand == 0.1
    assert SERVER_9.min_dash_power == -100.0 and SERVER_19.min_dash_power == 0.0
    assert SERVER_9.kickable_area == pytest.approx(1.085)
    assert server_params(19) is SERVER_19
    with pytest.raises(ValueError, match="unknown server parameter set 12"):
        server_params(12)


def test_params_are_frozen():
    with pytest.raises(AttributeError):
        SERVER_9.ball_decay = 0.5


def test_ball_decay_over_n_cycles():
    w = one_world(QUIET9)
    w.ball_vel[0] = [2.0, 0.0]
    for _ in range(10):
        ph.move_objects(QUIET9, w, 0)
    # position: 2 (1 + 0.94 + ... + 0.94^9) = 2 (1 - 0.94^10) / 0.06
    assert w.ball_pos[0, 0] == pytest.approx(2.0 * (1 - 0.94**10) / 0.06)
    assert w.ball_vel[0, 0] == pytest.approx(2.0 * 0.94**10)
    assert w.ball_pos[0, 1] == 0.0


def test_kick_effective_power_with_distance_and_angle_penalty():
    p = QUIET9
    w = one_world(p)
    # ball 0.8 m from the centre, 90 degrees to the left of the body (body = 0)
    w.ball_pos[0] = [0.0, 0.8]
    assert ph.kick(p, w, 0, 0, 100.0, 0.0)
    dist_ball = 0.8 - 0.3 - 0.085
    eff = 100 * 0.027 * (1 - 0.25 * 90 / 180 - 0.25 * dist_ball / 0.7)
    assert w.ball_acc[0, 0] == pytest.approx(eff)
    assert w.ball_acc[0, 1] == pytest.approx(0.0, abs=1e-12)
    ph.move_objects(p, w, 0)
    assert w.ball_vel[0, 0] == pytest.approx(eff * 0.94)


def test_kick_direction_is_relative_to_the_body_and_power_is_clipped():
    p = QUIET9
    w = one_world(p)
    w.body[0, 0] = 90.0
    w.ball_pos[0] = [0.0, 0.5]  # straight ahead of the body
    ph.kick(p, w, 0, 0, 250.0, -90.0)  # power clipped to 100; global direction 0 degrees
    eff = 100 * 0.027 * (1 - 0.25 * (0.5 - 0.385) / 0.7)
    assert w.ball_acc[0, 0] == pytest.approx(eff)
    assert w.ball_acc[0, 1] == pytest.approx(0.0, abs=1e-12)


def test_kickable_radius_is_1_085():
    p = QUIET9
    w = one_world(p)
    w.ball_pos[0] = [1.084, 0.0]
    assert ph.kick(p, w, 0, 0, 50.0, 0.0)
    w.ball_acc[0] = 0.0
    w.ball_pos[0] = [1.086, 0.0]
    assert not ph.kick(p, w, 0, 0, 50.0, 0.0)
    assert np.all(w.ball_acc[0] == 0.0)


def test_ball_acceleration_and_speed_caps():
    p = QUIET9
    w = one_world(p)
    w.ball_pos[0] = [0.4, 0.0]
    w.ball_vel[0] = [2.0, 0.0]
    ph.kick(p, w, 0, 0, 100.0, 0.0)
    ph.kick(p, w, 0, 0, 100.0, 0.0)  # two kicks add up, then the accel cap applies
    ph.move_objects(p, w, 0)
    # speed after the accel: min(2 + 2.7, 2.7) = 2.7 (v9 cap), then decay
    assert np.hypot(*w.ball_vel[0]) == pytest.approx(2.7 * 0.94)
    w19 = one_world(QUIET19)
    w19.ball_pos[0] = [0.4, 0.0]
    w19.ball_vel[0] = [2.0, 0.0]
    ph.kick(QUIET19, w19, 0, 0, 100.0, 0.0)
    ph.move_objects(QUIET19, w19, 0)
    assert np.hypot(*w19.ball_vel[0]) == pytest.approx(3.0 * 0.94)


def test_dash_terminal_speed():
    p = QUIET9._replace(stamina_inc_max=3500.0)
    w = one_world(p)
    for _ in range(60):
        ph.dash(p, w, 0, 0, 100.0, 0.0)
        ph.move_objects(p, w, 0)
        ph.update_stamina(p, w, 0, 0)
    # v_{t+1} = 0.4 (v_t + 0.6): before decay the speed tends to 0.6 / (1 - 0.4) = 1.0
    assert w.vel[0, 0, 0] / 0.4 == pytest.approx(1.0)
    assert w.vel[0, 0, 1] == 0.0


def test_backward_dash_old_server_and_clipped_on_19():
    w = one_world(QUIET9)
    ph.dash(QUIET9, w, 0, 0, -100.0, 0.0)
    assert w.acc[0, 0, 0] == pytest.approx(-0.6)
    assert w.stamina[0, 0] == pytest.approx(4000 - 200)  # backward costs twice the power
    w = one_world(QUIET19)
    ph.dash(QUIET19, w, 0, 0, -100.0, 0.0)  # min_dash_power 0 since 17.0
    assert np.all(w.acc[0, 0] == 0.0)
    ph.dash(QUIET19, w, 0, 0, 100.0, 180.0)  # backwards now needs a direction: back_dash_rate 0.7
    assert w.acc[0, 0, 0] == pytest.approx(-0.6 * 0.7)
    w = one_world(QUIET19)
    ph.dash(QUIET19, w, 0, 0, 100.0, 90.0)  # side dash: side_dash_rate 0.4
    assert w.acc[0, 0, 1] == pytest.approx(0.6 * 0.4)
    assert w.acc[0, 0, 0] == pytest.approx(0.0, abs=1e-12)


def test_player_speed_cap():
    p = QUIET9._replace(player_accel_max=5.0, dash_power_rate=0.05)
    w = one_world(p)
    ph.dash(p, w, 0, 0, 100.0, 0.0)
    ph.move_objects(p, w, 0)
    assert w.pos[0, 0, 0] == pytest.approx(1.2)  # accel 5 capped by speed 1.2


def test_turn_is_reduced_by_inertia():
    p = QUIET9
    w = one_world(p)
    w.vel[0, 0] = [0.5, 0.0]
    ph.turn(p, w, 0, 0, 90.0)
    assert w.body[0, 0] == pytest.approx(90.0 / (1 + 5.0 * 0.5))
    w.vel[0, 0] = [0.0, 0.0]
    w.body[0, 0] = 170.0
    ph.turn(p, w, 0, 0, 30.0)  # wraps into (-180, 180]
    assert w.body[0, 0] == pytest.approx(-160.0)


def test_turn_noise_bounds():
    p = SERVER_9
    w = one_world(p)
    for _ in range(200):
        w.body[0, 0] = 0.0
        ph.turn(p, w, 0, 0, 100.0)
        assert 90.0 - 1e-9 <= w.body[0, 0] <= 110.0 + 1e-9


def test_collision_pushes_apart_and_reverses_velocity():
    p = QUIET9
    w = one_world(p, n_players=2)
    w.pos[0, 0] = [0.0, 0.0]
    w.pos[0, 1] = [0.4, 0.0]
    w.vel[0, 0] = [0.3, 0.0]
    w.vel[0, 1] = [-0.2, 0.0]
    w.ball_pos[0] = [10.0, 10.0]
    ph.collisions(p, w, 0)
    assert w.pos[0, 1, 0] - w.pos[0, 0, 0] == pytest.approx(0.6, abs=1e-6)
    assert 0.5 * (w.pos[0, 0, 0] + w.pos[0, 1, 0]) == pytest.approx(0.2)  # symmetric about the midpoint
    assert w.vel[0, 0, 0] == pytest.approx(-0.03)
    assert w.vel[0, 1, 0] == pytest.approx(0.02)


def test_ball_player_collision_threshold_is_0_385():
    p = QUIET9
    w = one_world(p)
    w.ball_pos[0] = [0.38, 0.0]
    w.ball_vel[0] = [1.0, 0.0]
    ph.collisions(p, w, 0)
    assert w.ball_pos[0, 0] - w.pos[0, 0, 0] == pytest.approx(0.385, abs=1e-6)
    assert w.ball_vel[0, 0] == pytest.approx(-0.1)
    w = one_world(p)
    w.ball_pos[0] = [0.39, 0.0]  # in the kickable area, not colliding
    w.ball_vel[0] = [1.0, 0.0]
    ph.collisions(p, w, 0)
    assert w.ball_pos[0, 0] == 0.39 and w.ball_vel[0, 0] == 1.0


def test_stamina_with_keepaway_setting_is_refilled():
    p = QUIET9._replace(stamina_inc_max=3500.0)
    w = one_world(p)
    ph.dash(p, w, 0, 0, -100.0, 0.0)
    ph.update_stamina(p, w, 0, 0)
    assert w.stamina[0, 0] == p.stamina_max
    assert w.effort[0, 0] == 1.0


def test_stamina_runs_down_without_the_keepaway_setting():
    p = QUIET9
    w = one_world(p)
    for _ in range(10):
        ph.dash(p, w, 0, 0, 100.0, 0.0)
        ph.update_stamina(p, w, 0, 0)
    # each cycle: -100 for the dash, +recovery * stamina_inc_max = +45 (stamina stays above the thresholds)
    assert w.stamina[0, 0] == pytest.approx(4000 - 10 * (100 - 45))
    assert w.effort[0, 0] == 1.0 and w.recovery[0, 0] == 1.0
    for _ in range(50):  # now below recover_dec_thr * stamina_max = 1200 at some point: recovery falls
        ph.dash(p, w, 0, 0, 100.0, 0.0)
        ph.update_stamina(p, w, 0, 0)
    assert w.recovery[0, 0] < 1.0 and w.stamina[0, 0] < 1200.0


@settings(max_examples=60, deadline=None)
@given(
    vx=st.floats(-3, 3),
    vy=st.floats(-3, 3),
    power=st.floats(-100, 100),
    direction=st.floats(-180, 180),
    bx=st.floats(-1.2, 1.2),
    by=st.floats(-1.2, 1.2),
    version=st.sampled_from([9, 19]),
    seed=st.integers(0, 2**32),
)
def test_caps_hold_after_any_kick(vx, vy, power, direction, bx, by, version, seed):
    p = server_params(version)
    w = make_world(p, 1, 1, seed=seed)
    w.ball_pos[0] = [bx, by]
    w.ball_vel[0] = [vx, vy]
    ph.kick(p, w, 0, 0, power, direction)
    # The server's effective power: |power| kick_power_rate (1 - 0.25 dir/180 - 0.25 dist_ball/margin),
    # whose factor exceeds 1 when the ball overlaps the body (dist_ball < 0), plus the v12+ noise
    # of at most kick_rand |power|/maxpower (pos_rate + speed_rate).
    dist_ball = math.hypot(bx, by) - p.player_size - p.ball_size
    pos_rate = 0.5 + 0.25 * (1.0 + dist_ball / p.kickable_margin)
    speed_rate = 0.5 + 0.5 * math.hypot(vx, vy) / (p.ball_speed_max * p.ball_decay)
    most = abs(power) * p.kick_power_rate * (1.0 - 0.25 * dist_ball / p.kickable_margin) + p.kick_rand * abs(power) / p.maxpower * (pos_rate + speed_rate)
    assert np.hypot(*w.ball_acc[0]) <= most * (1 + 1e-9) + 1e-12
    ph.move_objects(p, w, 0)
    # after the cap the speed is at most ball_speed_max; noise adds up to ball_rand of it; then decay
    speed_before_decay = np.hypot(*w.ball_vel[0]) / p.ball_decay
    if np.hypot(vx, vy) > 0 or np.hypot(*w.ball_acc[0]) > 0:
        assert speed_before_decay <= max(p.ball_speed_max, np.hypot(vx, vy)) * (1 + p.ball_rand * math.sqrt(2)) + 1e-9


@settings(max_examples=60, deadline=None)
@given(
    xs=st.lists(st.tuples(st.floats(-2, 2), st.floats(-2, 2)), min_size=2, max_size=6),
    ball=st.tuples(st.floats(-2, 2), st.floats(-2, 2)),
    seed=st.integers(0, 2**32),
)
def test_collisions_never_increase_overlap_and_conserve_the_midpoint_of_a_pair(xs, ball, seed):
    p = SERVER_9
    w = make_world(p, 1, len(xs), seed=seed)
    w.pos[0] = np.array(xs)
    w.ball_pos[0] = ball
    before = w.pos[0].copy()
    ph.collisions(p, w, 0)
    assert np.all(np.isfinite(w.pos[0])) and np.all(np.isfinite(w.ball_pos[0]))
    if len(xs) == 2 and np.hypot(*(before[0] - before[1])) < 0.6 and min(np.hypot(*(before[i] - np.array(ball))) for i in range(2)) > 1.5:
        assert 0.5 * (w.pos[0, 0] + w.pos[0, 1]) == pytest.approx(0.5 * (before[0] + before[1]), abs=1e-6)
        assert np.hypot(*(w.pos[0, 0] - w.pos[0, 1])) >= 0.6 - 1e-6


@settings(max_examples=40, deadline=None)
@given(moment=st.floats(-400, 400), speed=st.floats(0, 1.2), body=st.floats(-180, 180))
def test_turn_keeps_body_angle_normalized(moment, speed, body):
    p = SERVER_9
    w = make_world(p, 1, 1)
    w.vel[0, 0] = [speed, 0.0]
    w.body[0, 0] = body
    ph.turn(p, w, 0, 0, moment)
    assert -180.0 < w.body[0, 0] <= 180.0
    actual = abs(((w.body[0, 0] - body) + 180) % 360 - 180)
    assert actual <= 180.0 * 1.1 / (1 + 5 * speed) + 1e-6


def test_same_seed_same_noise_and_batch_independence():
    p = SERVER_19
    w1 = make_world(p, 1, 1, seed=7, first_world=3)
    wb = make_world(p, 8, 1, seed=7)
    for w, b in ((w1, 0), (wb, 3)):
        w.ball_vel[b] = [1.0, 0.5]
        for _ in range(20):
            ph.move_objects(p, w, b)
    assert np.array_equal(w1.ball_pos[0], wb.ball_pos[3])
    w2 = make_world(p, 1, 1, seed=8, first_world=3)
    w2.ball_vel[0] = [1.0, 0.5]
    for _ in range(20):
        ph.move_objects(p, w2, 0)
    assert not np.array_equal(w1.ball_pos[0], w2.ball_pos[0])
