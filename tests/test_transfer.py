"""Inter-task mappings and the transfer functionals, on real tasks and tiny hand-made learners."""

import numpy as np
import pytest

from intertask.envs.keepaway.env import Keepaway
from intertask.learners import CMACSarsa, NeuralSarsa, RBFSarsa, TaskSpec
from intertask.transfer import InterTaskMapping, init_constant, init_random, keepaway_mapping, rho_linear, rho_neural


@pytest.fixture(scope="module")
def tasks():
    return Keepaway(3, 2, field=25.0, policy="external"), Keepaway(4, 3, field=25.0, policy="external"), Keepaway(5, 4, field=25.0, policy="external")


def test_keepaway_mapping_3v2_to_4v3_follows_seed000_table1_and_seed002_table4(tasks):
    s, t, _ = tasks
    m = keepaway_mapping(s, t)
    # seed 000 Table 1 (the rows it lists) and seed 002 Table 4 chi_H
    assert m.chi_x["dist(K1,C)"] == "dist(K1,C)"
    assert m.chi_x["dist(K2,C)"] == "dist(K2,C)"
    assert m.chi_x["dist(K3,C)"] == "dist(K3,C)"
    assert m.chi_x["dist(K4,C)"] == "dist(K3,C)"
    assert m.chi_x["min_dist(K2,T)"] == "min_dist(K2,T)"
    assert m.chi_x["min_dist(K3,T)"] == "min_dist(K3,T)"
    assert m.chi_x["min_dist(K4,T)"] == "min_dist(K3,T)"
    assert m.chi_x["dist(K1,K4)"] == "dist(K1,K3)"
    assert m.chi_x["dist(K1,T3)"] == "dist(K1,T2)"
    assert m.chi_x["dist(T3,C)"] == "dist(T2,C)"
    assert m.chi_x["min_ang(K4,K1,T)"] == "min_ang(K3,K1,T)"
    assert m.chi_a == {"hold": "hold", "pass(K2)": "pass(K2)", "pass(K3)": "pass(K3)", "pass(K4)": "pass(K3)"}
    assert m.is_complete and len(m.chi_x) == 19
    # every source variable is the image of its namesake
    for v in s.variable_names:
        assert m.chi_x[v] == v


def test_incomplete_mapping_leaves_new_objects_unmapped(tasks):
    s, t, _ = tasks
    m = keepaway_mapping(s, t, incomplete=True)
    assert m.chi_x["dist(K4,C)"] is None and m.chi_x["dist(T3,C)"] is None
    assert m.chi_x["dist(K1,K4)"] is None and m.chi_x["min_ang(K4,K1,T)"] is None
    assert m.chi_a["pass(K4)"] is None and m.chi_a["pass(K3)"] == "pass(K3)"
    assert not m.is_complete


def test_chain_4v3_to_5v4(tasks):
    _, t, u = tasks
    m = keepaway_mapping(t, u)
    assert m.chi_x["dist(K5,C)"] == "dist(K4,C)" and m.chi_x["dist(T4,C)"] == "dist(T3,C)"
    assert m.chi_a["pass(K5)"] == "pass(K4)" and len(m.chi_x) == 25


def test_mapping_names_are_checked(tasks):
    s, t, _ = tasks
    with pytest.raises(ValueError, match=r"target state variable 'dist\(K9,C\)'.*does not have"):
        InterTaskMapping.between(s, t, {"dist(K9,C)": "dist(K1,C)"}, {})
    with pytest.raises(ValueError, match=r"maps 'dist\(K4,C\)' to 'dist\(K4,C\)', which the source task does not have"):
        InterTaskMapping.between(s, t, {"dist(K4,C)": "dist(K4,C)"}, {})
    with pytest.raises(ValueError, match=r"target action 'shoot'"):
        InterTaskMapping.between(s, t, {}, {"shoot": "hold"})
    with pytest.raises(ValueError, match="fewer players"):
        keepaway_mapping(t, s)


def _specs():
    src = TaskSpec("toy-src", ("a", "b"), (1.0, 2.0), (4.0, 8.0), 2, n_agents=2, action_names=("hold", "p1"))
    tgt = TaskSpec("toy-tgt", ("a", "b", "c"), (1.0, 1.0, 1.0), (4.0, 8.0, 4.0), 3, n_agents=3, action_names=("hold", "p1", "p2"))
    return src, tgt


@pytest.mark.parametrize("memory", ["dense", "hashed"])
def test_rho_cmac_copies_tile_weights_and_averages_the_rest(memory):
    src_spec, tgt_spec = _specs()
    kw = dict(num_tilings=4, memory=memory, memory_size=4096)
    src = CMACSarsa(src_spec, **kw)
    tgt = CMACSarsa(tgt_spec, **kw)
    m = InterTaskMapping.between(src_spec, tgt_spec, {"a": "a", "b": "b", "c": "a"}, {"hold": "hold", "p1": "p1", "p2": "p1"})
    w = src.weights[src.weight_set(0)]
    # train two source tiles by hand: var a (width 1) tiling 1 tile 2 action hold; var b (width 2) tiling 0 tile 1 action p1
    w[src.index(0, 1, 2, 0)] = 3.0
    w[src.index(1, 0, 1, 1)] = 5.0
    info = rho_linear(src, tgt, m)
    for agent in range(3):
        wt = tgt.weights[tgt.weight_set(agent)]
        assert wt[tgt.index(0, 1, 2, 0)] == 3.0  # same variable, same width: the same tile
        assert wt[tgt.index(2, 1, 2, 0)] == 3.0  # c <- a
        # b has width 2 in the source, 1 in the target: target tiles 2 and 3 of tiling 0 (centres 2.5, 3.5)
        # lie in source tile 1 ([2, 4)); action p1 and p2 <- p1
        for t in (2, 3):
            assert wt[tgt.index(1, 0, t, 1)] == 5.0
            assert wt[tgt.index(1, 0, t, 2)] == 5.0
        # everything else without a trained source gets the average of the initialised weights
        copied = [3.0, 3.0, 5.0, 5.0, 5.0, 5.0]
        assert wt[tgt.index(0, 0, 0, 0)] == pytest.approx(np.mean(copied))
        assert wt[tgt.index(2, 3, 1, 2)] == pytest.approx(np.mean(copied))
    assert info["copied"] == 6


