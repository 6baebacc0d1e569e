"""Half Field Offense (seed 004): the task, its faces, the built-in strikers, P-DDPG and the curriculum."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from intertask.envs.hfo import core
from intertask.envs.hfo.env import ACTION_SET, HalfFieldOffense, evaluate_builtin
from intertask.envs.hfo.phases import start_region

TURN0 = np.zeros((1, 6))


def _place(task, ball, ball_vel=(0.0, 0.0), striker=(10.0, 0.0)):
    task.reset()
    S = task.state
    S.ball_pos[0] = ball
    S.ball_vel[0] = ball_vel
    S.pos[0, 0] = striker
    S.vel[0, 0] = 0.0


def _turn(task):
    return int(task.step([core.TURN], TURN0)[2][0])


# ---- the task ---------------------------------------------------------------------------
@pytest.mark.parametrize("goalie, n", [("none", 59), ("stationary", 68)])
def test_features_count_and_range(goalie, n):
    task = HalfFieldOffense(phase=5, goalie=goalie, n_worlds=32, seed=3)
    obs = task.reset()
    assert obs.shape == (32, n) and len(task.feature_names()) == n
    rng = np.random.default_rng(0)
    for _ in range(200):
        kinds = rng.choice([0, 1, 3], 32)
        params = rng.uniform(ACTION_SET.bounds[0], ACTION_SET.bounds[1], (32, 6))
        obs, _, status = task.step(kinds, params)
        assert np.all(obs >= -1.0) and np.all(obs <= 1.0)
        task.reset(status != core.IN_GAME)
    if goalie == "stationary":
        assert np.allclose(obs[:, 66], 0.01)  # the goalie's unum / 100


def test_features_of_a_hand_placed_field_follow_hfos_encoding():
    """The low-level features by name, worked out from HFO's encoding (research notes, section A.2)."""
    t = HalfFieldOffense(phase=5, goalie="none", seed=0)
    _place(t, ball=(34.0, 8.0), ball_vel=(1.0, 0.0), striker=(30.0, 5.0))
    t.state.body[0, 0] = 90.0
    core.write_features(t.params, t.cfg, t.state, 0)
    f = dict(zip(t.feature_names(), t.state.obs[0]))
    dmax = math.hypot(52.5, 34.0)  # the paper era's maxHFODist

    def landmark(name, x, y):  # (sin, cos) of the direction relative to the body, then 1 - d/dmax on [-1, 1]
        ang = math.radians(math.degrees(math.atan2(y - 5.0, x - 30.0)) - 90.0)
        assert (f[f"{name}_sin"], f[f"{name}_cos"]) == pytest.approx((math.sin(ang), math.cos(ang)), abs=1e-9)
        assert f[f"{name}_proximity"] == pytest.approx(2.0 * (1.0 - math.hypot(x - 30.0, y - 5.0) / dmax) - 1.0)

    assert (f["self_body_sin"], f["self_body_cos"]) == pytest.approx((1.0, 0.0), abs=1e-12)
    assert f["self_pos_valid"] == f["ball_pos_valid"] == f["ball_vel_valid"] == 1.0 and f["kickable"] == -1.0
    landmark("ball", 34.0, 8.0)  # 5 m away, 53.13 degrees to the body's right: (-0.8, 0.6)
    assert (f["ball_sin"], f["ball_cos"]) == pytest.approx((-0.8, 0.6))
    landmark("goal_centre", 52.5, 0.0)
    assert f["ball_speed"] == pytest.approx(2.0 * 1.0 / 5.0 - 1.0)  # norm [0, 5]
    assert (f["ball_vel_sin"], f["ball_vel_cos"]) == pytest.approx((0.0, 1.0), abs=1e-12)  # global: along +x
    assert f["oob_right"] > f["oob_left"] and f["oob_bottom"] > f["oob_top"]  # 22.5 m from the goal line, 29 m from y = 34
    _place(t, ball=(30.5, 5.0), striker=(30.0, 5.0))
    core.write_features(t.params, t.cfg, t.state, 0)
    f = dict(zip(t.feature_names(), t.state.obs[0]))
    assert f["kickable"] == 1.0 and f["colliding_ball"] == -1.0  # within the kickable margin, not touching


def test_episode_ends_on_constructed_cases():
    t = HalfFieldOffense(phase=5, goalie="none")
    _place(t, (52.0, 1.0), (2.0, 0.0))
    assert _turn(t) == core.GOAL and t.state.reward[0] == 5.0
    _place(t, (52.0, 10.0), (2.0, 0.0))  # crosses the goal line outside the posts
    assert _turn(t) == core.OUT_OF_BOUNDS and t.state.reward[0] == 0.0
    _place(t, (0.5, 0.0), (-2.0, 0.0))
    assert _turn(t) == core.OUT_OF_BOUNDS
    _place(t, (20.0, 33.5), (0.0, 2.0))
    assert _turn(t) == core.OUT_OF_BOUNDS
    g = HalfFieldOffense(phase=5, goalie="stationary")
    _place(g, (51.6, 0.3), (0.3, 0.0))  # reaches the goalie's kickable area: captured, no catch needed
    assert _turn(g) == core.CAPTURED
    short = HalfFieldOffense(phase=5, max_cycles=5)
    short.reset()
    assert [_turn(short) for _ in range(5)] == [core.IN_GAME] * 4 + [core.OUT_OF_TIME]
    assert short.state.ep_cycle[0] == 5
    untouched = HalfFieldOffense(phase=5, untouched_time=3)
    _place(untouched, (20.0, 0.0), striker=(5.0, 0.0))
    assert [_turn(untouched) for _ in range(4)][-1] == core.OUT_OF_TIME


def test_start_regions_of_table2():
    r1 = start_region(1)
    assert r1.ball_x_lo == r1.ball_x_hi == pytest.approx(50.9) and (r1.ball_y_lo, r1.ball_y_hi) == (-13.6, 13.6)
    assert start_region(2, "hfo_flags").ball_y_hi == pytest.approx(10.2)
    assert start_region(5, "hfo_flags").ball_y_hi == pytest.approx(27.2)
    with pytest.raises(ValueError, match="unknown phase 11"):
        start_region(11)
    t = HalfFieldOffense(phase=1, n_worlds=50, seed=1)
    t.reset()
    S = t.state
    assert np.allclose(S.pos[:, 0, 0], S.ball_pos[:, 0] - 0.1) and np.all(np.abs(S.ball_pos[:, 1]) <= 13.6)
    t3 = HalfFieldOffense(phase=3, n_worlds=50, seed=1)
    t3.reset()
    d = np.hypot(*(t3.state.ball_pos - t3.state.pos[:, 0]).T)
    assert np.allclose(d, 1.085 + 0.1)
    t5 = HalfFieldOffense(phase=5, n_worlds=200, seed=1)
    t5.reset()
    assert np.all((t5.state.ball_pos[:, 0] >= 0.0) & (t5.state.ball_pos[:, 0] <= 10.5))


