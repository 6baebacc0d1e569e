"""The NEAT learner (neat-python wrapped), its SJS trainer, and the population transfer rho (Algorithm 1)."""

from __future__ import annotations

import json
import random

import neat
import numpy as np
import pytest

from intertask.envs.registry import get_task
from intertask.envs.sjs.evaluate import evaluate_networks
from intertask.learners.neat import NEATConfigError, NEATPopulation, load_settings
from intertask.learners.registry import get_learner
from intertask.transfer.neat import rho_population

SJS = get_task("sjs")


@pytest.fixture(scope="module")
def tasks():
    return SJS.build({"job_types": 2}, {}, 0), SJS.build({"job_types": 4}, {}, 0)


def _genome(pop, key, nodes, links):
    """A hand-built genome of ``pop``: ``nodes`` {key: bias}, ``links`` {(in, out): (weight, enabled, innovation)}."""
    gc = pop.config.genome_config
    g = pop.config.genome_type(key)
    for k, bias in nodes.items():
        n = g.create_node(gc, k)
        n.bias = bias
        g.nodes[k] = n
    for (i, o), (w, enabled, inn) in links.items():
        c = gc.connection_gene_type((i, o), innovation=inn)
        c.weight, c.enabled = w, enabled
        g.connections[(i, o)] = c
    return g


# the hand-built source genome on SJS with 2 job types: inputs -1..-8 (job1 ages 0-3, job2 ages 0-3), outputs 0..7, hidden 8
SOURCE_LINKS = {
    (-1, 0): (0.5, True, 1),  # job1 age0-49 -> serve job1 age0-49
    (-5, 4): (-0.7, True, 2),  # job2 age0-49 -> serve job2 age0-49
    (-3, 1): (0.3, False, 3),  # a disabled link (split by the hidden node, say): copied, still disabled
    (-2, 8): (1.5, True, 4),  # job1 age50-99 -> hidden
    (8, 3): (2.0, True, 5),  # hidden -> serve job1 age150-199
    (-8, 7): (-1.2, True, 6),
}


def _source_population(source_task, seed=1, genomes=2):
    pop = NEATPopulation.build(source_task, seed=seed)
    nodes = {k: 0.1 * k for k in range(8)} | {8: -0.4}
    pop.replace_population([_genome(pop, i, nodes, SOURCE_LINKS) for i in range(genomes)])
    return pop


def _algorithm_1_literally(source_genome, psi, target_nodes):
    """Algorithm 1 as written: every ordered pair of target nodes whose psi-images are linked in the source."""
    out = {}
    for ni in target_nodes:
        for nj in target_nodes:
            a, b = psi.get(ni), psi.get(nj)
            if a is not None and b is not None and (a, b) in source_genome.connections:
                cg = source_genome.connections[(a, b)]
                out[(ni, nj)] = (cg.weight, cg.enabled)
    return out


def _psi_full():
    psi = {-(j + 1): -((j % 8) + 1) for j in range(16)}  # chi_H on inputs: job types 1, 3 -> 1 and 2, 4 -> 2
    psi |= {k: k % 8 for k in range(16)}  # chi_H on outputs
    psi[16] = 8  # delta: hidden node 8 of the source is 16 in the target (after 16 outputs)
    return psi


