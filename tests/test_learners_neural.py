"""Sarsa with a one-hidden-layer network: sizes, forward pass, backprop step vs numpy."""

import numpy as np
import pytest

from intertask.learners import neural
from intertask.learners.neural import NeuralSarsa
from intertask.learners.spec import TaskSpec
from intertask.rng import world_seeds


def keepaway_like(n_vars, n_actions, n_agents=1):
    return TaskSpec(f"k{n_vars}", [f"s{i}" for i in range(n_vars)], [2.0] * n_vars,
                    [35.0] * n_vars, n_actions, n_agents=n_agents)


def tiny(**kw):
    # 2 inputs (max values 10 and 20), 3 hidden, 2 actions (+1 never-legal output)
    spec = TaskSpec("tiny", ["a", "b"], [2.0, 4.0], [10.0, 20.0], 2)
    kw.setdefault("epsilon", 0.0)
    return NeuralSarsa(spec, n_hidden=3, **kw)


def set_net(L, W1, b1, W2, b2):
    net = L.network(0)
    net["W1"][...] = W1
    net["b1"][...] = b1
    net["W2"][...] = W2
    net["b2"][...] = b2


W1 = np.array([[0.5, -1.0], [0.25, 0.75], [-0.5, 0.1]])
B1 = np.array([0.1, -0.2, 0.3])
W2 = np.array([[1.0, -2.0, 0.5], [0.3, 0.4, -0.6], [2.0, 2.0, 2.0]])
B2 = np.array([0.05, 1.5, -0.5])


def np_forward(x, W1, b1, W2, b2):
    h = 1.0 / (1.0 + np.exp(-(W1 @ x + b1)))
    return h, W2 @ h + b2


def test_paper_sizes():
    assert NeuralSarsa(keepaway_like(13, 3)).sizes == (13, 20, 4)
    assert NeuralSarsa(keepaway_like(19, 4)).sizes == (19, 30, 5)
    assert NeuralSarsa(keepaway_like(13, 3), extra_outputs=0).sizes == (13, 20, 3)
    with pytest.raises(ValueError, match="no paper size for 7"):
        NeuralSarsa(keepaway_like(7, 3))
    assert NeuralSarsa(keepaway_like(7, 3), n_hidden=12).sizes == (7, 12, 4)


def test_defaults_and_initial_weights():
    L = NeuralSarsa(keepaway_like(19, 4, n_agents=4))
    k = L.kernel
    assert (k.alpha, k.gamma, k.lam, k.epsilon) == (0.001, 1.0, 0.0, 0.01)
    for name in ("W1", "b1", "W2", "b2"):
        arr = getattr(k, name)
        assert np.abs(arr).max() <= 0.1 and np.abs(arr).max() > 0.05 and arr.std() > 0.03
    assert not np.array_equal(k.W1[0], k.W1[1])  # each keeper its own random start
    np.testing.assert_array_equal(NeuralSarsa(keepaway_like(19, 4, 4), seed=3).kernel.W1,
                                  NeuralSarsa(keepaway_like(19, 4, 4), seed=3).kernel.W1)
    assert not np.array_equal(NeuralSarsa(keepaway_like(19, 4), seed=3).kernel.W1,
                              NeuralSarsa(keepaway_like(19, 4), seed=4).kernel.W1)


def test_forward_pass_against_numpy():
    L = tiny()
    set_net(L, W1, B1, W2, B2)
    s = np.array([4.0, 5.0])
    x = s / [10.0, 20.0]  # input_scaling="max"
    # by hand for hidden unit 0: z = 0.5 * 0.4 - 1.0 * 0.25 + 0.1 = 0.05
    assert (W1 @ x + B1)[0] == pytest.approx(0.05)
    _, y = np_forward(x, W1, B1, W2, B2)
    np.testing.assert_allclose(L.q_values(0, s), y, rtol=1e-14)
    L2 = tiny(input_scaling="width")
    set_net(L2, W1, B1, W2, B2)
    np.testing.assert_allclose(L2.q_values(0, s), np_forward(s / [2.0, 4.0], W1, B1, W2, B2)[1])


