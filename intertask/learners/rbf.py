"""SMDP Sarsa(lambda) with Gaussian radial basis functions on the CMAC's tiles.

Taylor, Stone & Liu's RBF keepers: "the same c_i's as a CMAC", "the
state-action values are computed as a sum of one-dimensional RBFs, one for
each feature", phi(x) = exp(-(x - c_i)^2 / (2 sigma^2)), "a value of sigma =
0.25 creates a Gaussian which roughly spans 3 CMAC tiles", and "the learning
for RBF networks is identical to that for CMACs except for the calculation of
state-action values".

Features.  The centres are the CMAC tile centres of
:mod:`~intertask.learners.tile_coding`: tile ``t`` of tiling ``j`` of variable
``v`` is centred at ``c = width_v * (t + j/J + 1/2)``.  We measure distances in
tile widths (``x = s_v / width_v``), so sigma = 0.25 means a quarter of a tile:
phi falls to exp(-2) = 0.14 at half a tile (the edge of its own tile) and to
0.011 at 0.75 tiles, so the bump of a centre spans its own tile and reaches a
quarter tile into each neighbour -- about 3 tiles.  (Read in metres or
degrees, sigma = 0.25 would be 1/8 to 1/40 of a tile -- widths are 2 to 10 --
and each Gaussian a spike inside one tile; the "3 tiles" sentence only fits
tile-width units.)  In each tiling a state
activates the tile that contains it and its neighbour on each side
(``radius = 1``); the next tiles out are at least 1.5 tiles away, where phi <=
exp(-18) = 1.5e-8, so leaving them out changes nothing measurable.  Per action
there are ``K = 3 * 32 * n_vars`` active features, with values

    phi_{v,j,m}(s) = exp(-(x_v - c_{v,j,t_j+m})^2 / (2 sigma^2)),   m in {-1, 0, 1},
    Q(s, a)        = sum_{v,j,m} w[v, j, t_j + m, a] * phi_{v,j,m}(s),

addressed by (variable, tiling, tile, action) exactly as the CMAC's weights,
so a transfer functional can copy one learner into the other weight for weight.

Update (the CMAC's, with feature values in place of ones)::

    a'    = epsilon-greedy(Q(s', .))                       epsilon = 0.01
    delta = r + gamma * Q(s', a') - Q(s, a)                gamma = 1
    w_f  += (alpha / N(s)) * delta * e_f                   alpha = 0.125
    delta = r - Q(s, a)                                    at the end of an episode

with ``e_f = phi_f(s)`` for the previous decision's features (lambda = 0;
replacing traces ``e_f = phi_f`` for lambda > 0), and ``N(s) = sum_f
phi_f(s)^2`` over the active features of one action (``spread="sumsq"``).

Why sum of squares: the benchmark's ``alpha / K`` (K = 32 n_vars ones) is the
normalised-LMS step ``alpha / ||phi||^2`` for binary features -- it moves Q(s,
a) by exactly ``alpha * delta`` whatever the number of variables.  Dividing by
``||phi||^2`` keeps that property for Gaussian features; "sum" (``N = sum
phi``, about 20 per variable for sigma = 0.25) moves Q by 0.71 alpha delta and
"count" (``N = K``, 96 per variable) by only 0.15 alpha delta, a much smaller
learning rate than the paper's CMAC at the same alpha.  Both remain options.

Speed: the Gaussians depend on the variable's value only, not on the action,
so they are computed once per variable and decision.  The 3 x 32 distances
of one variable form one arithmetic sequence with step 1/32 (the tilings'
offset), so the 96 values are a constant table times powers of one number:
three ``exp`` calls per variable instead of 96 (see ``_gaussians``; relative
error ~1e-15).
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
from numba import njit

from intertask.learners import linear_sarsa
from intertask.learners.base import agent_weight_sets, check_hyperparameters, check_memory, is_whole
from intertask.learners.spec import TaskSpec
from intertask.learners.tile_coding import block_of, linear_learner_bytes, make_layout

SPREADS = {"sumsq": 0, "sum": 1, "count": 2}


class RBFKernel(NamedTuple):
    """State of an RBF Sarsa learner, as the compiled functions see it."""

    alpha: float
    gamma: float
    lam: float
    epsilon: float
    min_trace: float
    sigma: float  # in tile widths
    radius: int  # neighbour tiles activated each side
    spread: int  # 0 sumsq, 1 sum, 2 count
    num_tilings: int
    n_vars: int
    n_actions: int
    tile_width: np.ndarray
    tile_lo: np.ndarray
    tile_hi: np.ndarray
    hashed: int
    n_blocks: int
    n_tiles: int
    tile_origin: int
    n_active: int  # K = (2 radius + 1) * num_tilings * n_vars
    n_blk: int  # 2 radius + 2 blocks (tiles t0 - 1 - radius .. t0 + radius) per variable
    w: np.ndarray
    weight_set: np.ndarray
    cur_blk: np.ndarray  # (agents, A, V, n_blk)
    psi: np.ndarray  # (agents, 2, V, n_blk, J) Gaussian values (0 where unused)
    psi_cur: np.ndarray
    cur_norm: np.ndarray
    last_blk: np.ndarray
    last_norm: np.ndarray
    last_action: np.ndarray
    in_episode: np.ndarray
    q: np.ndarray
    trace_slot: np.ndarray
    trace_idx: np.ndarray
    trace_val: np.ndarray
    n_traces: np.ndarray
    g: np.ndarray  # (agents, (2 radius + 3) J) scratch: Gaussians of one variable, 0-padded
    g_table: np.ndarray  # ((2 radius + 1) J,) exp(-(k/J - radius - 1/2)^2 / (2 sigma^2))
    pw: np.ndarray  # (agents, 8 + ceil((2 radius + 1) J / 8)) scratch: powers of beta


@njit(cache=True)
def _gaussians(L, agent, u):
    """g_k = exp(-c d_k^2), d_k = (k + u)/J - (R + 1/2), c = 1/(2 sigma^2), k < (2R+1)J.

    Written in reverse order into ``L.g[agent]`` (see ``encode``).

    Expanding the square, ``-c d_k^2 = -c e_k^2 - (2 c u / J^2) k + c (2 u k0 - u^2) / J^2``
    with ``e_k = (k - k0)/J`` and ``k0 = J (R + 1/2)``, so
    ``g_k = T_k * D * beta^k`` with the constant ``T_k = exp(-c e_k^2)``
    (``L.g_table``), ``D = exp(c (2 u k0 - u^2) / J^2)`` and ``beta = exp(-2 c u / J^2)``;
    ``beta^k = (beta^8)^(k // 8) * beta^(k % 8)``.  Three exp calls per variable.
    """
    J = L.num_tilings
    g = L.g[agent]  # reversed: g[J + n - 1 - k] holds the k-th Gaussian; J zeros either side
    pw = L.pw[agent]  # pw[0:8] = beta^q, pw[8:] = beta^(8 p)
    n = L.g_table.shape[0]
    c = 1.0 / (2.0 * L.sigma * L.sigma)
    k0 = J * (L.radius + 0.5)
    inv_j2 = 1.0 / (J * J)
    beta = math.exp(-2.0 * c * u * inv_j2)
    dfac = math.exp(c * (2.0 * u * k0 - u * u) * inv_j2)
    p = 1.0
    for q in range(8):
        pw[q] = p
        p *= beta
    p8 = p
    p = dfac
    for k in range(8, pw.shape[0]):
        pw[k] = p
        p *= p8
    top = J + n - 1
    for k in range(n):
        g[top - k] = L.g_table[k] * pw[8 + (k >> 3)] * pw[k & 7]


@njit(cache=True, fastmath={"reassoc", "contract", "nsz"})
def _spread_norm(g, spread):
    """This variable's share of N(s): sum g^2 (sumsq), sum g (sum) or the count."""
    total = 0.0
    if spread == 0:
        for k in range(g.shape[0]):
            total += g[k] * g[k]
    elif spread == 1:
        for k in range(g.shape[0]):
            total += g[k]
    else:
        total = float(g.shape[0])
    return total


@njit(cache=True)
def encode(L, agent, state):
    """Encode ``state``: blocks ``cur_blk`` (tiles t0-1-R .. t0+R) and values ``psi``.

    With ``q = floor(J s_v / width_v) = J t0 + r``, tiling ``j`` contains the
    state in tile ``t_j = t0`` (``j <= r``) or ``t0 - 1`` (``j > r``) at offset
    ``(r_j + u) / J`` from the tile's lower edge (``r_j = (q - j) mod J``, ``u =
    J s_v / width_v - q``); its tile ``t_j + m`` is at distance ``(r_j + u)/J -
    1/2 - m`` from the state, whose Gaussian is ``g[r_j + J (R - m)]``.
    """
    if state.shape[0] != L.n_vars:
        raise ValueError("state has the wrong number of variables")
    J = L.num_tilings
    R = L.radius
    nb = L.n_blk
    gpad = L.g[agent]  # J zeros, the (2R+1)J Gaussians in reverse order, J zeros
    n_g = (2 * R + 1) * J
    psi = L.psi[agent, L.psi_cur[agent]]
    norm = 0.0
    for v in range(L.n_vars):
        s = state[v]
        if not np.isfinite(s):
            raise ValueError("state values must be finite")
        xJ = s / L.tile_width[v] * J
        q = np.int64(math.floor(xJ))
        u = xJ - q
        t0 = q // J
        r0 = q - t0 * J
        _gaussians(L, agent, u)
        norm += _spread_norm(gpad[J:J + n_g], L.spread)
        tb = t0 - 1 - R  # lowest tile any tiling activates
        # Block i holds tile tb + i.  Tiling j uses it with m = tb + i - t_j, and
        # its Gaussian is g_k, k = r0 - j + J (2R + 1 - i); k falls outside
        # [0, (2R+1)J) exactly when |m| > R (the tiling does not reach that
        # tile), where the zero padding gives psi = 0.  In the reversed, padded
        # array g_k sits at J (i + 1) - 1 - r0 + j: one contiguous slice per block.
        for i in range(nb):
            start = J * (i + 1) - 1 - r0
            src = gpad[start:start + J]
            dst = psi[v, i]
            for j in range(J):
                dst[j] = src[j]
        for a in range(L.n_actions):
            for i in range(nb):
                L.cur_blk[agent, a, v, i] = block_of(L, a, v, tb + i) * J
    L.cur_norm[agent] = norm


@njit(cache=True)
def start_episode(L, agent, state, rng, rng_i):
    linear_sarsa.check_agent(L, agent)
    encode(L, agent, state)
    return linear_sarsa.start_encoded(L, agent, rng, rng_i)


@njit(cache=True)
def step(L, agent, reward, state, rng, rng_i):
    linear_sarsa.check_agent(L, agent)
    encode(L, agent, state)
    return linear_sarsa.step_encoded(L, agent, reward, rng, rng_i)


@njit(cache=True)
def end_episode(L, agent, reward):
    linear_sarsa.end_episode(L, agent, reward)


@njit(cache=True)
def greedy_action(L, agent, state, rng, rng_i):
    linear_sarsa.check_agent(L, agent)
    encode(L, agent, state)
    return linear_sarsa.greedy_encoded(L, agent, rng, rng_i)


@njit(cache=True)
def q_values(L, agent, state):
    linear_sarsa.check_agent(L, agent)
    encode(L, agent, state)
    return linear_sarsa.current_q(L, agent)


class RBFSarsa(linear_sarsa.LinearLearner):
    """SMDP Sarsa(lambda) with Gaussian RBFs centred on the CMAC tiles.

    Parameters are the CMAC's (:class:`~intertask.learners.cmac.CMACSarsa`)
    plus ``sigma`` (0.25, in tile widths), ``radius`` (neighbour tiles each
    side, 1) and ``spread`` ("sumsq", "sum" or "count": what alpha is divided
    by; see the module docstring).
    """

    kind = "rbf"
    _module = None
    _structure_keys = ("num_tilings", "memory", "memory_size", "shared_weights", "radius")
    _hyper_keys = ("alpha", "gamma", "lam", "epsilon", "min_trace", "sigma", "spread")

    def __init__(self, task, *, alpha: float = 0.125, gamma: float = 1.0, lam: float = 0.0,
                 epsilon: float = 0.01, min_trace: float = 0.01, sigma: float = 0.25,
                 radius: int = 1, spread: str = "sumsq", num_tilings: int = 32,
                 memory: str = "hashed", memory_size: int = 2**20,
                 shared_weights: bool = False, n_agents: int | None = None):
        self.spec = TaskSpec.coerce(task, n_agents)
        check_hyperparameters(alpha, gamma, lam, epsilon, min_trace)
        if not (isinstance(sigma, (int, float)) and math.isfinite(sigma) and sigma > 0):
            raise ValueError(f"sigma must be a positive number (tile widths), got {sigma!r}")
        if not is_whole(radius) or radius < 0:
            raise ValueError(f"radius must be a non-negative integer, got {radius!r}")
        if spread not in SPREADS:
            raise ValueError(f"spread must be one of {sorted(SPREADS)}, got {spread!r}")
        radius = int(radius)
        layout = make_layout(self.spec, num_tilings, memory, memory_size, radius=radius)
        n_weights = layout.pop("n_weights")
        self.memory = memory
        self.memory_size = int(memory_size) if memory == "hashed" else 0
        self.shared_weights = bool(shared_weights)
        self.spread = spread
        n_agents_ = self.spec.n_agents
        J = layout["num_tilings"]
        n_g = (2 * radius + 1) * J  # Gaussians per variable
        n_active = n_g * self.spec.n_vars
        n_sets = 1 if shared_weights else n_agents_
        check_memory(f"an RBF learner with {n_weights:,} weights per weight set",
                     linear_learner_bytes(n_agents_, n_sets, self.spec.n_actions, self.spec.n_vars,
                                          2 * radius + 2, J, n_active, n_weights, lam)
                     + 8.0 * n_g + 8.0 * n_agents_ * ((2 * radius + 3) * J + 8 + (n_g + 7) // 8))
        arrays = linear_sarsa.allocate(n_agents_, 1 if shared_weights else n_agents_,
                                       self.spec.n_actions, self.spec.n_vars, 2 * radius + 2,
                                       J, n_active, n_weights, gamma, lam, min_trace)
        self.kernel = RBFKernel(
            alpha=float(alpha), gamma=float(gamma), lam=float(lam), epsilon=float(epsilon),
            min_trace=float(min_trace), sigma=float(sigma), radius=radius,
            spread=SPREADS[spread],
            weight_set=agent_weight_sets(n_agents_, shared_weights),
            g=np.zeros((n_agents_, (2 * radius + 3) * J)),
            g_table=np.exp(-((np.arange(n_g) / J - radius - 0.5) ** 2) / (2.0 * sigma**2)),
            pw=np.zeros((n_agents_, 8 + (n_g + 7) // 8)),
            **layout, **arrays,
        )

    def _extra_metadata(self) -> dict:
        L = self.kernel
        return {
            "num_tilings": int(L.num_tilings), "memory": self.memory,
            "memory_size": self.memory_size, "n_weights": int(L.w.shape[1]),
            "shared_weights": self.shared_weights, "radius": int(L.radius),
            "alpha": L.alpha, "gamma": L.gamma, "lam": L.lam, "epsilon": L.epsilon,
            "min_trace": L.min_trace, "sigma": L.sigma, "spread": self.spread,
        }


import sys as _sys  # noqa: E402

RBFSarsa._module = _sys.modules[__name__]