# ---- Algorithm 1 ----------------------------------------------------------------------------------------------------
def test_algorithm_1_on_a_hand_built_genome(tasks):
    src_task, tgt_task = tasks
    source = _source_population(src_task)
    target = NEATPopulation.build(tgt_task, seed=2)
    info = rho_population(source, target, SJS.build_mapping(src_task, tgt_task, "full"))
    psi = _psi_full()
    expected = _algorithm_1_literally(source.genomes[0], psi, list(psi))
    assert len(expected) == 4 * 4 + 2 + 2  # 4 direct links x 4 copies, 1 input->hidden x 2, 1 hidden->output x 2
    for g in target.genomes:
        got = {k: (c.weight, c.enabled) for k, c in g.connections.items()}
        assert got == expected  # every link the algorithm implies, no other, weights and flags equal
        assert set(g.nodes) == set(range(16)) | {16}  # 16 outputs and the source's hidden node
        assert g.nodes[16].bias == -0.4 and g.nodes[11].bias == pytest.approx(0.3)  # node attributes from psi(node)
    # a few links by hand: job3 age0-49 -> serve job3 age0-49 and serve job1 age0-49 carry job1's weight
    g = target.genomes[0]
    assert g.connections[(-9, 8)].weight == 0.5 and g.connections[(-9, 0)].weight == 0.5 and g.connections[(-1, 8)].weight == 0.5
    assert g.connections[(-10, 16)].weight == 1.5 and g.connections[(16, 11)].weight == 2.0
    assert not g.connections[(-11, 9)].enabled
    assert info["links_copied"] == 2 * len(expected) and info["links_filled"] == 0 and info["genomes"] == 2
    # innovation numbers: one per target link, the same in every genome, and the counters moved past them
    inn = [{k: c.innovation for k, c in g.connections.items()} for g in target.genomes]
    assert inn[0] == inn[1] and len(set(inn[0].values())) == len(inn[0])
    assert target.reproduction.innovation_tracker.global_counter >= max(inn[0].values())
    assert next(target.config.genome_config.node_indexer) > 16
    # the transferred population breeds on (crossover lines the genes up by innovation number)
    target.tell(np.arange(2.0))
    assert target.size == 2 and target.generation == 1


def test_the_phenotype_of_a_transferred_network(tasks):
    """The target network on a state whose job-3 counts equal job-1's is the source network's outputs, twice."""
    src_task, tgt_task = tasks
    source = _source_population(src_task, genomes=1)
    target = NEATPopulation.build(tgt_task, seed=2)
    rho_population(source, target, SJS.build_mapping(src_task, tgt_task, "full"))
    # two source links feed serve_job1_age0-49 in the target (job1 and job3 counts), so compare a state with job3 = 0
    x = np.array([3, 1, 0, 2, 5, 0, 1, 4]) * 0.01
    out_s = source.networks().activate(0, x)
    out_t = target.networks().activate(0, np.concatenate([x, np.zeros(8)]))
    assert np.allclose(out_t[:8], out_s)
    net = neat.nn.FeedForwardNetwork.create(target.genomes[0], target.config)  # and neat-python agrees with our arrays
    y = np.random.default_rng(0).integers(0, 20, 16) * 0.01
    assert np.allclose(net.activate(list(y)), target.networks().activate(0, y))


def test_half_links(tasks):
    src_task, tgt_task = tasks
    source = _source_population(src_task, genomes=1)
    target = NEATPopulation.build(tgt_task, seed=2)
    info = rho_population(source, target, SJS.build_mapping(src_task, tgt_task, "full"), links="half")
    full = _algorithm_1_literally(source.genomes[0], _psi_full(), list(_psi_full()))
    # known job features (types 1, 2: inputs -1..-8) only to known actions (outputs 0..7), novel (-9..-16) to novel (8..15)
    kept = {k: v for k, v in full.items() if not (k[0] < 0 and k[1] < 16 and (k[0] >= -8) != (k[1] < 8))}
    got = {k: (c.weight, c.enabled) for k, c in target.genomes[0].connections.items()}
    assert got == kept and len(kept) == 4 * 2 + 4  # the direct links halved, the hidden node's links all kept
    assert (-1, 0) in got and (-9, 8) in got and (-1, 8) not in got and (-9, 0) not in got
    assert info["links_left_out_by_half"] == 8


