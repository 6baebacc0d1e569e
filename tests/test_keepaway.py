"""Keepaway N vs M: start positions, referee, state variables, SMDP interface, errors."""

import math

import numpy as np
import pytest

from intertask.envs.keepaway import beliefs, cycle, referee, state
from intertask.envs.keepaway.env import Decision, EpisodeEnd, Keepaway, make_task_config
from intertask.envs.keepaway.evaluate import evaluate
from intertask.envs.keepaway.policies import hand_coded_action
from intertask.players.perception import cycle_letter, fresh_see
from intertask.players.predict import CMD_KICK, kick_speed_to_travel
from intertask.envs.keepaway.variables import action_names, state_variables


@pytest.mark.parametrize("n,m,count", [(2, 1, 7), (3, 2, 13), (4, 3, 19), (5, 4, 25)])
def test_state_variable_count_and_order(n, m, count):
    vs = state_variables(n, m)
    assert len(vs) == count == 4 * n + 2 * m - 3
    assert vs[0].name == "dist(K1,C)"
    assert vs[1].name == "dist(K1,K2)"
    assert vs[n].name == "dist(K1,T1)"
    assert vs[-1].name == f"min_ang(K{n},K1,T)" and vs[-1].unit == "deg"
    assert [v.index for v in vs] == list(range(count))
    assert len(action_names(n)) == n and action_names(n)[0] == "hold"


def test_tile_widths_follow_the_benchmark_integer_division():
    w32 = [v.tile_width for v in state_variables(3, 2)]
    assert w32 == [2, 2, 3, 2, 3, 2, 3, 3, 3, 4, 4, 10, 10]
    w43 = [v.tile_width for v in state_variables(4, 3)]
    assert w43 == [2, 2, 2, 3, 3, 3, 3, 2, 2, 3, 3, 3, 3, 4, 4, 4, 10, 10, 10]
    w54 = [v.tile_width for v in state_variables(5, 4)]
    assert w54 == [2, 2, 2, 2, 3, 3, 3, 3, 3, 2, 2, 2, 3, 3, 3, 3, 3, 4, 4, 4, 4, 10, 10, 10, 10]
    published = {v.tile_width for v in state_variables(4, 3, published=True)}
    assert published == {3.0, 10.0}


@pytest.mark.parametrize("n,m,field", [(3, 2, 20.0), (4, 3, 25.0), (5, 4, 30.0)])
def test_start_positions(n, m, field):
    task = Keepaway(n, m, field=field, n_worlds=20, seed=3)
    S = task.state
    h = field / 2
    assert np.allclose(S.ball_pos, [-h + 4, -h + 4])
    assert np.all(S.ball_vel == 0)
    corners = 0
    centre = 0
    for b in range(20):
        for i in range(n):
            x, y = S.pos[b, i]
            if abs(x) <= 1 and abs(y) <= 1:
                centre += 1
            else:
                assert h - 3 <= abs(x) <= h and h - 3 <= abs(y) <= h
                assert not (x < 0 and y > 0), "the fourth corner belongs to the takers"
                corners += 1
        for j in range(m):
            x, y = S.pos[b, n + j]
            assert -h <= x <= -h + 3 and h - 3 <= y <= h
    assert corners == 20 * min(n, 3)
    assert centre == 20 * max(0, n - 3)


def _place(task, ball, keepers, takers):
    S = task.state
    S.ball_pos[0] = ball
    S.ball_vel[0] = 0
    for i, xy in enumerate(list(keepers) + list(takers)):
        S.pos[0, i] = xy
        S.vel[0, i] = 0


def test_referee_ball_out_ends_the_episode():
    task = Keepaway(3, 2)
    p, cfg, S = task.params, task.config, task.state
    _place(task, (10.0, 0.0), [(5, 5), (-5, -5), (5, -5)], [(-9, 9), (-8, 9)])
    start = S.episode_start[0]
    S.cycle[0] = start + 37
    assert referee.referee(p, cfg, S, 0)
    assert S.last_duration[0] == 37 and S.last_taken[0] == 0
    assert S.episodes[0] == 1 and S.episode_start[0] == start + 37
    assert np.allclose(S.ball_pos[0], [-6, -6])  # field reset at once


@pytest.mark.parametrize("turnover", [4, 5])
def test_referee_turnover_after_the_count_is_declared_one_cycle_late(turnover):
    task = Keepaway(3, 2, turnover=turnover)
    p, cfg, S = task.params, task.config, task.state
    _place(task, (0.0, 0.0), [(5, 5), (-5, -5), (5, -5)], [(0.5, 0.0), (-8, 9)])
    ended_at = None
    for c in range(1, 10):
        S.cycle[0] += 1
        if referee.referee(p, cfg, S, 0):
            ended_at = c
            break
    assert ended_at == turnover + 1  # take_time reaches the count, then the next check ends it
    assert S.last_taken[0] == 1


