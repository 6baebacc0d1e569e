"""A NEAT population on neat-python 2.x, wrapped for seeding, batch evaluation and JSON files.

neat-python supplies the genetic algorithm -- genomes, crossover, mutation,
speciation, stagnation, reproduction -- unchanged.  This wrapper adds what a
reproducible experiment needs and neat-python does not give:

* **Seeding.**  neat-python draws from the global ``random`` module.  Each
  population keeps its own ``random.Random`` state and swaps it in around
  every neat-python call (:meth:`NEATPopulation.rng_scope`), so a run's
  numbers come from its seed alone, whatever else the process does between
  generations (another trial, the source population of a transfer).
* **Batch evaluation.**  The trainer asks for the generation's phenotypes
  as arrays (:meth:`networks`), scores them all in one compiled call and
  hands the fitnesses back (:meth:`tell`); neat-python's
  ``Population.run(fitness_function)`` loop is replaced by that ask / tell
  pair, its body the same (evaluate, track the best, reproduce, speciate).
* **Speed.**  neat-python's crossover asks ``creates_cycle`` about every
  inherited link of a feed-forward genome, a pass over all the child's
  links each time: with SJS's 256 direct links that is most of a
  generation's cost.  A link from an input pin can never close a cycle
  (nothing links *into* an input), so :func:`_creates_cycle` answers those
  at once and hands every other question to neat-python's own function:
  the same answers, the same random draws, a fraction of the time.
* **Files.**  JSON with every genome, the species, the innovation counter
  and the random state (:meth:`save`, :meth:`from_file`): a saved
  population resumes exactly.  neat-python's checkpointer pickles, which
  runs code when loaded; it is not used.

The learner knows its task only by the names of its inputs and outputs
(``variable_names`` / ``action_names``), and a population refuses a task
of another size in one line.
"""

from __future__ import annotations

import contextlib
import json
import random
from itertools import count
from pathlib import Path

import numpy as np

from intertask.learners.neat import config as neat_settings
from intertask.learners.neat.phenotype import to_feedforward
from intertask.networks import FeedForwardNetworks

FILE_FORMAT = "intertask-neat-population"
FILE_VERSION = 1


def _creates_cycle(connections, test):
    """neat-python's ``creates_cycle``, answering links from input pins (negative keys) without a search."""
    i, o = test
    if i < 0 and i != o:
        return False
    return _neat_creates_cycle(connections, test)


def _install_fast_cycle_test():
    global _neat_creates_cycle
    import neat.genome
    import neat.graphs

    if neat.genome.creates_cycle is not _creates_cycle:
        _neat_creates_cycle = neat.graphs.creates_cycle
        neat.genome.creates_cycle = _creates_cycle


_neat_creates_cycle = None


class _Silent:
    """A reporter set that reports nothing (neat-python's reproduction and species sets want one)."""

    def __getattr__(self, name):
        return lambda *args, **kwargs: None


def _names(task, attr: str) -> tuple[str, ...]:
    names = getattr(task, attr, None)
    if names is None:
        raise TypeError(f"{type(task).__name__} has no {attr}: a NEAT population needs a task that names its inputs and outputs")
    return tuple(str(n) for n in names)


