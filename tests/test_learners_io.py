"""Weight files: npz round trips without pickle, metadata checks."""

import json
import zipfile

import numpy as np
import pytest

from intertask.learners import LEARNERS, CMACSarsa, NeuralSarsa, RBFSarsa, TaskSpec
from intertask.rng import world_seeds

SPEC = TaskSpec("keepaway-3v2", [f"s{i}" for i in range(13)], [2.0] * 9 + [4.0] * 2 + [10.0] * 2,
                [35.0] * 11 + [180.0] * 2, 3, n_agents=3)
STATES = np.random.default_rng(0).random((40, 13)) * np.array(SPEC.max_values) * 0.6


def train(L, seed=0):
    rng = world_seeds(seed, 1)
    for e in range(4):
        L.start_episode(e % 3, STATES[10 * e], rng)
        for d in range(1, 10):
            L.step(e % 3, float(d), STATES[10 * e + d], rng)
        L.end_episode(e % 3, 2.0)
    return L


MAKERS = {
    "cmac": lambda **kw: CMACSarsa(SPEC, **kw),
    "cmac-dense": lambda **kw: CMACSarsa(SPEC, memory="dense", **kw),
    "rbf": lambda **kw: RBFSarsa(SPEC, memory_size=2**16, **kw),
    "neural": lambda **kw: NeuralSarsa(SPEC, **kw),
}


@pytest.mark.parametrize("name", sorted(MAKERS))
def test_round_trip(name, tmp_path):
    L = train(MAKERS[name]())
    path = L.save(tmp_path / "w")
    assert path.name == "w.npz" and path.exists()
    fresh = MAKERS[name]()
    fresh.load(path)
    for field in L._weight_fields:
        np.testing.assert_array_equal(getattr(fresh.kernel, field), getattr(L.kernel, field))
    for agent in range(3):
        np.testing.assert_array_equal(fresh.q_values(agent, STATES[3]), L.q_values(agent, STATES[3]))
    rebuilt = type(L).from_file(path)
    assert rebuilt.metadata() == L.metadata()
    for field in L._weight_fields:
        np.testing.assert_array_equal(getattr(rebuilt.kernel, field), getattr(L.kernel, field))
    # trained further, the copies stay in step
    train(fresh, seed=5), train(L, seed=5)
    np.testing.assert_array_equal(fresh.q_values(1, STATES[7]), L.q_values(1, STATES[7]))


@pytest.mark.parametrize("name", sorted(MAKERS))
def test_file_is_plain_arrays_with_metadata(name, tmp_path):
    L = MAKERS[name]()
    path = L.save(tmp_path / "w.npz")
    with np.load(path, allow_pickle=False) as f:  # would raise on object arrays
        assert all(f[k].dtype != object for k in f.files)
        meta = json.loads(str(f["__metadata__"][()]))
    assert meta["kind"] == L.kind and meta["task"] == "keepaway-3v2"
    assert meta["variable_names"] == list(SPEC.variable_names)
    assert meta["n_actions"] == 3 and meta["n_agents"] == 3
    assert meta["alpha"] == L.kernel.alpha and meta["epsilon"] == 0.01
    with zipfile.ZipFile(path) as z:
        assert not any(n.endswith(".pkl") for n in z.namelist())
    assert type(LEARNERS[meta["kind"]].from_file(path)) is type(L)


def test_mismatched_files_are_refused_naming_the_difference(tmp_path):
    path = train(CMACSarsa(SPEC)).save(tmp_path / "c.npz")
    other_names = TaskSpec("keepaway-3v2", [f"x{i}" for i in range(13)], SPEC.tile_widths,
                           SPEC.max_values, 3, n_agents=3)
    with pytest.raises(ValueError, match="variable_names"):
        CMACSarsa(other_names).load(path)
    other_task = TaskSpec("keepaway-4v3", SPEC.variable_names, SPEC.tile_widths,
                          SPEC.max_values, 3, n_agents=3)
    with pytest.raises(ValueError, match="task: file has 'keepaway-3v2'"):
        CMACSarsa(other_task).load(path)
    with pytest.raises(ValueError, match="memory_size"):
        CMACSarsa(SPEC, memory_size=2**16).load(path)
    with pytest.raises(ValueError, match="memory"):
        CMACSarsa(SPEC, memory="dense").load(path)
    with pytest.raises(ValueError, match="shared_weights"):
        CMACSarsa(SPEC, shared_weights=True).load(path)
    with pytest.raises(ValueError, match="n_agents"):
        CMACSarsa(SPEC, n_agents=2).load(path)
    with pytest.raises(ValueError, match="kind: file has 'cmac'"):
        RBFSarsa(SPEC).load(path)
    with pytest.raises(ValueError, match="alpha: file has 0.125, learner has 0.25"):
        CMACSarsa(SPEC, alpha=0.25).load(path)
    # hyper-parameters may be waived; sizes may not
    L = CMACSarsa(SPEC, alpha=0.25, epsilon=0.0).load(path, check_hyperparameters=False)
    assert L.kernel.alpha == 0.25 and L.weights.any()
    with pytest.raises(ValueError, match="holds a 'cmac'"):
        NeuralSarsa.from_file(path)


def test_neural_mismatch_and_info_keys(tmp_path):
    path = NeuralSarsa(SPEC, seed=1).save(tmp_path / "n.npz")
    with pytest.raises(ValueError, match="n_hidden"):
        NeuralSarsa(SPEC, n_hidden=10).load(path)
    with pytest.raises(ValueError, match="extra_outputs"):
        NeuralSarsa(SPEC, extra_outputs=0).load(path)
    loaded = NeuralSarsa(SPEC, seed=2).load(path)  # the seed only drew the initial weights
    np.testing.assert_array_equal(loaded.kernel.W1, NeuralSarsa(SPEC, seed=1).kernel.W1)
    assert NeuralSarsa.from_file(path).seed == 1


def test_load_resets_episodes(tmp_path):
    L = CMACSarsa(SPEC, lam=0.5)
    path = L.save(tmp_path / "c.npz")
    L.start_episode(0, STATES[0], world_seeds(0, 1))
    assert L.kernel.in_episode[0] and L.kernel.n_traces[0] > 0
    L.load(path)
    assert not L.kernel.in_episode.any() and not L.kernel.n_traces.any()
    assert (L.kernel.trace_slot == -1).all()


def test_not_a_learner_file(tmp_path):
    np.savez(tmp_path / "x.npz", w=np.zeros(3))
    with pytest.raises(ValueError, match="not an intertask learner file"):
        CMACSarsa(SPEC).load(tmp_path / "x.npz")