def test_referee_keeper_possession_resets_take_time_and_no_one_keeps_it():
    task = Keepaway(3, 2)
    p, cfg, S = task.params, task.config, task.state
    _place(task, (0.0, 0.0), [(5, 5), (-5, -5), (5, -5)], [(0.5, 0.0), (-8, 9)])
    for _ in range(3):
        referee.referee(p, cfg, S, 0)
    assert S.take_time[0] == 3
    S.pos[0, 3] = (5.0, 0.0)  # nobody near the ball: take_time is kept
    referee.referee(p, cfg, S, 0)
    assert S.take_time[0] == 3
    S.pos[0, 0] = (0.6, 0.0)  # a keeper has it
    referee.referee(p, cfg, S, 0)
    assert S.take_time[0] == 0


def test_referee_possession_radius_option():
    # a taker 0.9 m from the ball touches it under the kickable area (1.085 m), not under a 0.7 m radius
    for radius, expected in ((None, 1), (0.7, 0)):
        task = Keepaway(3, 2, possession_radius=radius)
        _place(task, (0.0, 0.0), [(5, 5), (-5, -5), (5, -5)], [(0.9, 0.0), (-8, 9)])
        referee.referee(task.params, task.config, task.state, 0)
        assert task.state.take_time[0] == expected
    # naming the kickable area explicitly plays the same episodes as the default
    a = Keepaway(3, 2, policy="hold", seed=4).run_episodes(40)[0]
    b = Keepaway(3, 2, policy="hold", seed=4, possession_radius=1.085).run_episodes(40)[0]
    assert np.array_equal(a, b)


def test_state_variables_of_a_known_position():
    task = Keepaway(3, 2, policy="external", observation="full")
    _place(task, (0.5, 0.0), [(0.0, 0.0), (6.0, 0.0), (0.0, -4.0)], [(3.0, 3.0), (-2.0, 0.0)])
    ev = task.next_event()
    assert isinstance(ev, Decision) and ev.keeper == 0 and ev.reward == -1
    s = ev.state
    # K1 = keeper 1 at the origin (closest to the ball); K2 = (0,-4) (4 m), K3 = (6,0) (6 m)
    # T1 = (-2,0) (2 m), T2 = (3,3) (4.243 m)
    expect = [
        0.0,
        4.0,
        6.0,
        2.0,
        np.hypot(3, 3),
        4.0,
        6.0,
        2.0,
        np.hypot(3, 3),
        min(np.hypot(2, 4), np.hypot(3, 7)),
        min(np.hypot(8, 0), np.hypot(3, 3)),
        min(90.0, 135.0),  # angle at K1 between K2 (down) and T1 (left) / T2 (up-right)
        min(180.0, 45.0),
    ]
    assert s == pytest.approx(expect)


def test_hand_coded_policy_scores():
    # 3v2 layout: [dK1C, dK1K2, dK1K3, dK1T1, dK1T2, dK2C, dK3C, dT1C, dT2C, mdK2, mdK3, maK2, maK3]
    s = np.zeros(13)
    s[3] = 6.0  # nearest taker farther than 5 m: hold
    assert hand_coded_action(s, 3, 2) == 0
    s[3] = 3.0
    s[9], s[10] = 10.0, 12.0  # scores 4d + a: K2 40 + 30 = 70 < 90, K3 48 + 50 = 98 > 90
    s[11], s[12] = 30.0, 50.0
    assert hand_coded_action(s, 3, 2) == 2
    s[12] = 40.0  # K3: 88 < 90: hold
    assert hand_coded_action(s, 3, 2) == 0


def test_pass_speed_geometric_series():
    from intertask.sim import SERVER_9

    # d = 10 m, end speed 1.2: n = rint(ln(10 (1/0.94 - 1)/1.2 + 1) / ln(1/0.94)) = 7
    assert kick_speed_to_travel(SERVER_9, 10.0, 1.2) == pytest.approx(1.2 / 0.94**7)
    assert kick_speed_to_travel(SERVER_9, 20.0, 1.2) == pytest.approx(1.2 / 0.94**12)


def test_smdp_rewards_are_cycles_since_the_keepers_last_action():
    task = Keepaway(3, 2, policy="external", seed=5)
    S = task.state
    rng = np.random.default_rng(0)
    n_dec = 0
    zero_rewards = 0
    ev = task.next_event()
    while n_dec < 400:
        if isinstance(ev, Decision):
            n_dec += 1
            k = ev.keeper
            if ev.reward == -1:
                assert S.t_last_action[0, k] == state.UNKNOWN_TIME
            else:
                # 0 for the second decision of a cycle whose see arrives after its sense_body
                assert ev.reward == ev.cycle - S.t_last_action[0, k] >= 0
                zero_rewards += ev.reward == 0
            ev = task.next_event(action=int(rng.integers(3)))
        else:
            assert isinstance(ev, EpisodeEnd)
            assert ev.duration > 0 and ev.ended in ("out", "taken")
            assert np.all((ev.keeper_rewards == -1) | (ev.keeper_rewards > 0))
            ev = task.next_event()
    assert 0 < zero_rewards < n_dec  # some decisions come twice in a cycle (asynchronous see timing)


def test_action_out_of_range_is_refused_and_nothing_is_lost():
    task = Keepaway(3, 2, policy="external")
    ev = task.next_event()
    assert isinstance(ev, Decision)
    before = task.state.cycle.copy()
    with pytest.raises(ValueError, match=r"action 3 is out of range.*0\.\.2"):
        task.next_event(action=3)
    with pytest.raises(ValueError, match="waiting for an action"):
        task.next_event()
    assert np.array_equal(task.state.cycle, before) and task.state.pending[0] == ev.keeper
    ev2 = task.next_event(action=1)
    assert ev2 is not None


