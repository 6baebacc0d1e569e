"""HFO's partial observation (seed 004, experiment 1, Phase 6): the striker's view cone, noise and world model."""

from __future__ import annotations

import json
import math
import subprocess
import sys

import numpy as np
import pytest

from intertask.envs.hfo import core, perception
from intertask.envs.hfo.curriculum import load_curriculum
from intertask.envs.hfo.env import ACTION_SET, HalfFieldOffense, evaluate_builtin

NAMES = HalfFieldOffense(goalie="none").feature_names()
BALL_VALID = NAMES.index("ball_pos_valid")
BALL_PROX = NAMES.index("ball_proximity")
BALL_VEL_VALID = NAMES.index("ball_vel_valid")
KICKABLE = NAMES.index("kickable")


def _placed(ball, striker=(20.0, 0.0), body=0.0, ball_vel=(0.0, 0.0), goalie="none", seed=0):
    """A partial-observation task whose episode starts from a hand-placed field (and its first see)."""
    t = HalfFieldOffense(phase=5, goalie=goalie, observation="partial", seed=seed)
    t.reset()
    S = t.state
    S.ball_pos[0] = ball
    S.ball_vel[0] = ball_vel
    S.pos[0, 0] = striker
    S.vel[0, 0] = 0.0
    S.body[0, 0] = body
    perception.reset_beliefs(t.params, S, 0)
    core.write_features(t.params, t.cfg, S, 0)
    return t


def _dash(t, power=0.0):
    par = np.zeros((1, 6))
    par[0, 0] = power
    return t.step([core.DASH], par)


def test_a_ball_in_the_view_cone_is_seen_with_quantized_distance():
    t = _placed(ball=(40.0, 0.0))  # 20 m straight ahead
    o = t.state.obs[0]
    assert o[BALL_VALID] == 1.0 and o[BALL_VEL_VALID] == 1.0
    est = t.state.bel_ball_pos[0]
    err = math.hypot(est[0] - 40.0, est[1])
    assert 0.0 < err < 0.06 * 20.0  # Q(exp(Q(ln d, 0.1)), 0.1): a few per cent, not the truth
    full = HalfFieldOffense(phase=5, goalie="none")
    full.reset()
    full.state.ball_pos[0] = (40.0, 0.0)
    full.state.pos[0, 0] = (20.0, 0.0)
    full.state.body[0, 0] = 0.0
    core.write_features(full.params, full.cfg, full.state, 0)
    assert abs(o[BALL_PROX] - full.state.obs[0, BALL_PROX]) < 0.05 and o[BALL_PROX] != full.state.obs[0, BALL_PROX]


def test_a_ball_behind_is_not_seen_its_features_are_zero_and_the_agent_turns_to_find_it():
    t = _placed(ball=(10.0, 0.0))  # 10 m behind: outside the 60-degree narrow cone and beyond visible_distance
    o = t.state.obs[0]
    assert o[BALL_VALID] == -1.0 and o[BALL_VEL_VALID] == -1.0 and o[KICKABLE] == -1.0
    assert np.all(o[BALL_PROX - 2: BALL_PROX + 1] == 0.0)  # HFO writes an invalid object's values as 0
    found = None
    for c in range(1, 30):
        _dash(t)
        if t.state.obs[0, BALL_VALID] == 1.0:
            found = c
            break
    assert found is not None  # the neck scan and the preprocess's body turn find it
    est = t.state.bel_ball_pos[0]
    assert math.hypot(est[0] - 10.0, est[1]) < 1.0


def test_a_close_ball_outside_the_cone_is_felt_without_its_velocity():
    t = _placed(ball=(18.0, 0.5), ball_vel=(0.3, 0.0))  # 2.06 m behind, within visible_distance (3 m)
    S = t.state
    assert S.ball_count[0, 0] == 0 and S.ball_count[0, 1] > 0  # position sent, change information not
    o = S.obs[0]
    assert o[BALL_VALID] == 1.0 and o[BALL_VEL_VALID] == -1.0  # HFO's flags: position valid, velocity not
    assert np.all(o[BALL_VEL_VALID + 1: BALL_VEL_VALID + 4] == 0.0)  # an invalid velocity is written as 0
    est = S.bel_ball_pos[0]
    assert math.hypot(est[0] - 18.0, est[1] - 0.5) < 0.2  # felt where it is, within the quantisation