def test_action_set_checks():
    assert ACTION_SET.names == ("Dash", "Turn", "Tackle", "Kick")
    assert ACTION_SET.check((3, [0, 0, 0, 0, 50, 10]))[1].tolist() == [50, 10]
    with pytest.raises(ValueError, match="Kick: parameter power must lie in"):
        ACTION_SET.check((3, [0, 0, 0, 0, -5, 0]))
    with pytest.raises(ValueError, match="vector of 6 values"):
        ACTION_SET.check((0, [1, 2]))
    with pytest.raises(ValueError, match="integer in"):
        ACTION_SET.check((4, np.zeros(6)))
    t = HalfFieldOffense(phase=1)
    t.reset()
    obs, _, _ = t.step([core.TACKLE], TURN0)
    assert obs[0, -1] == -1.0  # offense cannot tackle: the last-action flag says so
    with pytest.raises(ValueError, match="unknown goalie"):
        HalfFieldOffense(goalie="agent3d")
    with pytest.raises(ValueError, match="capacity must be a number in"):
        HalfFieldOffense(goalie="stationary", capacity=1.5)


def test_gymnasium_face():
    import gymnasium as gym
    from gymnasium.utils.env_checker import check_env

    import intertask.envs  # noqa: F401  (registers the id)

    env = gym.make("intertask/HalfFieldOffense-v0", phase=2)
    check_env(env.unwrapped, skip_render_check=True)
    assert env.action_space == gym.spaces.Tuple((gym.spaces.Discrete(4), gym.spaces.Box(*ACTION_SET.bounds)))
    obs, _ = env.reset(seed=5)
    obs2, _ = env.reset(seed=5)
    assert np.array_equal(obs, obs2) and obs.shape == (59,)
    with pytest.raises(ValueError, match="Dash: parameter power"):
        env.step((0, np.array([200, 0, 0, 0, 0, 0], np.float32)))


def test_hand_striker_scores_far_more_than_random():
    hand = evaluate_builtin("hand", phase=5, episodes=200, seed=2, n_worlds=8)
    rand = evaluate_builtin("random", phase=5, episodes=200, seed=2, n_worlds=8)
    assert hand["goal_rate"] >= 0.9 and rand["goal_rate"] <= 0.05
    near = evaluate_builtin("random", phase=1, episodes=200, seed=2)
    assert 0.1 < near["goal_rate"] < 0.5  # a random kick next to the goal line sometimes scores
    assert evaluate_builtin("random", phase=2, episodes=50, seed=9) == evaluate_builtin("random", phase=2, episodes=50, seed=9)



# ---- the agent2d-like goalie and its capacity ------------------------------------------
def test_agent2d_goalie_captures_a_ball_rolled_at_it():
    t = HalfFieldOffense(phase=5, goalie="agent2d", seed=4)
    _place(t, (30.0, 0.0), striker=(10.0, -20.0))
    for _ in range(15):  # let it take up its hold point
        _turn(t)
    S = t.state
    gx, gy = S.pos[0, 1]
    assert 49.0 < gx < 51.0 and abs(gy) < 1.0  # on the ball-goal line, in front of the goal
    S.ball_pos[0] = (gx - 12.0, gy + 0.5)
    S.ball_vel[0] = (2.0, 0.0)
    statuses = [_turn(t) for _ in range(12)]
    assert core.CAPTURED in statuses and core.GOAL not in statuses


def test_goalie_capacity_gates_its_cycles():
    def travel(capacity):
        t = HalfFieldOffense(phase=5, goalie="agent2d", n_worlds=8, seed=5, capacity=capacity)
        t.reset()
        start = t.state.pos[:, 1].copy()
        for _ in range(60):
            t.step(np.full(8, core.TURN), np.zeros((8, 6)))
        return np.hypot(*(t.state.pos[:, 1] - start).T)

    assert np.sum(travel(1e-4) > 0.0) <= 1  # 480 draws at p = 1e-4: it almost never acts
    assert np.all(travel(1.0) > 1.0)
    with pytest.raises(ValueError, match=r"capacity must be a number in \(0, 1\], got 0"):
        HalfFieldOffense(goalie="agent2d", capacity=0)
    with pytest.raises(ValueError, match=r"capacity must be a number in \(0, 1\], got 1.5"):
        HalfFieldOffense(goalie="agent2d", capacity=1.5)
    with pytest.raises(ValueError, match="a goalie capacity needs goalie='agent2d'"):
        HalfFieldOffense(goalie="stationary", capacity=0.5)


def test_agent2d_goalie_stops_the_hand_striker_and_replays_by_seed():
    free = evaluate_builtin("hand", phase=5, goalie="none", episodes=100, seed=6, n_worlds=4)
    full = evaluate_builtin("hand", phase=5, goalie="agent2d", episodes=100, seed=6, n_worlds=4)
    assert full["goal_rate"] < free["goal_rate"] - 0.2 and full["captured"] > 0.2
    again = evaluate_builtin("hand", phase=5, goalie="agent2d", episodes=100, seed=6, n_worlds=4)
    assert again == full
    weak = evaluate_builtin("hand", phase=5, goalie="agent2d", capacity=0.1, episodes=100, seed=6, n_worlds=4)
    assert weak["goal_rate"] > full["goal_rate"]

# ---- P-DDPG -----------------------------------------------------------------------------
torch = pytest.importorskip("torch")
from intertask.learners.pddpg import HFO_OUTPUT_HIGH, HFO_OUTPUT_LOW, PDDPG, PDDPGConfig, invert_gradients, rho_carry  # noqa: E402

SMALL = PDDPGConfig(hidden=(32, 16), replay_capacity=2000, learning_starts=50, batch_size=8)


def test_inverting_gradients_on_a_hand_made_case():
    low, high = torch.tensor([0.0, 0.0, 0.0, 0.0, -180.0]), torch.tensor([100.0, 100.0, 100.0, 100.0, 180.0])
    value = torch.tensor([50.0, 90.0, 90.0, 110.0, -180.0])
    grad = torch.tensor([1.0, 1.0, -1.0, 1.0, -2.0])
    out = invert_gradients(grad, value, low, high)
    # raise 50 in [0, 100]: x0.5; raise 90: x0.1; lower 90: x0.9; raise 110 (past the bound): inverted; lower at the bound: 0
    assert torch.allclose(out, torch.tensor([0.5, 0.1, -0.9, -0.1, 0.0]))
    assert HFO_OUTPUT_LOW[4] == 0 and HFO_OUTPUT_HIGH[4] == 100 and HFO_OUTPUT_LOW[9] == -180


def test_paper_defaults_and_tackle_mask():
    c = PDDPGConfig()
    assert (c.hidden, c.actor_lr, c.critic_lr, c.beta, c.tau, c.gamma, c.epsilon_actions) == ((1024, 512, 256, 128), 1e-5, 1e-3, 0.2, 0.001, 0.99, 10_000)
    L = PDDPG(59, seed=0, config=SMALL)
    out = np.zeros((2, 10), np.float32)
    out[:, 2] = 5.0  # Tackle has the best score ...
    out[0, 3] = 1.0
    assert L.choose(out).tolist() == [3, 0]  # ... and is never chosen
    with pytest.raises(ValueError, match="unknown P-DDPG options"):
        PDDPGConfig.from_dict({"learning_rate": 1})


def _one_episode(L, seed=0):
    from intertask.envs.hfo.curriculum import PhaseTrainer

    tr = PhaseTrainer(HalfFieldOffense(phase=1, seed=seed), L, seed, eval_every=10**9, eval_episodes=2)
    tr.run(episodes=3)
    return tr