def test_rho_I_fills_from_the_scratch_distribution_with_the_seed(tasks):
    src_task, tgt_task = tasks
    source = _source_population(src_task, genomes=20)
    mapping = SJS.build_mapping(src_task, tgt_task, "incomplete")

    def transfer(seed, **options):
        target = NEATPopulation.build(tgt_task, seed=seed)
        info = rho_population(source, target, mapping, **options)
        return target, info

    a, info = transfer(5)
    g = a.genomes[0]
    known = {k for k in g.connections if k[0] >= -8 and (k[1] < 8 or k[1] == 16)}
    assert {k: g.connections[k].weight for k in known} == {(-1, 0): 0.5, (-5, 4): -0.7, (-3, 1): 0.3, (-8, 7): -1.2, (-2, 16): 1.5, (16, 3): 2.0}
    filled = {k for k in g.connections if k[0] < -8 or 8 <= k[1] < 16}
    assert len(filled) == 16 * 16 - 8 * 8  # every input/output pair with an unmapped end, none else
    assert info["links_filled"] == 20 * 192
    w = np.array([c.weight for g in a.genomes for k, c in g.connections.items() if k in filled])
    assert abs(w.mean()) < 0.1 and 0.9 < w.std() < 1.1  # N(0, 1): neat-python's from-scratch weights (defaults.toml)
    assert all(c.enabled for k, c in g.connections.items() if k in filled)
    b, _ = transfer(5)
    c, _ = transfer(6)
    weights = lambda p: [c.weight for g in p.genomes for c in g.connections.values()]  # noqa: E731
    assert weights(a) == weights(b) and weights(a) != weights(c)  # from the seed, and only from it
    # half-links: novel features filled towards novel actions only
    h, info = transfer(5, links="half")
    assert {k for k in h.genomes[0].connections if k[0] < -8 or 8 <= k[1] < 16} == {(i, o) for i in range(-16, -8) for o in range(8, 16)}
    # the literal reading: every unconnected input/output pair, mapped ones too
    lit, info = transfer(5, fill="all")
    assert sum(1 for k in lit.genomes[0].connections if k[0] < 0 and k[1] < 16) == 16 * 16


def test_bad_transfer_options_and_mismatched_tasks(tasks):
    src_task, tgt_task = tasks
    source, target = _source_population(src_task), NEATPopulation.build(tgt_task, seed=2)
    mapping = SJS.build_mapping(src_task, tgt_task, "full")
    with pytest.raises(ValueError, match="links must be one of full, half"):
        rho_population(source, target, mapping, links="quarter")
    with pytest.raises(ValueError, match="transfer options .* not accepted"):
        get_learner("neat").rho(source, target, mapping, nn_mode="paper")
    with pytest.raises(ValueError, match="built for other"):
        rho_population(target, source, mapping)


# ---- the learner ----------------------------------------------------------------------------------------------------
def test_defaults_population_sizes_and_config_refusals(tmp_path, tasks):
    s = load_settings()
    assert s["population"]["sjs"] == 50 and s["population"]["keepaway"] == 100
    assert s["genome"]["feed_forward"] and s["genome"]["activation_default"] == "sigmoid"
    pop = NEATPopulation.build(tasks[1], seed=0)
    assert pop.size == 50 and all(len(g.connections) == 256 and len(g.nodes) == 16 for g in pop.genomes)  # fully connected, no hidden
    for text, message in (
        ("[genome]\nconn_add_pro = 0.1\n", "unknown key genome.conn_add_pro"),
        ("[genome]\nconn_add_prob = 1.5\n", r"genome.conn_add_prob must be in \[0, 1\], got 1.5"),
        ("[mutation]\nx = 1\n", r"unknown section \[mutation\]"),
        ("[species]\ncompatibility_threshold = \"big\"\n", "must be a finite number"),
        ("[genome]\nactivation_default = \"softmax\"\n", "activation_default must be one of"),
        ("[population]\nsjs = 1\n", r"population.sjs must be in \[2,"),
    ):
        path = tmp_path / "bad.toml"
        path.write_text(text)
        with pytest.raises(NEATConfigError, match=message) as err:
            NEATPopulation.build(tasks[0], seed=0, config=path)
        assert "\n" not in str(err.value)
    good = tmp_path / "good.toml"
    good.write_text("[population]\nsjs = 12\n[genome]\nnode_add_prob = 0.5\n")
    assert NEATPopulation.build(tasks[0], seed=0, config=good).size == 12


def test_same_seed_same_population_whatever_else_draws_random_numbers(tasks):
    task = tasks[0]

    def run(seed, disturb):
        learner = get_learner("neat").new(task, seed=seed)
        trainer = SJS.trainer(task, learner, seed, "population")
        for _ in range(3):
            trainer.run(time=1)
            if disturb:
                random.seed(12345)  # other code using the global random module between generations
                random.random()
        return trainer.log.scores, json.dumps([[c.weight for c in g.connections.values()] for g in learner.genomes])

    a, b, c = run(4, False), run(4, True), run(5, False)
    assert a == b and a != c


