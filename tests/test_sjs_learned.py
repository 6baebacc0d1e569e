"""SJS's learned mapping (seed 002 §6.2): the recorded tuples, the learned correspondence, bad requests."""

from __future__ import annotations

import numpy as np
import pytest

from intertask.envs.registry import get_task
from intertask.envs.sjs.env import ServerJobScheduling
from intertask.envs.sjs.learned import RECORD_POLICY, learn_sjs_mapping, object_layout, record_transitions
from intertask.transfer.learned import LearnedMappingError


def test_tuples_have_the_shapes_of_the_task_and_a_random_legal_policy():
    task = ServerJobScheduling(4, seed=3)
    t = record_transitions(task, 450, seed=3)  # 2 whole episodes and the start of a third
    assert len(t) == 450 and t.s.shape == t.s2.shape == (450, 16) and t.r.shape == (450,) and t.policy == RECORD_POLICY
    assert t.s[np.arange(450), t.a].min() >= 1  # every action served a non-empty bin
    assert (t.s2.sum(axis=1) == t.s.sum(axis=1) - 1).all()  # s': one job fewer, the arrival not yet in
    assert np.isin(np.arange(16), t.a).all() and (t.r <= 0).all()
    again = record_transitions(task, 450, seed=3)
    assert np.array_equal(again.a, t.a) and np.array_equal(again.s2, t.s2)  # all from the seed
    assert not np.array_equal(record_transitions(task, 450, seed=4).a, t.a)
    layout = object_layout(task)
    assert layout.types == {"job type": ("job1", "job2", "job3", "job4")} and layout.variables["job3"] == (8, 9, 10, 11)


def test_next_state_is_taken_after_the_removal_and_before_the_arrival():
    # a tiny seeded case with one-timestep age ranges, so every job ages into the next bin each step;
    # the expected s and s' are rebuilt here from the episode's job types alone
    task = ServerJobScheduling(2, age_ranges=200, seed=5, initial_jobs=4, arrival_steps=2)
    n_jobs = task.config.n_jobs
    t = record_transitions(task, 2 * n_jobs, seed=5)
    job_types, _ = task.draw_episodes(2, 5)
    R = task.age_ranges
    for e in range(2):
        queue = [(int(job_types[e, j]), 0) for j in range(4)]  # (type, creation time)

        def counts(at, jobs):
            c = np.zeros(2 * R)
            for typ, created in jobs:
                c[typ * R + min(at - created, R - 1)] += 1
            return c

        for k in range(n_jobs):
            row = e * n_jobs + k
            assert np.array_equal(t.s[row], counts(k, queue))
            a = int(t.a[row])
            served = next(j for j in queue if j[0] * R + min(k - j[1], R - 1) == a)
            queue.remove(served)
            assert np.array_equal(t.s2[row], counts(k + 1, queue)), (e, k)  # aged one step, served job gone, no arrival
            if k < 2:
                queue.append((int(job_types[e, 4 + k]), k + 1))  # the arrival joins only in the next s
                assert not np.array_equal(t.s2[row], counts(k + 1, queue))


def test_learned_mapping_on_a_seeded_run_is_not_chi_h_under_the_provisional_curves():
    # docs/results_seed002_sjs.md, "rho_L": with a random recording policy the job-type classifier cannot tell
    # source types 1 and 2 apart (they arrive alike; only r's fit to the served bin tells), so every target type
    # lands on job2; the actions follow the served job's utility, which under provisional-v1 is not chi_H's
    src, tgt = ServerJobScheduling(2, seed=0), ServerJobScheduling(4, seed=0)
    lm = learn_sjs_mapping(src, tgt, 2000, 2000, classifier="ripper", seed=0)
    hand = get_task("sjs").build_mapping(src, tgt, "full")
    assert lm.objects == {"job1": "job2", "job2": "job2", "job3": "job2", "job4": "job2"}
    assert lm.mapping.chi_x != hand.chi_x and lm.mapping.chi_a != hand.chi_a
    assert lm.actions["serve_job1_age50-99"] == "serve_job1_age50-99" and lm.actions["serve_job2_age0-49"] == "serve_job2_age0-49"
    assert lm.actions["serve_job3_age50-99"] == "serve_job1_age100-149"  # type 3 costs twice type 1: it looks like an older type-1 job
    assert sum(lm.actions[a] == hand.chi_a[a] for a in tgt.action_names) == 8
    assert sum(lm.confusion["job type"]["job1"].values()) == 2000


def test_learned_is_a_registered_sjs_mapping_kind():
    assert "learned" in get_task("sjs").mappings