def test_save_load_round_trip_with_replay(tmp_path):
    L = PDDPG(59, seed=4, config=SMALL)
    _one_episode(L)
    L.end_episode(*(np.random.default_rng(0).random((60, k)).astype(np.float32) for k in (59, 10)), np.zeros(60, np.float32),
                  np.random.default_rng(1).random((60, 59)).astype(np.float32), np.zeros(60, bool))
    assert L.replay.size >= 60 and L.n_updates > 0
    M = PDDPG.from_file(L.save(tmp_path / "striker.npz"))
    for k, v in L.replay.arrays().items():
        assert np.array_equal(v, M.replay.arrays()[k])
    assert (M.n_steps, M.n_updates) == (L.n_steps, L.n_updates)
    assert L.update() == M.update()  # same minibatch, same Adam state, same result
    obs = np.random.default_rng(2).random((4, 59)).astype(np.float32)
    assert np.array_equal(L.actor_outputs(obs), M.actor_outputs(obs))
    with pytest.raises(ValueError, match="holds a learner of 59 features; this task has 68"):
        PDDPG.from_file(tmp_path / "striker.npz", n_features=68)


def test_a_wrapped_replay_memory_goes_back_into_its_slots_on_load(tmp_path):
    """Once the FIFO memory has wrapped, a sampled index names a slot, not an age: a loaded or carried memory
    keeps the slot layout, so that it samples the transitions the saved one would have sampled."""
    import dataclasses

    from intertask.learners.pddpg import rho_carry

    rng = np.random.default_rng(0)
    L = PDDPG(59, seed=4, config=dataclasses.replace(SMALL, replay_capacity=50, learning_starts=10))
    for n in (30, 35):  # 65 transitions into 50 slots: wrapped, head at 15
        L.end_episode(rng.random((n, 59)).astype(np.float32), rng.random((n, 10)).astype(np.float32), rng.random(n).astype(np.float32),
                      rng.random((n, 59)).astype(np.float32), np.zeros(n, bool))
    assert (L.replay.size, L.replay.head) == (50, 15)
    M = PDDPG.from_file(L.save(tmp_path / "striker.npz"))
    C = PDDPG(59, seed=9, config=L.config)
    rho_carry(L, C)
    for other in (M, C):
        assert other.replay.head == 15
        for k in ("s", "a", "r", "G", "s2", "done"):
            assert np.array_equal(getattr(other.replay, k), getattr(L.replay, k))
    assert [float(x) for x in L.replay.sample(np.random.default_rng(5), 8)[2]] == [float(x) for x in M.replay.sample(np.random.default_rng(5), 8)[2]]
    assert L.update() == M.update()
    small = PDDPG(59, seed=4, config=dataclasses.replace(SMALL, replay_capacity=40))
    small.replay.load_arrays(L.replay.arrays(), head=L.replay.head)  # another capacity: the newest 40, oldest first
    assert small.replay.size == 40 and small.replay.head == 0 and np.array_equal(small.replay.r, L.replay.arrays()["r"][10:])


def test_same_seed_same_result_and_carry():
    import copy

    a, b = PDDPG(59, seed=7, config=SMALL), PDDPG(59, seed=7, config=SMALL)
    ta, tb = _one_episode(a), _one_episode(b)
    assert ta.steps == tb.steps and np.array_equal(a.replay.arrays()["a"], b.replay.arrays()["a"])
    c = PDDPG(59, seed=99, config=SMALL)
    info = rho_carry(a, c)
    assert info["replay_size"] == a.replay.size and c.n_steps == a.n_steps
    obs = np.zeros((1, 59), np.float32)
    assert np.array_equal(a.actor_outputs(obs), c.actor_outputs(obs))
    for name, net in a._nets().items():  # every network, both optimisers and the replay contents are carried
        for k, v in net.state_dict().items():
            assert np.array_equal(v.numpy(), c._nets()[name].state_dict()[k].numpy()), (name, k)
    for oa, oc in ((a.actor_opt, c.actor_opt), (a.critic_opt, c.critic_opt)):
        sa, sc = oa.state_dict()["state"], oc.state_dict()["state"]
        assert sa and sa.keys() == sc.keys()
        for i in sa:
            assert all(np.array_equal(np.asarray(sa[i][k]), np.asarray(sc[i][k])) for k in ("step", "exp_avg", "exp_avg_sq"))
    for k, v in a.replay.arrays().items():
        assert np.array_equal(v, c.replay.arrays()[k])
    c.rng = copy.deepcopy(a.rng)  # the minibatch draws are the target's own: given the source's, it goes on as the source
    assert c.update() == a.update()
    moments = c.actor_opt.state[c.actor[0].weight]["exp_avg"].clone()
    a.update()  # the source trains on: the target's carried Adam moments are its own copy, not the source's tensors
    assert torch.equal(c.actor_opt.state[c.actor[0].weight]["exp_avg"], moments)


def test_replay_labels_each_transition_with_its_monte_carlo_return():
    from intertask.learners.pddpg import ReplayMemory

    m = ReplayMemory(4, 2, 10)
    z = np.zeros((3, 2), np.float32)
    m.add_episode(z, np.zeros((3, 10), np.float32), np.array([0.0, 1.0, 5.0], np.float32), z, np.array([0, 0, 1], bool), 0.5)
    assert np.allclose(m.arrays()["G"], [0.0 + 0.5 * (1.0 + 0.5 * 5.0), 1.0 + 0.5 * 5.0, 5.0])
    m.add_episode(z[:2], np.zeros((2, 10), np.float32), np.array([2.0, 0.0], np.float32), z[:2], np.array([0, 1], bool), 0.5)
    assert m.size == 4 and np.allclose(m.arrays()["G"], [3.5, 5.0, 2.0, 0.0])  # FIFO: the oldest (1.75) went first


def test_one_update_follows_the_equations_of_the_module_docstring():
    import copy

    L = PDDPG(59, seed=3, config=SMALL)
    rng = np.random.default_rng(0)
    n = 200
    L.replay.add_episode(rng.uniform(-1, 1, (n, 59)).astype(np.float32), rng.uniform(-1, 1, (n, 10)).astype(np.float32),
                         rng.uniform(0, 5, n).astype(np.float32), rng.uniform(-1, 1, (n, 59)).astype(np.float32), rng.random(n) < 0.2, L.config.gamma)
    torch, cfg = L.torch, L.config
    before = {k: copy.deepcopy(net) for k, net in L._nets().items()}
    s, a, r, G, s2, done = (torch.as_tensor(x) for x in L.replay.sample(copy.deepcopy(L.rng), cfg.batch_size))
    with torch.no_grad():  # y = beta G + (1 - beta)(r + gamma (1 - done) Q'(s', mu'(s'))), from the nets before the update
        q_next = before["critic_target"](torch.cat([s2, before["actor_target"](s2)], 1)).squeeze(1)
        y = cfg.beta * G + (1 - cfg.beta) * (r + cfg.gamma * (~done).float() * q_next)
        q = before["critic"](torch.cat([s, a], 1)).squeeze(1)
    info = L.update()
    assert np.isclose(info["critic_loss"], float(0.5 * ((q - y) ** 2).mean()), rtol=1e-5)
    assert np.isclose(info["q"], float(q.mean()), rtol=1e-5)
    for online, target in (("actor", "actor_target"), ("critic", "critic_target")):  # soft updates after the step
        new, old, tgt = L._nets()[online].state_dict(), before[target].state_dict(), L._nets()[target].state_dict()
        for k in tgt:
            assert np.allclose(tgt[k].numpy(), (1 - cfg.tau) * old[k].numpy() + cfg.tau * new[k].numpy(), atol=1e-7)
        assert any(not np.array_equal(new[k].numpy(), before[online].state_dict()[k].numpy()) for k in new)  # it stepped


