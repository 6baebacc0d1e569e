"""Seed 003's Middle Size League world, the rotate skill and NFQ with the Q-Batch rule."""

from __future__ import annotations

import math

import numpy as np
import pytest

from intertask.envs.msl.rotate import COST_W, RotateTask, run_pid, tanh2_cost
from intertask.learners.nfq import NFQ, MLP, irprop_minus, qbatch_targets, qlearning_targets
from intertask.sim.msl import MSLParams, make_world
from intertask.sim.msl.physics import saturate


# ---------------------------------------------------------------- the world
def test_a_forward_command_ramps_at_the_acceleration_clip_then_cruises():
    p = MSLParams()
    w = make_world(1, p)
    w.step([0.0, 1.0, 0.0])  # one cycle = 3 steps of 0.011 s, each adding 4 m/s^2 x 0.011 s = 0.044 m/s
    v = [0.044, 0.088, 0.132]
    assert w.robot[0, 4] == pytest.approx(0.132)
    assert w.robot[0, 0] == pytest.approx(sum(v) * p.dt)  # heading 0: forward is world +x
    assert w.robot[0, 1] == pytest.approx(0.0) and w.robot[0, 3] == 0.0
    for _ in range(30):  # 1 m/s is reached after 0.25 s; then it cruises
        w.step([0.0, 1.0, 0.0])
    assert w.robot[0, 4] == pytest.approx(1.0)


def test_the_robot_frame_x_axis_points_to_its_right():
    w = make_world(1)
    w.robot[0, 2] = math.pi / 2  # facing world +y: its right is world +x
    w.robot[0, 3] = 1.0  # already moving right at 1 m/s
    w.step([1.0, 0.0, 0.0])
    assert w.robot[0, 0] == pytest.approx(0.033) and abs(w.robot[0, 1]) < 1e-12


def test_wheel_saturation_scales_the_whole_command():
    p = MSLParams()
    args = (np.asarray(p.wheel_angles), p.setpoint_gain, p.robot_radius, p.setpoint_limit)
    # forward: the wheels at -60 and +60 degrees see 2 v sin(60) -> limit 1800 / (416.65 * 2 * 0.866) = 2.494 m/s
    vx, vy, w = saturate(0.0, 5.0, 0.0, *args)
    assert vy == pytest.approx(1800 / (416.65 * 2 * math.sin(math.pi / 3)))
    assert saturate(3.0, 0.0, 0.0, *args)[0] == pytest.approx(1800 / (416.65 * 2))  # sideways: 2.16 m/s
    vx, vy, w = saturate(0.0, 3.0, 3.0, *args)  # scaled together: the ratio is kept
    assert w / vy == pytest.approx(1.0) and vy < 2.494
    assert saturate(0.0, 1.0, 1.0, *args) == (0.0, 1.0, 1.0)  # within the limits: untouched


def test_a_slow_ball_in_the_cone_is_grabbed_and_carried():
    w = make_world(1)
    w.ball[0] = [0.32, 0.05, -0.1, 0.0]  # in front, 9 degrees off, slow
    w.step([0.0, 0.0, 0.0])
    assert w.engaged[0] == 1 and w.ball[0, 0] == pytest.approx(0.30)
    for _ in range(20):
        w.step([0.0, 1.0, 0.0])
    assert w.engaged[0] == 1 and w.ball[0, 0] == pytest.approx(w.robot[0, 0] + 0.30)
    far = make_world(1)
    far.ball[0] = [0.0, 0.32, 0.0, 0.0]  # beside the robot: outside the 25 degree cone
    far.step([0.0, 0.0, 0.0])
    assert far.engaged[0] == 0


def test_a_free_ball_loses_the_damping_per_hundredth_of_a_second():
    w = make_world(1)
    w.ball[0] = [5.0, 0.0, 2.0, 0.0]
    for _ in range(30):
        w.step([0.0, 0.0, 0.0])
    assert w.ball[0, 2] == pytest.approx(2.0 * (1 - 0.002) ** (30 * 0.033 / 0.01))