def test_json_round_trip_resumes_exactly(tmp_path, tasks):
    task = tasks[0]
    pop = NEATPopulation.build(task, seed=3)
    trainer = SJS.trainer(task, pop, 3, "population")
    trainer.run(time=3)
    path = pop.save(tmp_path / "pop.json")
    assert json.loads(path.read_text())["format"] == "intertask-neat-population"
    again = NEATPopulation.from_file(path, task=task)
    assert [g.key for g in again.genomes] == [g.key for g in pop.genomes] and again.generation == pop.generation == 3
    n1, n2 = pop.networks(), again.networks()
    assert all(np.array_equal(getattr(n1, f), getattr(n2, f)) for f in ("eval_node", "eval_bias", "link_src", "link_weight"))
    assert set(again.species.species) == set(pop.species.species)
    fitness = evaluate_networks(task, n1, 5, seed=9).mean(axis=1)
    pop.tell(fitness)
    again.tell(fitness)  # the same next generation: genomes, species and the random state all came back
    key = lambda p: [(g.key, sorted((k, c.weight, c.innovation, c.enabled) for k, c in g.connections.items())) for g in p.genomes]  # noqa: E731
    assert key(pop) == key(again)


def test_a_population_file_of_another_task_size_is_refused(tmp_path, tasks):
    path = NEATPopulation.build(tasks[0], seed=0).save(tmp_path / "pop2.json")
    with pytest.raises(ValueError, match=r"for sjs2 \(8 inputs, 8 outputs\); sjs4 has 16 state variables and 16 actions") as err:
        NEATPopulation.from_file(path, task=tasks[1])
    assert "\n" not in str(err.value)
    with pytest.raises(ValueError, match="cannot train|for sjs2"):
        SJS.trainer(tasks[1], get_learner("neat").from_file(path), 0, "population")
    (tmp_path / "junk.json").write_text("{\"format\": \"something else\"}")
    with pytest.raises(ValueError, match="not an intertask NEAT population"):
        NEATPopulation.from_file(tmp_path / "junk.json")


def test_phenotype_matches_neat_python_with_hidden_nodes(tmp_path, tasks):
    cfg = tmp_path / "grow.toml"
    cfg.write_text("[genome]\nnode_add_prob = 0.6\nconn_add_prob = 0.6\n")
    task = tasks[0]
    pop = NEATPopulation.build(task, seed=8, config=cfg, pop_size=20)
    for _ in range(4):
        pop.tell(evaluate_networks(task, pop.networks(), 2, seed=1).mean(axis=1))
    assert any(len(g.nodes) > 8 for g in pop.genomes)
    nets = pop.networks()
    x = np.random.default_rng(2).integers(0, 30, 8) * 0.01
    for p, g in enumerate(pop.genomes):
        assert np.allclose(neat.nn.FeedForwardNetwork.create(g, pop.config).activate(list(x)), nets.activate(p, x))


# ---- the SJS trainer --------------------------------------------------------------------------------------------------
def test_the_trainer_follows_seed_002s_protocol(tasks):
    task = tasks[0]
    learner = NEATPopulation.build(task, seed=2)
    trainer = SJS.trainer(task, learner, 11, "population")
    nets = learner.networks()
    trainer.run(episodes=2)  # a source's "episodes" are generations
    assert trainer.log.times == [1.0, 2.0] and trainer.time == 2.0 and trainer.n_episodes == 2
    assert trainer.training_episodes == 2 * 50 * 5
    # generation 1: fitness = mean of 5 common episodes; the champion's point = its mean over those and 95 more
    scores = evaluate_networks(task, nets, 5, seed=11, first_episode=0)
    champ = int(np.argmax(scores.mean(axis=1)))
    hundred = evaluate_networks(task, nets.take([champ]), 100, seed=11, first_episode=0)
    assert trainer.log.best_fitness[0] == pytest.approx(scores[champ].mean())
    assert trainer.log.scores[0] == pytest.approx(hundred.mean())
    with pytest.raises(ValueError, match="whole generations"):
        trainer.run(time=0.5)


def test_neat_improves_sjs_utility_over_a_few_generations(tasks):
    task = tasks[1]
    learner = get_learner("neat").new(task, seed=0)
    trainer = SJS.trainer(task, learner, 0, "population")
    trainer.run(time=8)
    s = trainer.log.scores
    # measured (seed 0): -5341 at generation 1, -4385 or better from generation 5 on; assert half of that gain
    assert max(s[4:]) > s[0] + 400
    greedy = -5036.8  # docs/sjs.md, 4 job types: NEAT's champions pass the curve-knowing greedy baseline
    assert np.mean(s[4:]) > greedy + 300