def test_the_fast_adam_and_target_steps_are_torchs_reference_adam_and_the_soft_update():
    """The learner's fused Adam and one-pass soft update train as torch's per-tensor Adam and tau-mixing do."""
    rng = np.random.default_rng(1)
    n = 300
    batch = (rng.uniform(-1, 1, (n, 59)).astype(np.float32), rng.uniform(-1, 1, (n, 10)).astype(np.float32),
             rng.uniform(0, 5, n).astype(np.float32), rng.uniform(-1, 1, (n, 59)).astype(np.float32), rng.random(n) < 0.2)
    fast, ref = PDDPG(59, seed=5, config=SMALL), PDDPG(59, seed=5, config=SMALL)
    if tuple(int(x) for x in torch.__version__.split(".")[:2]) >= (2, 4):  # a torch with the fused CPU kernel uses it
        assert fast.actor_opt.param_groups[0]["fused"] and fast.critic_opt.param_groups[0]["fused"]
    cfg = ref.config
    kw = {"betas": (cfg.adam_beta1, cfg.adam_beta2), "eps": cfg.adam_eps, "foreach": False, "fused": False}
    ref.actor_opt = torch.optim.Adam(ref.actor.parameters(), lr=cfg.actor_lr, **kw)
    ref.critic_opt = torch.optim.Adam(ref.critic.parameters(), lr=cfg.critic_lr, **kw)
    for L in (fast, ref):
        L.replay.add_episode(*batch, cfg.gamma)
    for _ in range(25):
        before = {k: [p.detach().clone() for p in net.parameters()] for k, net in ref._nets().items()}
        ref_info = ref.update()
        for online, target in (("actor", "actor_target"), ("critic", "critic_target")):
            for old, p, pt in zip(before[target], ref._nets()[online].parameters(), ref._nets()[target].parameters()):
                assert torch.allclose(pt, (1 - cfg.tau) * old + cfg.tau * p, atol=1e-7)
        assert np.isclose(fast.update()["critic_loss"], ref_info["critic_loss"], rtol=1e-4)
    for name, net in fast._nets().items():
        for p, q in zip(net.parameters(), ref._nets()[name].parameters()):
            assert torch.allclose(p, q, rtol=1e-4, atol=1e-6), name
    assert not torch.equal(fast.actor[0].weight, PDDPG(59, seed=5, config=SMALL).actor[0].weight)  # it trained


def test_exploration_anneals_over_agent_actions_and_updates_come_at_the_ratio():
    L = PDDPG(59, seed=0, config=SMALL)
    for steps, eps in ((0, 1.0), (5_000, 0.55), (10_000, 0.1), (50_000, 0.1)):
        L.n_steps = steps
        assert np.isclose(L.epsilon, eps)
    rng = np.random.default_rng(0)

    def episode(k):
        return L.end_episode(rng.random((k, 59)).astype(np.float32), rng.random((k, 10)).astype(np.float32), np.zeros(k, np.float32),
                             rng.random((k, 59)).astype(np.float32), np.zeros(k, bool))

    assert episode(49) == 0 and L.n_updates == 0  # below learning_starts (50): stored; its 4 updates are not owed later
    assert episode(6) == 1 and L.n_updates == 1  # 0.9 left + 0.6 = 1.5: one update, half of one owed
    assert episode(5) == 1 and L.n_updates == 2  # 0.5 + 0.5
    assert episode(38) == 3 and np.isclose(L.update_credit, 0.8)


def test_curriculum_file_and_resume(tmp_path):
    from intertask.envs.hfo.curriculum import load_curriculum, run_curriculum

    spec = tmp_path / "c.toml"
    body = """[curriculum]
eval_every = 200
eval_episodes = 3
max_phase_iterations = 200
[learner]
hidden = [16]
replay_capacity = 3000
learning_starts = 20
[[phase]]
phase = 1
[[phase]]
phase = 2
[[agent]]
name = "A"
advance = "goal_rate"
"""
    spec.write_text(body)
    s = load_curriculum(spec)
    lines = []
    r = run_curriculum(s, 0, tmp_path / "out", log=lines.append)
    p1, p2 = r["phases"]
    ev = p1["evaluations"][0]
    assert ev["eval_episodes"] == 3 and ev["episodes"] == p1["episodes"] == 1  # training episodes (one 500-cycle timeout), not the 3 evaluated
    assert any(m.startswith("A phase 1: ") and "greedy goal rate" in m for m in lines)  # a line per evaluation
    assert p2["replay_size"] == p1["replay_size"] + p2["steps"]  # the replay memory carried into phase 2
    assert p2["cumulative_steps"] == p1["steps"] + p2["steps"]
    from intertask.provenance import code_version

    assert p1["code"] == p2["code"] == code_version()  # each phase names the code that finished it
    assert run_curriculum(s, 0, tmp_path / "out", log=lambda m: None)["phases"] == r["phases"]  # resumes: nothing left
    for edit, message in ((("[curriculum]", '[curriculum]\nname = "other"'), "was trained with curriculum 'c', this run has 'other'"),
                          (("phase = 2", 'phase = 2\nreward = "shaped"'), "its phase 2 was trained as .* 'sparse'.*'shaped'"),
                          (('advance = "goal_rate"', 'advance = "iterations"'), "was trained with advance 'goal_rate'")):
        spec.write_text(body.replace(*edit))  # another curriculum's folder is refused, its files untouched
        with pytest.raises(ValueError, match=message):
            run_curriculum(load_curriculum(spec), 0, tmp_path / "out", log=lambda m: None)
        assert json.loads((tmp_path / "out" / "A" / "progress.json").read_text())["phases"] == r["phases"]
    for edit, message in ((("eval_every = 200", "eval_every = 100"), "was trained with eval_every 200, this run has 100"),
                          (("hidden = [16]", "hidden = [8]"), "was trained with learner.hidden \\[16\\], this run has \\[8\\]"),
                          (("phase = 2", "phase = 2\nthreshold = 0.5"), "its phase 2 was trained as .*1.0\\), the curriculum's is .*0.5\\)")):
        spec.write_text(body.replace(*edit))  # a setting that decides training, changed under the same name, is refused
        with pytest.raises(ValueError, match=message):
            run_curriculum(load_curriculum(spec), 0, tmp_path / "out", log=lambda m: None)
    spec.write_text(body.replace("eval_every", "eval_evry"))
    with pytest.raises(ValueError, match="unknown key 'eval_evry' in \\[curriculum\\]"):
        load_curriculum(spec)
    spec.write_text(body.replace("phase = 2", "phase = 12"))
    with pytest.raises(ValueError, match="unknown phase 12"):
        load_curriculum(spec)
    quick = body + "[quick]\nphases = [1]\nagents = [\"A\"]\n"
    for edit, message in ((("phase = 2", "phase = 2\ntreshold = 0.5"), "unknown key 'treshold' in \\[\\[phase\\]\\]"),
                          (("phase = 2", "phase = 42"), "unknown phase 42"),
                          (("phases = [1]", "phases = [1, 7]"), "\\[quick\\] phases names 7, which has no \\[\\[phase\\]\\]"),
                          (('agents = ["A"]', 'agents = ["A", "B"]'), "\\[quick\\] agents names 'B'")):
        spec.write_text(quick.replace(*edit))  # a phase the quick run leaves out is checked all the same
        with pytest.raises(ValueError, match=message):
            load_curriculum(spec, quick=True)
    spec.write_text(body.replace("[[agent]]", "[[phase]]\nphase = 1\n[[agent]]"))
    with pytest.raises(ValueError, match="phase 1 has two \\[\\[phase\\]\\] entries"):
        load_curriculum(spec)  # both would save phase1.npz
    spec.write_text(body + '[[agent]]\nname = "A"\nadvance = "iterations"\n')
    with pytest.raises(ValueError, match="two \\[\\[agent\\]\\] entries are named 'A'"):
        load_curriculum(spec)  # they would train into one folder
    spec.write_text(body)
    (tmp_path / "a_file").write_text("")
    with pytest.raises(ValueError, match="a_file exists and is not a directory"):
        run_curriculum(s, 0, tmp_path / "a_file", log=lambda m: None)  # before any training


