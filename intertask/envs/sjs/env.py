"""The SJS task object and its native batched interface.

:class:`ServerJobScheduling` holds one task's settings (job types, age
ranges, curve set) and its names: state variables ``job{t}_age{lo}-{hi}``
(queued jobs of type t aged lo..hi timesteps) and actions
``serve_job{t}_age{lo}-{hi}``, in bin order (type-major: the four ranges of
job type 1 first, as seed 002 §6.1 numbers them).  The mapping objects are
the job types ``job1 .. jobJ``, so an inter-task mapping reads
``job3_age0-49 -> job1_age0-49``.

:class:`SJSBatch` is the batched ``reset`` / ``observe`` / ``step`` API for
learners that choose actions in Python (many episodes advance one timestep
per call, all in compiled code); :func:`intertask.envs.sjs.evaluate.evaluate`
and :func:`~intertask.envs.sjs.evaluate.evaluate_networks` play whole
episodes of a baseline or of a population of networks inside the compiled
loop, which is faster still.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from intertask.envs.sjs import core
from intertask.envs.sjs.utilities import HORIZON, UtilityCurves, load_curves
from intertask.rng import world_seeds

SUPPORTED_JOB_TYPES = (2, 4)  # seed 002's source (types 1-2) and target (types 1-4) tasks
INITIAL_JOBS = 100  # jobs preloaded into the queue at the start of an episode (seed 002 §6)
ARRIVAL_STEPS = 100  # one new job arrives during each of the first 100 timesteps (seed 002 §6)
AGE_RANGES = 4  # job ages 0-200 split into four equal ranges (seed 002 §6)

# What happens to jobs still queued at the end: nothing can be.  One job
# leaves per timestep and at most one arrives, and the episode runs
# INITIAL_JOBS + ARRIVAL_STEPS timesteps ("ends when the queue empties", seed
# 002 §6), so every one of its 200 jobs is served and scored: no job is
# dropped and none needs a terminal penalty.  The queue is never empty
# before the last timestep, so the agent always has a bin to serve.


@dataclass(frozen=True)
class SJSConfig:
    """The settings of one SJS task; invalid settings are refused with a one-line ValueError."""

    job_types: int = 2
    age_ranges: int = AGE_RANGES
    initial_jobs: int = INITIAL_JOBS
    arrival_steps: int = ARRIVAL_STEPS

    def __post_init__(self):
        if isinstance(self.job_types, bool) or self.job_types not in SUPPORTED_JOB_TYPES:
            raise ValueError(f"job_types must be 2 (the source task) or 4 (the target task), got {self.job_types!r}")
        a = self.age_ranges
        if isinstance(a, bool) or not isinstance(a, (int, np.integer)) or a < 1 or HORIZON % a:
            raise ValueError(f"age_ranges must split the ages 0-{HORIZON} into equal whole ranges (a divisor of {HORIZON}), got {a!r}")
        for name, low in (("initial_jobs", 1), ("arrival_steps", 0)):
            v = getattr(self, name)
            if isinstance(v, bool) or not isinstance(v, (int, np.integer)) or v < low:
                raise ValueError(f"{name} must be a whole number >= {low}, got {v!r}")
        if self.arrival_steps > self.initial_jobs:
            raise ValueError(f"arrival_steps ({self.arrival_steps}) must not exceed initial_jobs ({self.initial_jobs}): the queue would run dry")
        if self.n_jobs > HORIZON:
            raise ValueError(f"initial_jobs + arrival_steps must be at most {HORIZON} (the utility curves' domain), got {self.n_jobs}")

    @property
    def n_jobs(self) -> int:
        """Jobs served per episode, one per timestep: the episode length."""
        return self.initial_jobs + self.arrival_steps

    @property
    def range_width(self) -> int:
        return HORIZON // self.age_ranges

    @property
    def n_bins(self) -> int:
        return self.job_types * self.age_ranges


def bin_names(job_types: int, age_ranges: int = AGE_RANGES) -> tuple[str, ...]:
    """``job1_age0-49``, ``job1_age50-99``, ...: one name per (job type, age range), in bin order."""
    width = HORIZON // age_ranges
    return tuple(f"job{t + 1}_age{r * width}-{(r + 1) * width - 1}" for t in range(job_types) for r in range(age_ranges))


@dataclass
class ServerJobScheduling:
    """One SJS task: ``job_types`` (2 or 4) types, ``age_ranges`` ranges, a curve set.

    ``utilities`` is a curve-set name, a ``.toml`` / ``.json`` file or a
    :class:`~intertask.envs.sjs.utilities.UtilityCurves`; ``seed`` is the
    default seed of :meth:`batch` and the evaluations.
    """

    job_types: int = 2
    utilities: str | UtilityCurves | None = None
    age_ranges: int = AGE_RANGES
    seed: int = 0
    initial_jobs: int = INITIAL_JOBS
    arrival_steps: int = ARRIVAL_STEPS
    config: SJSConfig = field(init=False, repr=False)
    curves: UtilityCurves = field(init=False, repr=False)

    def __post_init__(self):
        self.config = SJSConfig(self.job_types, self.age_ranges, self.initial_jobs, self.arrival_steps)
        self.curves = load_curves(self.utilities)
        self.utility_table = self.curves.table(self.job_types)  # (J, HORIZON + 1), u_j(t) at whole t
        self.created = core.creation_times(self.initial_jobs, self.arrival_steps)
        self.range_of_age = core.range_table(self.age_ranges, self.config.range_width, HORIZON)

    @property
    def name(self) -> str:
        return f"sjs{self.job_types}"

    @property
    def variable_names(self) -> tuple[str, ...]:
        return bin_names(self.job_types, self.age_ranges)

    @property
    def action_names(self) -> tuple[str, ...]:
        return tuple(f"serve_{b}" for b in bin_names(self.job_types, self.age_ranges))

    @property
    def objects(self) -> dict[str, tuple[str, ...]]:
        return {"job type": tuple(f"job{t + 1}" for t in range(self.job_types))}

    @property
    def n_inputs(self) -> int:
        return self.config.n_bins

    @property
    def n_actions(self) -> int:
        return self.config.n_bins

    def draw_episodes(self, n: int, seed: int | None = None, first_episode: int = 0):
        """Job types ``(n, n_jobs)`` and policy streams ``(n,)`` of episodes ``first_episode .. first_episode + n - 1``."""
        seed = self.seed if seed is None else seed
        if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or seed < 0:
            raise ValueError(f"seed must be a non-negative integer, got {seed!r}")
        job_seeds = world_seeds(int(seed), int(n), int(first_episode))
        policy_stream = np.empty(n, np.uint64)
        core.policy_streams(job_seeds, policy_stream)
        job_type = np.empty((n, self.config.n_jobs), np.int64)
        core.draw_jobs(job_seeds.copy(), self.job_types, job_type)
        return job_type, policy_stream

    def batch(self, n: int, seed: int | None = None, first_episode: int = 0) -> SJSBatch:
        """``n`` episodes to step together (see :class:`SJSBatch`)."""
        return SJSBatch(self, n, seed, first_episode)


class SJSBatch:
    """``n`` SJS episodes stepped together: the native batched interface.

    ::

        batch = task.batch(1024, seed=0)
        counts, mask = batch.observe()          # (n, bins) queued jobs per bin, (n, bins) non-empty bins
        rewards = batch.step(actions)           # (n,) utilities of the served jobs
        batch.after_removal                     # (n, bins) the queue right after the removal, before the arrival
        batch.done                              # (n,) True once an episode has served all its jobs

    All episodes advance one timestep per :meth:`step` and end together,
    after ``n_jobs`` (200) steps.  An action must name a non-empty bin (the
    mask); an empty one is refused with ValueError -- masking is the
    caller's job here, the Gymnasium face documents its own rule.
    ``after_removal`` is seed 002 §6.2's s': ages one timestep on, the served
    job gone, the new arrival not yet in.
    """

    def __init__(self, task: ServerJobScheduling, n: int, seed: int | None = None, first_episode: int = 0):
        if isinstance(n, bool) or not isinstance(n, (int, np.integer)) or n < 1:
            raise ValueError(f"a batch needs a positive number of episodes, got {n!r}")
        self.task = task
        self.n = int(n)
        self.seed = task.seed if seed is None else seed
        self.first_episode = int(first_episode)
        self.reset()

    def reset(self):
        """Start the batch's episodes afresh (the same jobs as before: they depend on seed and index only)."""
        cfg = self.task.config
        self.job_type, self.policy_stream = self.task.draw_episodes(self.n, self.seed, self.first_episode)
        self.served = np.zeros((self.n, cfg.n_jobs), np.uint8)
        self.head = np.zeros(self.n, np.int64)
        self.t = np.zeros(self.n, np.int64)
        self.counts = np.zeros((self.n, cfg.n_bins), np.int64)
        self.oldest = np.zeros((self.n, cfg.n_bins), np.int64)
        self.after_removal = np.zeros((self.n, cfg.n_bins), np.int64)
        self.scores = np.zeros(self.n)
        self._observe()
        return self.observe()

    def _observe(self):
        cfg = self.task.config
        core.batch_observe(self.t, self.job_type, self.served, self.head, self.task.created, cfg.arrival_steps, cfg.age_ranges, self.task.range_of_age, self.counts, self.oldest)

    def observe(self) -> tuple[np.ndarray, np.ndarray]:
        """Copies of the state (queued jobs per bin) and the action mask (the non-empty bins)."""
        return self.counts.copy(), self.counts > 0

    @property
    def done(self) -> np.ndarray:
        return self.t >= self.task.config.n_jobs

    def step(self, actions) -> np.ndarray:
        """Serve bin ``actions[e]`` in every episode; returns the rewards (the served jobs' utilities)."""
        cfg = self.task.config
        actions = np.asarray(actions)
        if actions.shape != (self.n,) or not np.issubdtype(actions.dtype, np.integer):
            raise ValueError(f"actions must be {self.n} whole numbers (one per episode), got shape {actions.shape} of {actions.dtype}")
        if self.done.any():
            raise ValueError("the batch's episodes have ended; call reset()")
        if (actions < 0).any() or (actions >= cfg.n_bins).any():
            bad = int(actions[(actions < 0) | (actions >= cfg.n_bins)][0])
            raise ValueError(f"actions are bins 0..{cfg.n_bins - 1}, got {bad}")
        actions = actions.astype(np.int64)
        empty = self.counts[np.arange(self.n), actions] == 0
        if empty.any():
            e = int(np.flatnonzero(empty)[0])
            raise ValueError(f"episode {e}: action {actions[e]} ({self.task.action_names[actions[e]]}) chooses an empty bin; serve a bin the mask allows")
        rewards = np.empty(self.n)
        completion = np.empty(self.n, np.int64)
        core.batch_serve(actions, self.oldest, self.t, self.job_type, self.served, self.head, self.task.created, self.task.utility_table, rewards, completion)
        self.last_completion = completion
        self.scores += rewards
        # s' of seed 002 §6.2: the queue at the next timestep's ages, before its arrival joins
        k = self.t - 1
        arrived = k < cfg.arrival_steps
        self._observe()
        self.after_removal[:] = self.counts
        rows = np.flatnonzero(arrived)
        if rows.size:
            new_job = cfg.initial_jobs + k[rows]
            self.after_removal[rows, self.job_type[rows, new_job] * cfg.age_ranges] -= 1
        return rewards
