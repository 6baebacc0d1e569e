"""Keepaway's trainer of online SMDP learners: one world, one learner per keeper, a compiled loop.

The loop (:func:`train_loop`) runs the task to its next event and hands it to
the learner, with no Python in between::

    decision of keeper k (state s, reward r):
        a = start_episode(L, k, s)         at k's first decision of an episode
        a = step(L, k, r, s)               otherwise
    episode end:
        end_episode(L, k, r_k)             for every keeper k that acted
        log (start cycle, duration, ended by a taker?)

Time is counted as the papers count it: simulated hours, the sum of episode
durations (10 cycles per second); wall-clock seconds are reported beside it.
:class:`Trainer` is what the task registry hands the experiment harness for
learners of kind ``online-smdp`` (``run(time=...)``, ``time``, ``log``).
"""

from __future__ import annotations

from time import perf_counter
from dataclasses import dataclass, field

import numpy as np
from numba import njit

from intertask.envs.keepaway import cycle
from intertask.envs.keepaway.env import ENDINGS, Keepaway
from intertask.learners import dispatch
from intertask.learners.registry import get_learner
from intertask.rng import world_seeds

CYCLES_PER_HOUR = 36_000


@njit(cache=True)
def train_loop(p, cfg, S, L, lrng, stop_cycle, max_episodes, log_start, log_duration, log_taken, n_logged, learn):
    """Run world 0 until ``stop_cycle`` or ``max_episodes`` logged episodes; returns the new count.

    Episodes are appended to the log arrays from index ``n_logged``.  With
    ``learn`` False the keepers act greedily and nothing is updated.  Each
    decision is answered at once, so a call never leaves one pending.
    """
    n = n_logged
    while S.cycle[0] < stop_cycle and n < max_episodes:
        ev = cycle.advance(p, cfg, S, 0, -1, stop_cycle - S.cycle[0])
        if ev == cycle.EV_DECISION:
            k = S.pending[0]
            if not learn:
                action = dispatch.greedy_action(L, k, S.obs[0], lrng, 0)
            elif S.reward[0] < 0:
                action = dispatch.start_episode(L, k, S.obs[0], lrng, 0)
            else:
                action = dispatch.step(L, k, float(S.reward[0]), S.obs[0], lrng, 0)
            cycle.advance(p, cfg, S, 0, action, 0)  # apply it; the next advance resumes the cycle
        elif ev == cycle.EV_EPISODE_END:
            if learn:
                for k in range(cfg.n_keepers):
                    if S.end_reward[0, k] >= 0:
                        dispatch.end_episode(L, k, float(S.end_reward[0, k]))
            if n < log_duration.shape[0]:
                log_start[n] = S.cycle[0] - S.last_duration[0]
                log_duration[n] = S.last_duration[0]
                log_taken[n] = S.last_taken[0]
            n += 1
        else:
            break
    return n


@dataclass
class EpisodeLog:
    """Episodes of one training run: start cycle, duration (cycles), how each ended (0 out, 1 taken, 2 limit)."""

    start: np.ndarray
    duration: np.ndarray
    ended: np.ndarray

    def __len__(self):
        return int(self.duration.size)

    @property
    def hold_s(self) -> np.ndarray:
        return self.duration / 10.0

    # what the experiment harness reads of any trainer's log (intertask.experiments.metrics)
    @property
    def scores(self) -> np.ndarray:
        """The metric of each episode: its hold time in seconds."""
        return self.hold_s

    @property
    def times(self) -> np.ndarray:
        """Training time at the end of each episode, in simulated hours."""
        return self.hours

    @property
    def hours(self) -> np.ndarray:
        """Simulated hours at the end of each episode (sum of durations so far)."""
        return np.cumsum(self.duration) / CYCLES_PER_HOUR

    def moving_average_s(self, window: int = 1000) -> np.ndarray:
        """Mean hold time of the last ``window`` episodes at each episode (shorter windows at the start)."""
        c = np.cumsum(np.concatenate([[0.0], self.hold_s]))
        n = np.arange(1, len(self) + 1)
        lo = np.maximum(0, n - window)
        return (c[n] - c[lo]) / (n - lo)

    def to_csv(self, path) -> None:
        with open(path, "w") as f:
            f.write("episode,start_cycle,duration_cycles,ended\n")
            for i, (s, d, e) in enumerate(zip(self.start, self.duration, self.ended)):
                f.write(f"{i + 1},{s},{d},{ENDINGS[e]}\n")

    @classmethod
    def from_csv(cls, path) -> "EpisodeLog":
        rows = np.genfromtxt(path, delimiter=",", skip_header=1, dtype=str, ndmin=2)
        if rows.size == 0:
            return cls(np.zeros(0, np.int64), np.zeros(0, np.int64), np.zeros(0, np.int64))
        ended = np.array([ENDINGS.index(e) for e in rows[:, 3]], dtype=np.int64)
        return cls(rows[:, 1].astype(np.int64), rows[:, 2].astype(np.int64), ended)


