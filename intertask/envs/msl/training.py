"""The trainer of batch learners (NFQ) on a Middle Size League skill: seed 003's iteration protocol.

One unit of training time is one **NFQ iteration** (Algorithm 3's outer
loop): the task gathers its batch of episodes (rotate: 10 x 70 cycles) with
the learner's current policy and the learner fits on all it has seen.  The
point logged per iteration is the **mean cost per cycle** of the episodes
gathered in it (Figure 4.8's measure: the batch is played greedily with the
Q of the previous iteration, so it measures that Q's controller).
``run(time=k)`` runs k more iterations; ``run(episodes=E)`` runs whole
iterations until E more episodes have been gathered.

The loop needs of the learner only ``iterate(gather) -> episodes`` and of
the task only ``gather(policy) -> episodes`` (:class:`~intertask.envs.msl.rotate.Episode`).
"""

from __future__ import annotations

import math
import time as _time
from dataclasses import dataclass, field

import numpy as np


@dataclass
class IterationLog:
    scores: list = field(default_factory=list)  # mean cost per cycle of the iteration's batch
    times: list = field(default_factory=list)  # NFQ iterations at the end of the iteration: 1, 2, ...
    tuples: list = field(default_factory=list)  # experience size after the iteration
    interaction_min: list = field(default_factory=list)  # robot time gathered so far, minutes
    wall_s: list = field(default_factory=list)

    def __len__(self) -> int:
        return len(self.scores)


class Trainer:
    """Train a batch learner on an MSL skill task, one NFQ iteration at a time."""

    def __init__(self, task, learner, seed: int = 0):
        self.task, self.learner = task, learner
        self.log = IterationLog()
        self.iterations, self.n_episodes, self.n_tuples = 0, 0, 0
        self.last_batch: list = []  # the episodes gathered in the latest iteration (their outcomes for the CSV)

    @property
    def time(self) -> float:
        """Training time so far, in NFQ iterations."""
        return float(self.iterations)

    def run(self, time: float | None = None, episodes: int | None = None) -> IterationLog:
        if time is not None and time < 0 or episodes is not None and episodes < 0:
            raise ValueError(f"time and episodes must be >= 0, got {time!r} and {episodes!r}")
        stop_iter = self.iterations + (math.ceil(time - 1e-9) if time is not None else math.inf)
        stop_ep = self.n_episodes + (episodes if episodes is not None else math.inf)
        while self.iterations < stop_iter and self.n_episodes < stop_ep:
            t0 = _time.perf_counter()
            batch = self.learner.iterate(self.task.gather)
            self.last_batch = batch
            self.iterations += 1
            self.n_episodes += len(batch)
            self.n_tuples += sum(len(ep) for ep in batch)
            self.log.scores.append(float(np.mean(np.concatenate([ep.costs for ep in batch]))))
            self.log.times.append(float(self.iterations))
            self.log.tuples.append(self.n_tuples)
            self.log.interaction_min.append(self.n_tuples * self.task.params.cycle_s / 60.0)
            self.log.wall_s.append(_time.perf_counter() - t0)
        return self.log
