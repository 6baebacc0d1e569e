"""Episodic SMDP Sarsa(lambda) for linear function approximators (CMAC, RBF).

This is the learning core shared by :mod:`~intertask.learners.cmac` and
:mod:`~intertask.learners.rbf`; each of them only encodes a state into
features.  For state ``s`` and action ``a`` the features are memory indices
``F(s, a) = {f_1 .. f_K}`` with values ``phi_k(s)`` (1 for a CMAC), and

    Q(s, a) = sum_k  w[f_k] * phi_k(s).

At each decision of an agent (SMDP: ``r`` is what accrued since that agent's
previous decision -- in Keepaway the cycles elapsed)::

    a'    = epsilon-greedy over Q(s', .)            (ties broken at random)
    delta = r + gamma * Q(s', a') - Q(s, a)         (both with the current weights)
    w_f  += alpha / N(s) * delta * e_f              for every f with e_f > 0

and at the end of an episode ``delta = r - Q(s, a)``.  ``N(s)`` spreads
``alpha`` over the active features: ``N = K`` (the number of tilings, 32 x
n_vars) for a CMAC, as the benchmark's ``alpha / numTilings``; the RBF module
chooses its own (see there).  With lambda = 0 (the default) ``e`` is the
indicator of ``F(s, a)`` weighted by ``phi``, so the update touches only the
features of the previous decision.  With lambda > 0 the traces are
*replacing* traces, handled as the benchmark does after each update::

    e    *= gamma * lambda;  drop traces below min_trace (0.01)
    e_f   = 0          for f in F(s', b), b != a'   (other actions' traces cleared)
    e_f   = phi_f(s')  for f in F(s', a')           (replace)

(With hashed memory two tiles of one state can share a memory word.  With
lambda = 0 such a word then gets both features' updates -- the gradient of
Q -- and with a replacing trace one; the two paths agree everywhere else.)

Feature layout.  A state activates, per variable ``v``, ``n_blk`` runs of
``J`` consecutive memory words ("blocks", one word per tiling; see
:mod:`~intertask.learners.tile_coding`): block ``i`` of action ``a`` starts at
``cur_blk[agent, a, v, i]`` and its words carry the values ``psi[v, i, 0..J-1]``
(zero where a tiling does not use that block).  The values do not depend on
the action.  So ``Q(s, a) = sum_{v,i,j} w[cur_blk[a, v, i] + j] psi[v, i, j]``
is a handful of contiguous 32-term dot products.  The encoder (CMAC or RBF)
writes ``cur_blk``, ``psi[agent, psi_cur[agent]]`` and ``cur_norm[agent]``;
the previous decision's values live in the other ``psi`` slot.
"""

from __future__ import annotations

from numba import njit

from intertask.learners import traces
from intertask.learners.policy import argmax_random_ties, epsilon_greedy

# Reassociation lets LLVM vectorise the 32-term block sums (several partial
# sums).  No NaN/inf assumptions are made; the summation order differs from a
# left-to-right loop but is fixed for a given build and machine, so results
# are reproducible.
_VEC = {"reassoc", "contract", "nsz"}


@njit(cache=True)
def check_agent(L, agent):
    if agent < 0 or agent >= L.last_action.shape[0]:
        raise ValueError("agent index out of range")


@njit(cache=True, fastmath=_VEC)
def _blocks_dot(w, blk, psi, n_vars, n_blk, J):
    """sum_{v,i,j} w[blk[v, i] + j] * psi[v, i, j]."""
    total = 0.0
    for v in range(n_vars):
        for i in range(n_blk):
            b = blk[v, i]
            wb = w[b:b + J]  # slices: non-negative indices, so the loop vectorises
            pb = psi[v, i]
            part = 0.0
            for j in range(J):
                part += wb[j] * pb[j]
            total += part
    return total


@njit(cache=True)
def current_q(L, agent):
    """Q(s, a) of every action for the encoded state, into ``L.q[agent]``."""
    w = L.w[L.weight_set[agent]]
    psi = L.psi[agent, L.psi_cur[agent]]
    for a in range(L.n_actions):
        L.q[agent, a] = _blocks_dot(w, L.cur_blk[agent, a], psi, L.n_vars, L.n_blk,
                                    L.num_tilings)
    return L.q[agent]


@njit(cache=True)
def last_q(L, agent):
    """Q(s, a) of this agent's previous decision, with the current weights."""
    w = L.w[L.weight_set[agent]]
    psi = L.psi[agent, 1 - L.psi_cur[agent]]
    return _blocks_dot(w, L.last_blk[agent], psi, L.n_vars, L.n_blk, L.num_tilings)


@njit(cache=True)
def _remember(L, agent, a):
    for v in range(L.n_vars):
        for i in range(L.n_blk):
            L.last_blk[agent, v, i] = L.cur_blk[agent, a, v, i]
    L.last_norm[agent] = L.cur_norm[agent]
    L.last_action[agent] = a
    L.psi_cur[agent] = 1 - L.psi_cur[agent]  # the encoded values become the last ones