@pytest.mark.parametrize("n, message", [(0, "positive whole number"), (3, "cannot train the action classifier on 8 classes")])
def test_too_few_tuples_are_refused_in_one_line(n, message):
    src, tgt = ServerJobScheduling(2), ServerJobScheduling(4)
    with pytest.raises((ValueError, LearnedMappingError), match=message) as err:
        learn_sjs_mapping(src, tgt, n, 100, classifier="tree")
    assert "\n" not in str(err.value)


def test_mapping_learn_cli_takes_sjs_tasks_and_writes_a_loadable_file(capsys, tmp_path):
    import json

    from intertask.cli import main
    from intertask.transfer.mapping import load_mapping

    out = tmp_path / "chi_l.json"
    rc = main(["mapping", "learn", "--source", "sjs2", "--target", "sjs4", "--source-tuples", "600", "--target-tuples", "400",
               "--classifier", "tree", "--seed", "2", "--out", str(out), "--json"])
    assert rc == 0
    d = json.loads(capsys.readouterr().out)
    assert set(d["objects"]) == {"job1", "job2", "job3", "job4"} and len(d["actions"]) == 16
    assert d["source_tuples"] == 600 and d["target_tuples"] == 400
    saved = json.loads(out.read_text())
    assert saved["provenance"]["utilities"] == "provisional-v1" and saved["provenance"]["seed"] == 2
    assert "--source sjs2 --target sjs4" in saved["provenance"]["command"]
    m = load_mapping(out, ServerJobScheduling(2), ServerJobScheduling(4))
    assert set(m.chi_a) == set(ServerJobScheduling(4).action_names)
    assert saved["actions"] == {a: m.chi_a[a] for a in saved["actions"]}
    # the text form prints chi_L beside chi_H
    assert main(["mapping", "learn", "--source", "sjs2", "--target", "sjs4", "--source-tuples", "600", "--target-tuples", "400",
                 "--classifier", "tree", "--seed", "2"]) == 0
    text = capsys.readouterr().out
    assert "chi_L, sjs2 -> sjs4, curves provisional-v1" in text and "600 source and 400 target tuples" in text


@pytest.mark.parametrize("argv, message", [
    (["--source", "sjs2", "--target", "4v3"], "must be the same task"),
    (["--source", "sjs4", "--target", "sjs2"], "at least as many job types"),
    (["--source", "sjs2", "--target", "sjs4", "--field", "20"], "--field does not apply to sjs mappings"),
    (["--source", "3v2", "--target", "4v3", "--utilities", "provisional-v1"], "--utilities does not apply to keepaway"),
])
def test_mapping_learn_cli_refuses_mixed_or_misapplied_requests_in_one_line(capsys, argv, message):
    from intertask.cli import main

    assert main(["mapping", "learn", *argv]) != 0
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and message in err[0]


def test_mapping_learn_cli_names_the_sjs_sizes_it_has(capsys):
    from intertask.cli import main

    with pytest.raises(SystemExit):
        main(["mapping", "learn", "--source", "sjs3", "--target", "sjs4"])
    assert "SJS has 2 or 4 job types" in capsys.readouterr().err


def test_the_shipped_chi_l_file_fits_the_spec_and_is_not_chi_h():
    import json

    from intertask.experiments.spec import load_spec
    from intertask.transfer.mapping import load_mapping

    path = "experiments/mappings/sjs2_sjs4_chi_L_seed0.json"
    src, tgt = ServerJobScheduling(2), ServerJobScheduling(4)
    m = load_mapping(path, src, tgt)
    assert m.chi_a != get_task("sjs").build_mapping(src, tgt, "full").chi_a
    prov = json.loads(open(path).read())["provenance"]
    assert prov["source_tuples"] == prov["target_tuples"] == 10_000 and prov["utilities"] == "provisional-v1"
    spec = load_spec("experiments/seed002_sjs_neat.toml")
    assert any(dict(c.transfer).get("mapping_file") == path for c in spec.conditions)


@pytest.mark.slow
def test_the_shipped_chi_l_file_is_what_its_provenance_command_learns(capsys, tmp_path):
    import json
    import shlex

    from intertask.cli import main

    path = "experiments/mappings/sjs2_sjs4_chi_L_seed0.json"
    shipped = json.loads(open(path).read())
    argv = shlex.split(shipped["provenance"]["command"])[1:]
    out = tmp_path / "again.json"
    argv[argv.index("--out") + 1] = str(out)
    assert main(argv) == 0
    again = json.loads(out.read_text())
    assert again["mapping"] == shipped["mapping"] and again["confusion"] == shipped["confusion"]