def test_one_backprop_step_against_numpy():
    L = tiny(alpha=0.01, gamma=0.9)
    set_net(L, W1, B1, W2, B2)
    s0, s1 = np.array([4.0, 5.0]), np.array([9.0, 2.0])
    x0, x1 = s0 / [10, 20], s1 / [10, 20]
    h0, y0 = np_forward(x0, W1, B1, W2, B2)
    _, y1 = np_forward(x1, W1, B1, W2, B2)
    rng = world_seeds(0, 1)
    a0 = L.start_episode(0, s0, rng)
    assert a0 == int(np.argmax(y0[:2]))  # output 2 (never legal) is the largest but not chosen
    assert y0[2] > y0[:2].max()
    a1 = L.step(0, 4.0, s1, rng)
    assert a1 == int(np.argmax(y1[:2]))
    delta = 4.0 + 0.9 * y1[a1] - y0[a0]
    # gradient of y_a0 at s0
    gW2 = np.zeros_like(W2)
    gW2[a0] = h0
    gb2 = np.zeros(3)
    gb2[a0] = 1.0
    dh = W2[a0] * h0 * (1 - h0)
    gW1, gb1 = np.outer(dh, x0), dh
    net = L.network(0)
    np.testing.assert_allclose(net["W1"], W1 + 0.01 * delta * gW1, rtol=1e-13)
    np.testing.assert_allclose(net["b1"], B1 + 0.01 * delta * gb1, rtol=1e-13)
    np.testing.assert_allclose(net["W2"], W2 + 0.01 * delta * gW2, rtol=1e-13)
    np.testing.assert_allclose(net["b2"], B2 + 0.01 * delta * gb2, rtol=1e-13)
    # the terminal update: delta = r - Q(s1, a1) with the updated weights
    new = {k: v.copy() for k, v in net.items()}
    h1n, y1n = np_forward(x1, new["W1"], new["b1"], new["W2"], new["b2"])
    L.end_episode(0, 2.0)
    d2 = 2.0 - y1n[a1]
    expect_b2 = new["b2"].copy()
    expect_b2[a1] += 0.01 * d2
    np.testing.assert_allclose(net["b2"], expect_b2, rtol=1e-13)
    np.testing.assert_allclose(net["b1"], new["b1"] + 0.01 * d2 * new["W2"][a1] * h1n * (1 - h1n),
                               rtol=1e-13)


def test_gradient_formula_against_finite_differences():
    x = np.array([0.4, 0.25])
    a, eps = 1, 1e-6
    h, _ = np_forward(x, W1, B1, W2, B2)
    analytic = np.outer(W2[a] * h * (1 - h), x)
    numeric = np.zeros_like(W1)
    for k in range(3):
        for i in range(2):
            Wp, Wm = W1.copy(), W1.copy()
            Wp[k, i] += eps
            Wm[k, i] -= eps
            numeric[k, i] = (np_forward(x, Wp, B1, W2, B2)[1][a]
                             - np_forward(x, Wm, B1, W2, B2)[1][a]) / (2 * eps)
    np.testing.assert_allclose(analytic, numeric, rtol=1e-7)