@njit(cache=True)
def _update(L, agent, delta):
    w = L.w[L.weight_set[agent]]
    step = L.alpha * delta / L.last_norm[agent]
    if L.lam > 0.0:
        for k in range(L.n_traces[agent]):
            w[L.trace_idx[agent, k]] += step * L.trace_val[agent, k]
        return
    psi = L.psi[agent, 1 - L.psi_cur[agent]]
    J = L.num_tilings
    for v in range(L.n_vars):
        for i in range(L.n_blk):
            b = L.last_blk[agent, v, i]
            wb = w[b:b + J]
            pb = psi[v, i]
            for j in range(J):
                wb[j] += step * pb[j]


@njit(cache=True)
def _set_traces(L, agent, a):
    """e = 0 on F(s', b) for b != a, then e = phi on F(s', a) (features: psi != 0)."""
    psi = L.psi[agent, L.psi_cur[agent]]
    J = L.num_tilings
    for b in range(L.n_actions):
        if b != a:
            for v in range(L.n_vars):
                for i in range(L.n_blk):
                    base = L.cur_blk[agent, b, v, i]
                    for j in range(J):
                        if psi[v, i, j] != 0.0:
                            traces.clear(L.trace_slot, L.trace_val, agent, base + j)
    for v in range(L.n_vars):
        for i in range(L.n_blk):
            base = L.cur_blk[agent, a, v, i]
            for j in range(J):
                if psi[v, i, j] != 0.0:
                    traces.replace(L.trace_slot, L.trace_idx, L.trace_val, L.n_traces, agent,
                                   base + j, psi[v, i, j], L.min_trace)


@njit(cache=True)
def start_encoded(L, agent, rng, rng_i):
    current_q(L, agent)
    a = epsilon_greedy(L.q[agent], L.n_actions, L.epsilon, rng, rng_i)
    if L.lam > 0.0:
        traces.clear_all(L.trace_slot, L.trace_idx, L.n_traces, agent)
        _set_traces(L, agent, a)
    _remember(L, agent, a)
    L.in_episode[agent] = 1
    return a


@njit(cache=True)
def step_encoded(L, agent, reward, rng, rng_i):
    if L.in_episode[agent] == 0:
        raise ValueError("step() called before start_episode() for this agent")
    current_q(L, agent)
    a = epsilon_greedy(L.q[agent], L.n_actions, L.epsilon, rng, rng_i)
    delta = reward + L.gamma * L.q[agent, a] - last_q(L, agent)
    _update(L, agent, delta)
    if L.lam > 0.0:
        traces.decay(L.trace_slot, L.trace_idx, L.trace_val, L.n_traces, agent,
                     L.gamma * L.lam, L.min_trace)
        _set_traces(L, agent, a)
    _remember(L, agent, a)
    return a


@njit(cache=True)
def end_episode(L, agent, reward):
    """Terminal update ``delta = r - Q(s, a)``; a no-op for an agent that made no
    decision this episode (as a benchmark keeper that never touched the ball)."""
    check_agent(L, agent)
    if L.in_episode[agent] == 0:
        return
    delta = reward - last_q(L, agent)
    _update(L, agent, delta)
    if L.lam > 0.0:
        traces.clear_all(L.trace_slot, L.trace_idx, L.n_traces, agent)
    L.in_episode[agent] = 0


@njit(cache=True)
def greedy_encoded(L, agent, rng, rng_i):
    current_q(L, agent)
    return argmax_random_ties(L.q[agent], L.n_actions, rng, rng_i)


@njit(cache=True)
def active_features(L, agent, a, idx, phi):
    """Memory indices and values of F(s, a) for the encoded state; returns their number."""
    psi = L.psi[agent, L.psi_cur[agent]]
    n = 0
    for v in range(L.n_vars):
        for i in range(L.n_blk):
            base = L.cur_blk[agent, a, v, i]
            for j in range(L.num_tilings):
                if psi[v, i, j] != 0.0:
                    idx[n] = base + j
                    phi[n] = psi[v, i, j]
                    n += 1
    return n


# ---------------------------------------------------------------------------
# Python side: arrays of a linear learner's kernel, and the wrapper class.
# ---------------------------------------------------------------------------

import numpy as np  # noqa: E402

from intertask.learners import tile_coding  # noqa: E402
from intertask.learners.base import SarsaLearner  # noqa: E402


