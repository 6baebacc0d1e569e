"""NEAT keepers on Keepaway (issue 17): the compiled phenotype, the generational protocol, rho, learned mappings."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from intertask.envs.keepaway.env import Keepaway
from intertask.envs.keepaway.generations import PopulationTrainer, check_protocol, episodes_per_generation
from intertask.envs.keepaway.objects import learn_keepaway_mapping, object_layout, record_transitions
from intertask.envs.keepaway.population import input_scale, play, python_choice
from intertask.learners.neat import NEATPopulation
from intertask.transfer.learned import LearnedMappingError, learn_mapping
from intertask.transfer.mapping import keepaway_mapping


def _task(n=3, m=2, seed=0):
    return Keepaway(n, m, field=25.0, policy="external", seed=seed, observation="noisy")


def _grown_population(task, seed=3, size=12, generations=6):
    """A population that has bred a few times on random fitness: some genomes carry hidden nodes and new links."""
    pop = NEATPopulation.build(task, seed=seed, pop_size=size)
    rng = np.random.default_rng(seed)
    for _ in range(generations):
        pop.tell(rng.random(pop.size))
    return pop


def test_compiled_choices_equal_python_evaluation_of_the_same_networks():
    task = _task()
    pop = _grown_population(task)
    nets = pop.networks()
    assert nets.n_inputs == 13 and nets.n_outputs == 3
    played = play(task, nets, np.arange(nets.size), np.full(nets.size, 2), seed=5, first_world=0, record=400)
    d = played.decisions
    assert len(d["action"]) >= 100
    scale = input_scale(task)
    for w, obs, a in zip(d["world"], d["obs"], d["action"]):
        assert int(a) in python_choice(nets, int(w), obs, scale)
    # the inputs are scaled by fixed constants, the same in every task size
    assert set(np.round(1 / scale, 6)) == set(np.round(1 / input_scale(_task(4, 3)), 6)) == {25.0, 180.0}


def test_the_papers_episode_counts_and_protocol_checks():
    assert episodes_per_generation(3, 2) == 6000 and episodes_per_generation(4, 3) == 10000
    assert check_protocol(0, 1000) == (0, 1000)
    for bad in ((-1, 1000), (100, 15), (100, 0), (1.5, 1000)):
        with pytest.raises(ValueError, match="must be"):
            check_protocol(*bad)


def _one_generation(seed):
    task = _task(seed=seed)
    pop = NEATPopulation.build(task, seed=seed, pop_size=10)
    tr = PopulationTrainer(task, pop, seed, episodes=20, champion_episodes=20)
    tr.run(episodes=1)
    return tr, pop


def test_same_seed_same_generation():
    a, pa = _one_generation(7)
    b, pb = _one_generation(7)
    assert a.log.scores == b.log.scores and a.log.times == b.log.times and a.log.best_fitness == b.log.best_fitness
    assert json.dumps(pa.to_dict(), sort_keys=True) == json.dumps(pb.to_dict(), sort_keys=True)
    assert a.generations == 1 and a.n_episodes == 1 and a.training_episodes == 20
    assert a.time == pytest.approx(a.log.times[0]) and a.time > 0  # hours of the 20 fitness episodes only
    assert a.log.champion_hours[0] > 0


def test_a_population_of_another_task_size_is_refused(tmp_path):
    pop = NEATPopulation.build(_task(), seed=1, pop_size=4)
    path = pop.save(tmp_path / "pop.json")
    with pytest.raises(ValueError, match="keepaway-3v2 .*13 inputs, 3 outputs.*19 state variables and 4 actions"):
        NEATPopulation.from_file(path, task=_task(4, 3))
    with pytest.raises(ValueError, match="13 inputs"):
        PopulationTrainer(_task(4, 3), pop, 0)


def test_rho_h_and_rho_i_translate_a_keepaway_population():
    from intertask.transfer.neat import rho_population

    src_task, tgt_task = _task(), _task(4, 3)
    src = NEATPopulation.build(src_task, seed=2, pop_size=6)
    for kind, incomplete in (("rho_H", False), ("rho_I", True)):
        tgt = NEATPopulation.build(tgt_task, seed=2, pop_size=6)
        info = rho_population(src, tgt, keepaway_mapping(src_task, tgt_task, incomplete=incomplete))
        assert info["functional"] == kind and info["genomes"] == 6
        nets = tgt.networks()
        assert nets.n_inputs == 19 and nets.n_outputs == 4
        g_s, g_t = src.genomes[0], tgt.genomes[0]
        v_s, v_t = src_task.variable_names, tgt_task.variable_names
        k4 = -(v_t.index("dist(K1,K4)") + 1)
        k3_src = -(v_s.index("dist(K1,K3)") + 1)
        if not incomplete:  # K4's input carries K3's weights; pass(K4) copies pass(K3)
            assert g_t.connections[(k4, 0)].weight == g_s.connections[(k3_src, 0)].weight
            assert g_t.connections[(-1, 3)].weight == g_s.connections[(-1, 2)].weight
            assert info["links_filled"] == 0
        else:  # unmapped K4 / T3 inputs and pass(K4) get from-scratch random links
            assert (k4, 0) in g_t.connections and (-1, 3) in g_t.connections
            assert info["links_filled"] > 0
        # Algorithm 1 in every genome: a link between two mapped nodes carries the weight of the link between their images
        mapping = keepaway_mapping(src_task, tgt_task, incomplete=incomplete)
        a_s, a_t = list(src_task.actions), list(tgt_task.actions)

        def psi(node):
            if node < 0:  # input -(i+1): target variable i
                image = mapping.chi_x.get(v_t[-node - 1])
                return None if image is None else -(v_s.index(image) + 1)
            if node < len(a_t):  # output k: target action k
                image = mapping.chi_a.get(a_t[node])
                return None if image is None else a_s.index(image)
            return node  # hidden nodes: the identity (delta)

        copied = 0
        for gs, gt in zip(src.genomes, tgt.genomes):
            for (i, o), link in gt.connections.items():
                image = (psi(i), psi(o))
                if None not in image and image in gs.connections:
                    assert link.weight == gs.connections[image].weight
                    copied += 1
                elif not incomplete:
                    raise AssertionError(f"rho_H made link {(i, o)} whose image {image} is not a source link")
        assert copied >= 6 * 3 * 13  # every source link reappears at least once per genome


def test_learned_mapping_on_a_small_seeded_case():
    src, tgt = _task(seed=4), _task(4, 3, seed=4)
    a = learn_keepaway_mapping(src, tgt, source_tuples=300, target_tuples=40, classifier="tree", seed=4)
    b = learn_keepaway_mapping(src, tgt, source_tuples=300, target_tuples=40, classifier="tree", seed=4)
    assert a.objects == b.objects and a.actions == b.actions and a.confusion == b.confusion
    assert a.objects["K1"] == "K1" and a.actions["hold"] == "hold"
    assert set(a.objects) == {"K1", "K2", "K3", "K4", "T1", "T2", "T3"}
    assert set(a.objects[o] for o in ("K2", "K3", "K4")) <= {"K2", "K3"}
    assert set(a.objects[o] for o in ("T1", "T2", "T3")) <= {"T1", "T2"}
    assert all(sum(v.values()) == 40 for v in a.confusion["keeper"].values())
    # the mapping it builds is complete and renames variables object by object
    m = a.mapping
    assert m.is_complete
    assert m.chi_x["dist(K1,K4)"] == f"dist(K1,{a.objects['K4']})"
    assert m.chi_x["min_ang(K4,K1,T)"] == f"min_ang({a.objects['K4']},K1,T)"


def test_ripper_learns_the_keeper_slots():
    src, tgt = _task(seed=1), _task(4, 3, seed=1)
    s = record_transitions(src, 200, seed=1)
    t = record_transitions(tgt, 30, seed=2)
    lm = learn_mapping(src, tgt, object_layout(src), object_layout(tgt), s, t, classifier="ripper", seed=1)
    assert lm.classifier == "ripper"
    # seed 002 Table 4's learned keeper correspondence: K3 -> K2, K4 -> K3 (K2 -> K2), from C_Keeper's votes
    assert (lm.objects["K2"], lm.objects["K3"], lm.objects["K4"]) == ("K2", "K2", "K3")
    assert lm.training_accuracy["keeper"] > 0.85  # keeper slots separate well (takers, under random play, do not)


def test_a_learned_mapping_with_fewer_tuples_than_classes_is_refused():
    src, tgt = _task(), _task(4, 3)
    s = record_transitions(src, 1, seed=0)
    t = record_transitions(tgt, 5, seed=0)
    with pytest.raises(LearnedMappingError, match="1 source tuples cannot train the keeper classifier on 2 classes"):
        learn_mapping(src, tgt, object_layout(src), object_layout(tgt), s, t, classifier="tree")


def test_mapping_learn_cli_json_keys(capsys, tmp_path):
    from intertask.cli import main

    out = tmp_path / "map.json"
    rc = main(["mapping", "learn", "--source", "3v2", "--target", "4v3", "--source-tuples", "150", "--target-tuples", "20",
               "--classifier", "tree", "--seed", "3", "--out", str(out), "--json"])
    assert rc == 0
    d = json.loads(capsys.readouterr().out)
    assert {"objects", "actions", "confusion"} <= set(d)
    assert d["objects"]["K1"] == "K1" and "pass(K4)" in d["actions"]
    saved = json.loads(out.read_text())
    assert saved["format"] == "intertask-mapping" and saved["mapping"]["chi_x"]["dist(K1,C)"] == "dist(K1,C)"


def test_mapping_learn_cli_bad_input_one_line(capsys):
    from intertask.cli import main

    with pytest.raises(SystemExit):
        main(["mapping", "learn", "--source", "3x2", "--target", "4v3"])
    assert "--source takes a Keepaway size" in capsys.readouterr().err
    assert main(["mapping", "learn", "--source", "4v3", "--target", "3v2"]) != 0
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "at least as many keepers" in err[0]


def test_spec_refuses_bad_neat_protocol_options(tmp_path):
    from intertask.experiments.spec import SpecError, load_spec

    text = open("experiments/seed001_table2_neat.toml").read()
    for bad, why in (("champion_episodes = 1000", "champion_episodes = 15"), ("generation_episodes = 0 ", "generation_episodes = -3 ")):
        p = tmp_path / "bad.toml"
        p.write_text(text.replace(bad, why, 1))
        with pytest.raises(SpecError, match="champion_episodes|generation_episodes"):
            load_spec(p)
    for quick in (False, True):
        spec = load_spec("experiments/seed002_keepaway_neat.toml", quick=quick)
        assert [c.label for c in spec.conditions] == ["0 (scratch)", "5", "10", "5 rho_I", "5 rho_L"] and spec.cap == "total"


def test_fitness_is_each_genomes_mean_hold_time_and_the_champion_is_replayed_apart():
    from intertask.envs.keepaway.generations import CHAMPION_WORLDS

    task = _task(seed=4)
    pop = NEATPopulation.build(task, seed=4, pop_size=10)
    nets = pop.networks()
    told = []
    tell = pop.tell
    pop.tell = lambda fitness: (told.append(np.array(fitness)), tell(fitness))[1]
    tr = PopulationTrainer(task, pop, 4, episodes=35, champion_episodes=40)
    tr.run(episodes=1)
    shares = tr.shares(10)
    assert shares.tolist() == [4] * 5 + [3] * 5  # 35 episodes split as evenly as they go
    direct = play(task, nets, np.arange(10), shares, 4, 0)  # generation 0's streams
    fitness = np.array([direct.hold_s(g).mean() for g in range(10)])
    assert np.array_equal(told[0], fitness)
    assert tr.log.best_fitness[0] == fitness.max() and tr.log.mean_fitness[0] == pytest.approx(fitness.mean())
    assert tr.training_cycles == direct.cycles  # training time: the fitness episodes only
    champ = int(np.argmax(fitness))
    per_world = 40 // CHAMPION_WORLDS
    again = play(task, nets.take([champ]), np.zeros(CHAMPION_WORLDS, np.int64), np.full(CHAMPION_WORLDS, per_world), 4, 10)
    assert tr.log.scores[0] == pytest.approx(again.durations[:, :per_world].mean() / 10.0)
    assert tr.log.scores[0] != pytest.approx(fitness.max())  # new episodes, not the fitness episodes again


def test_neat_keepers_hold_the_ball_longer_after_a_few_generations():
    task = _task(seed=1)
    pop = NEATPopulation.build(task, seed=1, pop_size=20)
    tr = PopulationTrainer(task, pop, 1, episodes=200, champion_episodes=100)
    tr.run(episodes=8)
    first, late = tr.log.mean_fitness[0], float(np.mean(tr.log.mean_fitness[4:]))
    assert late > first + 1.0, (first, tr.log.mean_fitness)  # fresh networks hold about 5.5 s; bred ones above 7 s


@pytest.mark.parametrize("quick", [False, True])
def test_seed002_scratch_and_rho_h_rows_are_seed001_table2s_trials(quick):
    # `intertask run experiments/seed002_keepaway_neat.toml --reuse runs/seed001-table2-neat` rests on this:
    # the two specs agree in every field a trial reads, and seed 002's thresholds are among seed 001's.
    from intertask.experiments.reuse import trial_inputs
    from intertask.experiments.spec import load_spec

    a = load_spec("experiments/seed001_table2_neat.toml", quick=quick)
    b = load_spec("experiments/seed002_keepaway_neat.toml", quick=quick)
    assert trial_inputs(a) == trial_inputs(b)
    assert set(b.thresholds) <= set(a.thresholds)
    shared = {c.key for c in a.conditions} & {c.key for c in b.conditions}
    assert shared == {"scratch", "transfer-5", "transfer-10"}


def test_the_seed002_summary_counts_the_thresholds_where_a_row_beats_scratch(tmp_path, capsys):
    import csv
    import importlib.util

    spec = importlib.util.spec_from_file_location("nkt", Path(__file__).parent.parent / "benchmarks" / "neat_keepaway_tables.py")
    nkt = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(nkt)
    rng = np.random.default_rng(0)
    with open(tmp_path / "results.csv", "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["condition", "trial", "threshold_s", "reached", "target_hours", "total_hours"])
        for cond, scale, source in (("scratch", 1.0, 0.0), ("transfer-5", 0.3, 10.0), ("transfer-10", 0.3, 400.0),
                                    ("transfer-5-rho_i", 1.0, 10.0), ("transfer-5-rho_l", 0.5, 10.0)):
            for trial in range(10):
                for th in (7.0, 7.5, 8.0, 8.5):
                    target = scale * 40 * (th - 6.0) * (1 + 0.1 * rng.standard_normal())
                    w.writerow([cond, trial, th, 1, target, target + source])
    assert nkt.main([str(tmp_path), "--paper", "002", "--summary", "--png", str(tmp_path / "f.png")]) == 0
    out = capsys.readouterr().out
    rows = {line.split(" | ")[0].strip("| "): line for line in out.splitlines() if line.startswith("| rho")}
    assert "| 4 (7, 7.5, 8, 8.5) | 4 (7, 7.5, 8, 8.5) |" in rows["rho5"]  # faster in both
    assert "| 4 (7, 7.5, 8, 8.5) | 0 (none) |" in rows["rho10"]  # its 400 source hours cost the total
    assert "| 0 (none) | 0 (none) |" in rows["rho_I"]
    assert out.index("| rho5 (10)") < out.index("| rho10 (10)") < out.index("| rho_I (10)")  # Figure 2's order
    assert (tmp_path / "f.png").stat().st_size > 10_000
