"""Keepaway N vs M as a Gymnasium environment: one learner plays every keeper.

## Description

N keepers try to keep the ball inside an L x W region (20 m x 20 m by
default) away from M takers, on intertask's model of the RoboCup Soccer
Server (:mod:`intertask.envs.keepaway.env`).  The takers and the keepers
without the ball play the keepaway 0.6 benchmark behaviour.  One policy (the
learner) makes the decisions of *whichever keeper can kick the ball*: a
policy shared by all keepers, as in the papers' shared-weights setting.
``step(action)`` answers the pending decision and runs the world -- 10
cycles per simulated second -- until the next decision of any keeper, or the
end of the episode.  A keeper with the ball decides every cycle it can kick
it, so most steps last 1 to 3 cycles and a pass up to about 20.  A step can
also last 0 cycles: in asynchronous noisy runs (the default) a keeper
decides twice in the cycle whose see arrives 50 ms late, first on its
prediction and then on the see, as the benchmark players do; only the second
decision's command is sent (``info["pre_see"]`` marks the first).  In
synchronous noisy runs a keeper in see phase 1, whose see arrives after the
cycle's think, decides on it once more, after the command it sent; that
decision's command is never sent either, and ``info["pre_see"]`` marks it
too.  keepaway.sh's launch never puts a player in phase 1
(``perception.INIT_THINK_PHASE``), so only a forced phase gives it.

```python
import gymnasium as gym
import intertask.envs  # registers the ids
env = gym.make("intertask/Keepaway-v0", keepers=3, takers=2, field=20)
obs, info = env.reset(seed=0)
```

## Action Space

``Discrete(N)``: ``0`` = hold the ball, ``k`` = pass to the k-th closest
teammate (``pass(K{k+1})``), k = 1..N-1 (``env.unwrapped.action_names``).

## Observation Space

``Box(0, high, (4N + 2M - 3,), float64)``: the benchmark state variables of
:mod:`intertask.envs.keepaway.variables` (distances in metres and angles in
degrees, 13 for 3v2, 19 for 4v3, 25 for 5v4) computed from the deciding
keeper's picture of the field -- its emulated UvA world model by default
(``observation="noisy"``), the true state with ``observation="full"``.
``high`` is the pitch diagonal (125.1 m) for distances and 180 for angles.
The values are exactly the native ``Decision.state`` (no clipping, no cast).

## Rewards

The reward of a step is the number of cycles it simulated: the cycles from
the decision it answered to the next decision of **any** keeper (or to the
episode's end).  The first step of an episode also counts the cycles
between the episode's start and its first decision (the "lead-in", a few
cycles of the keepers running to the ball, independent of any action; also
in the reset ``info["lead_in"]``).  So the undiscounted return of an episode
is exactly its duration in cycles -- ten times the benchmark's hold time --
and a Gymnasium ``RecordEpisodeStatistics`` / SB3 ``Monitor`` return is the
benchmark's learning-curve value.

This is not the native SMDP reward.  :meth:`Keepaway.next_event` gives each
keeper the cycles since *its own* previous ball action (a per-keeper
semi-Markov reward, ``-1`` at its first decision; one learner per keeper sums
to the duration only over each keeper's own decisions).  That reward is in
``info["smdp_reward"]`` for the keeper that decides now, and the per-keeper
terminal rewards in ``info["keeper_rewards"]`` at the episode's end.  A
learner that discounts per cycle should use ``gamma ** reward`` for a step.

## Starting State

As the server's keepaway referee: keepers rotate through three corners of
the region (extra keepers near the centre), the takers stand in the fourth,
the ball lies 4 m in from the first corner.  The observation returned by
``reset`` is the first decision of the episode.

## Episode End

``terminated`` when the ball leaves the region ("out") or a taker has held
it for the turnover count ("taken"); ``truncated`` when an episode reaches
the ``max_episode_s`` guard ("limit", 600 s by default; a frozen-taker
safeguard, not a rule of the server).  The terminal observation repeats the
last decision's state: no decision is pending at an episode's end, so do not
bootstrap from it.  Stepping again before ``reset`` raises
:class:`gymnasium.error.ResetNeeded`.

## Arguments

``keepers`` (N >= 2), ``takers`` (M >= 1), ``field`` (a side in metres or
``(length, width)``), ``server`` (9 = the papers' server, 19 = rcssserver
19), ``turnover`` (4, or 5 for servers before 10.0.4), ``observation``
(``"noisy"`` or ``"full"``), ``synch_mode``, ``max_episode_s`` (``None`` turns
the guard off), ``world`` (which world stream of the seed to play, see
below), ``render_mode`` (``None`` or ``"rgb_array"``).

## Seeding

``reset(seed=s)`` builds exactly the world of ``Keepaway(..., seed=s)``:
fed the same actions, it plays the same episodes as the native interface
(e.g. the hand-coded policy's hold times match ``Keepaway(policy="hand",
seed=s).run_episodes``).  ``reset()`` after an episode's end continues the
same world with its next episode, as the server does (on server 9 stamina
carries over between episodes).  ``reset()`` in the middle of an episode
(e.g. after a ``TimeLimit`` truncation) abandons it and builds a fresh world
from a seed drawn from ``self.np_random``.  The first ``reset()`` without a
seed draws one too.

## Info

Every step: ``keeper`` (0-based keeper whose decision the returned
observation is; -1 at an episode's end), ``acted`` (the keeper whose action
this step applied), ``cycles`` (= the reward), ``elapsed_s`` (the step's
simulated seconds), ``cycle`` (the world's clock), ``episode_cycles``
(cycles since the episode started), ``smdp_reward``, ``pre_see`` (the
pending decision's command is never sent: the first of two decisions in an
asynchronous cycle, or one on a see after the think of a phase-1 player in a synchronous run).  At an episode's end
also ``duration`` (cycles), ``ended`` (``"out"``, ``"taken"`` or
``"limit"``) and ``keeper_rewards`` (N,).  ``reset`` gives ``keeper``,
``cycle``, ``episode_cycles``, ``lead_in``, ``smdp_reward`` (-1),
``world_seed`` and ``skipped_episodes`` (episodes that ended before any
keeper could decide; they cannot be shown to a learner and are skipped).

## Vectorized environment

``gymnasium.make_vec("intertask/Keepaway-v0", num_envs=B, ...)`` builds a
:class:`KeepawayVectorEnv`: the B worlds live in one batched state and one
compiled call steps them all.  World ``i`` of ``reset(seed=s)`` is the world
of ``gymnasium.make(..., world=i).reset(seed=s)`` (the native batch's
streams, not ``SyncVectorEnv``'s ``seed + i``).  ``autoreset_mode`` is
``NEXT_STEP`` (the default: the step after an episode's end ignores its
action, returns the next episode's first observation and reward 0) or
``SAME_STEP`` (the next episode's first observation at once; the terminal
one in ``info["final_obs"]``).  Either way each episode's return is its
duration.

## Version History

* v0: first version.
"""