def test_rho_rbf_uses_the_same_addressing():
    src_spec, tgt_spec = _specs()
    src = RBFSarsa(src_spec, num_tilings=4, memory="dense")
    tgt = RBFSarsa(tgt_spec, num_tilings=4, memory="dense")
    m = InterTaskMapping.between(src_spec, tgt_spec, {"a": "a", "b": "b"}, {"hold": "hold", "p1": "p1"})
    src.weights[0, src.index(0, 2, 1, 1)] = -2.0
    rho_linear(src, tgt, m)
    assert tgt.weights[0, tgt.index(0, 2, 1, 1)] == -2.0
    assert tgt.weights[0, tgt.index(2, 0, 0, 2)] == -2.0  # unmapped variable / action: the average (of one weight)


def test_rho_neural_copies_named_inputs_and_old_units_and_averages_new_weights():
    src_spec, tgt_spec = _specs()
    src = NeuralSarsa(src_spec, n_hidden=3, seed=1)
    tgt = NeuralSarsa(tgt_spec, n_hidden=5, seed=2)
    m = InterTaskMapping.between(src_spec, tgt_spec, {"a": "a", "b": "b", "c": "a"}, {"hold": "hold", "p1": "p1", "p2": "p1"})
    s = src.network(0)
    info = rho_neural(src, tgt, m)
    t = tgt.network(1)
    mean_w1, mean_w2 = s["W1"].mean(), s["W2"].mean()
    # old hidden units keep their weights from the old inputs (a, b) and their biases
    assert np.array_equal(t["W1"][:3, :2], s["W1"])
    assert np.array_equal(t["b1"][:3], s["b1"])
    # new input c (a "similar variable" in chi_X, but rho_NN does not borrow) and new hidden units: average
    assert np.allclose(t["W1"][:, 2], mean_w1) and np.allclose(t["W1"][3:, :], mean_w1)
    assert np.allclose(t["b1"][3:], s["b1"].mean())
    # outputs hold, p1 and the extra output keep their weights from old hidden units; p2 is new
    assert np.array_equal(t["W2"][0, :3], s["W2"][0]) and np.array_equal(t["W2"][1, :3], s["W2"][1])
    assert np.array_equal(t["W2"][3, :3], s["W2"][2])  # the extra (never legal) output
    assert np.allclose(t["W2"][2], mean_w2) and np.allclose(t["W2"][:, 3:], mean_w2)
    assert info == {"copied_inputs": 2, "new_inputs": 1, "copied_outputs": 3, "new_outputs": 1, "new_hidden": 2}
    # the mapping mode copies through chi_X / chi_A instead
    rho_neural(src, tgt, m, mode="mapping")
    t = tgt.network(0)
    assert np.array_equal(t["W1"][:3, 2], s["W1"][:, 0]) and np.array_equal(t["W2"][2, :3], s["W2"][1])


def test_transfer_carries_the_source_keepers_greedy_choices(tasks):
    s, t, _ = tasks
    rng = np.random.default_rng(0)
    src = CMACSarsa(s)
    src.weights[0][:] = rng.normal(0, 1, src.weights[0].size)
    names_s, names_t = list(s.variable_names), list(t.variable_names)

    def states(n):
        return [rng.uniform(0, 1, len(names_s)) * np.array(s.max_values) for _ in range(n)]

    # 3v2 -> 3v2: the identity mapping copies every weight, so every greedy choice is the source's
    same = CMACSarsa(Keepaway(3, 2, field=25.0, policy="external"))
    rho_linear(src, same, keepaway_mapping(s, s))
    for x in states(100):
        assert np.argmax(same.q_values(0, x)) == np.argmax(src.q_values(0, x))
    # 3v2 -> 4v3 on states where K4 and T3 stand where chi_X says (K3's and T2's values): the target's
    # choice among hold / pass K2 / pass K3 is the source's in most states (chance: one in three);
    # not in all, since the duplicated variables' tiles add their own source weights to each action
    m = keepaway_mapping(s, t)
    tgt = CMACSarsa(t)
    rho_linear(src, tgt, m)
    agree = 0
    for x in states(300):
        x4 = np.array([x[names_s.index(m.chi_x[v])] for v in names_t])
        agree += int(np.argmax(tgt.q_values(2, x4)[:3]) == np.argmax(src.q_values(0, x)))
    assert agree >= 0.7 * 300  # 0.81 measured


def test_controls_set_every_weight():
    src_spec, _ = _specs()
    a = CMACSarsa(src_spec, num_tilings=4, memory="dense")
    init_constant(a, 1.0)
    assert np.all(a.weights == 1.0)
    init_random(a, 0.0, 0.5, seed=3)
    w1 = a.weights.copy()
    assert w1.min() >= 0.0 and w1.max() < 0.5 and w1.std() > 0.1
    init_random(a, 0.0, 0.5, seed=3)
    assert np.array_equal(a.weights, w1)
    with pytest.raises(ValueError, match="low < high"):
        init_random(a, 1.0, 0.5)
