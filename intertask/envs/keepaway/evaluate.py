"""Evaluate a benchmark keeper policy: many episodes, split over worlds and processes.

The episodes are dealt to a fixed set of independent worlds (``worlds``,
about one per 100 episodes by default) whose random streams depend only on
the seed and the world's index; ``workers`` only decides how many processes
play them.  So the same seed gives the same episodes for any number of
workers.
"""

from __future__ import annotations

import math
import time
from contextlib import closing
from dataclasses import dataclass, field

import numpy as np

from intertask._pool import cap_workers, imap
from intertask.envs.keepaway.referee import ENDED_LIMIT, ENDED_OUT, ENDED_TAKEN
from intertask.envs.keepaway.env import Keepaway, make_task_config

EPISODES_PER_WORLD = 100
# A bound on one command's work: at about 1,000 episodes per core-second this is days on one core,
# and the list of worlds it needs still fits in memory; a larger count cannot finish in a useful time.
MAX_EPISODES = 10**9


@dataclass
class EvalResult:
    keepers: int
    takers: int
    policy: str
    field_length: float
    field_width: float
    server: int
    seed: int
    durations: np.ndarray  # cycles, one per episode
    ended: np.ndarray  # one per episode: 0 ball out, 1 taken, 2 episode limit (see env.ENDINGS)
    wall_s: float
    sim_cycles: int
    workers: int = 1
    quick: bool = False
    observation: str = "noisy"
    extra: dict = field(default_factory=dict)

    @property
    def episodes(self) -> int:
        return int(self.durations.size)

    @property
    def hold_s(self) -> np.ndarray:
        return self.durations / 10.0

    @property
    def mean_hold_s(self) -> float:
        return float(self.hold_s.mean())

    @property
    def std_hold_s(self) -> float:
        return float(self.hold_s.std(ddof=1)) if self.episodes > 1 else 0.0

    @property
    def sem_hold_s(self) -> float:
        return self.std_hold_s / math.sqrt(self.episodes) if self.episodes > 1 else 0.0

    @property
    def ended_taken(self) -> float:
        return float(np.mean(self.ended == ENDED_TAKEN))

    @property
    def ended_out(self) -> float:
        return float(np.mean(self.ended == ENDED_OUT))

    @property
    def ended_limit(self) -> float:
        return float(np.mean(self.ended == ENDED_LIMIT))

    @property
    def n_limit(self) -> int:
        """Episodes stopped by the max_episode_s guard (frozen positions), not by the rules."""
        return int(np.sum(self.ended == ENDED_LIMIT))

    @property
    def finished(self) -> np.ndarray:
        """Mask of the episodes that ended by the server's rules (out or taken), not at the guard.

        A ``.kwy`` log of a fixed-length run on the real server lists only
        such episodes: one that never ends never appears.  Compare with it
        through :attr:`mean_finished_hold_s` and :attr:`ended_out_of_finished`.
        """
        return self.ended != ENDED_LIMIT

    @property
    def mean_finished_hold_s(self) -> float:
        f = self.finished
        return float(self.hold_s[f].mean()) if f.any() else math.nan

    @property
    def ended_out_of_finished(self) -> float:
        """Share of the finished episodes that ended with the ball out."""
        f = self.finished
        return float(np.mean(self.ended[f] == ENDED_OUT)) if f.any() else math.nan

    @property
    def sim_hours(self) -> float:
        return self.sim_cycles / 10.0 / 3600.0

    def histogram(self, bin_s: float = 2.0):
        """Counts of episode lengths in ``bin_s``-second bins: (edges_s, counts)."""
        top = max(bin_s, math.ceil(self.hold_s.max() / bin_s) * bin_s)
        edges = np.arange(0.0, top + bin_s, bin_s)
        counts, _ = np.histogram(self.hold_s, bins=edges)
        return edges, counts

    def to_dict(self) -> dict:
        return {
            "task": f"keepaway {self.keepers}v{self.takers}",
            "policy": self.policy,
            "field": [self.field_length, self.field_width],
            "server": self.server,
            "observation": self.observation,
            "seed": self.seed,
            "episodes": self.episodes,
            "mean_hold_s": round(self.mean_hold_s, 4),
            "std_hold_s": round(self.std_hold_s, 4),
            "sem_hold_s": round(self.sem_hold_s, 4),
            "median_hold_s": round(float(np.median(self.hold_s)), 4),
            "ended_out": round(self.ended_out, 4),
            "ended_taken": round(self.ended_taken, 4),
            "ended_limit": round(self.ended_limit, 4),
            "n_out": int(np.sum(self.ended == ENDED_OUT)),
            "n_taken": int(np.sum(self.ended == ENDED_TAKEN)),
            "n_limit": self.n_limit,
            # nothing finished: no mean, and JSON has no NaN
            "mean_hold_finished_s": _round_or_none(self.mean_finished_hold_s, 4),
            "ended_out_of_finished": _round_or_none(self.ended_out_of_finished, 4),
            "sim_hours": round(self.sim_hours, 4),
            "sim_cycles": int(self.sim_cycles),
            "wall_s": round(self.wall_s, 3),
            "cycles_per_wall_s": round(self.sim_cycles / self.wall_s, 1) if self.wall_s > 0 else None,
            "workers": self.workers,
            "quick": self.quick,
            **self.extra,
        }

    def summary(self) -> str:
        d = self.to_dict()
        quick = " [QUICK: reduced run]" if self.quick else ""
        lines = [
            f"keepaway {self.keepers}v{self.takers} {self.field_length:g}x{self.field_width:g} m, server {self.server}, "
            f"{self.observation} observation, policy {self.policy}{quick}",
            f"  episodes      {d['episodes']}",
            f"  hold time     {d['mean_hold_s']:.2f} s mean (std {d['std_hold_s']:.2f}, SEM {d['sem_hold_s']:.3f}, median {d['median_hold_s']:.1f})",
            f"  ended         {100 * d['ended_out']:.1f}% ball out, {100 * d['ended_taken']:.1f}% taken"
            + (f", {d['n_limit']} at the {self.extra.get('max_episode_s', '')} s episode limit" if d["n_limit"] else ""),
        ]
        if d["n_limit"] and d["mean_hold_finished_s"] is None:
            lines.append("  finished      no episode ended by the rules")
        elif d["n_limit"]:
            lines.append(
                f"  finished      {d['episodes'] - d['n_limit']} episodes ended by the rules: {d['mean_hold_finished_s']:.2f} s mean, "
                f"{100 * d['ended_out_of_finished']:.1f}% ball out"
            )
        lines += [
            f"  simulated     {d['sim_hours']:.3f} h ({d['sim_cycles']} cycles)",
            f"  wall time     {d['wall_s']:.2f} s ({d['cycles_per_wall_s']} cycles/s, {self.workers} worker(s))",
        ]
        return "\n".join(lines)