def test_reuse_starts_from_the_phases_another_curriculum_finished_and_trains_on_as_from_scratch(tmp_path):
    """Table 4 and its unshaped twin share Phases 1-5: a run that reuses them trains the rest as one from scratch."""
    from intertask.envs.hfo.curriculum import load_curriculum, run_curriculum

    def spec(name, phase3_reward, extra=""):
        p = tmp_path / f"{name}.toml"
        p.write_text(f'[curriculum]\nname = "{name}"\neval_every = 150\neval_episodes = 2\nmax_phase_iterations = 300\n{extra}'
                     '[learner]\nhidden = [16]\nreplay_capacity = 5000\nlearning_starts = 20\n'
                     '[[phase]]\nphase = 1\ngoalie = "stationary"\n[[phase]]\nphase = 2\ngoalie = "stationary"\n'
                     f'[[phase]]\nphase = 6\ngoalie = "agent2d"\ncapacity = 0.5\nreward = "{phase3_reward}"\n'
                     '[[agent]]\nname = "A"\nadvance = "iterations"\nseed = 3\n[[agent]]\nname = "B"\nadvance = "iterations"\nseed = 4\n')
        return load_curriculum(p)

    shaped, sparse = spec("shaped", "shaped"), spec("sparse", "sparse")
    src = run_curriculum(shaped, 0, tmp_path / "shaped", log=lambda m: None)
    scratch = run_curriculum(sparse, 0, tmp_path / "scratch", log=lambda m: None)
    lines = []
    reused = run_curriculum(sparse, 0, tmp_path / "reused", log=lines.append, reuse_dir=tmp_path / "shaped")
    assert f"A: reused phases 1, 2 from {tmp_path / 'shaped' / 'A'}" in lines
    assert not any(m.startswith("A phase 1:") or m.startswith("A phase 2:") for m in lines)  # not trained again
    assert [p["reused_from"] for p in reused["phases"][:2]] == [str(tmp_path / "shaped" / "A")] * 2 and "reused_from" not in reused["phases"][2]
    assert _without_wall(reused["phases"][:2]) == [{**p, "reused_from": str(tmp_path / "shaped" / "A")} for p in _without_wall(src["phases"][:2])]
    assert _without_wall(reused["phases"][2]) == _without_wall(scratch["phases"][2])  # phase 6 as from scratch
    assert _without_wall(scratch["phases"][2]) != _without_wall(src["phases"][2])  # which the shaped reward changed
    lines = []
    from intertask.envs.hfo.report import load_run, report_text

    text = report_text(load_run(tmp_path / "reused"))  # the report says which phases another run trained
    assert "phase 1 (full, goalie stationary, sparse reward, to 0.96): not reached" in text and f"(reused from {tmp_path / 'shaped' / 'A'})" in text
    assert "phase 6 (full, goalie agent2d at 0.5, sparse reward, to 1.00)" in text and text.count("reused from") == 2
    assert run_curriculum(sparse, 0, tmp_path / "reused", log=lines.append, reuse_dir=tmp_path / "shaped")["phases"] == reused["phases"]
    assert any("has begun, so it resumes" in m for m in lines)  # resumes as usual, and says why nothing was reused
    again = run_curriculum(shaped, 0, tmp_path / "again", log=lambda m: None, reuse_dir=tmp_path / "reused")
    assert [p.get("reused_from") for p in again["phases"]] == [str(tmp_path / "shaped" / "A")] * 2 + [None]  # the run that trained them

    lines = []  # an agent the other run has not begun trains from the start, and says so
    assert _without_wall(run_curriculum(sparse, 1, tmp_path / "b", log=lines.append, reuse_dir=tmp_path / "shaped")["phases"][0]) \
        == _without_wall(run_curriculum(sparse, 1, tmp_path / "b2", log=lambda m: None)["phases"][0])
    assert any("nothing to reuse in" in m for m in lines)
    for other, message in ((spec("s2", "sparse", "untouched_time = 50\n"), "was trained with untouched_time 0, this run has 50"),
                           (spec("s3", "sparse", "base_seed = 1\n"), "was trained with seed 3, this run has 1003")):
        with pytest.raises(ValueError, match=f"--reuse .*{message}: its phases are not this curriculum's"):
            run_curriculum(other, 0, tmp_path / "refused", log=lambda m: None, reuse_dir=tmp_path / "shaped")
        assert not (tmp_path / "refused" / "A" / "progress.json").exists()  # nothing written
    (tmp_path / "again" / "A" / "phase2.npz").unlink()
    with pytest.raises(ValueError, match="phase 2 is recorded as finished but phase2.npz, its learner, is missing"):
        run_curriculum(sparse, 0, tmp_path / "refused", log=lambda m: None, reuse_dir=tmp_path / "again")
    old = json.loads((tmp_path / "shaped" / "A" / "progress.json").read_text())
    del old["settings"]  # a folder from before runs recorded their settings: resumed, it records them from then on
    (tmp_path / "shaped" / "A" / "progress.json").write_text(json.dumps(old))
    run_curriculum(shaped, 0, tmp_path / "shaped", log=lambda m: None)
    stamped = json.loads((tmp_path / "shaped" / "A" / "progress.json").read_text())
    assert stamped["settings"] == json.loads((tmp_path / "reused" / "A" / "progress.json").read_text())["settings"]
    assert stamped["settings_unchecked_phases"] == 3
    with pytest.raises(ValueError, match="its first phases were trained before runs recorded their settings"):
        run_curriculum(sparse, 0, tmp_path / "refused", log=lambda m: None, reuse_dir=tmp_path / "shaped")
    assert not (tmp_path / "refused" / "A" / "progress.json").exists()


