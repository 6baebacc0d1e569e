"""SMDP Sarsa(lambda) with a one-hidden-layer neural network.

Taylor, Stone & Liu's neural-network keepers: "each input to the neural
network is set to the value of a state variable and each output corresponds
to an action.  The legal action with the highest activation is selected ...
a feed-forward network with a single hidden layer ... nodes in the hidden
layer have a sigmoid transfer function and output nodes are linear ... trained
using standard backpropagation", "all weights and biases in the neural network
are set to small random numbers", a 13-20-4 network for 3 vs 2 and a 19-30-5
network for 4 vs 3.

Network (one per agent, or one shared)::

    x_i  = s_i / scale_i                         (input scaling, see below)
    h_k  = sigmoid(sum_i W1[k, i] x_i + b1[k])   sigmoid(z) = 1 / (1 + exp(-z))
    y_o  = sum_k W2[o, k] h_k + b2[o]
    Q(s, a) = y_a      for the legal actions a = 0 .. n_actions - 1

Update: backpropagation of the Sarsa TD error of the chosen action's output
(gradient Sarsa(lambda), Sutton & Barto 1998, 8.2), theta = (W1, b1, W2, b2)::

    a'     = epsilon-greedy over the legal outputs y_0 .. y_{n_actions-1}(s')
    delta  = r + gamma * Q(s', a') - Q(s, a)       (delta = r - Q(s, a) at the end)
    e      = gamma * lambda * e + grad_theta Q(s, a)      (e = grad Q when lambda = 0)
    theta += alpha * delta * e

with the gradient of the chosen output::

    dQ/dW2[a, k] = h_k,   dQ/db2[a] = 1,
    dQ/dW1[k, i] = W2[a, k] h_k (1 - h_k) x_i,   dQ/db1[k] = W2[a, k] h_k (1 - h_k)

(only row ``a`` of W2/b2 is touched; traces are accumulating, since for a
network there is no "replacing").  ``Q(s, a)`` and its gradient are
recomputed with the current weights when the update is made.

Decisions this module makes where the paper is silent or terse:

* **Sizes.**  The paper's 13-20-4 (3 actions) and 19-30-5 (4 actions) have
  one output more than there are actions, its transfer adds "1 output node"
  and copies "hidden nodes 1-20 to outputs 1-4", and it selects "the legal
  action with the highest activation".  We read this as ``n_actions + 1``
  outputs of which the last is never a legal action (``extra_outputs=1``, the
  default): it is never selected, so it is never trained and keeps its initial
  weights, and behaviour equals a network with ``n_actions`` outputs -- but
  the sizes, and so the transfer's copying, match the paper.
  ``extra_outputs=0`` gives one output per action.  Hidden units default to
  the paper's 20 for 13 state variables and 30 for 19; other tasks must name
  ``n_hidden``.
* **Input scaling.**  The paper feeds the raw state values.  We divide each by
  its maximum value (``input_scaling="max"``, inputs in [0, 1]): raw Keepaway
  values are metres up to ~35 and degrees up to 180, which would saturate
  sigmoids whose initial weights are ~0.1 and make the hidden-layer gradient
  (proportional to x_i) hundreds of times larger for angles than for
  distances.  ``"width"`` divides by the CMAC tile widths, ``"none"`` keeps
  raw values.
* **Learning rate.**  ASPIRIN/MIGRAINES's setting is not given.  Returns are
  in cycles (Q ~ 100 for a 10 s hold), so the output weights grow to
  ``|W2| ~ 5-10`` and the squared gradient norm ``||grad Q||^2 ~ 1 + sum h^2 +
  sum_k W2[a,k]^2 h_k^2 (1-h_k)^2 (1 + ||x||^2)`` reaches a few hundred.  A
  step moves Q(s, a) by about ``alpha * delta * ||grad Q||^2``; for that to stay
  below the CMAC's ``0.125 * delta`` we take ``alpha = 0.001`` (about 0.01
  delta at initialisation, 0.1-0.3 delta once trained).  On a synthetic
  19-variable SMDP with returns of 25-170 cycles this reached the irreducible
  error; 0.01 stayed biased by 15 cycles after 20,000 episodes.
* **Initial weights.**  Uniform in ``[-0.1, 0.1]`` (``init_range``), drawn from
  :mod:`intertask.rng` with the learner's ``seed``: weight set ``i`` uses
  world ``i`` of ``world_seeds(seed, n_sets)``.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
from numba import njit

from intertask.learners.base import SarsaLearner, agent_weight_sets, check_hyperparameters, check_memory, is_whole
from intertask.learners.policy import argmax_random_ties, epsilon_greedy
from intertask.learners.spec import TaskSpec
from intertask.rng import uniform01, world_seeds

PAPER_HIDDEN = {13: 20, 19: 30}  # 3 vs 2 and 4 vs 3 Keepaway
INPUT_SCALINGS = ("max", "width", "none")


class NeuralKernel(NamedTuple):
    """State of a neural-network Sarsa learner, as the compiled functions see it."""

    alpha: float
    gamma: float
    lam: float
    epsilon: float
    n_vars: int
    n_actions: int  # legal actions = the first n_actions outputs
    n_outputs: int
    n_hidden: int
    in_scale: np.ndarray  # (I,) x_i = s_i / in_scale_i
    W1: np.ndarray  # (sets, H, I)
    b1: np.ndarray  # (sets, H)
    W2: np.ndarray  # (sets, O, H)
    b2: np.ndarray  # (sets, O)
    weight_set: np.ndarray  # (agents,)
    eW1: np.ndarray  # (agents, H, I) eligibility traces
    eb1: np.ndarray  # (agents, H)
    eW2: np.ndarray  # (agents, O, H)
    eb2: np.ndarray  # (agents, O)
    last_x: np.ndarray  # (agents, I) input of the previous decision
    last_action: np.ndarray  # (agents,)
    in_episode: np.ndarray  # (agents,) int8
    x: np.ndarray  # (agents, I) scratch
    h: np.ndarray  # (agents, H) scratch
    q: np.ndarray  # (agents, O) scratch: outputs for the state being decided


@njit(cache=True)
def _check_agent(L, agent):
    if agent < 0 or agent >= L.last_action.shape[0]:
        raise ValueError("agent index out of range")


@njit(cache=True)
def _scale(L, agent, state):
    if state.shape[0] != L.n_vars:
        raise ValueError("state has the wrong number of variables")
    for i in range(L.n_vars):
        if not np.isfinite(state[i]):
            raise ValueError("state values must be finite")
        L.x[agent, i] = state[i] / L.in_scale[i]


@njit(cache=True)
def forward(L, ws, x, h, y):
    """Hidden activations into ``h`` and outputs into ``y`` for input ``x``, weight set ``ws``."""
    W1 = L.W1[ws]
    W2 = L.W2[ws]
    for k in range(L.n_hidden):
        z = L.b1[ws, k]
        for i in range(L.n_vars):
            z += W1[k, i] * x[i]
        h[k] = 1.0 / (1.0 + math.exp(-z))
    for o in range(L.n_outputs):
        total = L.b2[ws, o]
        for k in range(L.n_hidden):
            total += W2[o, k] * h[k]
        y[o] = total


@njit(cache=True)
def _update(L, agent, delta):
    """theta += alpha delta e, with e = gamma lambda e + grad Q(s, a) at the last (s, a).

    Needs ``L.h[agent]`` to hold the hidden activations of ``last_x`` under the
    current weights (``_last_q`` leaves them there).
    """
    ws = L.weight_set[agent]
    x = L.last_x[agent]
    h = L.h[agent]
    a = L.last_action[agent]
    W1, b1, W2, b2 = L.W1[ws], L.b1[ws], L.W2[ws], L.b2[ws]
    step = L.alpha * delta
    H, I = L.n_hidden, L.n_vars
    if L.lam == 0.0:
        # hidden-layer gradient uses W2 before its update
        for k in range(H):
            gk = step * W2[a, k] * h[k] * (1.0 - h[k])
            b1[k] += gk
            for i in range(I):
                W1[k, i] += gk * x[i]
        for k in range(H):
            W2[a, k] += step * h[k]
        b2[a] += step
        return
    decay = L.gamma * L.lam
    eW1, eb1, eW2, eb2 = L.eW1[agent], L.eb1[agent], L.eW2[agent], L.eb2[agent]
    for k in range(H):
        dk = W2[a, k] * h[k] * (1.0 - h[k])
        eb1[k] = decay * eb1[k] + dk
        for i in range(I):
            eW1[k, i] = decay * eW1[k, i] + dk * x[i]
    for o in range(L.n_outputs):
        for k in range(H):
            eW2[o, k] *= decay
        eb2[o] *= decay
    for k in range(H):
        eW2[a, k] += h[k]
    eb2[a] += 1.0
    for k in range(H):
        b1[k] += step * eb1[k]
        for i in range(I):
            W1[k, i] += step * eW1[k, i]
    for o in range(L.n_outputs):
        for k in range(H):
            W2[o, k] += step * eW2[o, k]
        b2[o] += step * eb2[o]


@njit(cache=True)
def _last_q(L, agent):
    ws = L.weight_set[agent]
    y = L.q[agent]
    forward(L, ws, L.last_x[agent], L.h[agent], y)
    return y[L.last_action[agent]]


@njit(cache=True)
def _clear_traces(L, agent):
    L.eW1[agent, :, :] = 0.0
    L.eb1[agent, :] = 0.0
    L.eW2[agent, :, :] = 0.0
    L.eb2[agent, :] = 0.0


@njit(cache=True)
def _remember(L, agent, a):
    for i in range(L.n_vars):
        L.last_x[agent, i] = L.x[agent, i]
    L.last_action[agent] = a


@njit(cache=True)
def q_values(L, agent, state):
    """Outputs of the network for ``state`` (legal actions first); a view of ``L.q[agent]``."""
    _check_agent(L, agent)
    _scale(L, agent, state)
    forward(L, L.weight_set[agent], L.x[agent], L.h[agent], L.q[agent])
    return L.q[agent]


@njit(cache=True)
def start_episode(L, agent, state, rng, rng_i):
    q = q_values(L, agent, state)
    a = epsilon_greedy(q, L.n_actions, L.epsilon, rng, rng_i)
    if L.lam > 0.0:
        _clear_traces(L, agent)
    _remember(L, agent, a)
    L.in_episode[agent] = 1
    return a


@njit(cache=True)
def step(L, agent, reward, state, rng, rng_i):
    _check_agent(L, agent)
    if L.in_episode[agent] == 0:
        raise ValueError("step() called before start_episode() for this agent")
    q = q_values(L, agent, state)
    a = epsilon_greedy(q, L.n_actions, L.epsilon, rng, rng_i)
    q_next = q[a]
    delta = reward + L.gamma * q_next - _last_q(L, agent)
    _update(L, agent, delta)
    _remember(L, agent, a)
    return a


@njit(cache=True)
def end_episode(L, agent, reward):
    _check_agent(L, agent)
    if L.in_episode[agent] == 0:
        return
    delta = reward - _last_q(L, agent)
    _update(L, agent, delta)
    if L.lam > 0.0:
        _clear_traces(L, agent)
    L.in_episode[agent] = 0


@njit(cache=True)
def greedy_action(L, agent, state, rng, rng_i):
    q = q_values(L, agent, state)
    return argmax_random_ties(q, L.n_actions, rng, rng_i)


@njit(cache=True)
def _init_weights(W1, b1, W2, b2, init_range, rng):
    for ws in range(W1.shape[0]):
        for k in range(W1.shape[1]):
            for i in range(W1.shape[2]):
                W1[ws, k, i] = init_range * (2.0 * uniform01(rng, ws) - 1.0)
            b1[ws, k] = init_range * (2.0 * uniform01(rng, ws) - 1.0)
        for o in range(W2.shape[1]):
            for k in range(W2.shape[2]):
                W2[ws, o, k] = init_range * (2.0 * uniform01(rng, ws) - 1.0)
            b2[ws, o] = init_range * (2.0 * uniform01(rng, ws) - 1.0)


class NeuralSarsa(SarsaLearner):
    """SMDP Sarsa(lambda) with a sigmoid-hidden, linear-output network.

    Parameters
    ----------
    task : TaskSpec (or an object with its fields).
    alpha : backpropagation learning rate (0.001; see the module docstring).
    gamma, lam, epsilon : Sarsa parameters (1, 0, 0.01).
    n_hidden : hidden units (default: 20 for 13 variables, 30 for 19, as the
        paper; required for other sizes).
    extra_outputs : outputs beyond the legal actions (1, the paper's sizes).
    input_scaling : "max" (default), "width" or "none".
    init_range : initial weights uniform in [-init_range, init_range] (0.1).
    seed : seeds the initial weights.
    shared_weights, n_agents : as for the CMAC learner.
    """

    kind = "nn"
    _module = None
    _structure_keys = ("n_hidden", "extra_outputs", "input_scaling", "shared_weights")
    _hyper_keys = ("alpha", "gamma", "lam", "epsilon")
    _info_keys = ("init_range", "seed")  # recorded and rebuilt by from_file, not checked
    _check_only_keys = ()
    _weight_fields = ("W1", "b1", "W2", "b2")

    def __init__(self, task, *, alpha: float = 0.001, gamma: float = 1.0, lam: float = 0.0,
                 epsilon: float = 0.01, n_hidden: int | None = None, extra_outputs: int = 1,
                 input_scaling: str = "max", init_range: float = 0.1, seed: int = 0,
                 shared_weights: bool = False, n_agents: int | None = None):
        self.spec = spec = TaskSpec.coerce(task, n_agents)
        check_hyperparameters(alpha, gamma, lam, epsilon)
        if n_hidden is None:
            if spec.n_vars not in PAPER_HIDDEN:
                raise ValueError(
                    f"no paper size for {spec.n_vars} state variables (the paper gives "
                    f"{PAPER_HIDDEN}); pass n_hidden"
                )
            n_hidden = PAPER_HIDDEN[spec.n_vars]
        if not is_whole(n_hidden) or n_hidden < 1:
            raise ValueError(f"n_hidden must be a positive integer, got {n_hidden!r}")
        if not is_whole(extra_outputs) or extra_outputs < 0:
            raise ValueError(f"extra_outputs must be a non-negative integer, got {extra_outputs!r}")
        if input_scaling not in INPUT_SCALINGS:
            raise ValueError(f"input_scaling must be one of {INPUT_SCALINGS}, got {input_scaling!r}")
        if not (isinstance(init_range, (int, float)) and 0 <= init_range < math.inf):
            raise ValueError(f"init_range must be a non-negative number, got {init_range!r}")
        if not is_whole(seed) or seed < 0:
            raise ValueError(f"seed must be a non-negative integer, got {seed!r}")
        self.n_hidden, self.extra_outputs = int(n_hidden), int(extra_outputs)
        self.input_scaling, self.init_range, self.seed = input_scaling, float(init_range), int(seed)
        self.shared_weights = bool(shared_weights)
        if input_scaling == "max":
            scale = np.asarray(spec.max_values, dtype=np.float64)
            if np.any(scale <= 0):
                raise ValueError("input_scaling='max' needs positive max values")
        elif input_scaling == "width":
            scale = np.asarray(spec.tile_widths, dtype=np.float64)
        else:
            scale = np.ones(spec.n_vars)
        N, I, H = spec.n_agents, spec.n_vars, self.n_hidden
        O = spec.n_actions + self.extra_outputs
        S = 1 if shared_weights else N
        per_net = H * I + H + O * H + O  # weights of one network; each agent has traces of the same size
        check_memory(f"a {I}-{H}-{O} network", 8.0 * (S * per_net + N * (per_net + 2 * I + H + O)))
        W1, b1 = np.zeros((S, H, I)), np.zeros((S, H))
        W2, b2 = np.zeros((S, O, H)), np.zeros((S, O))
        _init_weights(W1, b1, W2, b2, self.init_range, world_seeds(self.seed, S))
        self.kernel = NeuralKernel(
            alpha=float(alpha), gamma=float(gamma), lam=float(lam), epsilon=float(epsilon),
            n_vars=I, n_actions=spec.n_actions, n_outputs=O, n_hidden=H, in_scale=scale,
            W1=W1, b1=b1, W2=W2, b2=b2, weight_set=agent_weight_sets(N, shared_weights),
            eW1=np.zeros((N, H, I)), eb1=np.zeros((N, H)), eW2=np.zeros((N, O, H)),
            eb2=np.zeros((N, O)), last_x=np.zeros((N, I)),
            last_action=np.zeros(N, dtype=np.int64), in_episode=np.zeros(N, dtype=np.int8),
            x=np.zeros((N, I)), h=np.zeros((N, H)), q=np.zeros((N, O)),
        )

    @property
    def sizes(self) -> tuple[int, int, int]:
        """(inputs, hidden, outputs), e.g. (13, 20, 4) for 3 vs 2."""
        return self.spec.n_vars, self.n_hidden, self.kernel.n_outputs

    def network(self, agent: int = 0) -> dict[str, np.ndarray]:
        """Writable views of ``agent``'s W1 (H x I), b1, W2 (O x H), b2."""
        ws = int(self.kernel.weight_set[self._agent(agent)])
        return {k: getattr(self.kernel, k)[ws] for k in self._weight_fields}

    def reset_episodes(self) -> None:
        self.kernel.in_episode[:] = 0
        for name in ("eW1", "eb1", "eW2", "eb2"):
            getattr(self.kernel, name)[...] = 0.0

    @classmethod
    def build(cls, task, seed: int = 0, **options) -> "NeuralSarsa":
        """A fresh network for ``task``; its initial weights are drawn from ``seed`` unless the options give one."""
        options.setdefault("seed", seed)
        return cls(task, **options)

    def _extra_metadata(self) -> dict:
        L = self.kernel
        return {
            "n_hidden": self.n_hidden, "extra_outputs": self.extra_outputs,
            "n_outputs": int(L.n_outputs), "input_scaling": self.input_scaling,
            "shared_weights": self.shared_weights, "alpha": L.alpha, "gamma": L.gamma,
            "lam": L.lam, "epsilon": L.epsilon, "init_range": self.init_range,
            "seed": self.seed,
        }


import sys as _sys  # noqa: E402

NeuralSarsa._module = _sys.modules[__name__]