@pytest.mark.parametrize("start_x, speed", [(-1.0, 2.0), (1.0, -2.0)])  # from behind; from the front, too fast to grab
def test_a_free_ball_bounces_off_the_body_and_never_enters_it(start_x, speed):
    w = make_world(1)
    w.robot[0] = 0.0  # at the origin, facing +x, at rest
    w.ball[0] = [start_x, 0.0, speed, 0.0]
    closest, before = 10.0, None
    for _ in range(40):
        v = w.ball[0, 2]
        w.step([0.0, 0.0, 0.0])
        closest = min(closest, math.hypot(w.ball[0, 0], w.ball[0, 1]))
        if before is None and math.copysign(1.0, w.ball[0, 2]) != math.copysign(1.0, speed):
            before, after = v, w.ball[0, 2]
    assert w.engaged[0] == 0 and closest >= MSLParams().hold_distance - 1e-12
    assert before is not None  # it came back ...
    assert abs(after) == pytest.approx(0.9 * abs(before), rel=0.03)  # ... with the restitution (and a step's damping)
    with pytest.raises(ValueError, match="body_restitution must be in"):
        MSLParams(body_restitution=1.5)


def test_a_ball_that_bounced_off_the_front_is_not_grabbed_on_its_way_out():
    w = make_world(1)
    w.robot[0] = 0.0
    w.ball[0] = [0.36, 0.0, -0.55, 0.0]  # head-on, a little faster than grab_speed: it bounces at ~0.49 m/s
    for _ in range(10):
        w.step([0.0, 0.0, 0.0])
    assert w.engaged[0] == 0 and w.ball[0, 2] > 0.0


def test_a_ball_grabbed_while_turning_is_kept():
    w = make_world(1)
    w.robot[0] = [0.0, 0.0, 0.0, 0.0, 0.0, 1.0]  # turning at 1 rad/s
    w.ball[0] = [0.34, 0.0, 0.0, 0.0]
    states = []
    for _ in range(5):
        w.step([0.0, 0.0, 1.0])
        states.append(int(w.engaged[0]))
    assert states == [1, 1, 1, 1, 1]  # the ball moves with the hold point (omega x r), not dropped every other step


# ---------------------------------------------------------------- the rotate task
def test_the_cost_is_95_percent_of_c_at_delta():
    assert COST_W == pytest.approx(21.7827, abs=1e-4)
    assert tanh2_cost(0.1) == pytest.approx(0.0095)
    assert tanh2_cost(-0.05) == pytest.approx(0.00635, abs=1e-5)
    assert tanh2_cost(0.2) == pytest.approx(0.01, abs=2e-5)
    assert tanh2_cost(0.0) == 0.0


def test_rotate_states_actions_and_the_sign_symmetry():
    task = RotateTask(seed=0)
    eps = task.gather(lambda s: 2, 2)  # always "turn at pi toward the target"
    ep = eps[0]
    assert ep.states.shape == (71, 2) and ep.actions.shape == (70,) and not ep.terminal
    assert np.all(ep.states[:, 1] >= 0) and np.all(ep.states[:, 1] <= math.pi)
    # the first cycles turn toward the target whatever its side: |e| falls, omega_toward > 0
    assert ep.states[3, 1] < ep.states[0, 1] and ep.states[3, 0] > 0
    assert np.allclose(ep.costs, tanh2_cost(ep.errors[1:]))
    assert task.cycles == 140


def test_same_seed_same_episodes():
    a, b = RotateTask(seed=7), RotateTask(seed=7)
    ea, eb = run_pid(a, 2), run_pid(b, 2)
    assert all(np.array_equal(x.states, y.states) for x, y in zip(ea, eb))
    assert not np.array_equal(ea[0].states, run_pid(RotateTask(seed=8), 1)[0].states)


# ---------------------------------------------------------------- NFQ
def _brute_force_qbatch(costs, min_q_next, gamma, terminal):
    T = len(costs)
    out = np.empty(T)
    for t in range(T):
        best = math.inf
        for n in range(1, T - t + 1):
            ret = sum(gamma**i * costs[t + i] for i in range(n))
            if not (terminal and t + n == T):
                ret += gamma**n * min_q_next[t + n - 1]
            best = min(best, ret)
        out[t] = best
    return out


@pytest.mark.parametrize("gamma,terminal", [(1.0, False), (0.9, False), (0.99, True)])
def test_qbatch_targets_are_the_minimum_n_step_return(gamma, terminal):
    rng = np.random.default_rng(0)
    lengths = [6, 1, 9]
    costs, min_q = rng.uniform(0, 1, sum(lengths)), rng.uniform(0, 3, sum(lengths))
    ends = np.cumsum(lengths)
    term = np.array([terminal] * 3)
    got = qbatch_targets(costs, min_q, ends, term, gamma)
    start = 0
    for end in ends:
        assert np.allclose(got[start:end], _brute_force_qbatch(costs[start:end], min_q[start:end], gamma, terminal))
        start = end
    ql = qlearning_targets(costs, min_q, ends, term, gamma)
    assert np.all(got <= ql + 1e-12)  # the 1-step return is one of the candidates
    if terminal:
        assert np.allclose(ql[ends - 1], costs[ends - 1])


