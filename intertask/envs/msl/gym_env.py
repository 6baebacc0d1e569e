"""The Middle Size League skills as Gymnasium environments (``intertask/MSLRotate-v0``, ``MSLDribble-v0``, ``MSLReceive-v0``).

```python
import gymnasium as gym
import intertask.envs  # registers the ids
env = gym.make("intertask/MSLDribble-v0")
obs, info = env.reset(seed=0)
obs, reward, terminated, truncated, info = env.step(0)   # 0 = the first of the thesis's six velocity tuples
```

Each env steps one skill task of seed 003 (:mod:`intertask.envs.msl.rotate`,
:mod:`~intertask.envs.msl.dribble`, :mod:`~intertask.envs.msl.receive`),
whose docstrings give the state, the actions, the cost and the episode's
end in full.

## Action Space

``Discrete(n)``: the skill's discrete actions (rotate 3, dribble 6, receive
6), applied with the skill's sign symmetry (``env.unwrapped.action_values``,
``action_names``).

## Observation Space

``Box(-1000, 1000, (d,), float32)``: the skill's state vector in the order of
``env.unwrapped.variable_names`` (rotate 2, dribble 5, receive 6 values).
The bounds are only finite stand-ins far beyond any reachable value (m,
m/s, rad, rad/s: the robot spins at most 22.7 rad/s and moves at most 2.5
m/s; receive's positions stay within some 20 m of the ball).

## Rewards

The **negative** of the thesis's cost of the cycle (eq 4.2-4.4: a cost to
minimise becomes a reward to maximise): in [-0.01, 0] for rotate, -1 for
dribble's lost ball and receive's passed ball, 0 on receive's success.
``info["cost"]`` holds the cost itself.

## Episode End

``terminated`` in the skill's terminal states (dribble: the ball lost;
receive: the ball received, 5 engaged cycles); ``truncated`` at the skill's
time limit (rotate 70, dribble 100, receive 100 cycles).
``info["outcome"]`` says which ("ball lost", "success", "ball passed",
"time limit") once the episode ends.  Every ``reset`` starts a fresh world
from the skill's start distribution (rotate: the robot at rest, a random
target; dribble: the ball held, a random heading), so that ``reset(seed=s)``
is reproducible; the learners' gathering protocol (rotate carrying the
robot over, dribble chaining kept-ball episodes with the target flipped) is
the tasks' ``gather``, not this face.
"""

from __future__ import annotations

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from intertask.envs.msl.receive import PASSED_X
from intertask.envs.msl.task import skill_task

OBS_BOUND = 1000.0  # see "Observation Space"


class MSLSkillEnv(gym.Env):
    """One episode of an MSL skill at a time."""

    metadata = {"render_modes": []}
    skill = ""

    def __init__(self, observation_noise: float = 0.0):
        self.observation_noise = float(observation_noise)
        self.task = skill_task(self.skill, 0, self.observation_noise)
        self.variable_names = self.task.variable_names
        self.action_names = self.task.action_names
        self.action_values = self.task.action_values
        self.action_space = spaces.Discrete(self.task.n_actions)
        self.observation_space = spaces.Box(-OBS_BOUND, OBS_BOUND, (self.task.state_dim,), np.float32)
        self._t, self._done = 0, True

    def reset(self, *, seed=None, options=None):
        super().reset(seed=seed)
        self.task = skill_task(self.skill, int(self.np_random.integers(0, 2**63 - 1)), self.observation_noise)
        self._t, self._done = 0, False
        return self.task.begin().astype(np.float32), {}

    def step(self, action):
        if self._done:
            raise RuntimeError("the episode has ended; call reset()")
        if not self.action_space.contains(action):
            raise ValueError(f"action must be an integer in 0..{self.action_space.n - 1}, got {action!r}")
        state, cost, terminated = self.task.advance(self.task.command(int(action)))
        self._t += 1
        truncated = not terminated and self._t >= self.task.max_cycles
        self._done = terminated or truncated
        info = {"cost": cost}
        if self._done:
            info["outcome"] = self._outcome(terminated)
        return state.astype(np.float32), -cost, bool(terminated), bool(truncated), info

    def _outcome(self, terminated: bool) -> str:
        if self.skill == "dribble" and terminated:
            return "ball lost"
        if self.skill == "receive":
            return "success" if terminated else ("ball passed" if self.task.frame[0] < PASSED_X else "time limit")
        return "time limit"


class MSLRotateEnv(MSLSkillEnv):
    """Rotate to face an absolute point (seed 003 §4.5)."""

    skill = "rotate"


class MSLDribbleEnv(MSLSkillEnv):
    """Dribble the ball in a given direction (seed 003 §4.6)."""

    skill = "dribble"


class MSLReceiveEnv(MSLSkillEnv):
    """Receive a pass (seed 003 §4.7)."""

    skill = "receive"