def test_same_seed_same_episodes_single_world_and_batch():
    a = Keepaway(3, 2, policy="random", seed=11).run_episodes(30)[0]
    b = Keepaway(3, 2, policy="random", seed=11).run_episodes(30)[0]
    assert np.array_equal(a, b)
    c = Keepaway(3, 2, policy="random", seed=12).run_episodes(30)[0]
    assert not np.array_equal(a, c)
    batch = Keepaway(3, 2, policy="random", seed=11, n_worlds=4).run_episodes(30)[0]
    assert np.array_equal(batch[0], a[0])
    single3 = Keepaway(3, 2, policy="random", seed=11, first_world=3).run_episodes(30)[0]
    assert np.array_equal(batch[3], single3[0])


def test_evaluate_is_independent_of_the_number_of_workers():
    r1 = evaluate(3, 2, "random", episodes=120, seed=2, workers=1)
    r2 = evaluate(3, 2, "random", episodes=120, seed=2, workers=2)
    assert np.array_equal(r1.durations, r2.durations)
    assert r1.episodes == 120 and 0 <= r1.ended_out <= 1
    assert r1.to_dict()["mean_hold_s"] == pytest.approx(r1.durations.mean() / 10, abs=1e-4)


@pytest.mark.parametrize(
    "kwargs,match",
    [
        (dict(keepers=1, takers=2), "at least 2 keepers"),
        (dict(keepers=3, takers=0), "at least 1 taker"),
        (dict(keepers=3, takers=2, field=6.0), "too small for the start positions"),
        (dict(keepers=3, takers=2, field=200.0), "does not fit on the"),
        (dict(keepers=3, takers=2, turnover=3), "turnover must be 4"),
        (dict(keepers=3, takers=2, server=12), "unknown server parameter set"),
        (dict(keepers=3, takers=2, observation="xray"), "unknown observation mode 'xray'"),
        (dict(keepers=3, takers=2, max_episode_s=-1.0), "max_episode_s must be a positive number"),
        (dict(keepers=3, takers=2, possession_radius=0.0), "possession_radius must be a positive distance"),
    ],
)
def test_bad_task_input(kwargs, match):
    with pytest.raises(ValueError, match=match):
        make_task_config(**kwargs)


def test_bad_policy_and_episode_count():
    with pytest.raises(ValueError, match="unknown keeper policy 'smart'"):
        Keepaway(3, 2, policy="smart")
    with pytest.raises(ValueError, match="positive integer"):
        Keepaway(3, 2).run_episodes(0)
    with pytest.raises(ValueError, match="positive integer"):
        evaluate(3, 2, "hand", episodes=-5)
    with pytest.raises(ValueError, match="unknown keeper policy"):
        evaluate(3, 2, "external", episodes=5)


def test_cli_errors_are_one_line(capsys):
    from intertask.cli import main

    with pytest.raises(SystemExit) as exc:  # refused by the flag's own type, before any work
        main(["keepaway", "eval", "--keepers", "1"])
    assert exc.value.code == 2
    err = capsys.readouterr().err
    assert "--keepers must be at least 2" in err and "Traceback" not in err
    with pytest.raises(SystemExit):
        main(["keepaway", "eval", "--episodes", "0"])
    assert "--episodes must be at least 1" in capsys.readouterr().err


def test_cli_eval_json(capsys):
    import json

    from intertask.cli import main

    assert main(["keepaway", "eval", "--policy", "random", "--episodes", "20", "--json"]) == 0
    d = json.loads(capsys.readouterr().out)
    for key in ("mean_hold_s", "std_hold_s", "episodes", "ended_out", "ended_taken", "sim_hours", "wall_s"):
        assert key in d
    assert d["episodes"] == 20 and d["ended_out"] + d["ended_taken"] == pytest.approx(1.0)


def test_observed_distance_is_the_servers_double_quantization():
    from intertask.players.perception import observed_distance

    # exp(Q(ln 10, 0.1)) = exp(2.3) = 9.974 -> 10.0; exp(Q(ln 20, 0.1)) = exp(3.0) = 20.09 -> 20.1
    assert observed_distance(10.0, 0.1) == pytest.approx(10.0)
    assert observed_distance(20.0, 0.1) == pytest.approx(20.1)
    # near the kicker: true [1.051, 1.162) reads 1.1, so a ball at 1.06 m looks out of reach
    assert observed_distance(1.06, 0.1) == pytest.approx(1.1)
    assert observed_distance(1.0, 0.1) == pytest.approx(1.0)


def test_noisy_mode_sees_two_cycles_in_three_and_predicts_between():
    task = Keepaway(3, 2, policy="hand", observation="noisy", seed=4)
    S = task.state
    P = 5
    sees = []
    errors = []
    for _ in range(60):
        cycle.advance(task.params, task.config, S, 0, 0, 1)
        cycle._begin_cycle(task.params, task.config, S, 0)  # what the players believe this cycle
        sees.append(bool(fresh_see(S, 0, 0)))
        # keeper 0's estimate of taker 1 vs the truth (not in a new episode's first cycle: the
        # referee's reset makes every estimate unknown until a see, and the players search)
        if S.episode_start[0] != S.cycle[0]:
            errors.append(np.hypot(*(S.bel_pos[0 * P + 0, 3] - S.pos[0, 3])))
    assert sum(sees) == 40  # exactly two of every three cycles
    assert 0 < max(errors) < 3.0  # quantized, never exact, never far off
    assert S.bel_ls_age[0, 3] in (0, 1)