def test_phase_start_restart_is_the_2020_rerun_keep_weights_and_replay_begin_targets_adam_epsilon_anew(tmp_path):
    from intertask.envs.hfo.curriculum import load_curriculum, run_curriculum

    L = PDDPG(59, seed=2, config=SMALL)
    rng = np.random.default_rng(0)
    n = 200
    L.replay.add_episode(rng.uniform(-1, 1, (n, 59)).astype(np.float32), rng.uniform(-1, 1, (n, 10)).astype(np.float32),
                         rng.uniform(0, 5, n).astype(np.float32), rng.uniform(-1, 1, (n, 59)).astype(np.float32), rng.random(n) < 0.2, L.config.gamma)
    L.n_steps = 50_000
    for _ in range(5):
        L.update()
    weights, replay = {k: v.clone() for k, v in L.actor.state_dict().items()}, L.replay.arrays()
    assert not torch.equal(L.actor_target[0].weight, L.actor[0].weight) and np.isclose(L.epsilon, L.config.epsilon_end)
    L.restart_phase()
    assert all(torch.equal(v, L.actor.state_dict()[k]) for k, v in weights.items())
    assert all(np.array_equal(v, L.replay.arrays()[k]) for k, v in replay.items())
    for online, target in ((L.actor, L.actor_target), (L.critic, L.critic_target)):
        assert all(torch.equal(p, q) for p, q in zip(online.parameters(), target.parameters()))
    assert not L.actor_opt.state and not L.critic_opt.state and L.epsilon == L.config.epsilon_start
    L.update()  # and it trains on from there

    body = """[curriculum]
eval_every = 100
eval_episodes = 2
max_phase_iterations = 100
phase_start = "restart"
[learner]
hidden = [16]
replay_capacity = 3000
learning_starts = 20
[[phase]]
phase = 1
[[phase]]
phase = 2
[[agent]]
name = "A"
advance = "goal_rate"
"""
    spec = tmp_path / "c.toml"
    for mode in ("restart", "continue"):
        spec.write_text(body.replace('"restart"', f'"{mode}"'))
        p1, p2 = run_curriculum(load_curriculum(spec), 0, tmp_path / mode, log=lambda m: None)["phases"]
        second = PDDPG.from_file(tmp_path / mode / "A" / "phase2.npz")
        adam_steps = int(second.actor_opt.state_dict()["state"][0]["step"])
        assert p1["updates"] > 0 and p2["updates"] > 0  # else the Adam counts could not tell the modes apart
        if mode == "restart":  # the exploration counter and Adam count phase 2 alone
            assert second.n_steps == p2["steps"] and adam_steps == p2["updates"]
        else:
            assert second.n_steps == p1["steps"] + p2["steps"] and adam_steps == p1["updates"] + p2["updates"]
        assert second.replay.size == p1["steps"] + p2["steps"]  # the replay carried either way
    spec.write_text(body.replace('"restart"', '"reset"'))
    with pytest.raises(ValueError, match="phase_start must be 'continue' or 'restart', got 'reset'"):
        load_curriculum(spec)


def test_curriculum_phases_carry_a_goalie_capacity_and_refuse_bad_ones_at_load(tmp_path):
    from intertask.envs.hfo.curriculum import load_curriculum, run_curriculum

    spec = tmp_path / "c.toml"
    body = """[curriculum]
eval_every = 100
eval_episodes = 2
max_phase_iterations = 100
[learner]
hidden = [8]
replay_capacity = 1000
learning_starts = 20
[[phase]]
phase = 6
goalie = "agent2d"
capacity = 0.25
reward = "shaped"
[[agent]]
name = "A"
advance = "iterations"
"""
    spec.write_text(body)
    r = run_curriculum(load_curriculum(spec), 0, tmp_path / "out", log=lambda m: None)
    (p6,) = r["phases"]
    assert p6["capacity"] == 0.25 and p6["goalie"] == "agent2d" and p6["reward"] == "shaped" and p6["steps"] >= 100
    for bad, message in (("capacity = 0.25", "capacity = 1.5"), ('goalie = "agent2d"', 'goalie = "stationary"'),
                         ('reward = "shaped"', 'reward = "dense"')):
        spec.write_text(body.replace(bad, message))
        with pytest.raises(ValueError, match="phase 6: (capacity must be a number in|a goalie capacity needs|unknown reward)") as err:
            load_curriculum(spec)
        assert "\n" not in str(err.value)


def test_the_table4_curriculum_is_seed_004s_defended_schedule():
    from intertask.envs.hfo.curriculum import load_curriculum

    s = load_curriculum("experiments/seed004_table4.toml")
    assert [(p.phase, p.goalie, p.capacity, p.reward) for p in s.phases] == (
        [(k, "stationary", None, "sparse") for k in range(1, 6)]
        + [(6, "agent2d", 0.10, "shaped"), (7, "agent2d", 0.25, "shaped"), (8, "agent2d", 0.50, "shaped"),
           (9, "agent2d", 0.75, "shaped"), (10, "agent2d", 1.0, "shaped")])
    assert [(a.name, a.advance) for a in s.agents] == [("Agent5", "goal_rate"), ("Agent6", "goal_rate"), ("Agent7", "iterations"), ("Agent8", "iterations")]
    assert load_curriculum("experiments/seed004_table4.toml", quick=True).label.startswith("QUICK")
    u = load_curriculum("experiments/seed004_table4_unshaped.toml")  # Figure 2c: the same schedule, no shaping
    assert [(p.phase, p.goalie, p.capacity) for p in u.phases] == [(p.phase, p.goalie, p.capacity) for p in s.phases]
    assert {p.reward for p in u.phases} == {"sparse"} and u.agents == s.agents and u.name != s.name


def test_the_2020_check_differs_from_table3_phase1_only_in_the_settings_it_names():
    import dataclasses

    from intertask.envs.hfo.curriculum import load_curriculum

    t3, check = load_curriculum("experiments/seed004_table3.toml"), load_curriculum("experiments/seed004_dqnhfo2020_phase1.toml")
    assert check.phases == t3.phases[:1]
    differ = {f.name for f in dataclasses.fields(t3) if getattr(t3, f.name) != getattr(check, f.name)}
    assert differ == {"name", "label", "phases", "agents", "learner", "iteration_unit", "threshold", "y_reading",
                      "max_phase_iterations", "checkpoint_every"}
    assert (check.iteration_unit, check.y_reading, check.threshold, check.learner) == ("update", "hfo_flags", 1.0, {"epsilon_actions": 100_000})


def test_report_lists_each_phase_beside_the_paper_and_draws_figure_2(tmp_path, capsys):
    from intertask.cli import main
    from intertask.envs.hfo.curriculum import load_curriculum, run_curriculum
    from intertask.envs.hfo.report import load_run, phase_rows

    spec = tmp_path / "c.toml"
    spec.write_text('[curriculum]\nlabel = "tiny"\neval_every = 200\neval_episodes = 2\nmax_phase_iterations = 400\n'
                    '[learner]\nhidden = [16]\nreplay_capacity = 3000\nlearning_starts = 20\n'
                    '[[phase]]\nphase = 1\nthreshold = 0.01\n[[phase]]\nphase = 6\nobservation = "partial"\n'
                    '[[agent]]\nname = "Agent1"\nadvance = "goal_rate"\n')
    run_curriculum(load_curriculum(spec), 0, tmp_path / "run", log=lambda m: None)
    rows = phase_rows(load_run(tmp_path / "run")["Agent1"])
    assert [r["phase"] for r in rows] == [1, 6] and rows[1]["observation"] == "partial"
    for r in rows:  # reached <=> some evaluation met the threshold, and then the cumulative count is where it did
        assert r["reached"] == (r["best_goal_rate"] >= r["threshold"])
        assert (r["cumulative_steps"] is None) == (not r["reached"])
    assert main(["hfo", "report", str(tmp_path / "run"), "--png", str(tmp_path / "f.png")]) == 0
    out = capsys.readouterr().out
    assert "phase 6 (partial, goalie none, sparse reward, to 1.00)" in out and "the paper's Table 3: full observation 710, partial 980" in out
    assert (tmp_path / "f.png").read_bytes()[:4] == b"\x89PNG"
    assert main(["hfo", "report", str(tmp_path)]) != 0  # no agent folder there: one line
    assert "holds no agent's progress.json" in capsys.readouterr().err