def test_irprop_fits_a_small_function():
    rng = np.random.default_rng(1)
    x = rng.uniform(-1, 1, (200, 3))
    y = 0.2 + 0.6 / (1 + np.exp(-3 * x[:, 0] * x[:, 1]))
    net = MLP((3, 10, 10, 1), rng)
    before = np.mean((net.forward(x) - y) ** 2)
    assert irprop_minus(net, x, y, 300) < 0.1 * before


def test_a_network_round_trips_through_npz(tmp_path):
    task = RotateTask(seed=0)
    learner = NFQ.build(task, seed=3, inner_loops=1, epochs=5)
    learner.iterate(task.gather)
    path = learner.save(tmp_path / "rotate.npz")
    again = NFQ.from_file(path, skill="rotate")
    states = np.random.default_rng(0).uniform(0, 3, (20, 2))
    assert np.array_equal(again.q_values(states), learner.q_values(states))
    assert again.metadata() == learner.metadata()
    with pytest.raises(ValueError, match="network of the 'rotate' skill, not 'dribble'"):
        NFQ.from_file(path, skill="dribble")
    (tmp_path / "junk.npz").write_bytes(b"not a zip")
    with pytest.raises(ValueError, match="not an intertask NFQ network file"):
        NFQ.from_file(tmp_path / "junk.npz")


def test_bad_learner_settings_are_refused_in_one_line():
    task = RotateTask(seed=0)
    with pytest.raises(ValueError, match="unknown update rule 'sarsa'"):
        NFQ.build(task, rule="sarsa")
    with pytest.raises(ValueError, match="inner_loops must be a whole number >= 1, got 0"):
        NFQ.build(task, inner_loops=0)
    with pytest.raises(ValueError, match="hint states must have 2 values each"):
        NFQ.build(task, hint_states=[[0.0, 0.0, 1.0]])


def test_nfq_training_is_reproducible_from_its_seed():
    from intertask.envs.msl.training import Trainer

    logs = []
    for _ in range(2):
        task = RotateTask(seed=5)
        tr = Trainer(task, NFQ.build(task, seed=5, inner_loops=1, epochs=20))
        tr.run(time=2)
        logs.append(tr.log.scores)
    assert logs[0] == logs[1] and tr.time == 2.0 and tr.n_episodes == 20 and tr.log.tuples == [700, 1400]


def test_nfq_lowers_rotate_cost_over_a_few_iterations():
    """Q-Batch, 1 inner loop, 300 epochs: the first batch (random net) costs about C; a few iterations later far less."""
    from intertask.envs.msl.training import Trainer

    task = RotateTask(seed=0)
    tr = Trainer(task, NFQ.build(task, seed=0, inner_loops=1))
    tr.run(time=6)
    first, best_late = tr.log.scores[0], min(tr.log.scores[3:])
    assert best_late < 0.75 * first


# ---------------------------------------------------------------- the registries
def test_the_msl_family_and_the_nfq_learner_are_registered():
    from intertask.envs.registry import get_task
    from intertask.learners.registry import get_learner

    fam = get_task("msl")
    assert fam.time_unit == "NFQ iterations" and not fam.metric.higher_is_better
    task = fam.build({"skill": "rotate"}, {}, seed=0)
    nfq = get_learner("nfq")
    learner = nfq.new(task, seed=0, inner_loops=1, epochs=5)
    assert nfq.kind == "batch" and learner.hidden == (10, 10) and learner.n_inputs == 3
    nfq.control("qlearning", learner)
    assert learner.rule == "qlearning"
    tr = fam.trainer(task, learner, 0, "batch")
    tr.run(time=1)
    assert len(tr.log.scores) == 1 and 0 < tr.log.scores[0] <= 0.01


def test_the_fig48_spec_validates_with_its_two_rows():
    from intertask.experiments.spec import SpecError, load_spec, validate

    spec = load_spec("experiments/seed003_rotate_nfq.toml")
    assert [c.key for c in spec.conditions] == ["scratch", "control-q-learning"]
    assert spec.trials == 10 and spec.max_target_hours == 50.0
    raw = dict(spec.raw)
    raw["source"] = {"task": "msl", "skill": "juggle"}
    with pytest.raises(SpecError, match="source.skill"):
        validate(raw)


