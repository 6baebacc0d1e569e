"""Keepaway's trainer of population learners (NEAT): the generational protocol of seeds 001 and 002.

:class:`PopulationTrainer` is what the task registry hands the harness for
learners of kind ``population`` (``trainers["population"]``).  Each
generation:

1. every genome's fitness is its mean hold time over its share of the
   generation's episodes: **6,000 episodes per generation in 3v2, 10,000 in
   4v3** (seed 002 §5; 60 and 100 per genome with population 100), played
   by the compiled loop of :mod:`.population` with one world per genome;
2. the generation's champion (highest fitness, the first of equals) is
   re-evaluated for **1,000 episodes** (seed 001 §8, seed 002 §5.4); their
   mean hold time is the generation's point in ``log.scores``.  These
   episodes are measurement and are **not** counted as training time;
3. the learner breeds the next generation from the fitnesses.

``log.times`` is the simulated hours of training episodes so far (the sum
of the fitness episodes' durations), so the harness's time to threshold
with ``window = 1`` is the hours up to the end of the first generation
whose champion's 1,000-episode mean reaches the threshold.  A source
trainer's ``run(episodes=G)`` runs G generations (a spec's
``source_episodes`` are source generations, as for SJS); ``run(time=h)``
runs whole generations until ``h`` more hours have passed, at least one.

Every random number comes from the trainer's seed: generation ``g`` plays
world streams ``g * STREAMS_PER_GENERATION + p`` (genome ``p``) and the
champion's worlds after them, so the same seed gives the same generation
and no two generations share episodes.
"""

from __future__ import annotations

import time as _time
from dataclasses import dataclass, field

import numpy as np

CYCLES_PER_HOUR = 36_000  # 10 cycles per simulated second
CHAMPION_EPISODES = 1_000  # seed 001 §8, seed 002 §5.4: each generation's champion "averaged over 1,000 episodes"
CHAMPION_WORLDS = 10  # the re-evaluation is played in 10 worlds of 100 episodes (any split gives the same statistics)
STREAMS_PER_GENERATION = 1 << 20  # world streams reserved for one generation (fitness worlds, then the champion's)


def episodes_per_generation(keepers: int, takers: int) -> int:
    """Seed 002 §5: 6,000 episodes per generation in 3v2, "increased ... to 10,000" in 4v3 (and in larger tasks)."""
    return 6_000 if keepers <= 3 and takers <= 2 else 10_000


def check_protocol(generation_episodes, champion_episodes) -> tuple[int, int]:
    """The task options ``generation_episodes`` (0 = the papers') and ``champion_episodes``, checked (one line)."""
    for name, v, low in (("generation_episodes", generation_episodes, 0), ("champion_episodes", champion_episodes, CHAMPION_WORLDS)):
        if isinstance(v, bool) or not isinstance(v, (int, np.integer)) or v < low:
            raise ValueError(f"{name} must be a whole number >= {low}, got {v!r}")
    if champion_episodes % CHAMPION_WORLDS:
        raise ValueError(f"champion_episodes must be a multiple of {CHAMPION_WORLDS} (the re-evaluation's worlds), got {champion_episodes!r}")
    return int(generation_episodes), int(champion_episodes)


@dataclass
class GenerationLog:
    """One point per generation: the champion's re-evaluation mean hold time at the generation's end."""

    scores: list = field(default_factory=list)  # champion's re-evaluation mean hold time (s)
    times: list = field(default_factory=list)  # simulated hours of training episodes at the end of the generation
    best_fitness: list = field(default_factory=list)  # the champion's fitness (the mean of its training episodes, s)
    mean_fitness: list = field(default_factory=list)
    species: list = field(default_factory=list)
    champion_hours: list = field(default_factory=list)  # simulated hours of the re-evaluation (not training time)
    wall_s: list = field(default_factory=list)

    def __len__(self) -> int:
        return len(self.scores)