def test_the_view_widens_when_the_ball_is_lost_and_sees_come_every_third_cycle():
    t = _placed(ball=(10.0, 0.0))
    S = t.state
    widths, sees = [], []
    for _ in range(12):
        _dash(t)
        widths.append(int(S.view_width[0]))
        sees.append(int(S.see_wait[0]) == 0)
        if S.ball_count[0, 0] == 0:
            break
    assert perception.VIEW_WIDE in widths
    # in the wide view a see arrives every 3rd cycle (synch_see), so no two sees in a row while it holds
    run = [s for s, w in zip(sees, widths) if w == perception.VIEW_WIDE]
    assert not any(a and b for a, b in zip(run, run[1:]))


def test_features_stay_in_range_and_replay_by_seed_with_a_goalie():
    def play(seed):
        task = HalfFieldOffense(phase=5, goalie="agent2d", n_worlds=16, seed=seed, observation="partial")
        obs = task.reset()
        rng = np.random.default_rng(seed)
        trace = []
        for _ in range(150):
            kinds = rng.choice([0, 1, 3], 16)
            params = rng.uniform(ACTION_SET.bounds[0], ACTION_SET.bounds[1], (16, 6))
            obs, _, status = task.step(kinds, params)
            assert np.all(obs >= -1.0) and np.all(obs <= 1.0)
            trace.append(obs.copy())
            task.reset(status != core.IN_GAME)
        return np.array(trace)

    a, b = play(5), play(5)
    assert np.array_equal(a, b)
    assert (a[:, :, BALL_VALID] == -1.0).any() and (a[:, :, BALL_VALID] == 1.0).any()  # the cone hides the ball at times
    assert not np.array_equal(a, play(6))


def test_the_hand_striker_on_its_world_model_still_scores_and_plays_other_episodes():
    full = evaluate_builtin("hand", phase=5, goalie="none", episodes=200, seed=1, n_worlds=16)
    part = evaluate_builtin("hand", phase=5, goalie="none", episodes=200, seed=1, n_worlds=16, observation="partial")
    assert part["goal_rate"] >= 0.9 and part["timeout"] < 0.05
    # it decides on noisy estimates, and the preprocess turns it to a ball it lost: it needs longer to score
    assert part["mean_cycles"] > full["mean_cycles"]


def test_unknown_observation_and_phase_threshold_are_refused_in_one_line(tmp_path):
    with pytest.raises(ValueError, match="unknown observation 'fog'"):
        HalfFieldOffense(observation="fog")
    bad = tmp_path / "c.toml"
    bad.write_text('[curriculum]\nname="x"\n[[phase]]\nphase=6\nobservation="partial"\nthreshold=1.5\n[[agent]]\nname="A"\nadvance="goal_rate"\n')
    with pytest.raises(ValueError, match="phase 6: threshold must be a goal rate in"):
        load_curriculum(bad)


def test_table3_spec_runs_phase_5_to_flawless_then_phase_6_partial():
    spec = load_curriculum("experiments/seed004_table3.toml")
    p5, p6 = spec.phases[4], spec.phases[5]
    assert (p5.phase, p5.observation, p5.threshold) == (5, "full", 1.0)
    assert (p6.phase, p6.observation) == (6, "partial") and spec.final_threshold == 1.0
    quick = load_curriculum("experiments/seed004_table3.toml", quick=True)
    assert [p.phase for p in quick.phases] == [1, 2] and quick.label.startswith("QUICK")


def test_cli_eval_with_the_partial_observation():
    out = subprocess.run(
        [sys.executable, "-m", "intertask.cli", "hfo", "eval", "--striker", "hand", "--phase", "6", "--observation", "partial",
         "--episodes", "20", "--json"], capture_output=True, text=True, check=True,
    )
    res = json.loads(out.stdout)
    assert res["observation"] == "partial" and res["episodes"] == 20 and res["goal_rate"] > 0.5


def test_gymnasium_face_passes_check_env_with_the_partial_observation():
    from gymnasium.utils.env_checker import check_env

    from intertask.envs.hfo.gym_env import HalfFieldOffenseEnv

    env = HalfFieldOffenseEnv(phase=6, observation="partial")
    check_env(env, skip_render_check=True)
    obs, _ = env.reset(seed=3)
    assert obs.shape == (59,) and env.task.cfg.partial


