"""Seed 003's dribble and receive skills in the MSL world: physics-level facts, stand-ins, faces, bad input."""

from __future__ import annotations

import json
import math
import re

import numpy as np
import pytest

from intertask.envs.msl.dribble import DribbleTask, run_hand as dribble_hand
from intertask.envs.msl.receive import PASSED_X, ReceiveTask, run_hand as receive_hand
from intertask.envs.msl.rotate import _wrap, tanh2_cost
from intertask.learners.nfq import NFQ
from intertask.sim.msl import MSLParams


def _stop(state, e):
    return -1, np.zeros(3)


def _spin(state, e):
    return -1, np.array([0.0, 0.0, 15.0])


# ---------------------------------------------------------------- dribble
def test_a_dribbler_that_stops_keeps_the_ball_and_the_next_episode_chains_with_the_target_flipped():
    task = DribbleTask(seed=0)
    ep = task.episode(_stop)
    assert len(ep) == 100 and not ep.terminal and ep.outcome == "time limit"
    assert np.all(ep.states[:, 4] == 1.0) and task.world.engaged[0] == 1
    assert np.allclose(ep.costs, tanh2_cost(ep.errors[1:]))
    before_target, before_robot = task.target, task.world.robot.copy()
    task.world.robot[0, 4] = 1.2  # moving forward with the ball when the next episode begins
    s0 = task.begin()
    assert abs(_wrap(task.target - before_target)) == pytest.approx(math.pi)
    assert np.array_equal(task.world.robot[0, :3], before_robot[0, :3])  # no reset: same place and heading
    assert s0[2] == pytest.approx(1.2) and s0[0] == pytest.approx(math.pi - abs(ep.errors[-1]))  # |e| turned by 180 degrees


def test_a_dribbler_that_spins_fast_loses_the_ball_and_the_episode_ends_terminal_with_cost_1():
    task = DribbleTask(seed=1)
    engaged = []

    def spin_and_watch(state, e):
        engaged.append(int(task.world.engaged[0]))
        return _spin(state, e)

    ep = task.episode(spin_and_watch)
    engaged.append(int(task.world.engaged[0]))
    assert ep.terminal and ep.outcome == "ball lost" and len(ep) < 100
    assert ep.costs[-1] == 1.0 and np.all(ep.costs[:-1] <= 0.01)
    assert ep.states[-1, 4] == 0.0 and np.all(ep.states[:-1, 4] == 1.0)  # the flag drops only at the loss
    assert engaged[-6] == 1 and engaged[-5:] == [0] * 5  # lost after 5 cycles in a row out
    assert abs(ep.states[-6, 3]) > 9.0  # it was spinning at over 9 rad/s: omega^2 x 0.3 m > 25 m/s^2 of grip
    # a loss resets the world for the next episode: robot at the centre, at rest, the ball held
    task.begin()
    assert task.world.engaged[0] == 1 and np.allclose(task.world.robot[0, [0, 1, 3, 4, 5]], 0.0)


def test_a_ball_out_of_the_grabber_for_fewer_than_5_cycles_is_not_lost():
    task = DribbleTask(seed=2)
    task.begin()
    w = task.world
    for k in range(4):  # four cycles out of the grabber (held far away, not re-grabbed)
        w.engaged[0] = 0
        w.ball[0] = [50.0, 50.0, 0.0, 0.0]
        state, cost, terminal = task.advance(np.zeros(3))
        assert not terminal and state[4] == 1.0 and cost < 1.0 and task.out_cycles == k + 1
    h = w.robot[0, 2]
    w.ball[0] = [w.robot[0, 0] + 0.3 * math.cos(h), w.robot[0, 1] + 0.3 * math.sin(h), 0.0, 0.0]  # back in front: re-grabbed
    state, cost, terminal = task.advance(np.zeros(3))
    assert w.engaged[0] == 1 and task.out_cycles == 0 and not terminal