class Killed(Exception):
    """A kill of a curriculum run at a chosen point."""


def _checkpointing_curriculum(tmp_path, phases, replay_capacity=5000):
    """A tiny curriculum of ``phases`` (none advances: threshold 1.0) that checkpoints every 300 iterations."""
    from intertask.envs.hfo.curriculum import load_curriculum

    spec = tmp_path / "c.toml"
    spec.write_text('[curriculum]\neval_every = 150\neval_episodes = 2\nmax_phase_iterations = 900\ncheckpoint_every = 300\n'
                    f'[learner]\nhidden = [16]\nreplay_capacity = {replay_capacity}\nlearning_starts = 20\n'
                    + "".join(f"[[phase]]\nphase = {k}\nthreshold = 1.0\n" for k in phases)
                    + '[[agent]]\nname = "A"\nadvance = "goal_rate"\n')
    return load_curriculum(spec)


@pytest.mark.parametrize("phase_start,replay_capacity", [("continue", 5000), ("restart", 5000), ("continue", 400)])
def test_a_phase_killed_mid_way_resumes_from_its_checkpoint_as_if_unbroken(tmp_path, phase_start, replay_capacity):
    import dataclasses

    from intertask.envs.hfo.curriculum import run_curriculum

    # capacity 400: the memory has wrapped by phase 2's checkpoint, and goes back into its slots
    s = dataclasses.replace(_checkpointing_curriculum(tmp_path, [1, 2], replay_capacity), phase_start=phase_start)
    whole = run_curriculum(s, 0, tmp_path / "whole", log=lambda m: None)
    if phase_start == "restart":  # killed in phase 2 before its first checkpoint: it begins again from phase1.npz, restarted once
        def kill_before_the_checkpoint(m):
            if m.startswith("A phase 2:"):
                raise Killed

        with pytest.raises(Killed):
            run_curriculum(s, 0, tmp_path / "early", log=kill_before_the_checkpoint)
        assert not (tmp_path / "early" / "A" / "phase2.partial.npz").exists()
        assert _without_wall(run_curriculum(s, 0, tmp_path / "early", log=lambda m: None)["phases"]) == _without_wall(whole["phases"])
    seen = []

    def kill_in_phase_2(m):
        seen.append(m)
        if m.startswith("A phase 2:") and (tmp_path / "cut" / "A" / "phase2.partial.npz").is_file():
            raise Killed  # after phase 2's first checkpoint

    with pytest.raises(Killed):
        run_curriculum(s, 0, tmp_path / "cut", log=kill_in_phase_2)
    saved = json.loads((tmp_path / "cut" / "A" / "progress.json").read_text())
    assert [p["phase"] for p in saved["phases"]] == [1] and saved["current"]["phase"] == 2
    from intertask.envs.hfo.report import load_run, phase_in_progress, report_text

    cur = phase_in_progress(load_run(tmp_path / "cut")["A"])  # the report shows the phase as of its checkpoint
    assert cur["phase"] == 2 and cur["phase_steps"] >= 300 and cur["evaluations"][0]["cumulative_steps"] == saved["phases"][0]["steps"] + saved["current"]["trainer"]["rows"][0]["steps"]
    assert "phase 2 in progress (its last checkpoint): " in report_text(load_run(tmp_path / "cut"))
    lines = []
    resumed = run_curriculum(s, 0, tmp_path / "cut", log=lines.append)
    assert any(m.startswith("A: resuming phase 2 at ") for m in lines)
    assert _without_wall(resumed["phases"]) == _without_wall(whole["phases"])  # identical, wrapped memory or not
    a, b = PDDPG.from_file(tmp_path / "whole/A/phase2.npz"), PDDPG.from_file(tmp_path / "cut/A/phase2.npz")
    assert all(np.array_equal(x, y) for x, y in zip(a.actor_outputs(np.eye(59, dtype=np.float32)), b.actor_outputs(np.eye(59, dtype=np.float32))))
    assert np.array_equal(a.replay.arrays()["s"], b.replay.arrays()["s"])  # the same minibatches drew the same weights
    assert not (tmp_path / "cut" / "A" / "phase2.partial.npz").exists()
    assert "current" not in json.loads((tmp_path / "cut" / "A" / "progress.json").read_text())


def test_a_run_killed_between_its_checkpoint_files_resumes_from_the_learners_own(tmp_path, monkeypatch):
    """The partial learner file carries the trainer's state: progress.json lagging behind it changes nothing."""
    from intertask.envs.hfo import curriculum
    from intertask.envs.hfo.curriculum import run_curriculum

    s = _checkpointing_curriculum(tmp_path, [1])
    whole = run_curriculum(s, 0, tmp_path / "whole", log=lambda m: None)
    real = curriculum._write_progress

    def killed_before_the_progress_file(out, progress):
        if "current" in progress:
            raise Killed  # the partial learner file is written; progress.json is not
        real(out, progress)

    monkeypatch.setattr(curriculum, "_write_progress", killed_before_the_progress_file)
    with pytest.raises(Killed):
        run_curriculum(s, 0, tmp_path / "cut", log=lambda m: None)
    monkeypatch.setattr(curriculum, "_write_progress", real)
    assert (tmp_path / "cut/A/phase1.partial.npz").is_file() and not (tmp_path / "cut/A/progress.json").exists()
    lines = []
    resumed = run_curriculum(s, 0, tmp_path / "cut", log=lines.append)
    assert any(m.startswith("A: resuming phase 1 at ") for m in lines)
    assert _without_wall(resumed["phases"]) == _without_wall(whole["phases"])

    def killed_after_the_progress_file(out, progress):
        real(out, progress)
        if "current" in progress:
            raise Killed

    monkeypatch.setattr(curriculum, "_write_progress", killed_after_the_progress_file)
    with pytest.raises(Killed):
        run_curriculum(s, 0, tmp_path / "old", log=lambda m: None)
    monkeypatch.setattr(curriculum, "_write_progress", real)
    partial = tmp_path / "old/A/phase1.partial.npz"
    PDDPG.from_file(partial).save(partial)  # a checkpoint of an earlier version: its trainer state only in progress.json
    assert PDDPG.from_file(partial).saved_extra is None
    (tmp_path / "junk.npz").write_bytes(b"PK\x03\x04" + b"\x00" * 50)
    from intertask.learners.pddpg import saved_extra

    with pytest.raises(ValueError, match="junk.npz is truncated or damaged"):  # read_npz's line, as for every npz
        saved_extra(tmp_path / "junk.npz")
    lines = []
    resumed = run_curriculum(s, 0, tmp_path / "old", log=lines.append)
    assert any(m.startswith("A: resuming phase 1 at ") for m in lines)  # from the checkpoint, not afresh
    assert _without_wall(resumed["phases"]) == _without_wall(whole["phases"])