@dataclass
class Trainer:
    """A training run in progress: a task, a learner, and the episode log so far."""

    task: Keepaway
    learner: object
    seed: int
    learn: bool = True
    log_start: np.ndarray = field(default_factory=lambda: np.zeros(1 << 12, np.int64))
    log_duration: np.ndarray = field(default_factory=lambda: np.zeros(1 << 12, np.int64))
    log_taken: np.ndarray = field(default_factory=lambda: np.zeros(1 << 12, np.int64))
    n_episodes: int = 0
    wall_s: float = 0.0

    def __post_init__(self):
        # the learner's exploration draws from its own stream, derived from the trial seed
        self.learner_rng = world_seeds(self.seed, 1, first_world=1 << 40)

    @property
    def cycles(self) -> int:
        return int(self.task.state.cycle[0])

    @property
    def sim_hours(self) -> float:
        return self.cycles / CYCLES_PER_HOUR

    time = sim_hours  # the harness's name: training time in the task's unit (simulated hours)

    def _grow(self, need: int) -> None:
        if need <= self.log_duration.size:
            return
        size = self.log_duration.size
        while size < need:
            size *= 2
        for name in ("log_start", "log_duration", "log_taken"):
            old = getattr(self, name)
            new = np.zeros(size, np.int64)
            new[: old.size] = old
            setattr(self, name, new)

    def run(self, cycles: int | None = None, episodes: int | None = None, time: float | None = None) -> int:
        """Run at most ``cycles`` more cycles (or ``time`` more simulated hours, at least one cycle) and
        ``episodes`` more episodes; returns episodes logged."""
        if time is not None:
            if cycles is not None:
                raise ValueError("give run() cycles or time, not both")
            cycles = max(1, int(round(time * CYCLES_PER_HOUR)))
        t = self.task
        stop = self.cycles + (cycles if cycles is not None else 10**15)
        max_ep = self.n_episodes + (episodes if episodes is not None else 10**15)
        before = self.n_episodes
        t0 = perf_counter()
        while True:
            self._grow(self.n_episodes + 4096)
            cap = min(max_ep, self.log_duration.size)
            self.n_episodes = train_loop(
                t.params, t.config, t.state, self.learner.kernel, self.learner_rng, stop, cap,
                self.log_start, self.log_duration, self.log_taken, self.n_episodes, self.learn,
            )
            if self.cycles >= stop or self.n_episodes >= max_ep:
                break
        self.wall_s += perf_counter() - t0
        return self.n_episodes - before

    @property
    def log(self) -> EpisodeLog:
        n = self.n_episodes
        return EpisodeLog(self.log_start[:n].copy(), self.log_duration[:n].copy(), self.log_taken[:n].copy())


def make_learner(fa: str, task: Keepaway, seed: int = 0, **kwargs):
    """A fresh learner of the registered family ``fa`` (cmac, rbf, nn) for the task's keepers."""
    family = get_learner(fa)
    if family.kind != "online-smdp":
        raise ValueError(f"the Keepaway Sarsa trainer takes online SMDP learners, not {fa!r} ({family.kind})")
    return family.new(task, seed=seed, **kwargs)