def allocate(n_agents, n_sets, n_actions, n_vars, n_blk, num_tilings, n_active, n_weights,
             gamma, lam, min_trace):
    """Weights (zero, as the benchmark) and per-agent bookkeeping of a linear learner."""
    cap = traces.trace_capacity(n_active, gamma, lam, min_trace) if lam > 0 else 0
    return dict(
        n_active=int(n_active),
        n_blk=int(n_blk),
        w=np.zeros((n_sets, n_weights), dtype=np.float64),
        cur_blk=np.zeros((n_agents, n_actions, n_vars, n_blk), dtype=np.int64),
        psi=np.zeros((n_agents, 2, n_vars, n_blk, num_tilings), dtype=np.float64),
        psi_cur=np.zeros(n_agents, dtype=np.int64),
        cur_norm=np.full(n_agents, float(n_active)),
        last_blk=np.zeros((n_agents, n_vars, n_blk), dtype=np.int64),
        last_norm=np.ones(n_agents, dtype=np.float64),
        last_action=np.zeros(n_agents, dtype=np.int64),
        in_episode=np.zeros(n_agents, dtype=np.int8),
        q=np.zeros((n_agents, n_actions), dtype=np.float64),
        trace_slot=np.full((n_agents, n_weights if lam > 0 else 0), -1, dtype=np.int32),
        trace_idx=np.zeros((n_agents, cap), dtype=np.int64),
        trace_val=np.zeros((n_agents, cap), dtype=np.float64),
        n_traces=np.zeros(n_agents, dtype=np.int64),
    )


class LinearLearner(SarsaLearner):
    """Shared Python side of the CMAC and RBF learners (tile addressing)."""

    _weight_fields = ("w",)
    _radius = 0  # neighbour tiles each side that a state activates (RBF: 1)

    @property
    def weights(self) -> np.ndarray:
        """All weights, ``[weight set, memory index]`` (one set per agent, or one shared)."""
        return self.kernel.w

    def weight_set(self, agent: int) -> int:
        """Row of :attr:`weights` that ``agent`` reads and writes."""
        return int(self.kernel.weight_set[self._agent(agent)])

    def index(self, v: int, j: int, tile: int, a: int) -> int:
        """Memory index of variable ``v``, tiling ``j``, tile ``tile``, action ``a``.

        ``weights[weight_set(agent), index(v, j, tile, a)]`` is that weight.
        Tiles outside :meth:`tile_range` are clipped in dense memory.
        """
        L = self.kernel
        if not 0 <= v < L.n_vars:
            raise ValueError(f"variable index {v} out of range [0, {L.n_vars})")
        if not 0 <= j < L.num_tilings:
            raise ValueError(f"tiling index {j} out of range [0, {L.num_tilings})")
        if not 0 <= a < L.n_actions:
            raise ValueError(f"action index {a} out of range [0, {L.n_actions})")
        return int(tile_coding.feature_index(L, int(v), int(j), int(tile), int(a)))

    def indices(self, v, j, tile, a) -> np.ndarray:
        """Vectorised :meth:`index` (arguments broadcast)."""
        v, j, tile, a = (np.ascontiguousarray(x, dtype=np.int64).ravel()
                         for x in np.broadcast_arrays(v, j, tile, a))
        L = self.kernel
        if (v.size and (v.min() < 0 or v.max() >= L.n_vars or j.min() < 0
                        or j.max() >= L.num_tilings or a.min() < 0 or a.max() >= L.n_actions)):
            raise ValueError("variable, tiling or action index out of range")
        out = np.empty(v.shape[0], dtype=np.int64)
        return tile_coding.feature_indices(L, v, j, tile, a, out)

    def tile_range(self, v: int) -> tuple[int, int]:
        """Lowest and highest tile (inclusive) of variable ``v`` over its value range,
        including the neighbour tiles a state at the range's ends activates."""
        if not 0 <= v < self.spec.n_vars:
            raise ValueError(f"variable index {v} out of range [0, {self.spec.n_vars})")
        return int(self.kernel.tile_lo[v]), int(self.kernel.tile_hi[v])

    def tile_ranges(self) -> list[tuple[int, int]]:
        return [self.tile_range(v) for v in range(self.spec.n_vars)]

    def tile_bounds(self, v: int, j: int, tile: int) -> tuple[float, float]:
        """Values ``[lo, hi)`` of variable ``v`` covered by ``tile`` of tiling ``j``."""
        return tile_coding.tile_bounds(self.spec.tile_widths[v], j, tile, self.kernel.num_tilings)

    def features(self, state, a: int = 0) -> tuple[np.ndarray, np.ndarray]:
        """(memory indices, values) of the active features F(s, a), in the order
        variable, block (lowest tile first), tiling.  Uses agent 0's scratch."""
        from intertask.learners.spec import check_state

        s = check_state(state, self.spec.n_vars)
        if not 0 <= a < self.spec.n_actions:
            raise ValueError(f"action index {a} out of range [0, {self.spec.n_actions})")
        L = self.kernel
        self._module.encode(L, 0, s)
        idx = np.empty(L.n_active * 2, dtype=np.int64)
        phi = np.empty(L.n_active * 2)
        n = active_features(L, 0, int(a), idx, phi)
        return idx[:n].copy(), phi[:n].copy()

    def dense_view(self) -> np.ndarray:
        """Writable view ``[weight set, a, v, j, tile - tile_origin]`` (dense memory only)."""
        return tile_coding.dense_view(self.kernel, self.kernel.w)

    @property
    def tile_origin(self) -> int:
        return int(self.kernel.tile_origin)

    def block_collisions(self) -> tuple[int, int]:
        """(tiles in range over all actions and variables, tiles sharing a block)."""
        return tile_coding.block_collisions(self.kernel)