class NEATPopulation:
    """A population of NEAT genomes for one task size (see the module docstring).

    ::

        pop = NEATPopulation.build(task, seed=7)            # 50 genomes for SJS, 100 for Keepaway
        nets = pop.networks()                               # FeedForwardNetworks, one per genome, in genome order
        pop.tell(fitness)                                   # one value per genome -> the next generation
        pop.save("pop.json"); NEATPopulation.from_file("pop.json", task=task)
    """

    def __init__(self, task_name: str, variable_names, action_names, settings: dict, pop_size: int, seed: int, genome_type=None):
        self.task_name = str(task_name)
        self.variable_names = tuple(variable_names)
        self.action_names = tuple(action_names)
        self.settings = settings
        self.pop_size = int(pop_size)
        self.seed = int(seed)
        self.config = neat_settings.neat_config(settings, self.n_inputs, self.n_outputs, self.pop_size, genome_type)
        _install_fast_cycle_test()
        self._random = random.Random(self.seed)
        reporters = _Silent()
        self.stagnation = self.config.stagnation_type(self.config.stagnation_config, reporters)
        self.reproduction = self.config.reproduction_type(self.config.reproduction_config, reporters, self.stagnation)
        self.config.genome_config.innovation_tracker = self.reproduction.innovation_tracker
        self.species = self.config.species_set_type(self.config.species_set_config, reporters)
        self.generation = 0
        self.population: dict = {}
        self.best_genome = None  # the fittest genome evaluated so far (neat-python's Population.best_genome)
        self.last_champion = None  # the fittest genome of the last generation told

    # ------------------------------------------------------------------ construction
    @classmethod
    def build(cls, task, seed: int = 0, config=None, pop_size: int | None = None, genome_type=None) -> NEATPopulation:
        """A fresh population for ``task``: minimal genomes, inputs fully connected to outputs, random weights.

        ``config``: a TOML file overriding keys of ``defaults.toml``;
        ``pop_size``: overrides the size the settings give the task's family;
        ``genome_type``: the genome class (default :class:`~intertask.learners.neat.genome.Genome`).
        """
        if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or seed < 0:
            raise ValueError(f"seed must be a non-negative integer, got {seed!r}")
        settings = neat_settings.load_settings(config)
        name = getattr(task, "name", type(task).__name__)
        size = neat_settings.population_size(settings, name) if pop_size is None else pop_size
        if isinstance(size, bool) or not isinstance(size, (int, np.integer)) or size < 2:
            raise ValueError(f"pop_size must be a whole number >= 2, got {size!r}")
        pop = cls(name, _names(task, "variable_names"), _names(task, "action_names"), settings, size, seed, genome_type)
        with pop.rng_scope():
            pop.population = pop.reproduction.create_new(pop.config.genome_type, pop.config.genome_config, pop.pop_size)
            pop.species.speciate(pop.config, pop.population, pop.generation)
        return pop

    # ------------------------------------------------------------------ sizes and names
    @property
    def n_inputs(self) -> int:
        return len(self.variable_names)

    @property
    def n_outputs(self) -> int:
        return len(self.action_names)

    @property
    def size(self) -> int:
        return len(self.population)

    @property
    def genomes(self) -> list:
        """The current generation's genomes, in a fixed order (the order of :meth:`networks` and :meth:`tell`)."""
        return list(self.population.values())

    def check_task(self, task) -> None:
        """Refuse a task whose inputs or outputs are not this population's (one line)."""
        v, a = _names(task, "variable_names"), _names(task, "action_names")
        if len(v) != self.n_inputs or len(a) != self.n_outputs:
            raise ValueError(
                f"this NEAT population is for {self.task_name} ({self.n_inputs} inputs, {self.n_outputs} outputs); "
                f"{getattr(task, 'name', 'the task')} has {len(v)} state variables and {len(a)} actions"
            )
        if v != self.variable_names or a != self.action_names:
            raise ValueError(f"this NEAT population is for {self.task_name}, whose state variables or actions are named differently from {getattr(task, 'name', 'the task')}'s")

    # ------------------------------------------------------------------ random numbers
    @contextlib.contextmanager
    def rng_scope(self):
        """Run neat-python code on this population's own random stream (the global one is restored after)."""
        outside = random.getstate()
        random.setstate(self._random.getstate())
        try:
            yield
        finally:
            self._random.setstate(random.getstate())
            random.setstate(outside)

    # ------------------------------------------------------------------ ask / tell
    def networks(self) -> FeedForwardNetworks:
        """The phenotypes of the current generation, one network per genome, in :attr:`genomes` order."""
        return to_feedforward(self.genomes, self.n_inputs, self.n_outputs)

    def tell(self, fitness) -> None:
        """Give every genome of the generation its fitness, then breed and speciate the next generation.

        The body of neat-python's ``Population.run`` loop, with the
        evaluation done by the caller.
        """
        fitness = np.asarray(fitness, np.float64)
        genomes = self.genomes
        if fitness.shape != (len(genomes),) or not np.all(np.isfinite(fitness)):
            raise ValueError(f"tell needs one finite fitness per genome ({len(genomes)}), got shape {fitness.shape}")
        for g, f in zip(genomes, fitness):
            g.fitness = float(f)
        champion = genomes[int(np.argmax(fitness))]  # first of equals: the genome order is fixed
        self.last_champion = champion
        if self.best_genome is None or champion.fitness > self.best_genome.fitness:
            self.best_genome = champion
        with self.rng_scope():
            self.population = self.reproduction.reproduce(self.config, self.species, self.pop_size, self.generation)
            if not self.species.species:  # cannot happen with species_elitism >= 1; say so if it does
                raise RuntimeError("every NEAT species stagnated and the population died out (set stagnation.species_elitism >= 1)")
            self.species.speciate(self.config, self.population, self.generation)
        self.generation += 1

    def replace_population(self, genomes: list) -> None:
        """Make ``genomes`` the current generation (a transfer's output): new keys, counters past them, speciated."""
        if not genomes:
            raise ValueError("a population needs at least one genome")
        self.population = {}
        for g in genomes:
            g.key = next(self.reproduction.genome_indexer)
            g.fitness = None
            self.population[g.key] = g
            self.reproduction.ancestors[g.key] = ()
        self.pop_size = len(genomes)
        self.config.pop_size = self.pop_size
        self._advance_counters()
        self.species = self.config.species_set_type(self.config.species_set_config, _Silent())
        self.best_genome = self.last_champion = None
        with self.rng_scope():
            self.species.speciate(self.config, self.population, self.generation)

    def _advance_counters(self) -> None:
        """Move neat-python's node and innovation counters past every key and number the genomes use."""
        nodes = [k for g in self.population.values() for k in g.nodes]
        gc = self.config.genome_config
        gc.node_indexer = count(max(max(nodes) + 1, self.n_outputs))
        innovations = [cg.innovation for g in self.population.values() for cg in g.connections.values()]
        tracker = self.reproduction.innovation_tracker
        tracker.global_counter = max(tracker.global_counter, max(innovations, default=0))
        tracker.reset_generation()

    # ------------------------------------------------------------------ files (JSON, never pickle)
    def to_dict(self) -> dict:
        version, state, gauss = self._random.getstate()
        species = []
        for sid, s in self.species.species.items():
            species.append({
                "key": sid, "created": s.created, "last_improved": s.last_improved,
                "representative": s.representative.key, "members": list(s.members),
                "fitness": s.fitness, "adjusted_fitness": s.adjusted_fitness, "fitness_history": list(s.fitness_history),
            })
        return {
            "format": FILE_FORMAT,
            "version": FILE_VERSION,
            "task": self.task_name,
            "variable_names": list(self.variable_names),
            "action_names": list(self.action_names),
            "settings": self.settings,
            "pop_size": self.pop_size,
            "seed": self.seed,
            "generation": self.generation,
            "random_state": [version, list(state), gauss],
            "innovation_counter": self.reproduction.innovation_tracker.global_counter,
            "next_genome_key": max(self.population) + 1,
            "next_species_key": max(self.species.species, default=0) + 1,
            "genomes": [_genome_to_dict(g) for g in self.genomes],
            "species": species,
            "best_genome": None if self.best_genome is None else _genome_to_dict(self.best_genome),
        }

    def save(self, path) -> Path:
        path = Path(path)
        path.write_text(json.dumps(self.to_dict()))
        return path

    @classmethod
    def from_dict(cls, d: dict, task=None) -> NEATPopulation:
        if not isinstance(d, dict) or d.get("format") != FILE_FORMAT:
            raise ValueError(f"not an intertask NEAT population (no \"format\": \"{FILE_FORMAT}\")")
        if d.get("version") != FILE_VERSION:
            raise ValueError(f"NEAT population file version {d.get('version')!r} is not supported (this intertask reads version {FILE_VERSION})")
        try:
            settings = neat_settings.validate_settings(d["settings"])
            pop = cls(d["task"], d["variable_names"], d["action_names"], settings, d["pop_size"], d["seed"])
            if task is not None:
                pop.check_task(task)
            version, state, gauss = d["random_state"]
            pop._random.setstate((version, tuple(state), gauss))
            pop.generation = int(d["generation"])
            gc = pop.config.genome_config
            pop.population = {}
            for gd in d["genomes"]:
                g = _genome_from_dict(gd, gc)
                pop.population[g.key] = g
            pop.reproduction.genome_indexer = count(int(d["next_genome_key"]))
            pop.reproduction.innovation_tracker.global_counter = int(d["innovation_counter"])
            pop._advance_counters()
            from neat.species import Species

            for sd in d["species"]:
                s = Species(sd["key"], sd["created"])
                s.last_improved = sd["last_improved"]
                s.representative = pop.population[sd["representative"]]
                s.members = {k: pop.population[k] for k in sd["members"]}
                s.fitness, s.adjusted_fitness, s.fitness_history = sd["fitness"], sd["adjusted_fitness"], list(sd["fitness_history"])
                pop.species.species[s.key] = s
                for k in s.members:
                    pop.species.genome_to_species[k] = s.key
            pop.species.indexer = count(int(d["next_species_key"]))
            if d.get("best_genome") is not None:
                pop.best_genome = _genome_from_dict(d["best_genome"], gc)
        except (KeyError, TypeError, IndexError) as exc:
            raise ValueError(f"damaged NEAT population file: {type(exc).__name__} {exc}") from None
        return pop

    @classmethod
    def from_file(cls, path, task=None) -> NEATPopulation:
        """A saved population; with ``task``, refused in one line if it was saved for another task size."""
        path = Path(path)
        if not path.is_file():
            raise ValueError(f"NEAT population file {path} does not exist")
        try:
            d = json.loads(path.read_text())
        except (ValueError, UnicodeDecodeError):
            raise ValueError(f"{path} is not a JSON NEAT population file") from None
        try:
            return cls.from_dict(d, task)
        except ValueError as exc:
            raise ValueError(f"{path}: {exc}") from None


def _genome_to_dict(g) -> dict:
    return {
        "key": g.key,
        "fitness": g.fitness,
        "nodes": [[k, n.bias, n.response, n.activation, n.aggregation] for k, n in g.nodes.items()],
        "connections": [[c.key[0], c.key[1], c.innovation, c.weight, bool(c.enabled)] for c in g.connections.values()],
    }


def _genome_from_dict(d: dict, genome_config):
    g = genome_config_genome_type()(int(d["key"]))
    g.fitness = d["fitness"]
    for k, bias, response, activation, aggregation in d["nodes"]:
        n = genome_config.node_gene_type(int(k))
        n.bias, n.response, n.activation, n.aggregation, n.time_constant = float(bias), float(response), str(activation), str(aggregation), 1.0
        g.nodes[n.key] = n
    for i, o, innovation, weight, enabled in d["connections"]:
        c = genome_config.connection_gene_type((int(i), int(o)), innovation=int(innovation))
        c.weight, c.enabled = float(weight), bool(enabled)
        g.connections[c.key] = c
    return g


def genome_config_genome_type():
    from intertask.learners.neat.genome import Genome

    return Genome