@dataclass
class TrainResult:
    """One finished training trial."""

    task: Keepaway
    learner: object
    log: EpisodeLog
    fa: str
    seed: int
    hours: float
    wall_s: float

    def summary_dict(self, window: int = 1000) -> dict:
        log = self.log
        ma = log.moving_average_s(window) if len(log) else np.zeros(0)
        first = log.hold_s[:window]
        last = log.hold_s[-window:]
        c = self.task.config
        return {
            "task": f"keepaway {c.n_keepers}v{c.n_takers}",
            "field": [c.length, c.width],
            "server": self.task.params.version,
            "observation": self.task.observation,
            "learner": self.fa,
            "turnover": int(c.turnover_cycles),
            "synch_mode": bool(c.synch_mode),
            "seed": self.seed,
            "episodes": len(log),
            "sim_hours": round(float(log.hours[-1]) if len(log) else 0.0, 4),
            "wall_s": round(self.wall_s, 2),
            "first_window_mean_s": round(float(first.mean()), 3) if len(first) else None,
            "last_window_mean_s": round(float(last.mean()), 3) if len(last) else None,
            "best_moving_average_s": round(float(ma.max()), 3) if len(ma) else None,
            "window": window,
            "ended_out": round(float(np.mean(log.ended == cycle.ENDED_OUT)), 4) if len(log) else None,
            "n_limit": int(np.sum(log.ended == cycle.ENDED_LIMIT)),
        }


def train_keepaway(keepers=3, takers=2, fa="cmac", hours=30.0, seed=0, field=20.0, server=9, observation="noisy", learner_kwargs=None, progress=False, turnover=4, synch_mode=False) -> TrainResult:
    """Train fresh ``fa`` keepers for ``hours`` simulated hours (the papers' clock)."""
    if not (isinstance(hours, (int, float)) and np.isfinite(hours) and hours > 0):
        raise ValueError(f"hours must be a positive number of simulated hours, got {hours!r}")
    get_learner(fa)  # an unknown learner is refused before the task is built
    task = Keepaway(keepers, takers, field=field, server=server, turnover=turnover, policy="external", seed=seed, observation=observation, synch_mode=synch_mode)
    learner = make_learner(fa, task, seed=seed, **(learner_kwargs or {}))
    trainer = Trainer(task, learner, seed)
    total = int(round(hours * CYCLES_PER_HOUR))
    chunk = CYCLES_PER_HOUR // 10
    bar = None
    if progress:
        from tqdm import tqdm

        bar = tqdm(total=round(hours, 3), desc=f"{keepers}v{takers} {fa}", unit="h", leave=False, dynamic_ncols=True, bar_format="{l_bar}{bar}| {n:.1f}/{total:.1f} sim h [{elapsed}<{remaining}] {postfix}")
    while trainer.cycles < total:
        trainer.run(cycles=min(chunk, total - trainer.cycles))
        if bar is not None:
            ma = trainer.log.moving_average_s(1000)
            bar.n = round(trainer.sim_hours, 3)
            bar.set_postfix_str(f"hold {ma[-1]:.2f} s" if len(ma) else "")
            bar.refresh()
    if bar is not None:
        bar.close()
    return TrainResult(task, learner, trainer.log, fa, seed, hours, trainer.wall_s)


def write_training_outputs(result: TrainResult, out_dir, window: int = 1000) -> dict:
    """episodes.csv, learner.npz, learning_curve.png and summary.json in ``out_dir``."""
    from pathlib import Path

    from intertask.experiments.plots import learning_curve_png

    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    result.log.to_csv(out / "episodes.csv")
    result.learner.save(out / "learner.npz")
    summary = result.summary_dict(window)
    c = result.task.config
    learning_curve_png(
        [result.log],
        out / "learning_curve.png",
        title=f"{c.n_keepers}v{c.n_takers} {c.length:g}x{c.width:g} m, {result.fa.upper()} Sarsa, server {result.task.params.version}, seed {result.seed}",
        window=window,
    )
    import json

    (out / "summary.json").write_text(json.dumps(summary, indent=2) + "\n")
    summary["out"] = str(out)
    return summary