def test_noisy_mode_is_deterministic_and_close_to_the_real_server_for_always_hold():
    a, ea = Keepaway(3, 2, policy="hold", server=19, seed=9, n_worlds=2).run_episodes(150)
    b, eb = Keepaway(3, 2, policy="hold", server=19, seed=9, n_worlds=2).run_episodes(150)
    assert np.array_equal(a, b) and np.array_equal(ea, eb)
    # rcssserver 19 + the benchmark players: median 2.6 s; a loose band, the fidelity benchmark checks 10 %.
    # (The median, because a rare frozen episode ends at the 600 s guard.)
    assert 2.0 < np.median(a) / 10 < 3.5
    assert np.mean(ea == 2) < 0.02


def test_episode_limit_guard_ends_and_counts_a_frozen_episode():
    # always-hold in full state freezes the takers (see env docstring): the guard ends it
    task = Keepaway(3, 2, policy="hold", observation="full", max_episode_s=30.0, seed=1)
    d, ended = task.run_episodes(3)
    assert d.max() <= 300
    assert set(np.unique(ended)) <= {0, 1, 2}
    assert (ended == 2).sum() >= 1 and np.all(d[ended == 2] == 300)


def test_finished_episode_statistics_leave_out_the_guards_episodes():
    # A guard shorter than many always-hold episodes (median ~2.6 s) stops some and lets others
    # finish; the real server's .kwy logs list only finished ones, so the comparison figures must too.
    from intertask.envs.keepaway.evaluate import EvalResult

    task = Keepaway(3, 2, policy="hold", server=19, max_episode_s=3.0, seed=1)
    d, ended = task.run_episodes(40)
    d, ended = d[0], ended[0]
    assert (ended == 2).any() and (ended != 2).any()
    r = EvalResult(3, 2, "hold", 20.0, 20.0, 19, 1, d, ended, wall_s=1.0, sim_cycles=int(d.sum()), extra={"max_episode_s": 3.0})
    done = ended != 2
    assert np.array_equal(r.finished, done)
    assert r.mean_finished_hold_s == pytest.approx(d[done].mean() / 10)
    assert r.mean_finished_hold_s < r.mean_hold_s  # the guard's 3 s episodes are longer than any finished one
    assert r.ended_out_of_finished == pytest.approx(np.mean(ended[done] == 0))
    row = r.to_dict()
    assert r.n_limit == row["n_limit"] == int((~done).sum()) and row["mean_hold_finished_s"] == pytest.approx(r.mean_finished_hold_s, abs=1e-4)
    assert f"{int(done.sum())} episodes ended by the rules" in r.summary()


@pytest.mark.parametrize("server", [9, 19])
def test_reach_bound_covers_every_simulated_run(server):
    # The interception search skips runs that reach_bound proves hopeless, so it must bound
    # the players' motion model from above for any start and target, or episodes would change.
    from intertask.envs.keepaway.env import keepaway_server_params
    from intertask.players.predict import move_step, player_model
    from intertask.players.skills import reach_bound

    pm = player_model(keepaway_server_params(server))
    rng = np.random.default_rng(server)
    tightest = np.inf
    for _ in range(400):
        px, py = rng.uniform(-10, 10, 2)
        speed = rng.uniform(0.0, pm.player_speed_max)
        heading = rng.uniform(-np.pi, np.pi)
        vx, vy = speed * np.cos(heading), speed * np.sin(heading)
        body = rng.uniform(-180.0, 180.0)
        tx, ty = rng.uniform(-25, 25, 2)
        k = int(rng.integers(1, 26))
        sx, sy, svx, svy, sb = px, py, vx, vy, body
        c, s = np.cos(np.radians(body)), np.sin(np.radians(body))
        for i in range(k):
            sx, sy, svx, svy, sb, c, s = move_step(pm, tx, ty, k - i, 2.5, sx, sy, svx, svy, sb, c, s)
            moved = np.hypot(sx - px, sy - py)
            bound = reach_bound(pm, i + 1, speed)
            assert moved <= bound + 1e-12, (i + 1, moved, bound)
            tightest = min(tightest, bound - moved)
        assert reach_bound(pm, k, speed) <= k * pm.player_speed_max + 1e-12  # never looser than the old one
    assert tightest < 0.05  # and not vacuous: some full-speed straight runs come close to it


def _beliefs(S):
    from intertask.players.predict import View

    return View(S.bel_ball_pos, S.bel_ball_vel, S.bel_pos, S.bel_vel, S.bel_body, S.bel_ls_pos, S.bel_ls_vel, S.bel_ls_body, S.bel_ls_age, S.bel_ls_pos_age)