def _round_or_none(x: float, digits: int):
    return round(x, digits) if math.isfinite(x) else None


def _episodes_per_world(episodes: int, worlds: int) -> list[int]:
    base, extra = divmod(episodes, worlds)
    return [base + (1 if w < extra else 0) for w in range(worlds)]


def _play_worlds(keepers, takers, field, server, turnover, policy, seed, observation, synch_mode, possession_radius, first_world, counts):
    """Play worlds first_world.. with the given episode counts; one process's share."""
    durations = []
    ended = []
    cycles = 0
    for i, n in enumerate(counts):
        if n == 0:
            continue
        task = Keepaway(keepers, takers, field, server, turnover, policy, n_worlds=1, seed=seed, first_world=first_world + i, observation=observation, synch_mode=synch_mode, possession_radius=possession_radius)
        d, t = task.run_episodes(n)
        durations.append(d[0])
        ended.append(t[0])
        cycles += int(task.state.cycle[0])
    return durations, ended, cycles


def evaluate(keepers=3, takers=2, policy="hand", episodes=1000, field=20.0, server=9, seed=0, turnover=4, workers=1, worlds=None, progress=False, quick=False, observation="noisy", synch_mode=False, possession_radius=None) -> EvalResult:
    """Play ``episodes`` episodes of ``policy`` keepers and collect hold times."""
    if policy not in ("hold", "random", "hand"):
        raise ValueError(f"unknown keeper policy {policy!r}; choose one of: hold, random, hand")
    if not isinstance(episodes, (int, np.integer)) or episodes < 1:
        raise ValueError(f"the number of episodes must be a positive integer, got {episodes!r}")
    if not isinstance(seed, (int, np.integer)) or seed < 0:
        raise ValueError(f"seed must be a non-negative integer, got {seed!r}")
    if episodes > MAX_EPISODES:
        raise ValueError(
            f"--episodes {episodes} is more than this command can play ({MAX_EPISODES:,} at most, already days "
            f"of compute on one core); split the run"
        )
    p, cfg = make_task_config(keepers, takers, field, server, turnover, observation, synch_mode=synch_mode, possession_radius=possession_radius)  # validate before any work
    if workers is not None and (not isinstance(workers, (int, np.integer)) or isinstance(workers, bool) or workers < 0):
        raise ValueError(f"workers must be a non-negative integer (0: all cores), got {workers!r}")
    if worlds is None:
        worlds = max(1, math.ceil(episodes / EPISODES_PER_WORLD))
    counts = _episodes_per_world(int(episodes), int(worlds))
    # more processes than worlds or cores only cost start-up time and memory
    workers = cap_workers(workers, len(counts))
    # chunks of worlds, so that a progress bar can move
    chunk = max(1, len(counts) // max(1, 4 * workers))
    jobs = [(w0, counts[w0 : w0 + chunk]) for w0 in range(0, len(counts), chunk)]
    args = (keepers, takers, (cfg.length, cfg.width), p.version if server in (9, 19) else server, turnover, policy, int(seed), observation, bool(synch_mode), possession_radius)
    t0 = time.perf_counter()
    bar = _progress_bar(episodes, progress, f"{keepers}v{takers} {policy}")
    results = []
    try:
        # in the order of the jobs (the same episodes for any number of workers); stopped on Ctrl-C or an error
        with closing(imap(_play_worlds, [(*args, w0, c) for w0, c in jobs], workers, ordered=True)) as played:
            for (w0, c), r in zip(jobs, played):
                results.append(r)
                bar.update(sum(c))
    finally:
        bar.close()
    wall = time.perf_counter() - t0
    durations = np.concatenate([d for r in results for d in r[0]])
    ended = np.concatenate([t for r in results for t in r[1]])
    cycles = sum(r[2] for r in results)
    extra = {"max_episode_s": cfg.max_episode_cycles / p.cycles_per_second if cfg.max_episode_cycles else None, "synch_mode": bool(synch_mode), "possession_radius_m": cfg.possession_radius if cfg.possession_radius > 0 else None}
    return EvalResult(keepers, takers, policy, cfg.length, cfg.width, p.version, int(seed), durations, ended, wall, cycles, int(workers), quick, observation, extra)


class _NoBar:
    def update(self, n):
        pass

    def close(self):
        pass


def _progress_bar(total, enabled, desc):
    if not enabled:
        return _NoBar()
    from tqdm import tqdm

    return tqdm(total=total, desc=desc, unit="ep", leave=False, dynamic_ncols=True)