def test_the_sign_of_the_dribble_error_mirrors_the_action_and_the_state():
    task = DribbleTask(seed=0)
    task.reset(heading=0.5)  # the target 0.5 rad to the robot's right: e = -0.5
    task.out_cycles = 0
    task.error = -0.5
    assert np.allclose(task.command(3), [-1.5, 1.5, -2.5]) and np.allclose(task.command(0), [0.0, 2.5, 0.0])
    task.world.robot[0, 3:] = [0.4, 1.0, -2.0]  # moving right and turning right: toward the target
    s = task._observe()
    assert np.allclose(s, [0.5, -0.4, 1.0, 2.0, 1.0])
    task.error = 0.5
    assert np.allclose(task.command(3), [1.5, 1.5, 2.5])


def test_the_thesis_dribble_actions_never_lose_the_ball_in_this_world():
    """A fact of the world's fixed grip limit (25 m/s^2), reported in docs/msl.md: the six tuples ask for less."""
    rng = np.random.default_rng(0)
    task = DribbleTask(seed=0)
    eps = task.gather(lambda s: int(rng.integers(6)), 10)
    assert not any(ep.terminal for ep in eps) and all(len(ep) == 100 for ep in eps)


# ---------------------------------------------------------------- receive
def test_the_pass_rolls_at_the_documented_speed_toward_the_robots_area():
    p = MSLParams()
    for seed in range(5):
        task = ReceiveTask(p, seed=seed)
        s0 = task.begin()
        w = task.world
        speed = math.hypot(w.ball[0, 2], w.ball[0, 3])
        steps = p.receive_warmup_cycles * p.substeps
        assert speed == pytest.approx(p.pass_speed * p.ball_decay**steps)  # 2.5 m/s, damped for the 5 warm-up cycles
        assert s0[0] == pytest.approx(speed)  # BALLVEL: the speed along the ball's own axis
        assert 4.0 - 0.5 < s0[1] <= 6.0 and s0[2] <= 1.0  # the robot ahead of the ball, within 1 m of its line
        assert s0[5] == 0 and np.allclose(s0[3:5], 0.0)
        bearing = math.atan2(w.ball[0, 1], w.ball[0, 0])
        assert abs((w.robot[0, 2] - bearing + math.pi) % (2 * math.pi) - math.pi) < 0.05  # facing the ball


def test_receive_succeeds_after_5_engaged_cycles_with_cost_0_and_a_terminal_state():
    task = ReceiveTask(seed=0)
    task.begin()
    w = task.world
    h = w.robot[0, 2]
    w.ball[0] = [0.3 * math.cos(h), 0.3 * math.sin(h), 0.0, 0.0]  # a ball resting in front of the grabber
    w.robot[0, 3:] = 0.0
    out = [task.advance(np.zeros(2)) for _ in range(5)]
    assert [o[0][5] for o in out] == [1, 2, 3, 4, 5]
    assert [o[2] for o in out] == [False] * 4 + [True] and out[-1][1] == 0.0
    assert all(0.01 <= o[1] <= 0.03 for o in out[:4])  # the working cost, at most 0.03


def test_a_ball_that_passes_the_robot_is_a_failure_with_cost_1_and_no_terminal_state():
    task = ReceiveTask(seed=3)
    ep = task.gather(lambda s: 0, 1)[0]  # stand still: the ball arrives too fast for the grabber
    assert ep.outcome == "ball passed" and not ep.terminal and len(ep) == 100
    passed = ep.states[1:, 1] < PASSED_X
    assert passed.any() and np.all(ep.costs[passed] == 1.0) and np.all(ep.costs[~passed] < 0.031)


def test_receive_mirrors_the_lateral_action_by_the_side_of_the_line():
    for seed in range(6):
        task = ReceiveTask(seed=seed)
        s0 = task.begin()
        if s0[2] < 0.3:
            continue
        for _ in range(5):
            s, _, _ = task.advance(task.command(1))  # (0, -1): toward the ball's line
        assert s[2] < s0[2] and s[4] < -0.3  # |Y| falls and the mirrored Y velocity is negative
        break
    else:
        pytest.fail("no start 0.3 m off the line in 6 seeds")