def test_a_pass_kick_is_announced_and_a_hold_kick_is_not():
    from intertask.players.perception import pass_message

    task = Keepaway(3, 2, server=9, observation="noisy", seed=1)
    S = task.state
    Bel = _beliefs(S)
    r = 0  # keeper 0's own picture in world 0
    S.bel_pos[r, 0] = (0.0, 0.0)
    S.bel_vel[r, 0] = (0.0, 0.0)
    S.bel_body[r, 0] = 0.0
    S.bel_ball_pos[r] = (0.5, 0.0)
    S.bel_ball_vel[r] = (0.0, 0.0)
    # full power straight ahead: eff = 100 * 0.027 * (1 - 0.25 * (0.5 - 0.385) / 0.7) = 2.589 m/cycle, ball at 3.089 m
    is_pass, x, y, vx, vy = pass_message(task.params, Bel, r, 0, 100.0, 0.0)
    assert is_pass and x == pytest.approx(0.5 + 2.589, abs=1e-3) and y == pytest.approx(0.0)
    assert vx == pytest.approx(2.589 * 0.94, abs=1e-3)
    # a touch that leaves the ball within kickable distance + 0.2 m (1.285 m) is not a pass
    is_pass, *_ = pass_message(task.params, Bel, r, 0, 20.0, 0.0)
    assert not is_pass


def test_an_announced_pass_is_heard_as_the_say_message_codes_it():
    """SayMsgDataTypes.h: 73 characters per number, truncated, read back as the step's lower edge."""
    from intertask.players.perception import SAY_VEL, SAY_X, SAY_Y, say_decode

    # x = 2.0: (55 / 106) * 73 = 37.88 -> 37 -> 37 / 73 * 106 - 53 = 0.726
    assert say_decode(2.0, *SAY_X) == pytest.approx(0.72603, abs=1e-4)
    # y = 1.0: (35 / 68) * 73 = 37.57 -> 37 -> 37 / 73 * 68 - 34 = 0.466
    assert say_decode(1.0, *SAY_Y) == pytest.approx(0.46575, abs=1e-4)
    # vx = 1.5: (4.2 / 5.4) * 73 = 56.78 -> 56 -> 1.4425; vy = 0.3 -> 40 -> 0.2589
    assert say_decode(1.5, *SAY_VEL) == pytest.approx(1.44247, abs=1e-4)
    assert say_decode(0.3, *SAY_VEL) == pytest.approx(0.25890, abs=1e-4)
    # out of range: clamped to the first and last character (ball_speed_max 3.0 > 2.7)
    assert say_decode(3.0, *SAY_VEL) == pytest.approx(72 / 73 * 5.4 - 2.7, abs=1e-5)
    assert say_decode(-60.0, *SAY_X) == pytest.approx(-53.0)
    # what a running noisy world stores for its listeners lies on that grid
    task = Keepaway(3, 2, server=19, policy="random", observation="noisy", seed=3)
    S = task.state
    seen = 0
    for _ in range(400):
        cycle.run_cycles(task.params, task.config, S, 1)
        for k in range(3):
            if S.said_pass[0, k] and S.said_cycle[0, k] == S.cycle[0] - 1:
                x, y, vx, vy = S.said_ball[0, k]
                for v, (lo, span) in ((x, SAY_X), (y, SAY_Y), (vx, SAY_VEL), (vy, SAY_VEL)):
                    step = (v - lo) / span * 73
                    assert abs(step - round(step)) < 1e-4
                seen += 1
    assert seen > 5


def test_a_keeper_goes_on_with_its_fastest_teammate_until_a_see_a_heard_ball_or_its_own_kick():
    """UvA's getFastestInSetTo answers from a feature stamped with the last see and heard times
    (isFeatureRelevant): without a see -- cycle C of an asynchronous run -- the keeper keeps last
    cycle's answer, unless it heard a ball or its own kick was performed."""
    task = Keepaway(3, 2, server=19, policy="hand", observation="noisy", seed=4)
    S, p, cfg = task.state, task.params, task.config
    kept = renewed = 0
    for _ in range(3000):
        letter = cycle_letter(S, 0)
        now = int(S.cycle[0])
        heard_possible = any(S.said_pass[0, j] and S.said_cycle[0, j] == now - 1 for j in range(3))
        planted = -1
        for k in range(3):
            if S.fastest_mate[0, k] >= 0:
                planted = k
                S.fastest_mate[0, k] = (S.fastest_mate[0, k] + 1) % 3  # an answer a fresh search may not give
                break
        if planted < 0:
            cycle.run_cycles(p, cfg, S, 1)
            continue
        value = int(S.fastest_mate[0, planted])
        ended = cycle.run_cycles(p, cfg, S, 1)
        after = int(S.fastest_mate[0, planted])
        kicked = S.last_kind[0, planted] == CMD_KICK
        if letter == 2 and not heard_possible and not ended and not kicked:
            assert after == value  # kept: nothing made it stale
            kept += 1
        elif letter != 2 and not ended:
            renewed += after != value  # a see: recomputed, or left to recompute
    assert kept > 50 and renewed > 50
    # synchronous, phase 1: the see of B arrives after B's think; keeper() runs on it, and its
    # answer (on B's picture) is what C, without a see, goes on with
    from intertask.players.interception import NOT_COMPUTED, fastest_teammate
    from intertask.players.predict import player_model

    synch = Keepaway(3, 2, server=19, policy="hand", observation="noisy", seed=4, synch_mode=True)
    S, p, cfg = synch.state, synch.params, synch.config
    S.see_phase[0, :] = 1
    checked = 0
    for _ in range(1500):
        letter = cycle_letter(S, 0)
        if cycle.run_cycles(p, cfg, S, 1) or letter != 1:
            continue
        for k in range(3):
            if S.fastest_mate[0, k] >= -1:  # computed on the late see (not kicked this cycle)
                cache = np.full_like(S.cyc_cache, NOT_COMPUTED)
                assert S.fastest_mate[0, k] == fastest_teammate(player_model(p), state.belief_view(S), k, k, 3, 5, cache)
                checked += 1
    assert checked > 100
    # the full-state mode sees every cycle: nothing is kept
    full = Keepaway(3, 2, server=19, policy="hand", observation="full", seed=4)
    cycle.run_cycles(full.params, full.config, full.state, 300)
    assert (full.state.fastest_mate == state.FASTEST_TO_RECOMPUTE).all()


