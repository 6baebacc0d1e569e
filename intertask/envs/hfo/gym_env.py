"""Half Field Offense as a Gymnasium environment (``intertask/HalfFieldOffense-v0``).

```python
import gymnasium as gym
import intertask.envs  # registers the ids
env = gym.make("intertask/HalfFieldOffense-v0", phase=2, goalie="none")
obs, info = env.reset(seed=0)
obs, reward, terminated, truncated, info = env.step((3, np.array([0, 0, 0, 0, 100, 0], np.float32)))
```

One striker on one field of :class:`~intertask.envs.hfo.env.HalfFieldOffense`.

## Action Space

``Tuple(Discrete(4), Box(6))``: the action index (0 Dash, 1 Turn, 2 Tackle,
3 Kick) and the flat vector of every action's parameters, of which only the
chosen action's slice is read:

=====  ======================  ============
slice  parameter               range
=====  ======================  ============
0      Dash power              [-100, 100]
1      Dash direction (deg)    [-180, 180]
2      Turn direction          [-180, 180]
3      Tackle direction        [-180, 180]
4      Kick power              [0, 100]
5      Kick direction          [-180, 180]
=====  ======================  ============

An action of the wrong form, or whose chosen parameters lie outside their
range, is refused with a one-line ValueError (nothing is clipped here).
Tackle does nothing: HFO's offense cannot tackle.

## Observation Space

``Box(-1, 1, (59,) or (68,), float32)``: HFO's low-level features (2017-18
layout), full state; names in ``env.unwrapped.feature_names``.

## Rewards

5 for a goal, 0 otherwise (``reward="shaped"`` adds dqn-hfo's ball-to-goal term).

## Episode End

``terminated`` on a goal, the ball captured by the goalie or out of the half
field; ``truncated`` after ``max_cycles`` (500) cycles.  ``info["status"]``
names the end: ``in_game``, ``goal``, ``captured``, ``out``, ``timeout``.
"""

from __future__ import annotations

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from intertask.envs.hfo import core
from intertask.envs.hfo.env import ACTION_SET, HalfFieldOffense
from intertask.rng import world_seeds


class HalfFieldOffenseEnv(gym.Env):
    """One HFO striker (see the module docstring); keyword arguments are :class:`HalfFieldOffense`'s."""

    metadata = {"render_modes": []}

    def __init__(self, **task_options):
        task_options.pop("n_worlds", None)
        task_options.pop("seed", None)
        self.task = HalfFieldOffense(n_worlds=1, seed=0, **task_options)
        self.feature_names = self.task.feature_names()
        self.action_set = ACTION_SET
        self.action_space = ACTION_SET.gymnasium_space()
        self.observation_space = spaces.Box(-1.0, 1.0, (self.task.n_features,), np.float32)
        self._in_game = False

    def reset(self, *, seed=None, options=None):
        super().reset(seed=seed)
        if seed is not None or not hasattr(self, "_seeded"):
            # the field's own generator (start positions and noise) follows from the env's
            self.task.state.rng[0] = world_seeds(int(self.np_random.integers(0, 2**62)), 1)[0]
            self._seeded = True
        obs = self.task.reset()[0]
        self._in_game = True
        return obs, {"status": "in_game"}

    def step(self, action):
        if not self._in_game:
            raise RuntimeError("the episode has ended; call reset() first")
        index, mine = ACTION_SET.check(action)
        params = np.zeros(core.N_PARAMS)
        params[ACTION_SET._slices()[index]] = mine
        obs, reward, status = self.task.step(np.array([index]), params[None, :])
        s = int(status[0])
        terminated = s in (core.GOAL, core.CAPTURED, core.OUT_OF_BOUNDS)
        truncated = s == core.OUT_OF_TIME
        self._in_game = not (terminated or truncated)
        return obs[0], float(reward[0]), terminated, truncated, {"status": core.STATUS_NAMES[s]}
