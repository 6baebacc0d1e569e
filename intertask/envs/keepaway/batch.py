"""The batch under Keepaway's standard faces: B worlds with external keepers, stepped by one compiled call.

The Gymnasium envs (:mod:`.gym_env`, one world or a vector of them) and the
PettingZoo env (:mod:`.pettingzoo_env`) are thin faces over
:class:`ExternalBatch`: a :class:`~intertask.envs.keepaway.env.Keepaway`
whose every keeper is driven from outside, the scratch arrays of
:func:`advance_worlds`, and what both faces check and draw the same way --
the observation space, the action, seed, world and reset-option checks, the
rgb renderer, and the refusal of a closed environment.
"""

from __future__ import annotations

import numpy as np
from gymnasium import spaces
from gymnasium.error import ClosedEnvironmentError
from numba import njit

from intertask.envs.keepaway import cycle
from intertask.envs.keepaway.env import PITCH, Keepaway
from intertask.envs.keepaway.variables import KIND_ANGLE

MAX_DISTANCE = float(np.hypot(*PITCH))  # the pitch diagonal: the Box bound of every distance variable
RUN_LIMIT = 1 << 60  # cycles one call may simulate; episodes end long before (the max_episode_s guard)
SEED_BOUND = 2**63 - 1  # seeds drawn from np_random lie in [0, SEED_BOUND)
RENDER_MODES = ("rgb_array",)


@njit(cache=True)
def _first_decision(p, cfg, S, b, lead, skipped):
    """From an episode boundary, run world b to the first decision of the next episode."""
    while True:
        ev = cycle.advance(p, cfg, S, b, -1, RUN_LIMIT)
        if ev == cycle.EV_DECISION:
            lead[b] = S.cycle[b] - S.episode_start[b]
            return ev
        if ev != cycle.EV_EPISODE_END:
            return ev
        skipped[b] += 1  # an episode ended before any keeper could decide


@njit(cache=True)
def advance_worlds(p, cfg, S, actions, same_step, event, finished, cycles, duration, ended, end_rewards, lead, skipped):
    """One step of every world of the batch.

    ``actions[b] >= 0`` answers world b's pending decision and runs it to its
    next event; ``actions[b] < 0`` starts the next episode of a world that
    stands at an episode boundary (runs it to that episode's first
    decision).  With ``same_step``, a world whose episode ends goes on to the
    next episode's first decision in the same call.  Writes the last event
    (cycle.EV_*), ``finished`` (the answered episode ended), the cycles
    simulated up to that end or decision, at an end the episode's duration,
    ending and the keepers' terminal rewards, and for a started episode its
    lead-in and the episodes on the way that ended before any decision.
    """
    for b in range(actions.shape[0]):
        lead[b] = 0
        skipped[b] = 0
        cycles[b] = 0
        finished[b] = False
        if actions[b] < 0:
            event[b] = _first_decision(p, cfg, S, b, lead, skipped)
            continue
        c0 = S.cycle[b]
        ev = cycle.advance(p, cfg, S, b, actions[b], RUN_LIMIT)
        cycles[b] = S.cycle[b] - c0
        if ev == cycle.EV_EPISODE_END:
            finished[b] = True
            duration[b] = S.last_duration[b]
            ended[b] = S.last_taken[b]
            for k in range(end_rewards.shape[1]):
                end_rewards[b, k] = S.end_reward[b, k]
            if same_step:
                ev = _first_decision(p, cfg, S, b, lead, skipped)
        event[b] = ev


def keepaway_observation_space(task: Keepaway) -> spaces.Box:
    """The Box of a task's state variables: [0, pitch diagonal] for distances, [0, 180] for angles."""
    high = np.array([180.0 if v.kind == KIND_ANGLE else MAX_DISTANCE for v in task.variables])
    return spaces.Box(low=np.zeros_like(high), high=high, dtype=np.float64)


def check_action(action, n_actions: int, what: str) -> int:
    """``action`` as an int in 0..n_actions-1, or a ValueError/TypeError that says what is allowed."""
    a = action
    if isinstance(a, np.ndarray) and a.size == 1 and a.ndim <= 1:
        a = a.reshape(()).item() if np.issubdtype(a.dtype, np.integer) else a
    if isinstance(a, (bool, np.bool_)) or not isinstance(a, (int, np.integer)):
        raise TypeError(f"{what} takes an integer action in 0..{n_actions - 1} (Discrete({n_actions})), got {action!r} of type {type(action).__name__}")
    if not 0 <= int(a) < n_actions:
        raise ValueError(f"action {int(a)} is outside the action space Discrete({n_actions}) of {what}: choose 0 (hold) .. {n_actions - 1}")
    return int(a)