def _without_wall(d):
    if isinstance(d, dict):
        return {k: _without_wall(v) for k, v in d.items() if k != "wall_s"}
    if isinstance(d, list):
        return [_without_wall(v) for v in d]
    return d


def test_curriculum_workers_train_agents_at_once_as_one_after_another_would(tmp_path, capsys):
    from intertask.cli import main
    from intertask.experiments.store import lock_directory

    spec = tmp_path / "c.toml"
    spec.write_text('[curriculum]\neval_every = 100\neval_episodes = 2\nmax_phase_iterations = 200\n'
                    '[learner]\nhidden = [16]\nreplay_capacity = 3000\nlearning_starts = 20\n'
                    '[[phase]]\nphase = 1\n[[agent]]\nname = "A"\nadvance = "goal_rate"\n'
                    '[[agent]]\nname = "B"\nadvance = "goal_rate"\n')
    assert main(["hfo", "curriculum", str(spec), "--out", str(tmp_path / "one")]) == 0
    assert main(["hfo", "curriculum", str(spec), "--workers", "2", "--out", str(tmp_path / "two")]) == 0
    out = capsys.readouterr().out
    assert "A phase 1: " in out and "B phase 1: " in out
    for name in ("A", "B"):
        one, two = (json.loads((tmp_path / d / name / "progress.json").read_text()) for d in ("one", "two"))
        assert _without_wall(one) == _without_wall(two) and one["phases"][0]["steps"] >= 200
    assert _without_wall(json.loads((tmp_path / "one/A/progress.json").read_text())) != _without_wall(
        json.loads((tmp_path / "one/B/progress.json").read_text()))  # two agents, two seeds
    folder = tmp_path / "three" / "A"
    folder.mkdir(parents=True)
    held = lock_directory(folder, "curriculum.lock", "the agent folder", "hfo curriculum run")
    try:  # another run holds A's folder: B still trains, A is named in one line, exit 2
        assert main(["hfo", "curriculum", str(spec), "--workers", "2", "--out", str(tmp_path / "three")]) == 2
    finally:
        held.close()
    err = capsys.readouterr().err
    assert err.startswith("intertask: error: A: ") and "is in use by another hfo curriculum run" in err and err.count("\n") == 1
    assert not (tmp_path / "three/A/progress.json").exists() and (tmp_path / "three/B/progress.json").exists()
    (tmp_path / "file").write_text("")
    assert main(["hfo", "curriculum", str(spec), "--out", str(tmp_path / "file")]) == 2  # said once, not once per agent
    assert capsys.readouterr().err == f"intertask: error: --out {tmp_path / 'file'} exists and is not a directory\n"
    # --agent names a list of agents; an unknown name is refused before any trains
    assert main(["hfo", "curriculum", str(spec), "--agent", "B, A", "--workers", "2", "--out", str(tmp_path / "four")]) == 0
    assert (tmp_path / "four/A/progress.json").exists() and (tmp_path / "four/B/progress.json").exists()
    assert main(["hfo", "curriculum", str(spec), "--agent", "B", "--out", str(tmp_path / "five")]) == 0
    assert not (tmp_path / "five/A").exists() and (tmp_path / "five/B/progress.json").exists()
    capsys.readouterr()
    assert main(["hfo", "curriculum", str(spec), "--agent", "A,Agent9", "--out", str(tmp_path / "six")]) == 2
    assert capsys.readouterr().err == "intertask: error: unknown agent 'Agent9'; the spec has: A, B\n"
    assert not (tmp_path / "six").exists()


@pytest.mark.slow
def test_curriculum_on_a_local_ray_instance_trains_as_local_processes_do(tmp_path, capsys):
    ray = pytest.importorskip("ray")
    from intertask.cli import main

    spec = tmp_path / "c.toml"
    spec.write_text('[curriculum]\neval_every = 100\neval_episodes = 2\nmax_phase_iterations = 200\n'
                    '[learner]\nhidden = [16]\nreplay_capacity = 3000\nlearning_starts = 20\n'
                    '[[phase]]\nphase = 1\n[[agent]]\nname = "A"\nadvance = "goal_rate"\n'
                    '[[agent]]\nname = "B"\nadvance = "goal_rate"\n')
    try:  # a machine that cannot start Ray at all (no shared memory, ...) is not our defect
        ray.init(num_cpus=2, include_dashboard=False, log_to_driver=False)
    except Exception as e:  # noqa: BLE001
        pytest.skip(f"cannot start a local Ray instance here: {e}")
    try:
        assert main(["hfo", "curriculum", str(spec), "--backend", "ray", "--workers", "0", "--out", str(tmp_path / "ray")]) == 0
    finally:
        ray.shutdown()
    assert main(["hfo", "curriculum", str(spec), "--out", str(tmp_path / "local")]) == 0
    for name in ("A", "B"):
        on_ray, local = (json.loads((tmp_path / d / name / "progress.json").read_text()) for d in ("ray", "local"))
        assert _without_wall(on_ray) == _without_wall(local)


def test_curriculum_backend_errors_are_one_line_before_any_agent_trains(tmp_path, capsys, monkeypatch):
    import sys

    from intertask.cli import main

    spec = tmp_path / "c.toml"
    spec.write_text('[curriculum]\n[[phase]]\nphase = 1\n[[agent]]\nname = "A"\nadvance = "goal_rate"\n')
    assert main(["hfo", "curriculum", str(spec), "--address", "ray://example:10001", "--out", str(tmp_path / "a")]) == 2
    assert capsys.readouterr().err == "intertask: error: --address is the address of a Ray cluster: it needs --backend ray\n"
    monkeypatch.setitem(sys.modules, "ray", None)  # 'import ray' raises ImportError, as where it is not installed
    assert main(["hfo", "curriculum", str(spec), "--backend", "ray", "--out", str(tmp_path / "b")]) == 2
    assert "--backend ray needs Ray, which is not installed: pip install 'intertask[ray]'" in capsys.readouterr().err
    assert not (tmp_path / "a").exists() and not (tmp_path / "b").exists()
    assert main(["hfo", "curriculum", str(spec), "--agent", "A,", "--out", str(tmp_path / "c")]) == 2
    assert capsys.readouterr().err == "intertask: error: --agent 'A,' has an empty name; name agents separated by commas, e.g. Agent3,Agent4\n"
    assert main(["hfo", "curriculum", str(spec), "--reuse", str(tmp_path / "none"), "--out", str(tmp_path / "d")]) == 2
    assert capsys.readouterr().err == f"intertask: error: --reuse {tmp_path / 'none'} is not a directory\n"
    (tmp_path / "d").mkdir()
    assert main(["hfo", "curriculum", str(spec), "--reuse", str(tmp_path / "d"), "--out", str(tmp_path / "d")]) == 2
    assert capsys.readouterr().err == f"intertask: error: --reuse {tmp_path / 'd'} is the --out directory itself\n"
    assert list((tmp_path / "d").iterdir()) == []