# ---------------------------------------------------------------- stand-ins and seeds
def test_the_stand_ins_beat_a_random_policy_on_their_skill():
    rng = np.random.default_rng(0)
    hand = dribble_hand(DribbleTask(seed=4), 5, chain=False)
    rand = DribbleTask(seed=4).gather(lambda s: int(rng.integers(6)), 5)
    assert np.mean(np.concatenate([e.costs for e in hand])) < 0.85 * np.mean(np.concatenate([e.costs for e in rand]))
    hand = receive_hand(ReceiveTask(seed=4), 6)
    rand = ReceiveTask(seed=4).gather(lambda s: int(rng.integers(6)), 6)
    assert sum(e.outcome == "success" for e in hand) >= 4 > sum(e.outcome == "success" for e in rand)
    assert np.mean(np.concatenate([e.costs for e in hand])) < np.mean(np.concatenate([e.costs for e in rand]))


@pytest.mark.parametrize("cls,run", [(DribbleTask, dribble_hand), (ReceiveTask, receive_hand)])
def test_same_seed_same_episodes(cls, run):
    noisy = MSLParams(observation_noise=0.02)
    a, b = run(cls(noisy, seed=7), 2), run(cls(noisy, seed=7), 2)
    assert all(np.array_equal(x.states, y.states) and np.array_equal(x.costs, y.costs) for x, y in zip(a, b))
    assert not np.array_equal(a[0].states, run(cls(noisy, seed=8), 1)[0].states)


# ---------------------------------------------------------------- the learner, the registry, the faces
@pytest.mark.parametrize("skill,state_dim", [("dribble", 5), ("receive", 6)])
def test_nfq_builds_8_input_networks_and_round_trips(skill, state_dim, tmp_path):
    from intertask.envs.msl.task import skill_task

    task = skill_task(skill, seed=0)
    learner = NFQ.build(task, seed=0, inner_loops=1, epochs=5)
    assert learner.net.sizes == (8, 20, 20, 1) and learner.gamma == task.gamma and learner.hint_states.shape == (1, state_dim)
    batch = learner.iterate(lambda policy: task.gather(policy, 2))
    assert len(batch) == 2 and all(ep.states.shape[1] == state_dim for ep in batch)
    path = learner.save(tmp_path / f"{skill}.npz")
    again = NFQ.from_file(path, skill=skill)
    states = np.random.default_rng(0).uniform(0, 2, (5, state_dim))
    assert np.array_equal(again.q_values(states), learner.q_values(states))
    other = "receive" if skill == "dribble" else "dribble"
    with pytest.raises(ValueError, match=f"network of the '{skill}' skill, not '{other}'"):
        NFQ.from_file(path, skill=other)


def test_the_registry_builds_each_skill_and_refuses_an_unknown_one():
    from intertask.envs.msl.task import SKILLS, skill_task
    from intertask.envs.registry import get_task

    fam = get_task("msl")
    assert SKILLS == ("rotate", "dribble", "receive")
    assert [type(fam.build({"skill": s}, {}, seed=0)).__name__ for s in SKILLS] == ["RotateTask", "DribbleTask", "ReceiveTask"]
    with pytest.raises(ValueError, match="unknown skill 'juggle'; known skills: rotate, dribble, receive"):
        skill_task("juggle")


@pytest.mark.parametrize("env_id", ["intertask/MSLRotate-v0", "intertask/MSLDribble-v0", "intertask/MSLReceive-v0"])
def test_the_gymnasium_envs_pass_check_env(env_id):
    gym = pytest.importorskip("gymnasium")
    from gymnasium.utils.env_checker import check_env

    import intertask.envs  # noqa: F401  (registers the ids)

    env = gym.make(env_id)
    check_env(env.unwrapped)
    obs, _ = env.reset(seed=3)
    again, _ = env.reset(seed=3)
    assert np.array_equal(obs, again)
    obs, reward, terminated, truncated, info = env.step(0)
    assert reward == -info["cost"] and obs.shape == env.observation_space.shape


