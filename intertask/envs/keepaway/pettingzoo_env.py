"""Keepaway N vs M as a turn-based PettingZoo (AEC) environment: every keeper is an agent.

## Description

The task of :mod:`intertask.envs.keepaway.gym_env`, with one agent per
keeper: ``keeper_0`` .. ``keeper_{N-1}``.  The agent whose turn it is
(``agent_selection``) is the keeper that can kick the ball; ``step(action)``
answers its decision and runs the world, 10 cycles per simulated second,
until the next decision of any keeper -- which may be the same keeper again
(a keeper holding the ball decides every cycle) -- or the episode's end.
Keepers that cannot reach the ball play the benchmark behaviour; the takers
are part of the environment.

```python
from intertask.envs.keepaway.pettingzoo_env import env
e = env(keepers=3, takers=2)
e.reset(seed=0)
for agent in e.agent_iter():
    obs, reward, terminated, truncated, info = e.last()
    e.step(None if terminated or truncated else policy(obs))
```

## Action Space

``Discrete(N)`` for every agent: 0 = hold, k = pass to the k-th closest
teammate.

## Observation Space

``Box(0, high, (4N + 2M - 3,), float64)``, the benchmark state variables (see
the Gymnasium env).  ``observe(agent)`` is the state the agent saw at its
latest decision in this episode; an agent that has not decided yet in this
episode sees the episode's first decision state.  The agent in turn always
observes the state of its pending decision.

## Rewards

Undiscounted cycle counts, shared by the team.  Each step gives *every*
keeper the number of cycles that step simulated (the first step of an
episode also counts the lead-in before the first decision), so each keeper's
rewards add up to the episode's duration in cycles -- the benchmark's hold
time x 10.

An SMDP learner (one per keeper, as the benchmark's Sarsa) reads them
through ``last()``: the accumulated reward of the agent in turn is the
number of cycles since *its own* previous decision -- the duration of the
option it chose then, its SMDP reward -- and the accumulated reward of an
agent reported done is the cycles from its last decision to the episode's
end, its terminal reward.  Ignore the reward at an agent's first turn of an
episode (it has no previous decision; it holds the cycles since the episode
began), and a keeper that never decided in an episode has nothing to update
at its end.  In asynchronous noisy runs a keeper decides twice in the cycle
whose see arrives late (``info["pre_see"]`` marks the first decision, whose
command is never sent); the second turn then carries reward 0.  In
synchronous noisy runs a keeper in see phase 1 (only when a phase is forced:
keepaway.sh's launch never gives it) also decides on a see that arrives
after the cycle's think, with a command that is never sent (also marked
``info["pre_see"]``).  One caveat: the first transition of an episode also counts the
lead-in cycles, which no action influenced (``info["lead_in"]`` at reset).
With discounting per cycle, apply ``gamma ** reward``.  The native
:meth:`Keepaway.next_event` reward differs slightly: it counts from the
keeper's last *ball action*, and a pass of several kicks follows through
automatically, so it can be one or two cycles shorter
(``info["smdp_reward"]``).

## Starting State, Episode End, Arguments, Seeding

As in the Gymnasium env.  At an episode's end every agent is terminated
("out", "taken") or truncated (the ``max_episode_s`` guard, "limit"); step
each with ``None`` to retire it, then ``reset()`` -- which continues the
same world with its next episode, so consecutive episodes of a seed are
those of ``Keepaway(seed=seed)``; ``reset(seed=s)`` builds world ``s``.
``infos[agent]`` of the agent in turn has ``keeper``, ``cycle``,
``episode_cycles``, ``smdp_reward`` and ``pre_see``; at the end every agent's info has
``duration``, ``ended`` and ``keeper_reward``.

## Version History

* v0: first version (``metadata["name"] = "keepaway_v0"``).
"""

from __future__ import annotations

import numpy as np
from gymnasium import spaces
from gymnasium.utils import seeding
from pettingzoo import AECEnv
from pettingzoo.utils.wrappers import OrderEnforcingWrapper

from intertask.envs.keepaway.batch import RENDER_MODES, SEED_BOUND, ExternalBatch, check_action, check_render_mode, check_reset_options, check_seed, check_world, keepaway_observation_space
from intertask.envs.keepaway.cycle import EV_DECISION
from intertask.envs.keepaway.env import ENDINGS, MAX_EPISODE_S