def test_the_spec_of_seed_002_validates_with_its_rows():
    from intertask.experiments.spec import load_spec

    spec = load_spec("experiments/seed002_sjs_neat.toml")
    keys = [c.key for c in spec.conditions]
    assert keys == ["scratch", "transfer-5", "transfer-10", "transfer-5-half-links", "transfer-10-half-links", "transfer-5-rho_i", "transfer-5-rho_i-half-links", "transfer-5-rho_l"]
    assert dict(spec.conditions[-2].transfer) == {"mapping": "incomplete", "links": "half"}
    assert dict(spec.conditions[-1].transfer) == {"mapping_file": "experiments/mappings/sjs2_sjs4_chi_L_seed0.json"}  # chi_L, learned once
    assert spec.trials == 100 and spec.max_target_hours == 100 and load_spec("experiments/seed002_sjs_neat.toml", quick=True).trials == 10


def test_the_harness_finds_the_first_generation_at_a_threshold_as_a_direct_run_does():
    """A scratch SJS trial: its target time is the first generation whose champion reaches the threshold."""
    from intertask.envs.registry import get_task
    from intertask.experiments.spec import validate
    from intertask.experiments.trial import run_trial
    from intertask.learners.registry import get_learner

    raw = {
        "name": "neat-sjs-threshold", "source": {"task": "sjs", "job_types": 2}, "target": {"task": "sjs", "job_types": 4},
        "learner": {"family": "neat", "pop_size": 10}, "transfer": {"mapping": "full"},
        "protocol": {"source_episodes": [0], "thresholds": [-6000.0], "window": 1, "max_target_hours": 6.0, "chunk_hours": 1.0, "trials": 1},
    }
    spec = validate(raw)
    seed = spec.conditions[0].seed(spec.base_seed, 0)
    fam, family = get_task(spec.task), get_learner(spec.learner_family)
    task = fam.build(spec.target, spec.task_options, seed)
    tr = fam.trainer(task, family.new(task, seed=seed, **spec.learner_options), seed + 1, family.kind)
    for _ in range(6):
        tr.run(time=1.0)
    scores = tr.log.scores
    early, late = max(scores[:2]), max(scores[2:])
    assert late > early  # the champions improve within six generations
    threshold = round((early + late) / 2, 1)
    first = next(g for g, x in enumerate(scores) if x >= threshold) + 1  # generations are this task's hours
    assert 3 <= first < len(scores) and scores[first - 1] < max(scores)  # neither the last generation nor the best
    raw["protocol"] = {**raw["protocol"], "thresholds": [threshold, late + 1000.0]}
    row = run_trial(validate(raw), validate(raw).conditions[0], 0)
    assert row["target_hours"][str(threshold)] == float(first) and row["reached"][str(threshold)]
    assert not row["reached"][str(late + 1000.0)] and row["target_hours"][str(late + 1000.0)] == 6.0  # the cap


def test_one_trial_through_the_harness():
    from intertask.experiments.spec import validate
    from intertask.experiments.trial import run_trial

    raw = {
        "name": "neat-sjs-tiny",
        "source": {"task": "sjs", "job_types": 2},
        "target": {"task": "sjs", "job_types": 4},
        "learner": {"family": "neat", "pop_size": 10},
        "transfer": {"mapping": "full"},
        "protocol": {"source_episodes": [0, 2], "thresholds": [-6000.0, -1000.0], "window": 1, "max_target_hours": 3.0, "chunk_hours": 1.0, "trials": 1},
        "variant": [{"name": "rho_I", "mapping": "incomplete", "links": "half", "source_episodes": [2]}],
    }
    spec = validate(raw)
    row = run_trial(spec, spec.conditions[-1], 0)
    assert row["transfer"]["functional"] == "rho_I" and row["transfer"]["links"] == "half"
    assert row["source_episodes"] == 2 and row["source_hours"] == 2.0
    assert row["reached"] == {"-6000.0": True, "-1000.0": False} and row["target_hours"]["-1000.0"] == 3.0
    assert row["target_hours"]["-6000.0"] == 1.0  # the first generation's champion already beats -6000
    bad = dict(raw, variant=[{"name": "x", "links": "quarter"}])
    with pytest.raises(ValueError, match=r"variant\[0\].links"):
        validate(bad)