def test_accumulating_traces_with_lambda():
    L = tiny(alpha=0.01, gamma=1.0, lam=0.5)
    set_net(L, W1, B1, W2, B2)
    s = [np.array([4.0, 5.0]), np.array([9.0, 2.0]), np.array([1.0, 18.0])]
    xs = [v / [10, 20] for v in s]
    rng = world_seeds(0, 1)
    p = {"W1": W1.copy(), "b1": B1.copy(), "W2": W2.copy(), "b2": B2.copy()}
    e = {k: np.zeros_like(v) for k, v in p.items()}
    acts = [L.start_episode(0, s[0], rng)]
    for t, r in ((1, 3.0), (2, 1.0)):
        acts.append(L.step(0, r, s[t], rng))
        _, yn = np_forward(xs[t], **p)
        hp, yp = np_forward(xs[t - 1], **p)
        assert acts[t] == int(np.argmax(yn[:2]))
        a = acts[t - 1]
        delta = r + yn[acts[t]] - yp[a]
        g = {k: np.zeros_like(v) for k, v in p.items()}
        g["W2"][a] = hp
        g["b2"][a] = 1.0
        dh = p["W2"][a] * hp * (1 - hp)
        g["W1"] = np.outer(dh, xs[t - 1])
        g["b1"] = dh
        for k in p:
            e[k] = 0.5 * e[k] + g[k]
            p[k] = p[k] + 0.01 * delta * e[k]
    for k, v in L.network(0).items():
        np.testing.assert_allclose(v, p[k], rtol=1e-12)
    np.testing.assert_allclose(L.kernel.eb2[0], e["b2"])


def test_never_legal_output_is_never_chosen_nor_trained():
    L = tiny(epsilon=0.5)
    L.network(0)["b2"][2] = 1000.0
    before = L.network(0)["W2"][2].copy()
    rng = world_seeds(1, 1)
    acts = [L.start_episode(0, [5.0, 5.0], rng)]
    for t in range(300):
        acts.append(L.step(0, 1.0, [t % 10, (3 * t) % 20], rng))
    L.end_episode(0, 1.0)
    assert set(acts) == {0, 1}
    np.testing.assert_array_equal(L.network(0)["W2"][2], before)
    assert L.network(0)["b2"][2] == 1000.0


def test_ties_random_and_determinism():
    L = tiny(init_range=0.0)  # all weights 0: every action ties
    rng = world_seeds(5, 1)
    counts = np.bincount([L.greedy_action(0, [1.0, 1.0], rng) for _ in range(2000)], minlength=3)
    assert counts[2] == 0 and 880 < counts[0] < 1120
    runs = []
    for _ in range(2):
        L = NeuralSarsa(keepaway_like(13, 3, 2), seed=9, epsilon=0.1)
        rng = world_seeds(2, 1)
        states = np.random.default_rng(0).random((60, 13)) * 30
        acts = []
        for e in range(6):
            acts.append(L.start_episode(e % 2, states[10 * e], rng))
            for d in range(1, 10):
                acts.append(L.step(e % 2, 2.0, states[10 * e + d], rng))
            L.end_episode(e % 2, 1.0)
        runs.append((acts, L.kernel.W1.copy()))
    assert runs[0][0] == runs[1][0]
    np.testing.assert_array_equal(runs[0][1], runs[1][1])


def test_shared_weights_and_bad_arguments():
    L = NeuralSarsa(keepaway_like(13, 3, 3), shared_weights=True)
    assert L.kernel.W1.shape == (1, 20, 13)
    rng = world_seeds(0, 1)
    s = np.full(13, 5.0)
    a = L.start_episode(1, s, rng)
    before = L.q_values(0, s)[a]
    L.end_episode(1, 50.0)
    assert L.q_values(0, s)[a] > before  # agent 1's update is agent 0's too
    with pytest.raises(ValueError, match="input_scaling"):
        NeuralSarsa(keepaway_like(13, 3), input_scaling="std")
    with pytest.raises(ValueError, match="n_hidden"):
        NeuralSarsa(keepaway_like(13, 3), n_hidden=0)
    with pytest.raises(ValueError, match="13 values"):
        L.step(0, 1.0, np.zeros(12), rng)
    with pytest.raises(ValueError, match="wrong number"):
        neural.start_episode(L.kernel, 0, np.zeros(12), rng, 0)
    with pytest.raises(ValueError, match="start_episode"):
        L.step(0, 1.0, s, rng)