def _full_state_fingerprint():
    """Episodes of the built-in strikers and feature sums under random actions, all on the full state."""
    out = {"episodes": {}, "features": {}}
    for striker in ("hand", "random"):
        for goalie, cap in (("none", None), ("stationary", None), ("agent2d", None), ("agent2d", 0.5)):
            for phase in (1, 3, 5):
                t = HalfFieldOffense(phase=phase, goalie=goalie, n_worlds=8, seed=11, capacity=cap)
                st = np.zeros(64, np.int64)
                cy = np.zeros(64, np.int64)
                code = core.STRIKER_HAND if striker == "hand" else core.STRIKER_RANDOM
                core.run_episodes(t.params, t.cfg, t.state, t.view, code, 8, t._par, st, cy)
                out["episodes"][f"{striker}-{goalie}-{cap}-{phase}"] = {"status": st.tolist(), "cycles": cy.tolist()}
    for goalie in ("none", "agent2d"):
        t = HalfFieldOffense(phase=5, goalie=goalie, n_worlds=8, seed=4, reward="shaped")
        obs = t.reset().astype(np.float64)
        rng = np.random.default_rng(4)
        sums, rew = [float(obs.sum())], 0.0
        for _ in range(300):
            obs, r, status = t.step(rng.choice([0, 1, 3], 8), rng.uniform(ACTION_SET.bounds[0], ACTION_SET.bounds[1], (8, 6)))
            sums.append(float(np.asarray(obs, np.float64).sum()))
            rew += float(r.sum())
            t.reset(status != core.IN_GAME)
        out["features"][goalie] = {"obs_sums": sums, "reward_sum": rew}
    return out


def test_the_full_state_plays_bit_for_bit_as_before_the_partial_observation():
    from pathlib import Path

    # tests/data/hfo_full_state.json was written by this function at commit ce80f65, before perception.py existed
    pinned = json.loads((Path(__file__).parent / "data" / "hfo_full_state.json").read_text())
    now = _full_state_fingerprint()
    for key, ep in pinned["episodes"].items():
        assert now["episodes"][key] == ep, key
    assert now["features"] == pinned["features"]


def test_the_see_schedule_follows_the_view_width():
    t = _placed(ball=(40.0, 0.0))
    S = t.state
    for width, interval in ((perception.VIEW_NARROW, 1), (perception.VIEW_NORMAL, 2), (perception.VIEW_WIDE, 3)):
        S.view_width[0] = width
        S.see_wait[0] = 0
        sees = []
        for _ in range(9):
            perception.perceive(t.params, S, 0)
            sees.append(int(S.see_wait[0] == 0))
        assert sees == [int((k + 1) % interval == 0) for k in range(9)], (width, sees)


def test_a_ball_behind_and_away_from_the_centre_is_found_by_the_search_flip():
    t = _placed(ball=(35.0, 0.0), body=180.0)  # the striker faces the centre, where findBall first looks; the ball is behind
    assert t.state.obs[0, BALL_VALID] == -1.0
    for c in range(1, 30):
        _dash(t)
        if t.state.ball_count[0, 0] == 0:
            break
    assert t.state.ball_count[0, 0] == 0 and c > 3  # found after the first 3-cycle search the other way


def test_the_world_model_knows_its_own_kicks_and_gates_the_goalies_velocity():
    task = HalfFieldOffense(phase=6, goalie="agent2d", n_worlds=1, seed=3, observation="partial")
    S, p, par = task.state, task.params, task._par[0]
    G = core.N_BASIC_FEATURES
    errors, gated = [], 0
    for _ in range(30):
        task.reset()
        st = core.IN_GAME
        while st == core.IN_GAME:
            kind = core.hand_action(p, S, task.view, 0, par)
            st = core.step_world(p, task.cfg, S, 0, kind, par)
            if kind == core.KICK and S.last_ok[0] and S.ball_count[0, 1] > 0 and S.ball_count[0, 1] < perception.BALL_VEL_VALID:
                errors.append(math.hypot(*(S.bel_ball_vel[0] - S.ball_vel[0])))  # velocity not seen: the kick's prediction
            if st == core.IN_GAME and S.player_count[0, 1, 0] < perception.PLAYER_POS_VALID <= 30 and S.player_count[0, 1, 1] >= perception.PLAYER_VEL_VALID:
                assert np.all(S.obs[0, G + 5: G + 8] == 0.0) and S.obs[0, G + 8] == 0.01
                gated += 1
    assert len(errors) > 5 and np.median(errors) < 0.15  # the kick's noise only, not the kick itself (about 1 m/cycle)
    assert gated > 0