class KeepawayAECEnv(AECEnv):
    """Keepaway N vs M, one agent per keeper, turn-based (see the module docstring)."""

    metadata = {"name": "keepaway_v0", "render_modes": list(RENDER_MODES), "render_fps": 10, "is_parallelizable": False}

    def __init__(self, keepers: int = 3, takers: int = 2, field=20.0, server=9, turnover: int = 4, observation: str = "noisy", synch_mode: bool = False, max_episode_s: float | None = MAX_EPISODE_S, world: int = 0, render_mode: str | None = None):
        super().__init__()
        self.render_mode = check_render_mode(render_mode)
        self._batch = ExternalBatch("KeepawayAECEnv", 1, check_world(world), keepers=keepers, takers=takers, field=field, server=server, turnover=turnover, observation=observation, synch_mode=synch_mode, max_episode_s=max_episode_s)
        task = self._batch.task
        N = task.keepers
        self.possible_agents = [f"keeper_{k}" for k in range(N)]
        self.agent_name_mapping = {a: k for k, a in enumerate(self.possible_agents)}
        space = keepaway_observation_space(task)
        self.observation_spaces = {a: space for a in self.possible_agents}
        self.action_spaces = {a: spaces.Discrete(N) for a in self.possible_agents}
        self.action_names = task.action_names
        self.variable_names = task.variable_names
        self.agents = []
        self.rewards, self._cumulative_rewards, self.terminations, self.truncations, self.infos = {}, {}, {}, {}, {}
        self.agent_selection = None
        self.np_random, _ = seeding.np_random(None)
        self._seeded = False
        self._in_episode = False  # an episode is running (its end not reached)
        self._after_end = False  # the last episode reached its end: reset() continues the world
        self._carry = 0
        self._obs = {}
        self._actions = np.zeros(1, dtype=np.int64)

    @property
    def task(self):
        return self._batch.task

    def observation_space(self, agent):
        return self.observation_spaces[agent]

    def action_space(self, agent):
        return self.action_spaces[agent]

    def observe(self, agent):
        if agent not in self._obs:
            raise KeyError(f"unknown agent {agent!r}; agents are {', '.join(self.possible_agents)}")
        return self._obs[agent].copy()

    def reset(self, seed: int | None = None, options: dict | None = None):
        """Start an episode (see "Seeding").

        There are no ``options``, but unlike the Gymnasium faces this one does
        not refuse unknown ones: PettingZoo's own ``api_test`` resets with an
        arbitrary option (``{"options": 1}``) and expects it to be taken.
        """
        self._batch.check_open("reset")
        check_reset_options(options, "KeepawayAECEnv", refuse_unknown=False)
        if seed is not None:
            self.np_random, _ = seeding.np_random(check_seed(seed))
            self._build(int(seed))
        elif not self._after_end or not self._seeded:  # the first reset, or an episode abandoned half-way
            self._build(int(self.np_random.integers(SEED_BOUND)))
        b = self._batch
        self._actions[0] = -1
        b.advance(self._actions)
        S = self.task.state
        lead = int(b.lead[0])
        self._carry = lead
        self.agents = list(self.possible_agents)
        first = S.obs[0].copy()
        self._obs = {a: first.copy() for a in self.agents}
        self.rewards = {a: 0 for a in self.agents}
        self._cumulative_rewards = {a: 0 for a in self.agents}
        self.terminations = {a: False for a in self.agents}
        self.truncations = {a: False for a in self.agents}
        self.infos = {a: {} for a in self.agents}
        k = int(S.pending[0])
        self.agent_selection = self.possible_agents[k]
        self.infos[self.agent_selection] = {"keeper": k, "cycle": int(S.cycle[0]), "episode_cycles": lead, "lead_in": lead, "smdp_reward": -1, "pre_see": bool(S.pre_see[0]), "skipped_episodes": int(b.skipped[0])}
        self._in_episode, self._after_end = True, False

    def step(self, action):
        self._batch.check_open("step")
        if self.agent_selection is None or not self.agents:
            raise RuntimeError("Keepaway: call reset() before step(); after an episode's end, step each agent with None and then reset()")
        agent = self.agent_selection
        if self.terminations[agent] or self.truncations[agent]:
            if action is not None:
                raise ValueError(f"{agent} is done (the episode ended); the only valid action is None")
            self._was_dead_step(action)
            return
        if action is None:
            raise ValueError(f"{agent} holds the ball and must act: pass an action in 0..{self.action_spaces[agent].n - 1}")
        a = check_action(action, self.action_spaces[agent].n, f"{self.task.keepers}v{self.task.takers} Keepaway ({agent})")
        self._cumulative_rewards[agent] = 0
        b = self._batch
        S = self.task.state
        self._actions[0] = a
        b.advance(self._actions)
        cycles = int(b.cycles[0]) + self._carry
        self._carry = 0
        for x in self.agents:
            self.rewards[x] = cycles
            self.infos[x] = {}
        if b.event[0] == EV_DECISION:
            k = int(S.pending[0])
            nxt = self.possible_agents[k]
            self._obs[nxt] = S.obs[0].copy()
            self.infos[nxt] = {"keeper": k, "cycle": int(S.cycle[0]), "episode_cycles": int(S.cycle[0] - S.episode_start[0]), "smdp_reward": int(S.reward[0]), "pre_see": bool(S.pre_see[0])}
            self.agent_selection = nxt
        else:
            ending = ENDINGS[int(b.ended[0])]
            limit = ending == "limit"
            for x in self.agents:
                k = self.agent_name_mapping[x]
                self.terminations[x] = not limit
                self.truncations[x] = limit
                self.infos[x] = {"keeper": k, "cycle": int(S.cycle[0]), "duration": int(b.duration[0]), "ended": ending, "keeper_reward": int(b.end_rewards[0, k])}
            self._in_episode, self._after_end = False, True
            # agent_selection stays on the agent that acted: it is now done, and the dead steps retire them in turn
        self._accumulate_rewards()

    def render(self):
        if self.render_mode is None:
            return None
        self._batch.check_open("render")
        if not self.agents and not self._after_end:
            raise RuntimeError("Keepaway: call reset() before render()")
        return self._batch.frame(0)

    def close(self):
        self._batch.close()

    def _build(self, seed: int) -> None:
        self._batch.rebuild(seed)
        self._seeded = True
        self._after_end = False


raw_env = KeepawayAECEnv


def env(**kwargs):
    """:class:`KeepawayAECEnv` wrapped in PettingZoo's ``OrderEnforcingWrapper`` (reset before step, etc.)."""
    return OrderEnforcingWrapper(KeepawayAECEnv(**kwargs))
