"""Server Job Scheduling: queue dynamics, masking, baselines, seeding, curve validation, faces."""

from __future__ import annotations

import json
import re

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import intertask.envs  # noqa: F401  (registers the Gymnasium ids)
from intertask.envs.sjs import evaluate as sjs_evaluate
from intertask.envs.sjs.cli import main as sjs_main
from intertask.envs.sjs.env import ServerJobScheduling
from intertask.envs.sjs.evaluate import evaluate, evaluate_networks
from intertask.envs.sjs.gym_env import ServerJobSchedulingEnv
from intertask.networks import FeedForwardNetworks
from intertask.envs.sjs.utilities import PROVISIONAL_V1, load_curves, make_curves

LINEAR = make_curves("linear-test", {1: [[0, 0], [200, -200]], 2: [[0, 0], [200, -400]]})  # u = -t, -2t: rewards read off by hand


# ---- the queue, by hand ------------------------------------------------------------------------------------------
def _reference_episode(types, initial, arrivals, width, ranges, utility, pick):
    """A plain-Python SJS episode: a list of (type, created) in queue order; ``pick(k, counts, oldest)`` -> bin."""
    queue = [(int(types[j]), 0, j) for j in range(initial)]
    out = []
    for k in range(initial + arrivals):
        counts = np.zeros(utility.shape[0] * ranges, int)
        oldest = np.full(counts.size, -1)
        for jt, created, j in queue:
            b = jt * ranges + min((k - created) // width, ranges - 1)
            counts[b] += 1
            if oldest[b] < 0:
                oldest[b] = j
        b = pick(k, counts, oldest)
        i = next(i for i, (_, _, j) in enumerate(queue) if j == oldest[b])
        jt, created, _ = queue.pop(i)
        reward = utility[jt, k + 1 - created]
        if k < arrivals:
            queue.append((int(types[initial + k]), k + 1, initial + k))
        out.append((counts, b, reward))
    return out


def test_queue_dynamics_on_a_tiny_case_by_hand():
    # 3 preloaded jobs, 2 arrivals, ages in ranges of 2 timesteps (100 ranges): 5 timesteps
    task = ServerJobScheduling(2, LINEAR, age_ranges=100, initial_jobs=3, arrival_steps=2)
    batch = task.batch(1, seed=3)
    types = batch.job_type[0]
    counts, mask = batch.observe()
    # timestep 0: the 3 preloaded jobs, age 0, all in the youngest range of their type
    expected = np.zeros(200, int)
    for jt in types[:3]:
        expected[jt * 100] += 1
    assert (counts[0] == expected).all() and (mask[0] == (expected > 0)).all()
    # serve the first job's bin: its oldest job is job 0, completion time 1, reward u(1)
    r = batch.step(np.array([types[0] * 100]))
    assert r[0] == pytest.approx(-(1.0 if types[0] == 0 else 2.0))
    assert batch.served[0, 0] == 1 and batch.last_completion[0] == 1
    # timestep 1: jobs 1, 2 (age 1) and the first arrival (job 3, age 0), still range 0
    counts, _ = batch.observe()
    assert counts[0].sum() == 3 and counts[0, types[3] * 100] >= 1
    # after_removal (seed 002's s'): the queue before the arrival joined
    assert batch.after_removal[0].sum() == 2
    # timestep 2: serve job 3's bin -> its oldest is the oldest job of that type; then job ages 2 fall in range 1
    batch.step(np.array([types[3] * 100]))
    counts, _ = batch.observe()  # timestep 2: ages 2 (preloaded) and 1 (job 4)
    for j in (1, 2):
        if not batch.served[0, j]:
            assert counts[0, types[j] * 100 + 1] >= 1
    # play to the end with FIFO and compare every step with the plain-Python reference
    def fifo(k, c, o):
        return min((b for b in range(c.size) if c[b]), key=lambda b: o[b])

    ref = _reference_episode(types, 3, 2, 2, 100, task.utility_table, fifo)
    batch.reset()
    for counts_ref, b_ref, reward_ref in ref:
        counts, _ = batch.observe()
        assert (counts[0] == counts_ref).all()
        assert batch.step(np.array([b_ref]))[0] == pytest.approx(reward_ref)
    assert batch.done.all() and batch.observe()[0].sum() == 0


def test_a_full_episode_matches_the_plain_python_reference_under_random_bins():
    task = ServerJobScheduling(4)
    batch = task.batch(1, seed=11)
    rng = np.random.default_rng(0)

    def ref_pick(k, c, o):
        return int(rng.choice(np.flatnonzero(c)))

    ref = _reference_episode(batch.job_type[0], 100, 100, 50, 4, task.utility_table, ref_pick)
    total = 0.0
    for counts_ref, b_ref, reward_ref in ref:
        counts, mask = batch.observe()
        assert (counts[0] == counts_ref).all() and mask[0, b_ref]
        total += batch.step(np.array([b_ref]))[0]
        assert batch.after_removal[0].sum() == counts_ref.sum() - 1
    assert batch.scores[0] == pytest.approx(total) == pytest.approx(sum(r for _, _, r in ref))
    assert batch.done.all()


def test_names_objects_and_sizes():
    t2, t4 = ServerJobScheduling(2), ServerJobScheduling(4)
    assert t2.variable_names == ("job1_age0-49", "job1_age50-99", "job1_age100-149", "job1_age150-199",
                                 "job2_age0-49", "job2_age50-99", "job2_age100-149", "job2_age150-199")
    assert len(t4.variable_names) == len(t4.action_names) == 16
    assert t4.action_names[8] == "serve_job3_age0-49"
    assert t4.objects == {"job type": ("job1", "job2", "job3", "job4")}


# ---- masking ------------------------------------------------------------------------------------------------------
def test_the_batch_api_refuses_an_empty_bin():
    batch = ServerJobScheduling(2).batch(4, seed=0)
    _, mask = batch.observe()
    assert not mask[:, [1, 2, 3, 5, 6, 7]].any()  # at the start every job is age 0
    with pytest.raises(ValueError, match=r"episode 0: action 3 \(serve_job1_age150-199\) chooses an empty bin"):
        batch.step(np.array([3, 0, 0, 0]))
    with pytest.raises(ValueError, match="actions are bins 0..7"):
        batch.step(np.array([8, 0, 0, 0]))


def test_the_gymnasium_face_on_an_empty_bin():
    env = ServerJobSchedulingEnv(job_types=2, empty_bin="raise")
    _, info = env.reset(seed=0)
    assert info["action_mask"].tolist() == [1, 0, 0, 0, 1, 0, 0, 0]
    with pytest.raises(ValueError, match=r"action 2 \(serve_job1_age100-149\) chooses an empty bin"):
        env.step(2)
    # the default: the oldest job of the chosen type (or of the queue), reported in info
    env = ServerJobSchedulingEnv(job_types=2)
    _, info = env.reset(seed=0)
    _, reward, *_, info = env.step(2)
    assert info["fallback"] and info["served_action"] == 0 and reward == pytest.approx(PROVISIONAL_V1(1, 1))
    _, _, *_, info = env.step(4)
    assert not info["fallback"] and info["served_action"] == 4
    with pytest.raises(ValueError, match="empty_bin must be one of"):
        ServerJobSchedulingEnv(empty_bin="ignore")


@pytest.mark.parametrize("job_types", [2, 4])
def test_gymnasium_check_env_and_a_full_episode(job_types):
    env = gym.make("intertask/ServerJobScheduling-v0", job_types=job_types)
    check_env(env.unwrapped, skip_render_check=True)
    obs, info = env.reset(seed=5)
    assert obs.shape == (4 * job_types,) and obs.sum() == 100 and info["utilities"] == "provisional-v1"
    total, steps, terminated = 0.0, 0, False
    while not terminated:
        obs, reward, terminated, truncated, info = env.step(int(np.flatnonzero(info["action_mask"])[0]))
        assert reward <= 0 and not truncated and not info["fallback"]
        total += reward
        steps += 1
    assert steps == 200 and obs.sum() == 0 and info["action_mask"].sum() == 0


# ---- the compiled loop --------------------------------------------------------------------------------------------
def _play_in_python(task, n, seed, choose):
    """Scores of ``n`` episodes stepped through SJSBatch with a Python policy ``choose(batch) -> actions``."""
    batch = task.batch(n, seed=seed)
    while not batch.done.all():
        batch.step(choose(batch))
    return batch.scores


def _fifo_actions(batch):
    return np.where(batch.counts > 0, batch.oldest, np.iinfo(np.int64).max).argmin(axis=1)


def _greedy_actions(batch):
    task = batch.task
    out = np.empty(batch.n, np.int64)
    for e in range(batch.n):
        best = None
        for b in np.flatnonzero(batch.counts[e]):
            j = batch.oldest[e, b]
            c = batch.t[e] + 1 - task.created[j]
            u = task.utility_table[batch.job_type[e, j]]
            key = (u[c] - u[min(c + 1, 200)], -j)
            if best is None or key > best[0]:
                best = (key, b)
        out[e] = best[1]
    return out


@pytest.mark.parametrize("job_types", [2, 4])
def test_the_compiled_loop_plays_the_same_episodes_as_the_step_api(job_types):
    task = ServerJobScheduling(job_types)
    for policy, choose in (("fifo", _fifo_actions), ("greedy", _greedy_actions)):
        compiled = evaluate(job_types, policy, 6, seed=2).scores
        assert compiled == pytest.approx(_play_in_python(task, 6, 2, choose), abs=1e-9)
    # a network policy: the argmax of a fixed linear map of the counts (no ties)
    rng = np.random.default_rng(1)
    w = rng.normal(size=(task.n_actions, task.n_inputs))
    bias = rng.normal(size=task.n_actions) * 1e-3
    nets = FeedForwardNetworks.from_linear(w, bias[None])

    def net_actions(batch):
        out = batch.counts * sjs_evaluate.INPUT_SCALE @ w.T + bias
        return np.where(batch.counts > 0, out, -np.inf).argmax(axis=1)

    assert evaluate_networks(task, nets, 4, seed=9)[0] == pytest.approx(_play_in_python(task, 4, 9, net_actions), abs=1e-9)


def test_baselines_rank_random_fifo_greedy_under_the_default_curves():
    # measured (seed 0, 10,000 episodes): 2 types  random -8305, fifo -8033, greedy -5422;
    #                                     4 types  random -7912, fifo -6520, greedy -5037
    # paired differences (same episodes) over 4,000 episodes have a standard error of 10-15
    margins = {2: (100, 1500), 4: (500, 800)}
    for job_types, (fifo_over_random, greedy_over_fifo) in margins.items():
        r, f, g = (evaluate(job_types, p, 4000, seed=1).scores for p in ("random", "fifo", "greedy"))
        assert (f - r).mean() > fifo_over_random
        assert (g - f).mean() > greedy_over_fifo


def test_same_seed_same_scores_and_independent_of_batch_size_and_workers(monkeypatch):
    a = evaluate(4, "random", 250, seed=7)
    assert (evaluate(4, "random", 250, seed=7).scores == a.scores).all()
    assert not np.allclose(evaluate(4, "random", 250, seed=8).scores, a.scores)
    assert (evaluate(4, "random", 100, seed=7).scores == a.scores[:100]).all()  # episode i is episode i
    monkeypatch.setattr(sjs_evaluate, "CHUNK_EPISODES", 7)
    assert (evaluate(4, "random", 250, seed=7).scores == a.scores).all()
    monkeypatch.undo()
    assert (evaluate(4, "random", 250, seed=7, workers=2).scores == a.scores).all()
    # common random numbers: every policy meets the same jobs in episode i
    t = ServerJobScheduling(4)
    assert (t.draw_episodes(5, 7)[0] == t.batch(5, seed=7).job_type).all()


def test_a_population_is_evaluated_per_network_independently_of_its_neighbours():
    task = ServerJobScheduling(2)
    rng = np.random.default_rng(3)
    w = rng.normal(size=(3, 8, 8))
    pop = FeedForwardNetworks.from_linear(w, activation="sigmoid")
    scores = evaluate_networks(task, pop, 5, seed=4, first_episode=10)
    assert scores.shape == (3, 5)
    alone = evaluate_networks(task, FeedForwardNetworks.from_linear(w[1], activation="sigmoid"), 5, seed=4, first_episode=10)
    assert (alone[0] == scores[1]).all()
    own = evaluate_networks(task, pop, 5, seed=4, common_episodes=False)
    assert (own[0] == evaluate_networks(task, FeedForwardNetworks.from_linear(w[0], activation="sigmoid"), 5, seed=4)[0]).all()
    with pytest.raises(ValueError, match="sjs2 networks need 8 inputs and 8 outputs"):
        evaluate_networks(task, FeedForwardNetworks.from_linear(np.zeros((16, 16))), 5)


def test_a_network_with_a_hidden_node():
    # inputs 0..7, outputs 8..15, hidden 16: hidden = count of job1_age0-49; output job2_age0-49 = -hidden, others 0
    task = ServerJobScheduling(2)
    net = FeedForwardNetworks(
        n_inputs=8, n_outputs=8, n_nodes=np.array([17]), eval_start=np.array([0, 2]), eval_node=np.array([16, 12]),
        eval_bias=np.zeros(2), eval_response=np.ones(2), eval_activation=np.zeros(2, np.int64),
        link_start=np.array([0, 1, 2]), link_src=np.array([0, 16]), link_weight=np.array([1.0, -1.0]),
    )
    from intertask.networks import network_outputs

    rng = np.random.default_rng(0)
    for x in rng.uniform(0, 5, (5, 8)):  # the hidden node passes -x0 to output 4 (node 12); every other output reads 0
        want = np.zeros(8)
        want[4] = -x[0]
        assert np.allclose(net.activate(0, x), want)
        compiled = np.zeros(8)
        network_outputs(0, x, 1.0, 8, net.eval_start, net.eval_node, net.eval_bias, net.eval_response, net.eval_activation,
                        net.link_start, net.link_src, net.link_weight, np.zeros(17), compiled)
        assert np.allclose(compiled, want)
    # with type-1 jobs young and queued, every bin but job2_age0-49 reads 0 and ties break at random: a legal policy
    assert np.isfinite(evaluate_networks(task, net, 3, seed=0)).all()
    with pytest.raises(ValueError, match="a link comes from a node outside its network"):
        FeedForwardNetworks(**{**net.__dict__, "link_src": np.array([0, 17])})


# ---- the utility curves -------------------------------------------------------------------------------------------
def test_the_provisional_curves():
    c = load_curves()
    assert c.name == "provisional-v1" and c.provisional and c.job_types == 4
    table = c.table(4)
    assert (table <= 0).all() and (np.diff(table, axis=1) <= 0).all()
    assert c(2, 50) == -10 and c(2, 60) == pytest.approx(-26) and c(1, 100) == -30
    assert c(3, 100) == 2 * c(1, 100)  # type 3 shaped like type 1
    step = make_curves("step", {1: [[0, 0], [100, 0], [100, -50], [200, -50]]})
    assert step(1, 99.5) == 0 and step(1, 100) == -50


BAD_CURVES = [
    ({1: [[0, 0], [200, -10]], 2: [[0, 5], [200, -10]]}, r"job type 2: utility must not be positive, got u\(0\) = 5"),
    ({1: [[0, 0], [100, -20], [200, -10]]}, r"job type 1: utility must not increase with completion time, got u\(100\) = -20 then u\(200\) = -10"),
    ({1: [[0, 0], [200, -1]], 3: [[0, 0], [200, -1]]}, "is missing job type 2"),
    ({1: [[0, 0], [150, -1]]}, "breakpoints must run from t = 0 to t = 200"),
    ({1: [[0, 0], [120, -1], [100, -2], [200, -3]]}, "breakpoint times must not decrease"),
    ({1: [[0, 0], ["a", -1], [200, -3]]}, "a breakpoint is a pair of numbers"),
    ({"one": [[0, 0], [200, -1]]}, "job types are numbered 1, 2, ..."),
    ({1: [[0, 0]]}, "at least two breakpoints"),
]


@pytest.mark.parametrize("curves, message", BAD_CURVES)
def test_bad_curve_sets_are_refused_in_one_line(curves, message, tmp_path):
    with pytest.raises(ValueError, match=message) as err:
        make_curves("bad", curves)
    assert "\n" not in str(err.value)
    # the same from a file, the message naming the file
    path = tmp_path / "bad.json"
    path.write_text(json.dumps({"name": "bad", "curves": {str(k): v for k, v in curves.items()}}))
    with pytest.raises(ValueError, match=re.escape(f"{path}: curve set 'bad'")):
        load_curves(path)


@pytest.mark.parametrize(
    "kwargs, message",
    [
        ({"job_types": 3}, "job_types must be 2 .* or 4 .*, got 3"),
        ({"job_types": 4, "age_ranges": 3}, "age_ranges must split the ages 0-200 into equal whole ranges .*got 3"),
        ({"job_types": 4, "utilities": make_curves("two", {1: [[0, 0], [200, -1]], 2: [[0, 0], [200, -1]]})}, "curve set 'two' has no curve for job type 3"),
        ({"job_types": 2, "utilities": "provisional-v9"}, "utilities must be a curve set name"),
        ({"job_types": 2, "initial_jobs": 150, "arrival_steps": 100}, "at most 200"),
    ],
)
def test_bad_task_settings_are_refused_in_one_line(kwargs, message):
    with pytest.raises(ValueError, match=message):
        ServerJobScheduling(**kwargs)


def test_curve_files_toml_and_json(tmp_path):
    toml = tmp_path / "mine.toml"
    toml.write_text('name = "mine"\ndescription = "test"\n[curves]\n1 = [[0, 0], [200, -100]]\n2 = [[0, 0], [50, 0], [200, -300]]\n')
    c = load_curves(toml)
    assert c.name == "mine" and not c.provisional and c(2, 125) == pytest.approx(-150)
    assert evaluate(2, "fifo", 10, utilities=str(toml)).utilities == "mine"
    js = tmp_path / "mine.json"
    js.write_text(json.dumps({"name": "provisional-v1", "curves": {"1": [[0, 0], [200, -1]]}}))
    with pytest.raises(ValueError, match="name of a built-in curve set"):
        load_curves(js)
    js.write_text(json.dumps({"curves": {"1": [[0, 0], [200, -1]]}}))
    with pytest.raises(ValueError, match="needs a non-empty 'name'"):
        load_curves(js)
    js.write_text('{"name": "x", "curvs": {}}')
    with pytest.raises(ValueError, match="unknown key 'curvs'"):
        load_curves(js)
    (tmp_path / "broken.toml").write_text("name = \n")
    with pytest.raises(ValueError, match="not valid TOML"):
        load_curves(tmp_path / "broken.toml")


# ---- registry and command line ------------------------------------------------------------------------------------
def test_the_task_registry_entry():
    from intertask.envs.registry import get_task

    family = get_task("sjs")
    task = family.build({"job_types": 4}, {}, seed=3)
    assert task.job_types == 4 and task.curves.name == "provisional-v1" and task.seed == 3
    assert family.object_names(task) == {"job type": ("job1", "job2", "job3", "job4")}
    assert family.metric.higher_is_better and family.time_unit == "generations"
    assert set(family.trainers) == {"population"} and family.mappings == ("full", "incomplete", "learned")
    assert family.section["job_types"].check(3, "source.job_types") is not None
    assert family.metric.check_threshold(-8150) is None and family.metric.check_threshold(10) is not None
    from intertask._lazy import resolve

    check_pair = resolve(family.check_pair)
    assert check_pair({"job_types": 2}, {"job_types": 4}) is None and check_pair({"job_types": 4}, {"job_types": 2}) is not None


def test_the_hand_coded_mappings_of_seed_002():
    from intertask.envs.registry import get_task

    family = get_task("sjs")
    src, tgt = family.build({"job_types": 2}, {}, 0), family.build({"job_types": 4}, {}, 0)
    full = family.build_mapping(src, tgt, "full")
    # chi_H: type 1 -> 1 and 3, type 2 -> 2 and 4, the same age range, for counts and actions
    assert full.chi_x["job3_age50-99"] == "job1_age50-99" and full.chi_x["job4_age150-199"] == "job2_age150-199"
    assert full.chi_x["job2_age0-49"] == "job2_age0-49" and full.chi_a["serve_job4_age100-149"] == "serve_job2_age100-149"
    assert full.is_complete and full.variable_index_map() == [0, 1, 2, 3, 4, 5, 6, 7] * 2 and full.action_index_map() == [0, 1, 2, 3, 4, 5, 6, 7] * 2
    part = family.build_mapping(src, tgt, "incomplete")
    # chi_I: types 1 and 2 to themselves, types 3 and 4 unmapped
    assert part.variable_index_map() == list(range(8)) + [None] * 8 and part.action_index_map() == list(range(8)) + [None] * 8
    assert not part.is_complete
    with pytest.raises(ValueError, match="no mapping 'hand'"):
        family.build_mapping(src, tgt, "hand")
    with pytest.raises(ValueError, match="same age ranges"):
        family.build_mapping(src, family.build({"job_types": 4}, {"age_ranges": 5}, 0), "full")


def _cli(argv, capsys):
    """Run ``intertask`` (its own ``main`` once ``sjs`` is hooked into it, else this module's parser)."""
    import argparse

    import intertask.cli as top

    sub = next(a for a in top.build_parser()._actions if isinstance(a, argparse._SubParsersAction))
    rc = (top.main if "sjs" in sub.choices else sjs_main)(argv)
    out = capsys.readouterr()
    return rc, out.out, out.err


def test_cli_eval_json(capsys):
    rc, out, _ = _cli(["sjs", "eval", "--job-types", "4", "--policy", "greedy", "--episodes", "50", "--seed", "1", "--json"], capsys)
    assert rc == 0
    d = json.loads(out)
    assert {"mean_utility", "std_utility", "episodes", "utilities"} <= set(d)
    assert d["episodes"] == 50 and d["utilities"] == "provisional-v1" and d["mean_utility"] < 0
    assert d["mean_utility"] == pytest.approx(evaluate(4, "greedy", 50, seed=1).mean_utility, abs=1e-3)
    rc, out, _ = _cli(["sjs", "eval", "--episodes", "5"], capsys)
    assert rc == 0 and "provisional-v1 (PROVISIONAL" in out


def test_cli_bad_input_is_one_line_and_exit_2(capsys, tmp_path):
    bad = tmp_path / "up.toml"
    bad.write_text('name = "up"\n[curves]\n1 = [[0, -5], [200, 0]]\n2 = [[0, 0], [200, -1]]\n')
    rc, _, err = _cli(["sjs", "eval", "--utilities", str(bad)], capsys)
    assert rc == 2 and err.startswith("intertask: error: ") and err.count("\n") == 1 and "must not increase" in err
    with pytest.raises(SystemExit) as exit_:
        _cli(["sjs", "eval", "--job-types", "3"], capsys)
    assert exit_.value.code == 2