def test_the_specs_validate_and_a_wrong_width_hint_is_refused_in_one_line():
    from intertask.experiments.spec import SpecError, load_spec, validate

    for skill in ("rotate", "dribble", "receive"):
        spec = load_spec(f"experiments/seed003_skills_{skill}.toml", quick=True)
        assert spec.raw["source"]["skill"] == skill and spec.learner_options["inner_loops"] == 10 and spec.trials == 1
    raw = dict(load_spec("experiments/seed003_skills_receive.toml").raw)
    raw["learner"] = {**raw["learner"], "hint_states": [[0.0, 0.0, 0.0, 0.0, 5.0]]}  # the thesis's printed 5 values
    with pytest.raises(SpecError, match=r"^spec field 'learner': hint states must have 6 values each, got shape \(1, 5\)$"):
        validate(raw)
    raw["learner"] = {k: v for k, v in raw["learner"].items() if k != "hint_states"}
    raw["source"] = {"task": "msl", "skill": "juggle"}
    with pytest.raises(SpecError, match="source.skill"):
        validate(raw)


def test_msl_train_and_eval_on_dribble_and_receive(tmp_path, capsys):
    from intertask.envs.msl.cli import main

    assert main(["msl", "train", "--skill", "receive", "--iterations", "1", "--inner-loops", "1", "--epochs", "5", "--out", str(tmp_path), "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    row = out["iterations"][0]
    assert row[0] == 1 and row[4] + row[5] == 10  # successes + failures = the 10 episodes of the batch
    header = (tmp_path / "iterations.csv").read_text().splitlines()[0]
    assert header == "iteration,tuples,interaction_min,mean_cost_per_cycle,successes,failures"
    net = str(tmp_path / "net_1.npz")
    assert main(["msl", "eval", "--skill", "receive", "--controller", net, "--trials", "2", "--json"]) == 0
    res = json.loads(capsys.readouterr().out)
    assert res["trials"] == 2 and res["successes"] + res["failures"] == 2 and res["ball_passed"] + res["time_limit"] == res["failures"]
    assert main(["msl", "eval", "--skill", "dribble", "--controller", "hand", "--trials", "2", "--json"]) == 0
    res = json.loads(capsys.readouterr().out)
    assert res["successes"] == 2 and res["ball_lost"] == 0 and res["mean_cycles"] == 100.0
    assert main(["msl", "eval", "--skill", "dribble", "--controller", net]) == 2
    assert re.fullmatch(r"intertask: error: .*network of the 'receive' skill, not 'dribble'\n", capsys.readouterr().err)
    with pytest.raises(SystemExit):
        main(["msl", "eval", "--skill", "juggle", "--controller", "hand"])
    assert "invalid choice: 'juggle'" in capsys.readouterr().err


@pytest.mark.parametrize("skill", ["dribble", "receive"])
def test_a_skill_spec_runs_a_trial_through_the_harness(skill):
    from intertask.experiments.spec import load_spec, validate
    from intertask.experiments.trial import run_trial

    raw = dict(load_spec(f"experiments/seed003_skills_{skill}.toml").raw)
    raw["learner"] = {**raw["learner"], "inner_loops": 1, "epochs": 5}  # the spec's pipeline, cut to seconds
    spec = validate(raw, quick=True)
    from intertask.envs.registry import get_task
    from intertask.experiments.metrics import moving_average
    from intertask.learners.registry import get_learner

    row = run_trial(spec, spec.conditions[0], 0)
    assert row["target_episodes"] == 2 and row["target_sim_hours"] == 2.0 and len(row["curve"]) > 0
    assert row["reached"] == {str(spec.thresholds[0]): False}  # 2 iterations cannot fill the 3-iteration window
    # the same two NFQ iterations played directly: the harness's curve is their moving average
    fam, seed = get_task(spec.task), row["seed"]
    task = fam.build(spec.target, spec.task_options, seed)
    tr = fam.trainer(task, get_learner(spec.learner_family).new(task, seed=seed, **spec.learner_options), seed + 1, "batch")
    tr.run(time=2)
    ma = moving_average(tr.log.scores, spec.window)
    assert row["curve"][-1] == [2.0, pytest.approx(ma[-1], abs=5e-5)] and row["final_moving_average_s"] == pytest.approx(ma[-1], abs=5e-5)
