"""Sarsa with Gaussian RBFs on the CMAC tiles: feature values, update by hand, addressing."""

import math

import numpy as np
import pytest

from intertask.learners import rbf
from intertask.learners.cmac import CMACSarsa
from intertask.learners.rbf import RBFSarsa
from intertask.learners.spec import TaskSpec
from intertask.rng import world_seeds


def spec1(width=2.0, max_value=30.0, n_actions=2):
    return TaskSpec("one-var", ["d"], [width], [max_value], n_actions)


def test_defaults():
    L = RBFSarsa(TaskSpec("t", [f"s{i}" for i in range(19)], [3.0] * 19, [35.0] * 19, 4))
    k = L.kernel
    assert (k.alpha, k.gamma, k.lam, k.epsilon, k.sigma, k.radius) == (0.125, 1.0, 0.0, 0.01, 0.25, 1)
    assert L.spread == "sumsq" and k.n_active == 3 * 32 * 19
    assert L.weights.shape == (1, 2**20) and not L.weights.any()


def test_feature_values_at_3_1_with_width_2():
    # x = 3.1 / 2 = 1.55 tile widths; q = 49.  Tiling j contains x in tile
    # t_j = (49 - j) // 32 (1 for j <= 17, 0 after) centred at t + j/32 + 1/2; the state
    # activates t_j - 1, t_j, t_j + 1 with phi = exp(-(x - c)^2 / (2 * 0.25^2)).
    L = RBFSarsa(spec1(), memory="dense")
    # dense index by hand: tiles -2..16 (radius 1), origin -2, T = 19, index = ((a T) + t + 2) 32 + j
    assert L.tile_range(0) == (-2, 16) and L.tile_origin == -2

    def index(j, t, a):
        return (a * 19 + t + 2) * 32 + j

    idx, phi = L.features([3.1], a=1)
    got = dict(zip(idx.tolist(), phi.tolist()))
    assert len(got) == 96
    x = 1.55
    for j in range(32):
        tj = (49 - j) // 32
        for t in (tj - 1, tj, tj + 1):
            c = t + j / 32 + 0.5
            assert got[index(j, t, 1)] == pytest.approx(math.exp(-((x - c) ** 2) / 0.125), rel=1e-12)
    # a few by name: tiling 0's own tile is centred at 1.5 -> exp(-0.05^2 / 0.125) = exp(-0.02)
    assert got[index(0, 1, 1)] == pytest.approx(math.exp(-0.02), rel=1e-13)
    assert got[index(0, 0, 1)] == pytest.approx(math.exp(-1.05**2 * 8), rel=1e-12)
    assert got[index(0, 2, 1)] == pytest.approx(math.exp(-0.95**2 * 8), rel=1e-12)
    # tiling 18 is in tile 0, centred at 18/32 + 1/2 = 1.0625: d = 0.4875
    assert got[index(18, 0, 1)] == pytest.approx(math.exp(-0.4875**2 * 8), rel=1e-13)


def test_feature_values_at_tile_edges_and_other_sigma():
    L = RBFSarsa(spec1(width=1.0), memory="dense", sigma=0.5, radius=2, num_tilings=4)
    idx, phi = L.features([2.0], a=0)  # q = 8, u = 0: tilings 0 in tile 2, 1..3 in tile 1
    assert len(phi) == 5 * 4
    expected = []
    for j in range(4):
        tj = (8 - j) // 4
        for t in range(tj - 2, tj + 3):
            expected.append(math.exp(-((2.0 - (t + j / 4 + 0.5)) ** 2) / (2 * 0.25)))
    np.testing.assert_allclose(np.sort(phi), np.sort(expected), rtol=1e-12)


def _dense_index(L, j, t, a):
    return ((a * L.kernel.n_tiles) + t - L.tile_origin) * L.kernel.num_tilings + j


def _hand_features_j2(x):
    """J = 2, width 1, sigma 0.25, radius 1: {(j, t): phi} for value x (hand formulas)."""
    q = math.floor(2 * x)
    out = {}
    for j in range(2):
        tj = (q - j) // 2
        for t in (tj - 1, tj, tj + 1):
            c = t + j / 2 + 0.5
            out[(j, t)] = math.exp(-((x - c) ** 2) * 8)
    return out


@pytest.mark.parametrize("spread", ["sumsq", "sum", "count"])
def test_terminal_update_by_hand(spread):
    L = RBFSarsa(spec1(width=1.0, max_value=6.0), num_tilings=2, memory="dense", epsilon=0.0,
                 spread=spread)
    rng = world_seeds(0, 1)
    a = L.start_episode(0, [0.3], rng)
    L.end_episode(0, 2.0)  # delta = 2 - 0
    # x = 0.3: tiling 0 tiles -1, 0, 1 (centres -0.5, 0.5, 1.5); tiling 1 tiles -2, -1, 0
    # (centres -1, 0, 1): phi = exp(-8 d^2) for d = .8, -.2, -1.2, 1.3, .3, -.7
    phi = _hand_features_j2(0.3)
    assert set(phi) == {(0, -1), (0, 0), (0, 1), (1, -2), (1, -1), (1, 0)}
    assert phi[(0, 0)] == pytest.approx(math.exp(-0.32)) and phi[(1, -1)] == pytest.approx(math.exp(-0.72))
    values = np.array(list(phi.values()))
    N = {"sumsq": (values**2).sum(), "sum": values.sum(), "count": 6.0}[spread]
    for (j, t), p in phi.items():
        assert L.weights[0, _dense_index(L, j, t, a)] == pytest.approx(0.125 / N * 2.0 * p, rel=1e-12)
    assert np.count_nonzero(L.weights) == 6
    q = L.q_values(0, [0.3])[a]
    assert q == pytest.approx(0.125 * 2.0 * (values**2).sum() / N, rel=1e-12)
    if spread == "sumsq":  # normalised LMS: Q(s, a) moves by exactly alpha * delta
        assert q == pytest.approx(0.25, rel=1e-12)


