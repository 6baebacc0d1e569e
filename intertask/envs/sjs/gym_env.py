"""Server Job Scheduling as a Gymnasium environment (``intertask/ServerJobScheduling-v0``).

```python
import gymnasium as gym
import intertask.envs  # registers the ids
env = gym.make("intertask/ServerJobScheduling-v0", job_types=4)
obs, info = env.reset(seed=0)
obs, reward, terminated, truncated, info = env.step(int(info["action_mask"].argmax()))
```

The task, its state, actions, rewards and episode end are described in
:mod:`intertask.envs.sjs`; this face steps one episode of
:class:`~intertask.envs.sjs.env.SJSBatch`.

## Action Space

``Discrete(4 J)``: serve the oldest job of bin ``type * 4 + range``
(``env.unwrapped.action_names``: ``serve_job1_age0-49`` ...).
``info["action_mask"]`` (int8, 1 = the bin holds a job) says which actions
serve the bin they name.  An action for an **empty** bin is, by default
(``empty_bin="fallback"``), answered by serving the oldest queued job of the
chosen *type*, or the oldest job in the queue if none of that type is
queued; ``info["served_action"]`` names the bin actually served and
``info["fallback"]`` is True.  So every action is legal, as Gymnasium's
``check_env`` and agents without masking expect.  ``empty_bin="raise"``
refuses such an action with a one-line ValueError instead.

## Observation Space

``Box(0, 100, (4 J,), float32)``: the number of queued jobs per (job type,
age range), in the order of ``env.unwrapped.variable_names``
(``job1_age0-49`` ...).  A queue never holds more than 100 jobs.

## Rewards

The utility of the served job at its completion time (<= 0); an episode's
return is its score.  ``info["utilities"]`` names the curve set
(``provisional-v1`` by default: not seed 002's Figure 4, see
:mod:`intertask.envs.sjs.utilities`).

## Episode End

``terminated`` after the 200th timestep, when the queue is empty; never
``truncated``.  The final observation is all zeros, with an all-zero mask.
"""

from __future__ import annotations

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from intertask.envs.sjs.env import ServerJobScheduling

EMPTY_BIN_RULES = ("fallback", "raise")


class ServerJobSchedulingEnv(gym.Env):
    """One SJS episode at a time; ``job_types`` 2 (source) or 4 (target)."""

    metadata = {"render_modes": []}

    def __init__(self, job_types: int = 2, utilities=None, age_ranges: int = 4, empty_bin: str = "fallback"):
        if empty_bin not in EMPTY_BIN_RULES:
            raise ValueError(f"empty_bin must be one of {', '.join(EMPTY_BIN_RULES)}, got {empty_bin!r}")
        self.task = ServerJobScheduling(job_types, utilities, age_ranges)
        self.empty_bin = empty_bin
        self.variable_names = self.task.variable_names
        self.action_names = self.task.action_names
        self.utilities = self.task.curves.name
        n = self.task.n_actions
        self.action_space = spaces.Discrete(n)
        self.observation_space = spaces.Box(0.0, float(self.task.config.initial_jobs), (n,), np.float32)
        self._batch = None

    def reset(self, *, seed=None, options=None):
        super().reset(seed=seed)
        # one episode drawn from the env's generator: its jobs follow from the 63-bit episode seed
        episode_seed = int(self.np_random.integers(0, 2**63 - 1))
        self._batch = self.task.batch(1, seed=episode_seed)
        counts, mask = self._batch.observe()
        return counts[0].astype(np.float32), {"action_mask": mask[0].astype(np.int8), "utilities": self.utilities}

    def _fallback(self, action: int, counts: np.ndarray) -> int:
        """The bin served for an empty-bin ``action``: the oldest job of its type, else the oldest queued job."""
        R = self.task.age_ranges
        t = action // R
        oldest = self._batch.oldest[0]
        same_type = [b for b in range(t * R, (t + 1) * R) if counts[b] > 0]
        candidates = same_type or [b for b in range(counts.size) if counts[b] > 0]
        return min(candidates, key=lambda b: oldest[b])

    def step(self, action):
        if self._batch is None:
            raise RuntimeError("call reset() before step()")
        if self._batch.done[0]:
            raise RuntimeError("the episode has ended; call reset()")
        if not self.action_space.contains(action):
            raise ValueError(f"action must be an integer in 0..{self.action_space.n - 1}, got {action!r}")
        action = int(action)
        counts = self._batch.counts[0]
        served = action
        if counts[action] == 0:
            if self.empty_bin == "raise":
                raise ValueError(f"action {action} ({self.action_names[action]}) chooses an empty bin; info['action_mask'] lists the allowed actions")
            served = self._fallback(action, counts)
        reward = float(self._batch.step(np.array([served]))[0])
        obs, mask = self._batch.observe()
        info = {
            "action_mask": mask[0].astype(np.int8),
            "served_action": served,
            "fallback": served != action,
            "completion_time": int(self._batch.last_completion[0]),
            "utilities": self.utilities,
        }
        return obs[0].astype(np.float32), reward, bool(self._batch.done[0]), False, info