class PopulationTrainer:
    """Evolve a population learner (NEAT) on Keepaway by seeds 001 / 002's protocol (see the module docstring)."""

    def __init__(self, task, learner, seed: int, episodes: int | None = None, champion_episodes: int | None = None):
        learner.check_task(task)
        options = getattr(task, "population_protocol", (0, CHAMPION_EPISODES))  # the spec's task options, where built by a spec
        gen, champ = check_protocol(options[0] if episodes is None else episodes, options[1] if champion_episodes is None else champion_episodes)
        self.task = task
        self.learner = learner
        self.seed = int(seed)
        self.episodes = gen or episodes_per_generation(task.keepers, task.takers)
        self.champion_episodes = champ
        if self.episodes < learner.size:
            raise ValueError(f"{self.episodes} episodes per generation cannot give each of the {learner.size} genomes one episode")
        self.log = GenerationLog()
        self.generations = 0
        self.training_cycles = 0
        self.training_episodes = 0
        self.wall_s = 0.0

    @property
    def time(self) -> float:
        """Training time so far: simulated hours of the fitness episodes (the champions' re-evaluations excluded)."""
        return self.training_cycles / CYCLES_PER_HOUR

    @property
    def n_episodes(self) -> int:
        """What the harness records as the source's "episodes": generations, the unit of a population's training."""
        return self.generations

    def shares(self, size: int) -> np.ndarray:
        """Episodes of each genome: the generation's episodes split as evenly as they go (60 each for 6,000 over 100)."""
        base, extra = divmod(self.episodes, size)
        return np.array([base + (1 if p < extra else 0) for p in range(size)], np.int64)

    def run_generation(self) -> float:
        """Evaluate every genome, re-evaluate the champion, breed the next generation; returns the champion's score."""
        from intertask.envs.keepaway.population import play

        t0 = _time.perf_counter()
        nets = self.learner.networks()
        P = nets.size
        first = self.generations * STREAMS_PER_GENERATION
        shares = self.shares(P)
        played = play(self.task, nets, np.arange(P), shares, self.seed, first)
        fitness = np.array([played.hold_s(g).mean() for g in range(P)])
        champ = int(np.argmax(fitness))  # the first of equals (the learner's genome order is fixed)
        per_world = self.champion_episodes // CHAMPION_WORLDS
        check = play(self.task, nets.take([champ]), np.zeros(CHAMPION_WORLDS, np.int64), np.full(CHAMPION_WORLDS, per_world), self.seed, first + P)
        champion_score = float(np.mean(check.durations[:, :per_world]) / 10.0)
        self.learner.tell(fitness)
        self.generations += 1
        self.training_cycles += played.cycles
        self.training_episodes += int(shares.sum())
        log = self.log
        log.scores.append(champion_score)
        log.times.append(self.time)
        log.best_fitness.append(float(fitness[champ]))
        log.mean_fitness.append(float(fitness.mean()))
        species = getattr(self.learner, "species", None)
        log.species.append(len(species.species) if species is not None and hasattr(species, "species") else 0)
        log.champion_hours.append(check.cycles / CYCLES_PER_HOUR)
        wall = _time.perf_counter() - t0
        log.wall_s.append(wall)
        self.wall_s += wall
        return champion_score

    def run(self, time: float | None = None, episodes: int | None = None) -> None:
        """``episodes=G``: G more generations (a source task's "episodes" are generations);
        ``time=h``: whole generations until ``h`` more simulated hours have passed (at least one)."""
        if (time is None) == (episodes is None):
            raise ValueError("run needs exactly one of time (simulated hours) or episodes (generations, for a source task)")
        if episodes is not None:
            if isinstance(episodes, bool) or not isinstance(episodes, (int, np.integer)) or episodes < 0:
                raise ValueError(f"generations to run must be a whole number >= 0, got {episodes!r}")
            for _ in range(int(episodes)):
                self.run_generation()
            return
        if isinstance(time, bool) or not isinstance(time, (int, float, np.integer, np.floating)) or not time > 0:
            raise ValueError(f"time to run must be a positive number of simulated hours, got {time!r}")
        stop = self.time + float(time)
        self.run_generation()
        while self.time < stop:
            self.run_generation()


def Trainer(task, learner, seed: int) -> PopulationTrainer:
    """Keepaway's trainer for ``population`` learners (the task registry's factory)."""
    return PopulationTrainer(task, learner, seed)
