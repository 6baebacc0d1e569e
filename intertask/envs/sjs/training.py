"""The generational trainer of population learners (NEAT) on SJS: seed 002 §6's protocol.

Each generation:

1. every organism's fitness is the mean score of **5 episodes** (seed 002
   §6), all organisms of a generation on the same 5 episodes (common random
   numbers: selection compares networks, not luck of the draw);
2. the generation's champion -- the organism of the highest fitness -- is
   evaluated on **95 more episodes**; its mean over all **100** is the
   generation's point in the log (``log.scores``), what thresholds are tested
   on ("champion performance is averaged over 100 episodes", §6.3);
3. the learner breeds the next generation from the fitnesses.

Time is counted in **generations**: ``log.times`` is 1, 2, 3, ... (the end
of each generation; the champion's 95 extra episodes are measurement, not
training, and are not counted).  ``run(time=g)`` runs ``g`` more
generations; ``run(episodes=E)`` also runs ``E`` generations -- the harness
asks a source trainer for "episodes", and for a population learner one
generation is the unit of training (so a spec's ``source_episodes`` are
source generations).

Episodes are numbered per trainer: generation ``g`` uses episodes ``100 g ..
100 g + 99`` of the trainer's seed (5 for fitness, 95 for the champion), so
a run is reproducible from its seed and no two generations share episodes.

The loop needs of the learner only the population protocol
(:mod:`intertask.learners.neat`: ``check_task``, ``networks()``,
``tell(fitness)``) and of the task only a scoring function
``score(networks, episodes, first_episode) -> (P, episodes)``: Keepaway can
reuse :class:`GenerationalTrainer` with its own scoring function and episode
counts.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field

import numpy as np

FITNESS_EPISODES = 5  # seed 002 §6: "evaluate each organism by averaging the reward from 5 episodes"
CHAMPION_EPISODES = 100  # seed 002 §6: the champions "evaluated for an additional 95 episodes" (100 in all)


@dataclass
class GenerationLog:
    """One point per generation: the champion's ``CHAMPION_EPISODES``-episode mean, at the generation's end."""

    scores: list = field(default_factory=list)  # champion's mean score
    times: list = field(default_factory=list)  # training time in generations at the end of the generation
    best_fitness: list = field(default_factory=list)  # the champion's fitness (its FITNESS_EPISODES-episode mean)
    mean_fitness: list = field(default_factory=list)
    species: list = field(default_factory=list)  # species in the generation (where the learner tells)
    wall_s: list = field(default_factory=list)

    def __len__(self) -> int:
        return len(self.scores)


class GenerationalTrainer:
    """Evolve a population learner on a task scored by ``score(networks, episodes, first_episode)``."""

    def __init__(self, learner, score, fitness_episodes: int = FITNESS_EPISODES, champion_episodes: int = CHAMPION_EPISODES):
        if not 1 <= fitness_episodes <= champion_episodes:
            raise ValueError(f"need 1 <= fitness_episodes ({fitness_episodes}) <= champion_episodes ({champion_episodes})")
        self.learner = learner
        self.score = score
        self.fitness_episodes = int(fitness_episodes)
        self.champion_episodes = int(champion_episodes)
        self.log = GenerationLog()
        self.generations = 0

    @property
    def time(self) -> float:
        """Training time so far, in generations."""
        return float(self.generations)

    @property
    def n_episodes(self) -> int:
        """What the harness records as the source's "episodes": generations (the unit of a population's training)."""
        return self.generations

    @property
    def training_episodes(self) -> int:
        """Episodes played for fitness (the champion's extra evaluations excluded)."""
        return self.generations * self.learner.size * self.fitness_episodes

    def run_generation(self) -> float:
        """Evaluate, log the champion, breed; returns the champion's score."""
        t0 = time.perf_counter()
        first = self.generations * self.champion_episodes
        nets = self.learner.networks()
        scores = self.score(nets, self.fitness_episodes, first)
        fitness = scores.mean(axis=1)
        champ = int(np.argmax(fitness))  # the first of equals (the learner's genome order is fixed)
        extra = self.score(nets.take([champ]), self.champion_episodes - self.fitness_episodes, first + self.fitness_episodes)
        champion_score = float((scores[champ].sum() + extra.sum()) / self.champion_episodes)
        self.learner.tell(fitness)
        self.generations += 1
        log = self.log
        log.scores.append(champion_score)
        log.times.append(float(self.generations))
        log.best_fitness.append(float(fitness[champ]))
        log.mean_fitness.append(float(fitness.mean()))
        species = getattr(self.learner, "species", None)
        log.species.append(len(species.species) if species is not None and hasattr(species, "species") else 0)
        log.wall_s.append(time.perf_counter() - t0)
        return champion_score

    def run(self, time: float | None = None, episodes: int | None = None) -> None:
        """Run ``time`` more generations, or ``episodes`` more generations (see the module docstring)."""
        if (time is None) == (episodes is None):
            raise ValueError("run needs exactly one of time (generations) or episodes (generations, for a source task)")
        n = episodes if episodes is not None else time
        if isinstance(n, bool) or not isinstance(n, (int, float, np.integer, np.floating)) or not n >= 0:
            raise ValueError(f"generations to run must be a number >= 0, got {n!r}")
        whole = int(round(float(n)))
        if abs(float(n) - whole) > 1e-9:
            raise ValueError(f"a population learner trains whole generations, got {n!r}")
        for _ in range(whole):
            self.run_generation()


def Trainer(task, learner, seed: int) -> GenerationalTrainer:
    """SJS's trainer for ``population`` learners (the task registry's factory): seed 002 §6's protocol."""
    from intertask.envs.sjs.evaluate import evaluate_networks

    learner.check_task(task)
    seed = int(seed)

    def score(networks, episodes, first_episode):
        return evaluate_networks(task, networks, episodes, seed=seed, first_episode=first_episode)

    return GenerationalTrainer(learner, score)