@pytest.mark.parametrize("case", ["heard", "ball_near", "same_velocity", "old_message", "own_message"])
def test_a_teammate_without_a_see_takes_an_announced_pass(case):
    # 2 keepers: each hears its only teammate, so the draw cannot hide the message
    task = Keepaway(2, 1, server=9, observation="noisy", seed=1)
    S = task.state
    P = 3
    sender = 0
    listener = sender if case == "own_message" else 1  # a keeper does not take its own announcement
    r = 0 * P + listener
    now = int(S.cycle[0])
    S.said_cycle[0, sender] = now - 2 if case == "old_message" else now - 1
    S.said_pass[0, sender] = 1
    S.said_ball[0, sender] = (2.0, 1.0, 1.5, 0.3)
    S.bel_pos[r, listener] = (-6.0, 0.0)
    S.bel_ball_pos[r] = (-4.0, 0.0) if case == "ball_near" else (1.0, 1.0)
    S.bel_ball_vel[r] = (1.4, 0.3) if case == "same_velocity" else (0.0, 0.0)
    before = (S.bel_ball_pos[r].copy(), S.bel_ball_vel[r].copy())
    S.fastest_mate[0, listener] = 0
    beliefs.hear_pass(task.config, S, _beliefs(S), 0, listener)
    if case == "heard":
        assert np.allclose(S.bel_ball_pos[r], (2.0, 1.0)) and np.allclose(S.bel_ball_vel[r], (1.5, 0.3))
        assert S.fastest_mate[0, listener] == state.FASTEST_TO_RECOMPUTE  # heard information: features stale
    else:
        assert np.array_equal(S.bel_ball_pos[r], before[0]) and np.array_equal(S.bel_ball_vel[r], before[1])
        assert S.fastest_mate[0, listener] == 0


@pytest.mark.parametrize("keepers,takers", [(3, 2), (4, 3)])
def test_synchronous_see_phases_follow_keepaway_sh_launch(keepers, takers):
    """A synchronous run reads each (init) at a think (80, 180 or 280 ms of the 300-ms see
    pattern), which fixes the player's see phase: 2, 4 or 3 (phase 1 cannot arise).  keepaway.sh
    launches the keepers together and the takers 2 s -- 40 pre-game thinks -- later, so every
    world has one phase for its keepers and, for its takers, the phase of the think one on in
    the pattern; each world draws the keepers' think from its own seed.  Asynchronous runs keep
    phase 4 for everyone."""
    from intertask.players.perception import INIT_THINK_PHASE

    task = Keepaway(keepers, takers, server=19, policy="hand", observation="noisy", n_worlds=300, seed=5, synch_mode=True)
    phases = task.state.see_phase
    assert phases.shape == (300, keepers + takers)
    pairs = {}
    for row in phases:
        assert len(set(row[:keepers])) == 1 and len(set(row[keepers:])) == 1, row  # one phase per team
        pair = (int(row[0]), int(row[keepers]))
        pairs[pair] = pairs.get(pair, 0) + 1
    assert INIT_THINK_PHASE == (2, 4, 3)
    assert set(pairs) == {(2, 4), (4, 3), (3, 2)}  # keepers at the think of A, B, C; takers one think of the pattern later
    assert all(70 <= n <= 130 for n in pairs.values()), pairs  # the keepers' think uniform over A, B, C (100 each)
    again = Keepaway(keepers, takers, server=19, policy="hand", observation="noisy", n_worlds=300, seed=5, synch_mode=True)
    assert np.array_equal(again.state.see_phase, phases)  # same seed, same launch
    other = Keepaway(keepers, takers, server=19, policy="hand", observation="noisy", n_worlds=300, seed=6, synch_mode=True)
    assert not np.array_equal(other.state.see_phase, phases)
    asynchronous = Keepaway(keepers, takers, server=19, policy="hand", observation="noisy", n_worlds=4, seed=5)
    assert (asynchronous.state.see_phase == 4).all()


