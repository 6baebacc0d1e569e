"""Batched, compiled evaluation of SJS policies: the baselines and populations of networks.

``evaluate`` plays ``episodes`` episodes of a baseline (random, fifo,
greedy) and reports the mean and spread of the episode scores (the sum of
the utilities of the 200 jobs served).  ``evaluate_networks`` plays a
population of feed-forward networks (:mod:`.networks`), ``episodes`` each,
in one compiled call: the fitness evaluation of a NEAT generation.

Episode ``i`` of a seed always meets the same jobs (:mod:`.core`), so the
results do not depend on how the episodes are split into chunks or over
``workers`` processes, and two policies run on one seed are compared on the
same episodes.
"""

from __future__ import annotations

import itertools
import math
import os
import time
from dataclasses import dataclass

import numpy as np

from intertask.envs.sjs import core
from intertask.envs.sjs.env import ServerJobScheduling
from intertask.networks import FeedForwardNetworks

CHUNK_EPISODES = 2_000  # episodes per compiled call (memory: 200 job types each)
INPUT_SCALE = 0.01  # network inputs are the bin counts / 100 (a queue holds at most 100 jobs); the same in every task size, so copied weights keep their meaning


@dataclass
class EvalResult:
    job_types: int
    policy: str
    utilities: str
    seed: int
    scores: np.ndarray  # one per episode: the sum of its rewards
    wall_s: float
    workers: int = 1
    provisional: bool = False
    jobs_per_episode: int = 200  # = decisions per episode

    @property
    def episodes(self) -> int:
        return int(self.scores.size)

    @property
    def mean_utility(self) -> float:
        return float(self.scores.mean())

    @property
    def std_utility(self) -> float:
        return float(self.scores.std(ddof=1)) if self.episodes > 1 else 0.0

    @property
    def sem_utility(self) -> float:
        return self.std_utility / math.sqrt(self.episodes) if self.episodes > 1 else 0.0

    @property
    def decisions(self) -> int:
        return self.episodes * self.jobs_per_episode

    def to_dict(self) -> dict:
        return {
            "task": f"sjs{self.job_types}",
            "job_types": self.job_types,
            "policy": self.policy,
            "utilities": self.utilities,
            "utilities_provisional": self.provisional,
            "seed": self.seed,
            "episodes": self.episodes,
            "mean_utility": round(self.mean_utility, 4),
            "std_utility": round(self.std_utility, 4),
            "sem_utility": round(self.sem_utility, 4),
            "min_utility": round(float(self.scores.min()), 4),
            "max_utility": round(float(self.scores.max()), 4),
            "decisions": self.decisions,
            "wall_s": round(self.wall_s, 4),
            "workers": self.workers,
        }

    def summary(self) -> str:
        tag = " (PROVISIONAL curves: not seed 002's Figure 4)" if self.provisional else ""
        return "\n".join([
            f"SJS {self.job_types} job types, policy {self.policy}, utilities {self.utilities}{tag}",
            f"  episodes      {self.episodes} (seed {self.seed})",
            f"  utility       {self.mean_utility:.2f} mean per episode (std {self.std_utility:.2f}, SEM {self.sem_utility:.2f})",
            f"  wall time     {self.wall_s:.2f} s ({self.workers} worker(s))",
        ])


_NO_NETWORK = FeedForwardNetworks.from_linear(np.zeros((1, 1, 1)))


def _network_args(nets: FeedForwardNetworks):
    return (nets.eval_start, nets.eval_node, nets.eval_bias, nets.eval_response, nets.eval_activation,
            nets.link_start, nets.link_src, nets.link_weight, int(nets.n_nodes.max()))


def _play(task: ServerJobScheduling, policy_code: int, seed: int, first_episode: int, n: int, nets=None, network_of_episode=None) -> np.ndarray:
    """Scores of episodes ``first_episode .. first_episode + n - 1``, in compiled chunks."""
    scores = np.empty(n)
    cfg = task.config
    for start in range(0, n, CHUNK_EPISODES):
        m = min(CHUNK_EPISODES, n - start)
        job_type, policy_stream = task.draw_episodes(m, seed, first_episode + start)
        which = np.zeros(m, np.int64) if network_of_episode is None else network_of_episode[start : start + m]
        core.play_episodes(
            job_type, task.created, cfg.arrival_steps, cfg.age_ranges, cfg.range_width, task.utility_table, policy_code,
            policy_stream, which, INPUT_SCALE, *_network_args(nets if nets is not None else _NO_NETWORK), scores[start : start + m],
        )
    return scores