from __future__ import annotations

import numpy as np

import gymnasium as gym
from gymnasium import spaces
from gymnasium.error import ResetNeeded
from gymnasium.vector import AutoresetMode, VectorEnv
from gymnasium.vector.utils import batch_space

from intertask.envs.keepaway.batch import RENDER_MODES, SEED_BOUND, ExternalBatch, check_action, check_render_mode, check_reset_options, check_seed, check_world, keepaway_observation_space
from intertask.envs.keepaway.cycle import EV_DECISION
from intertask.envs.keepaway.env import ENDINGS, MAX_EPISODE_S, Keepaway
from intertask.envs.keepaway.referee import ENDED_LIMIT

_NEW, _DECIDING, _ENDED = 0, 1, 2  # where a world stands between calls


class KeepawayEnv(gym.Env):
    """Keepaway N vs M with one shared learner for every keeper (see the module docstring)."""

    metadata = {"render_modes": list(RENDER_MODES), "render_fps": 10}

    def __init__(self, keepers: int = 3, takers: int = 2, field=20.0, server=9, turnover: int = 4, observation: str = "noisy", synch_mode: bool = False, max_episode_s: float | None = MAX_EPISODE_S, world: int = 0, render_mode: str | None = None):
        self.render_mode = check_render_mode(render_mode)
        self._batch = ExternalBatch("KeepawayEnv", 1, check_world(world), keepers=keepers, takers=takers, field=field, server=server, turnover=turnover, observation=observation, synch_mode=synch_mode, max_episode_s=max_episode_s)
        task = self._batch.task
        self.observation_space = keepaway_observation_space(task)
        self.action_space = spaces.Discrete(task.n_actions)
        self.action_names = task.action_names
        self.variable_names = task.variable_names
        self._phase = _NEW
        self._carry = 0  # lead-in cycles that the next step's reward also counts
        self._obs = None  # the pending decision's state (the terminal observation repeats it)
        self._actions = np.zeros(1, dtype=np.int64)
        self._world_seed = None

    # ------------------------------------------------------------------ description
    @property
    def task(self) -> Keepaway:
        """The underlying :class:`Keepaway` task (one world, external keepers)."""
        return self._batch.task

    @property
    def keepers(self) -> int:
        return self.task.keepers

    @property
    def takers(self) -> int:
        return self.task.takers

    def describe(self) -> str:
        return self.task.describe()

    # ------------------------------------------------------------------ API
    def reset(self, *, seed: int | None = None, options: dict | None = None):
        """Start an episode; see "Seeding" in the module docstring.  There are no ``options``."""
        self._batch.check_open("reset")
        check_reset_options(options, "KeepawayEnv")
        seed = None if seed is None else check_seed(seed)
        super().reset(seed=seed)
        if seed is not None:
            self._build(seed)
        elif self._phase != _ENDED:  # the first reset, or an episode abandoned half-way
            self._build(int(self.np_random.integers(SEED_BOUND)))
        return self._start()

    def step(self, action):
        self._batch.check_open("step")
        if self._phase == _NEW:
            raise ResetNeeded("Keepaway: call reset() before step()")
        if self._phase == _ENDED:
            raise ResetNeeded("Keepaway: the episode has ended (terminated or truncated); call reset() before stepping again")
        a = check_action(action, self.action_space.n, f"{self.keepers}v{self.takers} Keepaway")
        S = self.task.state
        acted = int(S.pending[0])
        self._actions[0] = a
        b = self._batch
        b.advance(self._actions)
        cycles = int(b.cycles[0]) + self._carry
        self._carry = 0
        info = {"keeper": -1, "acted": acted, "cycles": cycles, "elapsed_s": cycles / 10.0, "cycle": int(S.cycle[0])}
        if b.event[0] == EV_DECISION:
            self._obs = S.obs[0].copy()
            info["keeper"] = int(S.pending[0])
            info["episode_cycles"] = int(S.cycle[0] - S.episode_start[0])
            info["smdp_reward"] = int(S.reward[0])
            info["pre_see"] = bool(S.pre_see[0])
            return self._obs.copy(), float(cycles), False, False, info
        self._phase = _ENDED
        ending = ENDINGS[int(b.ended[0])]
        info.update(episode_cycles=int(b.duration[0]), smdp_reward=-1, pre_see=False, duration=int(b.duration[0]), ended=ending, keeper_rewards=b.end_rewards[0].copy())
        limit = ending == "limit"
        return self._obs.copy(), float(cycles), not limit, limit, info

    def render(self):
        if self.render_mode is None:
            gym.logger.warn("render() was called without a render_mode; make the env with render_mode='rgb_array'")
            return None
        self._batch.check_open("render")
        if self._phase == _NEW:
            raise ResetNeeded("Keepaway: call reset() before render()")
        return self._batch.frame(0)

    def close(self):
        self._batch.close()

    # ------------------------------------------------------------------ internals
    def _build(self, seed: int) -> None:
        self._batch.rebuild(seed)
        self._world_seed = seed
        self._phase = _NEW

    def _start(self):
        b = self._batch
        self._actions[0] = -1
        b.advance(self._actions)
        S = self.task.state
        lead = int(b.lead[0])
        self._carry = lead
        self._obs = S.obs[0].copy()
        self._phase = _DECIDING
        info = {"keeper": int(S.pending[0]), "cycle": int(S.cycle[0]), "episode_cycles": lead, "lead_in": lead, "smdp_reward": -1, "pre_see": bool(S.pre_see[0]), "world_seed": self._world_seed, "skipped_episodes": int(b.skipped[0])}
        return self._obs.copy(), info


