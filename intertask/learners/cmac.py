"""SMDP Sarsa(lambda) with CMAC tile coding: the Keepaway benchmark learner.

As the UT Keepaway benchmark's ``LinearSarsaAgent`` (Stone, Sutton &
Kuhlmann 2005; Taylor, Stone & Liu's CMAC keepers): each state variable has
32 one-dimensional tilings per action (:mod:`~intertask.learners.tile_coding`),
so a state activates ``K = 32 * n_vars`` features ``F(s, a)`` per action
(416 in 3v2, 608 in 4v3), each of value 1, and

    Q(s, a) = sum_{f in F(s, a)} w_f.

Update (episodic SMDP Sarsa(lambda); ``r`` = cycles since this agent's
previous decision)::

    a'    = epsilon-greedy(Q(s', .))        epsilon = 0.01, uniform over all actions,
                                            ties in the argmax broken at random
    delta = r + gamma * Q(s', a') - Q(s, a)                  gamma = 1
    w_f  += (alpha / K) * delta * e_f                        alpha = 0.125, K = 32 n_vars
    delta = r - Q(s, a)                                      at the end of an episode

``alpha / K`` spreads the step over the active tiles, so one update moves
Q(s, a) by ``alpha * delta``.  With lambda = 0 (the default) ``e_f = 1`` for
``f in F(s, a)`` and 0 elsewhere; with lambda > 0 the traces are replacing,
those of the other actions' features are cleared, and traces below
``min_trace = 0.01`` are dropped (see :mod:`~intertask.learners.linear_sarsa`).
All weights start at zero.  Each agent (keeper) learns its own weights unless
``shared_weights=True``.

Compiled API (``L`` is a :class:`CMACKernel`)::

    start_episode(L, agent, state, rng, rng_i) -> action
    step(L, agent, reward, state, rng, rng_i)  -> action
    end_episode(L, agent, reward)
    greedy_action(L, agent, state, rng, rng_i) -> action
    q_values(L, agent, state)                  -> L.q[agent]
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
from numba import njit

from intertask.learners import linear_sarsa
from intertask.learners.base import agent_weight_sets, check_hyperparameters, check_memory
from intertask.learners.spec import TaskSpec
from intertask.learners.tile_coding import block_of, linear_learner_bytes, make_layout, quantize


class CMACKernel(NamedTuple):
    """State of a CMAC Sarsa learner, as the compiled functions see it."""

    # Sarsa parameters
    alpha: float
    gamma: float
    lam: float
    epsilon: float
    min_trace: float
    # tile layout (see tile_coding)
    num_tilings: int
    n_vars: int
    n_actions: int
    tile_width: np.ndarray  # (V,)
    tile_lo: np.ndarray  # (V,) int64
    tile_hi: np.ndarray  # (V,) int64
    hashed: int
    n_blocks: int
    n_tiles: int
    tile_origin: int
    n_active: int  # K = num_tilings * n_vars
    n_blk: int  # blocks per variable a state touches: 2 (tiles t0 - 1 and t0)
    # weights
    w: np.ndarray  # (sets, memory) float64
    weight_set: np.ndarray  # (agents,) int64: row of w each agent uses
    # per-agent bookkeeping (see linear_sarsa)
    cur_blk: np.ndarray  # (agents, A, V, 2) block starts for the state being decided
    psi: np.ndarray  # (agents, 2, V, 2, J) 0/1: which tilings use which block
    psi_cur: np.ndarray  # (agents,) slot of psi being encoded; the other is the last
    cur_norm: np.ndarray  # (agents,) K
    last_blk: np.ndarray  # (agents, V, 2) block starts of the previous decision's (s, a)
    last_norm: np.ndarray
    last_action: np.ndarray  # (agents,) int64
    in_episode: np.ndarray  # (agents,) int8
    q: np.ndarray  # (agents, A) scratch: Q of the state being decided
    # replacing traces (lambda > 0 only; see traces)
    trace_slot: np.ndarray
    trace_idx: np.ndarray
    trace_val: np.ndarray
    n_traces: np.ndarray


@njit(cache=True)
def encode(L, agent, state):
    """Encode ``state``: F(s, a) of every action as blocks ``cur_blk`` and 0/1 ``psi``.

    Block 0 is tile ``t0 - 1`` (used by tilings ``j > r``), block 1 tile ``t0``
    (tilings ``j <= r``), where ``q = floor(J s_v / width_v) = J t0 + r``.
    """
    if state.shape[0] != L.n_vars:
        raise ValueError("state has the wrong number of variables")
    J = L.num_tilings
    psi = L.psi[agent, L.psi_cur[agent]]
    for v in range(L.n_vars):
        x = state[v]
        if not np.isfinite(x):
            raise ValueError("state values must be finite")
        q = quantize(L, v, x)
        t0 = q // J
        r = q - t0 * J
        for j in range(J):
            used = 1.0 if j <= r else 0.0
            psi[v, 1, j] = used
            psi[v, 0, j] = 1.0 - used
        for a in range(L.n_actions):
            L.cur_blk[agent, a, v, 0] = block_of(L, a, v, t0 - 1) * J
            L.cur_blk[agent, a, v, 1] = block_of(L, a, v, t0) * J


@njit(cache=True)
def start_episode(L, agent, state, rng, rng_i):
    """First decision of an episode: choose a from s, remember (s, a)."""
    linear_sarsa.check_agent(L, agent)
    encode(L, agent, state)
    return linear_sarsa.start_encoded(L, agent, rng, rng_i)


@njit(cache=True)
def step(L, agent, reward, state, rng, rng_i):
    """Choose a' from s', then update with delta = r + gamma Q(s', a') - Q(s, a)."""
    linear_sarsa.check_agent(L, agent)
    encode(L, agent, state)
    return linear_sarsa.step_encoded(L, agent, reward, rng, rng_i)


@njit(cache=True)
def end_episode(L, agent, reward):
    """Terminal update delta = r - Q(s, a) (no-op if the agent made no decision)."""
    linear_sarsa.end_episode(L, agent, reward)


@njit(cache=True)
def greedy_action(L, agent, state, rng, rng_i):
    """argmax_a Q(s, a), ties at random; no exploration, no learning."""
    linear_sarsa.check_agent(L, agent)
    encode(L, agent, state)
    return linear_sarsa.greedy_encoded(L, agent, rng, rng_i)


@njit(cache=True)
def q_values(L, agent, state):
    """Q(s, a) of every action (a view of the scratch row ``L.q[agent]``)."""
    linear_sarsa.check_agent(L, agent)
    encode(L, agent, state)
    return linear_sarsa.current_q(L, agent)


class CMACSarsa(linear_sarsa.LinearLearner):
    """SMDP Sarsa(lambda) with CMAC tile coding (defaults: the benchmark's).

    Parameters
    ----------
    task : TaskSpec (or an object with its fields): variable names, tile
        widths, value ranges, number of actions and of agents.
    alpha, gamma, lam, epsilon, min_trace : Sarsa parameters (0.125, 1, 0,
        0.01, 0.01 as ``LinearSarsaAgent``).
    num_tilings : tilings per variable (32).
    memory : ``"hashed"`` (2**20 weights per weight set, as the benchmark) or
        ``"dense"`` (exact, tiles bounded by the value ranges).
    memory_size : size of the hashed memory (a multiple of num_tilings).
    shared_weights : all agents read and write one weight set (traces and
        bookkeeping stay per agent).
    n_agents : overrides ``task.n_agents``.
    """

    kind = "cmac"
    _module = None  # set below (this module)
    _structure_keys = ("num_tilings", "memory", "memory_size", "shared_weights")
    _hyper_keys = ("alpha", "gamma", "lam", "epsilon", "min_trace")

    def __init__(self, task, *, alpha: float = 0.125, gamma: float = 1.0, lam: float = 0.0,
                 epsilon: float = 0.01, min_trace: float = 0.01, num_tilings: int = 32,
                 memory: str = "hashed", memory_size: int = 2**20,
                 shared_weights: bool = False, n_agents: int | None = None):
        self.spec = TaskSpec.coerce(task, n_agents)
        check_hyperparameters(alpha, gamma, lam, epsilon, min_trace)
        layout = make_layout(self.spec, num_tilings, memory, memory_size)
        n_weights = layout.pop("n_weights")
        self.memory = memory
        self.memory_size = int(memory_size) if memory == "hashed" else 0
        self.shared_weights = bool(shared_weights)
        n_sets = 1 if shared_weights else self.spec.n_agents
        J = layout["num_tilings"]
        check_memory(f"a CMAC learner with {n_weights:,} weights per weight set",
                     linear_learner_bytes(self.spec.n_agents, n_sets, self.spec.n_actions, self.spec.n_vars,
                                          2, J, J * self.spec.n_vars, n_weights, lam))
        arrays = linear_sarsa.allocate(self.spec.n_agents, n_sets, self.spec.n_actions,
                                       self.spec.n_vars, 2, J, J * self.spec.n_vars,
                                       n_weights, gamma, lam, min_trace)
        self.kernel = CMACKernel(
            alpha=float(alpha), gamma=float(gamma), lam=float(lam), epsilon=float(epsilon),
            min_trace=float(min_trace), weight_set=agent_weight_sets(self.spec.n_agents,
                                                                     shared_weights),
            **layout, **arrays,
        )

    def _extra_metadata(self) -> dict:
        L = self.kernel
        return {
            "num_tilings": int(L.num_tilings),
            "memory": self.memory,
            "memory_size": self.memory_size,
            "n_weights": int(L.w.shape[1]),
            "shared_weights": self.shared_weights,
            "alpha": L.alpha, "gamma": L.gamma, "lam": L.lam, "epsilon": L.epsilon,
            "min_trace": L.min_trace,
        }


import sys as _sys  # noqa: E402

CMACSarsa._module = _sys.modules[__name__]