def test_a_see_after_the_think_brings_a_decision_whose_command_is_not_sent():
    """Synchronous noisy runs: a phase-1 keeper's see of cycle B arrives after B's think; the
    UvA client decides on it (an SMDP step, reward 0 after B's own decision) but cannot send
    it, and a pass chosen there is followed through in the next cycle without asking."""
    task = Keepaway(3, 2, server=19, policy="external", seed=2, observation="noisy", synch_mode=True)
    S = task.state
    S.see_phase[0, :] = 1  # every player in phase 1: sees in A, and B's see only after B's think
    rng = np.random.default_rng(1)
    late, followed, held = [], 0, 0
    asked = set()  # (keeper, cycle) of every decision asked for
    ev = task.next_event()
    while len(late) < 150:
        if isinstance(ev, Decision):
            asked.add((ev.keeper, ev.cycle))
            action = int(rng.integers(3))
            if S.pre_see[0]:
                assert cycle_letter(S, 0) == 1  # only in cycle B
                assert ev.reward >= 0
                late.append((ev.keeper, ev.cycle, action))
            ev = task.next_event(action=action)
        else:
            ev = task.next_event()
    for k, when, action in late[:-1]:
        if action > 0:
            followed += 1
            assert (k, when + 1) not in asked  # the next cycle follows this pass through
        else:
            held += (k, when + 1) in asked
    assert followed > 20 and held > 0


def _collision_setup(sense_v, prev_v, last_kind=0, ball=(0.6, 0.0), other=(5.0, 5.0)):
    """Keeper 0 of a 3v2 noisy task at the origin, body 0: its last velocity estimate, the
    velocity sense_body will report (the true one), the ball estimate after its roll."""
    from intertask.players.perception import senses_of
    from intertask.players.predict import player_model

    task = Keepaway(3, 2, server=9, observation="noisy", seed=1)
    S = task.state
    r, i = 0, 0
    S.bel_pos[r, :] = other  # every other player
    S.bel_pos[r, i] = (0.0, 0.0)
    S.bel_vel[r, i] = prev_v
    S.bel_body[r, i] = 0.0
    S.pos[0, i] = (0.0, 0.0)
    S.vel[0, i] = sense_v
    S.body[0, i] = 0.0
    S.last_kind[0, i] = last_kind
    return player_model(task.params), senses_of(S), _beliefs(S), ball


def _collide(pm, E, Bel, ball, bvel=(0.5, 0.0)):
    from intertask.players.perception import _agent_and_ball_after_sense, _own_velocity

    ovx, ovy = _own_velocity(E, 0, 0, 0.0)
    return _agent_and_ball_after_sense(pm, E, Bel, 0, 0, 0, 5, ball[0], ball[1], bvel[0], bvel[1], ovx, ovy)


def test_the_client_infers_a_collision_with_the_ball_from_its_sense_body_velocity():
    # expected to move on at 0.3 m/cycle (last command a kick: no predicted move), sense_body says 0
    pm, E, Bel, ball = _collision_setup(sense_v=(0.0, 0.0), prev_v=(0.3, 0.0))
    collided, x, y, bx, by, bvx, bvy = _collide(pm, E, Bel, ball)
    assert collided and (x, y) == (0.0, 0.0)
    assert (bx, by) == pytest.approx((0.2, 0.0)) and (bvx, bvy) == pytest.approx((-0.05, 0.0))  # 0.2 m on the ball's side, v * -0.1
    # the velocity came back reversed and small (0.05 against an expected 0.3): a collision too
    pm, E, Bel, ball = _collision_setup(sense_v=(-0.05, 0.0), prev_v=(0.3, 0.0), ball=(1.4, 0.0))
    assert _collide(pm, E, Bel, ball)[0]
    # a player nearer than the ball: it was that player, and the ball estimate stays
    pm, E, Bel, ball = _collision_setup(sense_v=(0.0, 0.0), prev_v=(0.3, 0.0), other=(0.5, 0.0))
    collided, x, y, bx, by, bvx, bvy = _collide(pm, E, Bel, ball)
    assert collided and (bx, by, bvx, bvy) == (0.6, 0.0, 0.5, 0.0)


def test_without_a_collision_the_own_position_moves_by_the_sensed_velocity():
    # sense_body reports 0.2 m/cycle straight ahead: last cycle's move was 0.2 / player_decay = 0.5 m
    pm, E, Bel, ball = _collision_setup(sense_v=(0.2, 0.0), prev_v=(0.2, 0.0), ball=(3.0, 0.0))
    collided, x, y, bx, by, bvx, bvy = _collide(pm, E, Bel, ball)
    assert not collided and (x, y) == pytest.approx((0.5, 0.0)) and (bx, by, bvx, bvy) == (3.0, 0.0, 0.5, 0.0)
    # the same velocity with the ball 0.6 m away and no change: still no collision
    pm, E, Bel, ball = _collision_setup(sense_v=(0.2, 0.0), prev_v=(0.2, 0.0))
    assert not _collide(pm, E, Bel, ball)[0]