def check_world(world) -> int:
    if isinstance(world, (bool, np.bool_)) or not isinstance(world, (int, np.integer)) or world < 0:
        raise ValueError(f"world must be a non-negative integer (which world stream of the seed to play), got {world!r}")
    return int(world)


def check_seed(seed) -> int:
    if isinstance(seed, (bool, np.bool_)) or not isinstance(seed, (int, np.integer)) or seed < 0:
        raise ValueError(f"seed must be a non-negative integer or None, got {seed!r}")
    return int(seed)


def check_reset_options(options, who: str, refuse_unknown: bool = True) -> None:
    """Refuse reset options: Keepaway takes none, and an ignored one would be a silent mistake.

    ``refuse_unknown=False`` checks only that ``options`` is a dict or None (the
    PettingZoo face: its API test passes an arbitrary option).
    """
    if options is None:
        return
    if not isinstance(options, dict):
        raise TypeError(f"{who}.reset takes options as a dict or None, got {options!r} of type {type(options).__name__}")
    if options and refuse_unknown:
        names = ", ".join(repr(k) for k in options)
        raise ValueError(f"{who}.reset: unknown option(s) {names}; Keepaway takes no reset options (build the task with other arguments instead)")


def check_render_mode(render_mode) -> str | None:
    if render_mode is not None and render_mode not in RENDER_MODES:
        raise ValueError(f"unknown render_mode {render_mode!r}; choose None or one of: {', '.join(RENDER_MODES)}")
    return render_mode


class ExternalBatch:
    """B Keepaway worlds with external keepers, the scratch arrays of :func:`advance_worlds`, and a renderer."""

    def __init__(self, who: str, n_worlds: int, first_world: int, *, keepers, takers, field, server, turnover, observation, synch_mode, max_episode_s):
        self.who = who  # the face's name in messages
        self.task_kwargs = dict(keepers=keepers, takers=takers, field=field, server=server, turnover=turnover, observation=observation, max_episode_s=max_episode_s, synch_mode=synch_mode)
        self.n_worlds = int(n_worlds)
        self.first_world = int(first_world)
        self.task = self.make_task(0)  # validates the arguments; rebuilt by every seeded reset
        B, N = self.n_worlds, self.task.keepers
        self.event = np.zeros(B, dtype=np.int64)
        self.finished = np.zeros(B, dtype=np.bool_)
        self.cycles = np.zeros(B, dtype=np.int64)
        self.duration = np.zeros(B, dtype=np.int64)
        self.ended = np.zeros(B, dtype=np.int64)
        self.end_rewards = np.zeros((B, N), dtype=np.int64)
        self.lead = np.zeros(B, dtype=np.int64)
        self.skipped = np.zeros(B, dtype=np.int64)
        self.closed = False
        self._painter = None

    def make_task(self, seed: int) -> Keepaway:
        return Keepaway(**self.task_kwargs, policy="external", n_worlds=self.n_worlds, seed=int(seed), first_world=self.first_world)

    def rebuild(self, seed: int) -> None:
        self.task = self.make_task(seed)

    def advance(self, actions: np.ndarray, same_step: bool = False) -> None:
        t = self.task
        advance_worlds(t.params, t.config, t.state, actions, bool(same_step), self.event, self.finished, self.cycles, self.duration, self.ended, self.end_rewards, self.lead, self.skipped)
        bad = self.event[(self.event != cycle.EV_DECISION) & (self.event != cycle.EV_EPISODE_END)]
        if bad.size:  # pragma: no cover - actions are checked before, and episodes end within RUN_LIMIT
            raise RuntimeError(f"the Keepaway core returned event {int(bad[0])} where a decision or an episode end was expected")

    def check_open(self, call: str) -> None:
        """Refuse ``call`` on a closed face: its renderer is gone and a closed env must not play on."""
        if self.closed:
            raise ClosedEnvironmentError(f"{self.who}: {call}() after close(); make a new environment")

    def frame(self, world: int) -> np.ndarray:
        """World ``world`` drawn as an (H, W, 3) uint8 image."""
        from intertask.viz.draw import FieldPainter, state_frame

        if self._painter is None:
            c = self.task.config
            self._painter = FieldPainter(c.n_keepers, c.n_takers, c.length, c.width)
        return self._painter.rgb(state_frame(self.task, world))

    def close(self) -> None:
        if self._painter is not None:
            self._painter.close()
            self._painter = None
        self.closed = True