def _play_task(job_types, utilities, age_ranges, policy_code, seed, first_episode, n):
    """One worker's share (top-level, so worker processes can import it)."""
    task = ServerJobScheduling(job_types, utilities, age_ranges)
    return _play(task, policy_code, seed, first_episode, n)


def evaluate(job_types: int = 2, policy: str = "fifo", episodes: int = 1000, seed: int = 0, utilities=None, workers: int = 1, age_ranges: int = 4) -> EvalResult:
    """Play ``episodes`` episodes of a baseline ``policy`` (random, fifo, greedy) and collect their scores.

    ``workers`` processes (0 = every core) share the episodes; the scores
    are the same for any number of them.
    """
    if policy not in core.POLICIES:
        raise ValueError(f"unknown SJS policy {policy!r}; choose one of: {', '.join(core.POLICIES)}")
    if isinstance(episodes, bool) or not isinstance(episodes, (int, np.integer)) or episodes < 1:
        raise ValueError(f"the number of episodes must be a positive integer, got {episodes!r}")
    if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or seed < 0:
        raise ValueError(f"seed must be a non-negative integer, got {seed!r}")
    if workers is None or workers == 0:
        workers = os.cpu_count() or 1
    if isinstance(workers, bool) or not isinstance(workers, (int, np.integer)) or workers < 1:
        raise ValueError(f"workers must be a positive integer, got {workers!r}")
    task = ServerJobScheduling(job_types, utilities, age_ranges)  # validates before any work
    code = core.POLICIES[policy]
    t0 = time.perf_counter()
    workers = int(min(workers, episodes))
    if workers == 1:
        scores = _play(task, code, int(seed), 0, int(episodes))
    else:
        from joblib import Parallel, delayed

        bounds = np.linspace(0, episodes, workers + 1).astype(int)
        parts = Parallel(n_jobs=workers)(
            delayed(_play_task)(job_types, task.curves, age_ranges, code, int(seed), int(a), int(b - a)) for a, b in itertools.pairwise(bounds)
        )
        scores = np.concatenate(parts)
    return EvalResult(task.job_types, policy, task.curves.name, int(seed), scores, time.perf_counter() - t0, workers, task.curves.provisional, task.config.n_jobs)


def evaluate_networks(task: ServerJobScheduling, networks: FeedForwardNetworks, episodes: int, seed: int | None = None, first_episode: int = 0, common_episodes: bool = True) -> np.ndarray:
    """Scores ``(networks.size, episodes)`` of every network of a population, ``episodes`` episodes each.

    With ``common_episodes`` every network plays the same episodes
    ``first_episode .. first_episode + episodes - 1`` (a fair comparison
    within a generation: e.g. ``first_episode = generation * episodes``);
    without, network ``p`` plays its own ``first_episode + p * episodes ..``.
    Fitness as in seed 002 §6 is ``scores.mean(axis=1)`` with 5 episodes.
    """
    if networks.n_inputs != task.n_inputs or networks.n_outputs != task.n_actions:
        raise ValueError(f"{task.name} networks need {task.n_inputs} inputs and {task.n_actions} outputs, got {networks.n_inputs} and {networks.n_outputs}")
    if isinstance(episodes, bool) or not isinstance(episodes, (int, np.integer)) or episodes < 1:
        raise ValueError(f"the number of episodes must be a positive integer, got {episodes!r}")
    seed = task.seed if seed is None else seed
    P = networks.size
    which = np.repeat(np.arange(P, dtype=np.int64), episodes)
    if common_episodes:
        out = np.empty((P, episodes))
        cfg = task.config
        job_type, policy_stream = task.draw_episodes(episodes, seed, first_episode)
        job_type = np.tile(job_type, (P, 1))
        policy_stream = np.tile(policy_stream, P)
        core.play_episodes(
            job_type, task.created, cfg.arrival_steps, cfg.age_ranges, cfg.range_width, task.utility_table, core.POLICY_NETWORK,
            policy_stream, which, INPUT_SCALE, *_network_args(networks), out.reshape(-1),
        )
        return out
    return _play(task, core.POLICY_NETWORK, seed, first_episode, P * episodes, networks, which).reshape(P, episodes)
