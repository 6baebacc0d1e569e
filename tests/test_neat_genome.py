"""intertask's NEAT genome draws the same numbers as neat-python's DefaultGenome: seeded runs are bit-identical."""

from __future__ import annotations

import neat
import numpy as np
import pytest

from intertask.envs.sjs.env import ServerJobScheduling
from intertask.learners.neat.genome import Genome, _has_cycle
from intertask.learners.neat.population import NEATPopulation, _genome_to_dict

# Structural mutations far above the defaults, and links that can be switched off and on,
# so that a few generations exercise every path: hidden nodes, new links, disabled genes,
# the 75 % disable rule of crossover, replaced weights.
BUSY = """
[genome]
conn_add_prob = 0.5
node_add_prob = 0.3
enabled_mutate_rate = 0.05
weight_replace_rate = 0.2
bias_replace_rate = 0.2
"""


def _fitness(pop, generation):
    """Depends on the genes (so selection follows them) and on the generation's draw."""
    rng = np.random.default_rng(generation)
    return np.array([sum(c.weight for c in g.connections.values() if c.enabled) for g in pop.genomes]) + rng.normal(0, 1, pop.size)


def _state(pop):
    genomes = [_genome_to_dict(g) for g in pop.genomes]
    species = sorted((sid, sorted(s.members)) for sid, s in pop.species.species.items())
    return genomes, species


@pytest.mark.parametrize("job_types", [2, 4])
def test_genome_evolves_exactly_as_neat_python(tmp_path, job_types):
    settings = tmp_path / "busy.toml"
    settings.write_text(BUSY)
    task = ServerJobScheduling(job_types)
    ours = NEATPopulation.build(task, seed=11, config=settings, pop_size=30)
    theirs = NEATPopulation.build(task, seed=11, config=settings, pop_size=30, genome_type=neat.DefaultGenome)
    assert isinstance(ours.genomes[0], Genome) and type(theirs.genomes[0]) is neat.DefaultGenome
    for generation in range(12):
        assert _state(ours) == _state(theirs), f"generation {generation}"
        fitness = _fitness(ours, generation)
        ours.tell(fitness)
        theirs.tell(fitness)
    assert _state(ours) == _state(theirs)
    genomes = ours.genomes
    # the paths the comparison is about were taken
    assert any(len(g.nodes) > task.n_actions for g in genomes), "no hidden node was added"
    assert any(not c.enabled for g in genomes for c in g.connections.values()), "no disabled link"
    assert np.array_equal(ours.networks().link_weight, theirs.networks().link_weight)


def test_distance_equals_neat_pythons():
    task = ServerJobScheduling(2)
    pop = NEATPopulation.build(task, seed=3, pop_size=10)
    pop.tell(np.arange(10.0))
    gc = pop.config.genome_config
    gs = pop.genomes
    for a in gs:
        for b in gs:
            assert a.distance(b, gc) == neat.DefaultGenome.distance(a, b, gc)


def test_has_cycle():
    assert not _has_cycle([(-1, 0), (-2, 0), (-1, 5), (5, 0)])
    assert _has_cycle([(-1, 5), (5, 6), (6, 5)])
    assert _has_cycle([(3, 3)])
    assert not _has_cycle([])