class KeepawayVectorEnv(VectorEnv):
    """``num_envs`` Keepaway worlds stepped by one compiled call (see "Vectorized environment" above)."""

    metadata = {"render_modes": list(RENDER_MODES), "render_fps": 10, "autoreset_mode": AutoresetMode.NEXT_STEP}

    def __init__(self, num_envs: int = 1, keepers: int = 3, takers: int = 2, field=20.0, server=9, turnover: int = 4, observation: str = "noisy", synch_mode: bool = False, max_episode_s: float | None = MAX_EPISODE_S, autoreset_mode=AutoresetMode.NEXT_STEP, render_mode: str | None = None, max_episode_steps: int | None = None):
        if isinstance(num_envs, (bool, np.bool_)) or not isinstance(num_envs, (int, np.integer)) or num_envs < 1:
            raise ValueError(f"num_envs must be a positive integer, got {num_envs!r}")
        if max_episode_steps is not None:
            raise ValueError("Keepaway episodes end by themselves (ball out or taken) and a world cannot be cut short on its own; use max_episode_s (a simulated-time guard, 600 s by default) instead of max_episode_steps")
        try:
            mode = AutoresetMode(autoreset_mode)
        except ValueError:
            raise ValueError(f"unknown autoreset_mode {autoreset_mode!r}; choose AutoresetMode.NEXT_STEP or AutoresetMode.SAME_STEP") from None
        if mode not in (AutoresetMode.NEXT_STEP, AutoresetMode.SAME_STEP):
            raise ValueError(f"autoreset_mode {mode.value!r} is not supported: Keepaway worlds go on to their next episode by themselves; choose NEXT_STEP or SAME_STEP")
        self.metadata = dict(type(self).metadata, autoreset_mode=mode)
        self.autoreset_mode = mode
        self.render_mode = check_render_mode(render_mode)
        self.num_envs = int(num_envs)
        self._batch = ExternalBatch("KeepawayVectorEnv", self.num_envs, 0, keepers=keepers, takers=takers, field=field, server=server, turnover=turnover, observation=observation, synch_mode=synch_mode, max_episode_s=max_episode_s)
        task = self._batch.task
        self.single_observation_space = keepaway_observation_space(task)
        self.single_action_space = spaces.Discrete(task.n_actions)
        self.observation_space = batch_space(self.single_observation_space, self.num_envs)
        self.action_space = batch_space(self.single_action_space, self.num_envs)
        self.action_names = task.action_names
        self.variable_names = task.variable_names
        B = self.num_envs
        self._started = False
        self._restart = np.zeros(B, dtype=bool)  # NEXT_STEP: worlds whose episode ended on the last step
        self._carry = np.zeros(B, dtype=np.int64)
        self._obs = np.zeros((B, task.state.obs.shape[1]))
        self._actions = np.zeros(B, dtype=np.int64)
        self._world_seed = None

    @property
    def task(self) -> Keepaway:
        """The underlying batched :class:`Keepaway` task (``n_worlds = num_envs``)."""
        return self._batch.task

    def reset(self, *, seed: int | None = None, options: dict | None = None):
        """Rebuild every world: world i of ``seed`` is ``Keepaway(..., seed=seed, n_worlds=num_envs)``'s world i.

        ``seed`` is one integer (or None: drawn from ``np_random``); there
        are no ``options``.
        """
        self._batch.check_open("reset")
        check_reset_options(options, "KeepawayVectorEnv")
        if isinstance(seed, (list, tuple, np.ndarray)):
            raise ValueError("KeepawayVectorEnv.reset takes one integer seed: world i of the batch plays the stream (seed, i), as Keepaway(seed=seed, n_worlds=num_envs) does")
        seed = None if seed is None else check_seed(seed)
        super().reset(seed=seed)
        s = seed if seed is not None else int(self.np_random.integers(SEED_BOUND))
        b = self._batch
        b.rebuild(s)
        self._world_seed = s
        self._actions[:] = -1
        b.advance(self._actions)
        S = b.task.state
        self._obs[:] = S.obs
        self._carry[:] = b.lead
        self._restart[:] = False
        self._started = True
        ones = np.ones(self.num_envs, dtype=bool)
        info = {"keeper": S.pending.copy(), "_keeper": ones.copy(), "cycle": S.cycle.copy(), "_cycle": ones.copy(), "lead_in": b.lead.copy(), "_lead_in": ones.copy(), "skipped_episodes": b.skipped.copy(), "_skipped_episodes": ones.copy()}
        return self._obs.copy(), info

    def step(self, actions):
        self._batch.check_open("step")
        if not self._started:
            raise ResetNeeded("KeepawayVectorEnv: call reset() before step()")
        B = self.num_envs
        a = np.asarray(actions)
        if a.shape != (B,) or not (np.issubdtype(a.dtype, np.integer) and a.dtype != np.bool_):
            raise ValueError(f"step takes {B} integer actions (an array of shape ({B},) in MultiDiscrete({[self.single_action_space.n] * B})), got {actions!r}")
        n = self.single_action_space.n
        live = ~self._restart
        bad = live & ((a < 0) | (a >= n))
        if bad.any():
            i = int(np.flatnonzero(bad)[0])
            raise ValueError(f"action {int(a[i])} of world {i} is outside the action space Discrete({n}): choose 0 (hold) .. {n - 1}")
        b = self._batch
        S = b.task.state
        acted = np.where(live, S.pending, -1)
        self._actions[:] = np.where(live, a, -1)
        same = self.autoreset_mode == AutoresetMode.SAME_STEP
        b.advance(self._actions, same_step=same)
        ended_now = live & b.finished
        rewards = np.where(live, b.cycles + self._carry, 0).astype(np.float64)
        truncated = ended_now & (b.ended == ENDED_LIMIT)
        terminated = ended_now & ~truncated
        # the reward of a world's next step also counts the lead-in of an episode started in this one
        self._carry = np.where(~live | (same & ended_now), b.lead, 0)
        obs = S.obs.copy()
        info = self._infos(S, acted, rewards, ended_now, live)
        if same:
            if ended_now.any():
                final = np.full(B, None, dtype=object)
                for i in np.flatnonzero(ended_now):
                    final[i] = self._obs[i].copy()
                info["final_obs"] = final
                info["_final_obs"] = ended_now.copy()
                info["final_info"] = {k: info[k].copy() for k in ("duration", "_duration", "ended", "_ended", "keeper_rewards", "_keeper_rewards")}
            self._obs[:] = S.obs
        else:
            obs[ended_now] = self._obs[ended_now]  # the terminal observation repeats the last decision's
            self._obs[~ended_now] = S.obs[~ended_now]
            self._restart = ended_now.copy()
        return obs, rewards, terminated, truncated, info

    def _infos(self, S, acted, rewards, ended_now, live):
        B = self.num_envs
        ones = np.ones(B, dtype=bool)
        b = self._batch
        same = self.autoreset_mode == AutoresetMode.SAME_STEP
        keeper = S.pending.copy() if same else np.where(ended_now, -1, S.pending)
        episode_cycles = S.cycle - S.episode_start if same else np.where(ended_now, b.duration, S.cycle - S.episode_start)
        info = {
            "keeper": keeper, "_keeper": ones.copy(),
            "acted": acted, "_acted": ones.copy(),
            "cycles": rewards.astype(np.int64), "_cycles": ones.copy(),
            "elapsed_s": rewards / 10.0, "_elapsed_s": ones.copy(),
            "cycle": S.cycle.copy(), "_cycle": ones.copy(),
            "episode_cycles": episode_cycles, "_episode_cycles": ones.copy(),
            "pre_see": (S.pre_see != 0) & (keeper >= 0), "_pre_see": ones.copy(),
        }
        if ended_now.any():
            ended = np.full(B, None, dtype=object)
            for i in np.flatnonzero(ended_now):
                ended[i] = ENDINGS[int(b.ended[i])]
            info.update({
                "duration": np.where(ended_now, b.duration, 0), "_duration": ended_now.copy(),
                "ended": ended, "_ended": ended_now.copy(),
                "keeper_rewards": np.where(ended_now[:, None], b.end_rewards, 0), "_keeper_rewards": ended_now.copy(),
            })
        started = ~live | (ended_now & same)  # worlds that began an episode in this step
        if started.any():
            info["lead_in"] = np.where(started, b.lead, 0)
            info["_lead_in"] = started
        return info

    def render(self):
        if self.render_mode is None:
            gym.logger.warn("render() was called without a render_mode; make the env with render_mode='rgb_array'")
            return None
        self._batch.check_open("render")
        if not self._started:
            raise ResetNeeded("KeepawayVectorEnv: call reset() before render()")
        return tuple(self._batch.frame(i) for i in range(self.num_envs))

    def close_extras(self, **kwargs):
        self._batch.close()