def test_a_kick_the_server_did_not_perform_is_left_out_and_can_hold_the_next_command_back():
    from intertask.players.predict import CMD_DASH, CMD_KICK, CMD_NONE

    task = Keepaway(3, 2, server=9, observation="noisy", seed=1)
    p, cfg, S = task.params, task.config, task.state
    S.pos[0, 0] = S.ball_pos[0] + (3.0, 0.0)  # far out of reach
    S.cmd_kind[0, 0], S.cmd_v1[0, 0], S.cmd_v2[0, 0] = CMD_KICK, 100.0, 0.0
    ball_before = S.ball_vel[0].copy()
    S.fastest_mate[0, 0] = 1
    cycle._finish_cycle(p, cfg, S, 0)
    assert S.kick_failed[0, 0] == 1 and S.last_kind[0, 0] == CMD_NONE  # not in the client's ball prediction
    assert S.fastest_mate[0, 0] == 1  # sense_body's kick count did not move: UvA's features stay
    assert np.allclose(S.ball_vel[0], ball_before * p.ball_decay)
    # after a sense update that inferred a collision the client sends nothing (its dash is lost)
    S.hold_back[0, 0] = 1
    S.vel[0, 0] = (0.0, 0.0)
    S.cmd_kind[0, 0], S.cmd_v1[0, 0] = CMD_DASH, 100.0
    cycle._finish_cycle(p, cfg, S, 0)
    assert S.last_kind[0, 0] == CMD_NONE and np.allclose(S.vel[0, 0], 0.0) and S.hold_back[0, 0] == 0 and S.kick_failed[0, 0] == 0
    # a kick the server performs makes the keeper's fastest-teammate answer stale
    S.pos[0, 0] = S.ball_pos[0] + (0.5, 0.0)
    S.fastest_mate[0, 0] = 1
    S.cmd_kind[0, 0], S.cmd_v1[0, 0], S.cmd_v2[0, 0] = CMD_KICK, 50.0, 180.0
    cycle._finish_cycle(p, cfg, S, 0)
    assert S.last_kind[0, 0] == CMD_KICK and S.fastest_mate[0, 0] == state.FASTEST_TO_RECOMPUTE


def test_decay_power_tables_hold_the_compiled_power_bit_for_bit():
    """The planners look ``decay ** n`` up in a table; it must be the compiled power exactly,
    for the decays of both parameter sets, and fall back to it for anything else."""
    from numba import njit

    from intertask.players.predict import BALL_DECAY_POW, PLAYER_DECAY_POW, POWER_TABLE_N, ball_pred, decay_power
    from intertask.sim.rcss.params import server_params

    @njit
    def compiled_power(base, n):
        return base ** n

    @njit
    def ball_pred_with_power(decay, bx, by, vx, vy, n):  # ball_pred as it was, with the power inline
        speed = math.sqrt(vx * vx + vy * vy)
        dn = decay ** n
        d = speed * (1.0 - dn) / (1.0 - decay)
        return bx + d * vx / speed, by + d * vy / speed, vx * dn, vy * dn

    for server in (9, 19):
        p = server_params(server)
        for table, decay in ((BALL_DECAY_POW, p.ball_decay), (PLAYER_DECAY_POW, p.player_decay)):
            assert table[1] == decay  # the table is the one built for this parameter set's decay
            for n in range(-2, POWER_TABLE_N + 5):  # inside the table, and both fallbacks
                assert decay_power(table, decay, n) == compiled_power(decay, n)
        for n in (0, 1, 7, 30, 63, 64, 101):
            assert ball_pred(p, 1.5, -2.0, 1.7, -0.9, n) == ball_pred_with_power(p.ball_decay, 1.5, -2.0, 1.7, -0.9, n)  # to the bit
    assert decay_power(BALL_DECAY_POW, 0.9, 7) == compiled_power(0.9, 7)  # another decay: the power itself
    assert decay_power(BALL_DECAY_POW[:8], 0.94, 20) == compiled_power(0.94, 20)  # past a short table's end


@pytest.mark.slow  # 2,000 episodes of each policy: .ci/run's second step runs it
@pytest.mark.parametrize("synch_mode", [True, False], ids=["synchronous", "asynchronous"])
def test_server_19_stays_where_the_fidelity_table_puts_it(synch_mode):
    """A regression guard on ``benchmarks/fidelity.py`` (server 19, noisy, 2,000 episodes, seed 0):
    in the synchronous schedule, the measurement's, all six figures stay within the issue's bar
    of the real rcssserver 19 (10 % of the mean, 10 points of the out-share, on the finished
    episodes); in the asynchronous one always-hold and random do, and the hand-coded keepers'
    excess there over the real synchronous run (+23 %, README "Fidelity") does not grow past 30 %.  Fixed seeds make
    this exact: it fails only when the model changes, and then the table must be rerun."""
    import importlib.util
    from pathlib import Path

    from intertask.envs.keepaway.evaluate import evaluate

    path = Path(__file__).resolve().parents[1] / "benchmarks" / "fidelity.py"
    spec = importlib.util.spec_from_file_location("fidelity", path)
    fidelity = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(fidelity)
    for policy, ref in fidelity.REFERENCE_19.items():  # the real server's figures, as the benchmark compares them
        mean, out = ref["mean"], ref["out"]
        r = evaluate(3, 2, policy, 2000, 20.0, 19, seed=0, observation="noisy", synch_mode=synch_mode)
        rel = r.mean_finished_hold_s / mean - 1.0
        pts = 100.0 * (r.ended_out_of_finished - out)
        assert abs(pts) < 10.0, (policy, pts)
        if policy == "hand" and not synch_mode:
            assert -0.10 < rel < 0.30, (policy, rel)  # a fix may bring it inside the bar; it must not drift further out
        else:
            assert abs(rel) < 0.10, (policy, rel)