# ---------------------------------------------------------------- the command line
def test_msl_train_writes_a_row_and_a_network_per_iteration_and_eval_reads_it(tmp_path, capsys):
    import json

    from intertask.envs.msl.cli import cycles_to_target, main

    assert main(["msl", "train", "--skill", "rotate", "--iterations", "2", "--inner-loops", "1", "--seed", "3", "--out", str(tmp_path), "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert [r[1] for r in out["iterations"]] == [700, 1400]
    assert (tmp_path / "iterations.csv").read_text().count("\n") == 3 and (tmp_path / "net_2.npz").exists()
    assert main(["msl", "eval", "--skill", "rotate", "--controller", str(tmp_path / "net_2.npz"), "--trials", "2", "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["trials"] == 2
    assert cycles_to_target(np.array([1.0, 0.5, 0.05, 0.01]), 0.1) == 2
    assert cycles_to_target(np.array([1.0, 0.05, 0.5]), 0.1) is None
    with pytest.raises(SystemExit):
        main(["msl", "train", "--skill", "rotate", "--iterations", "0", "--out", str(tmp_path)])
    assert "--iterations must be >= 1, got 0" in capsys.readouterr().err
    net = (tmp_path / "net_1.npz").read_bytes()
    assert main(["msl", "train", "--skill", "dribble", "--iterations", "1", "--out", str(tmp_path)]) != 0
    assert "already holds a training run" in capsys.readouterr().err
    assert (tmp_path / "net_1.npz").read_bytes() == net  # the earlier run is kept
    (tmp_path / "file").write_text("")
    assert main(["msl", "train", "--skill", "rotate", "--iterations", "1", "--out", str(tmp_path / "file")]) != 0
    assert "exists and is not a directory" in capsys.readouterr().err


def test_each_inner_loop_fits_the_rules_targets_and_the_hint_patterns(monkeypatch):
    """What iterate() hands to RPROP: every stored tuple with its rule's target, then the hints at 0 (seed 003 §4.5.3)."""
    from intertask.learners import nfq as nfq_module

    fits = []
    real = nfq_module.irprop_minus

    def spy(net, x, y, epochs):
        fits.append((net, x.copy(), y.copy(), [w.copy() for w in net.weights]))  # the net as handed to RPROP
        out = real(net, x, y, epochs)
        fits[-1] += ([w.copy() for w in net.weights],)  # ... and as RPROP left it
        return out

    monkeypatch.setattr(nfq_module, "irprop_minus", spy)
    task = RotateTask(seed=2)
    hints = task.hint_states
    for rule, targets_of in (("qbatch", nfq_module.qbatch_targets), ("qlearning", nfq_module.qlearning_targets)):
        fits.clear()
        L = NFQ.build(task, seed=2, inner_loops=2, epochs=3, rule=rule)
        L.iterate(task.gather)
        batch = L.experience
        states = np.concatenate([ep.states[:-1] for ep in batch])
        n_tuples, n_hints = len(states), len(hints) * nfq_module.HINT_COPIES * len(task.action_values)  # 100 per action
        assert len(fits) == 2 and all(len(f[2]) == n_tuples + n_hints for f in fits)
        _, x, y = fits[1][:3]
        assert np.all(y[n_tuples:] == 0.0)  # hint-to-goal patterns: target 0
        assert np.allclose(x[n_tuples:], L._scale(L._inputs(np.repeat(hints, nfq_module.HINT_COPIES, axis=0))))
        # rebuild the first loop's targets from a fresh learner of the same seed, and check the scaling of y
        M = NFQ.build(task, seed=2, inner_loops=1, epochs=3, rule=rule)
        next_states = np.concatenate([ep.states[1:] for ep in batch])
        want = targets_of(np.concatenate([ep.costs for ep in batch]), M.q_values(next_states).min(axis=1),
                          np.cumsum([len(ep) for ep in batch]), np.array([ep.terminal for ep in batch]), M.gamma)
        y0 = fits[0][2]  # the first inner loop's targets come from Q_0, normalised to [0, 1]
        assert np.allclose(y0[:n_tuples], want / max(want.max(), 1e-12))
    fits.clear()
    L = NFQ.build(task, seed=2, inner_loops=1, epochs=3, qmin=True)
    L.iterate(task.gather)
    y = fits[0][2]
    assert y[: len(y) - len(hints) * nfq_module.HINT_COPIES * len(task.action_values)].min() == 0.0  # Q-min: a 0 among the targets
    for reinit in (False, True):  # each inner loop goes on from the last fit, or (reinit) from new random weights
        fits.clear()
        NFQ.build(task, seed=2, inner_loops=2, epochs=3, reinit=reinit).iterate(task.gather)
        went_on = all(np.array_equal(a, b) for a, b in zip(fits[0][4], fits[1][3]))
        assert went_on == (not reinit)