def test_step_update_by_hand():
    L = RBFSarsa(spec1(width=1.0, max_value=6.0), num_tilings=2, memory="dense",
                 epsilon=0.0, gamma=0.9)
    view = L.dense_view()
    view[0, 1] = 1.0  # action 1 preferred everywhere (all phi > 0)
    rng = world_seeds(0, 1)
    assert L.start_episode(0, [0.3], rng) == 1
    f0, f1 = _hand_features_j2(0.3), _hand_features_j2(0.8)
    q0, q1 = sum(f0.values()), sum(f1.values())
    assert L.q_values(0, [0.8])[1] == pytest.approx(q1, rel=1e-12)
    assert L.step(0, 3.0, [0.8], rng) == 1
    delta = 3.0 + 0.9 * q1 - q0
    N = sum(p * p for p in f0.values())
    for (j, t), p in f0.items():
        assert L.weights[0, _dense_index(L, j, t, 1)] == pytest.approx(1.0 + 0.125 / N * delta * p)
    changed = np.flatnonzero(L.weights[0] != np.where(np.arange(L.weights.shape[1]) >=
                                                       L.weights.shape[1] // 2, 1.0, 0.0))
    assert len(changed) == 6


def test_replacing_traces_take_feature_values():
    L = RBFSarsa(spec1(width=1.0, max_value=12.0), num_tilings=2, memory="dense",
                 epsilon=0.0, lam=0.5)
    rng = world_seeds(0, 1)
    L.start_episode(0, [0.3], rng)
    f0 = _hand_features_j2(0.3)
    n = L.kernel.n_traces[0]
    assert n == 6
    np.testing.assert_allclose(np.sort(L.kernel.trace_val[0, :n]), np.sort(list(f0.values())))
    L.step(0, 1.0, [5.3], rng)  # far away: old traces decay by 0.5, those < 0.01 go
    vals = np.sort(L.kernel.trace_val[0, :L.kernel.n_traces[0]])
    kept = sorted([0.5 * p for p in f0.values() if 0.5 * p >= 0.01] + list(_hand_features_j2(5.3).values()))
    np.testing.assert_allclose(vals, kept)


def test_rbf_and_cmac_share_the_weight_addressing():
    spec = TaskSpec("t", [f"s{i}" for i in range(13)], [2.0] * 13, [35.0] * 13, 3)
    c, r = CMACSarsa(spec), RBFSarsa(spec)
    for v, j, t, a in [(0, 0, 0, 0), (5, 17, 3, 2), (12, 31, -1, 1), (7, 4, 16, 0)]:
        assert c.index(v, j, t, a) == r.index(v, j, t, a)
    # the CMAC's active tiles are the RBF's central tiles, with the largest phi per tiling
    idx_c, _ = c.features(np.full(13, 7.3), a=2)
    idx_r, phi_r = r.features(np.full(13, 7.3), a=2)
    assert set(idx_c) <= set(idx_r)
    central = dict(zip(idx_r.tolist(), phi_r.tolist()))
    assert min(central[i] for i in idx_c) >= math.exp(-2)  # within half a tile of the centre


def test_rbf_speed_path_matches_direct_exp():
    L = RBFSarsa(spec1(width=3.0, max_value=40.0), memory="dense")
    for u in (0.0, 0.25, 0.6, 0.999999):
        rbf._gaussians(L.kernel, 0, u)
        k = np.arange(96)
        d = (k + u) / 32 - 1.5
        got = L.kernel.g[0, 32:128][::-1]
        np.testing.assert_allclose(got, np.exp(-d * d * 8), rtol=1e-13)
        assert not L.kernel.g[0, :32].any() and not L.kernel.g[0, 128:].any()


def test_learning_reduces_td_error_on_a_fixed_return():
    # each episode: one decision in s, then reward 10: Q(s, a) -> 10 geometrically
    L = RBFSarsa(TaskSpec("t", ["a", "b"], [2.0, 3.0], [20.0, 20.0], 2), epsilon=0.0)
    rng = world_seeds(0, 1)
    for _ in range(40):
        L.start_episode(0, [4.1, 9.9], rng)
        L.end_episode(0, 10.0)
    assert L.q_values(0, [4.1, 9.9]).max() == pytest.approx(10.0, rel=1e-2)


def test_bad_arguments():
    spec = spec1()
    with pytest.raises(ValueError, match="sigma"):
        RBFSarsa(spec, sigma=0.0)
    with pytest.raises(ValueError, match="spread"):
        RBFSarsa(spec, spread="mean")
    with pytest.raises(ValueError, match="radius"):
        RBFSarsa(spec, radius=-1)
    L = RBFSarsa(spec)
    with pytest.raises(ValueError, match="1 values"):
        L.step(0, 1.0, [1.0, 2.0], world_seeds(0, 1))
    with pytest.raises(ValueError, match="wrong number"):
        rbf.q_values(L.kernel, 0, np.zeros(2))
