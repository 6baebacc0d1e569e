"""Neural Fitted Q iteration with the Q-Batch update rule (seed 003, Serra 2013, chapter 3 and Algorithm 3).

A batch learner of costs: Q(s, a) estimates the cost to go, the policy is
``pi(s) = argmin_a Q(s, a)`` (eq 3.11), ties broken at random.  One outer
iteration of Algorithm 3 (:meth:`NFQ.iterate`, the loop in view)::

    D <- D + a batch of episodes gathered greedily with the current Q     (all past tuples kept)
    repeat N (inner loops) times:
        P <- {(s_t, a_t) -> target_t  for every tuple of D}                 (the update rule, with Q_k)
        P <- P + hint-to-goal patterns (goal state, every action) -> 0      (§3.6)
        [Q-min: subtract the smallest target]                               (§3.6, an option, off)
        scale inputs to [-1, 1] and targets to [0, 1]                       ("normalize", "scale")
        Q_{k+1} <- Q_k trained on P by Rprop, full batch, 300 epochs

Update rules, for the tuple ``(s_t, a_t, c_t, s_{t+1})`` with ``c_t`` the
cost of reaching ``s_{t+1}``:

* ``qlearning`` (eq 3.14-3.15, alpha = 1): ``c_t + gamma min_b Q_k(s_{t+1}, b)``;
* ``qbatch`` (eq 3.16-3.18): the minimum over every n-step return along the
  stored trajectory, ``min_n [sum_{i<n} gamma^i c_{t+i} + gamma^n min_b Q_k(s_{t+n}, b)]``,
  computed by one backward pass per episode::

      target_{T-1} = c_{T-1} + gamma min_b Q_k(s_T, b)
      target_t     = c_t + gamma min( min_b Q_k(s_{t+1}, b), target_{t+1} )

Terminal and time-limit tuples: a tuple whose ``s_{t+1}`` is terminal (an
episode recorded with ``terminal=True``: dribble's ball loss, receive's
success) has target ``c_t`` (nothing to bootstrap, and no longer return to
take the minimum with); a time-limit end (rotate's every episode) is not
terminal, and its last tuple bootstraps through ``min_b Q_k(s_T, b)``.

Choices where the thesis is silent (research note §5), fixed here once:
sigmoid hidden and output units, initial weights uniform in [-0.5, 0.5];
the network warm-starts from Q_k at each fit with a fresh Rprop state
(``reinit=True`` starts each fit from new random weights); input scaling by
the min and max of each column of P, target scaling by the largest target
(both stored with the network); greedy exploration (``epsilon`` > 0 makes it
epsilon-greedy).

Rprop is **iRprop-** (Igel & Huesken 2000; what ``torch.optim.Rprop``
implements) in numpy float64, with the classic constants eta+ 1.2, eta- 0.5,
Delta_0 0.1, Delta in [1e-6, 50].  numpy, not torch: at these sizes (3-10-10-1
and 8-20-20-1 on up to ~35,000 patterns) it measured faster than
``torch.optim.Rprop`` on one thread (``benchmarks/msl_rprop.py``,
docs/results_seed003_msl.md), and it keeps the learner free of the optional
torch dependency.

A learner is saved as a small ``.npz`` (weights, biases, input scaler,
target scale, metadata as JSON), never pickle.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
from numba import njit

from intertask._npz import read_npz

RULES = ("qbatch", "qlearning")
RPROP = {"eta_plus": 1.2, "eta_minus": 0.5, "delta0": 0.1, "delta_max": 50.0, "delta_min": 1e-6}  # classic constants
HINT_COPIES = 100  # seed 003 §4.5.3: each hint pattern 100 times per action


# ---------------------------------------------------------------- the network
def _sigmoid(z):
    return 0.5 * (1.0 + np.tanh(0.5 * z))  # = 1 / (1 + exp(-z)), without overflow


class MLP:
    """Sigmoid units in two hidden layers and one output: the Q function's approximator (3-10-10-1, 8-20-20-1)."""

    def __init__(self, sizes, rng):
        self.sizes = tuple(int(s) for s in sizes)
        if len(self.sizes) != 4 or self.sizes[-1] != 1:
            raise ValueError(f"the network must be inputs-hidden-hidden-1, got {'-'.join(map(str, self.sizes))}")
        self.weights = [rng.uniform(-0.5, 0.5, (a, b)) for a, b in zip(self.sizes[:-1], self.sizes[1:])]
        self.biases = [rng.uniform(-0.5, 0.5, b) for b in self.sizes[1:]]

    def forward(self, x):
        """Outputs ``(n,)`` for the scaled inputs ``x (n, inputs)``."""
        for W, b in zip(self.weights, self.biases):
            x = _sigmoid(x @ W + b)
        return x[:, 0]


@njit(cache=True)
def _gradients(x, y, W0, b0, W1, b1, W2, b2, g):
    """Gradients of ``mean((out - y)^2) / 2``, pattern by pattern, into the flat ``g`` (W0, b0, W1, b1, W2, b2)."""
    n_in, h1 = W0.shape
    h2 = W1.shape[1]
    g[:] = 0.0
    a1 = np.empty(h1)
    a2 = np.empty(h2)
    d1 = np.empty(h1)
    o_w0, o_b0 = 0, n_in * h1
    o_w1 = o_b0 + h1
    o_b1 = o_w1 + h1 * h2
    o_w2 = o_b1 + h2
    o_b2 = o_w2 + h2
    sse = 0.0
    for p in range(x.shape[0]):
        for j in range(h1):
            z = b0[j]
            for i in range(n_in):
                z += x[p, i] * W0[i, j]
            a1[j] = 1.0 / (1.0 + np.exp(-z))
        z = b2[0]
        for k in range(h2):
            zk = b1[k]
            for j in range(h1):
                zk += a1[j] * W1[j, k]
            a2[k] = 1.0 / (1.0 + np.exp(-zk))
            z += a2[k] * W2[k, 0]
        out = 1.0 / (1.0 + np.exp(-z))
        err = out - y[p]
        sse += err * err
        do = err * out * (1.0 - out)
        g[o_b2] += do
        for j in range(h1):
            d1[j] = 0.0
        for k in range(h2):
            g[o_w2 + k] += a2[k] * do
            d2 = do * W2[k, 0] * a2[k] * (1.0 - a2[k])
            g[o_b1 + k] += d2
            for j in range(h1):
                g[o_w1 + j * h2 + k] += a1[j] * d2
                d1[j] += d2 * W1[j, k]
        for j in range(h1):
            dj = d1[j] * a1[j] * (1.0 - a1[j])
            g[o_b0 + j] += dj
            for i in range(n_in):
                g[o_w0 + i * h1 + j] += x[p, i] * dj
    g /= x.shape[0]
    return sse / x.shape[0]


@njit(cache=True)
def _irprop_minus(x, y, W0, b0, W1, b1, W2, b2, epochs, eta_plus, eta_minus, delta0, delta_max, delta_min):
    n = W0.size + b0.size + W1.size + b1.size + W2.size + b2.size
    g, g_prev, step = np.zeros(n), np.zeros(n), np.full(n, delta0)
    views = (W0.reshape(-1), b0, W1.reshape(-1), b1, W2.reshape(-1), b2)
    mse = 0.0
    for _ in range(epochs):
        mse = _gradients(x, y, W0, b0, W1, b1, W2, b2, g)
        for i in range(n):
            s = g[i] * g_prev[i]
            if s > 0.0:
                step[i] = min(step[i] * eta_plus, delta_max)
            elif s < 0.0:
                step[i] = max(step[i] * eta_minus, delta_min)
                g[i] = 0.0  # iRprop-: after a sign change, no step and no memory of the gradient
            g_prev[i] = g[i]
        o = 0
        for v in views:
            for i in range(v.size):
                if g[o + i] > 0.0:
                    v[i] -= step[o + i]
                elif g[o + i] < 0.0:
                    v[i] += step[o + i]
            o += v.size
    return mse


def irprop_minus(net: MLP, x, y, epochs: int) -> float:
    """Train ``net`` on ``(x, y)`` by full-batch iRprop- for ``epochs`` epochs (in place); the last epoch's MSE."""
    for k in range(3):
        net.weights[k] = np.ascontiguousarray(net.weights[k], dtype=np.float64)
        net.biases[k] = np.ascontiguousarray(net.biases[k], dtype=np.float64)
    W0, W1, W2 = net.weights
    b0, b1, b2 = net.biases
    return float(_irprop_minus(np.ascontiguousarray(x, dtype=np.float64), np.ascontiguousarray(y, dtype=np.float64),
                               W0, b0, W1, b1, W2, b2, int(epochs), RPROP["eta_plus"], RPROP["eta_minus"],
                               RPROP["delta0"], RPROP["delta_max"], RPROP["delta_min"]))


# ---------------------------------------------------------------- the update rules
@njit(cache=True)
def qbatch_targets(costs, min_q_next, episode_ends, terminal, gamma):
    """Eq 3.18 by one backward pass per episode: ``min`` over the n-step returns along each stored trajectory.

    ``costs[t]`` and ``min_q_next[t] = min_b Q_k(s_{t+1}, b)`` for every tuple, episodes stored one after
    another and ending (exclusive) at ``episode_ends``; ``terminal[j]``: episode j ends in a terminal state.
    """
    out = np.empty_like(costs)
    start = 0
    for j in range(episode_ends.size):
        end = episode_ends[j]
        last = end - 1
        out[last] = costs[last] if terminal[j] else costs[last] + gamma * min_q_next[last]
        for t in range(last - 1, start - 1, -1):
            out[t] = costs[t] + gamma * min(min_q_next[t], out[t + 1])
        start = end
    return out


def qlearning_targets(costs, min_q_next, episode_ends, terminal, gamma):
    """Eq 3.14-3.15 with alpha = 1: ``c_t + gamma min_b Q_k(s_{t+1}, b)``; terminal tuples get ``c_t``."""
    out = costs + gamma * min_q_next
    last = episode_ends[terminal] - 1
    out[last] = costs[last]
    return out


# ---------------------------------------------------------------- the learner
class NFQ:
    """An NFQ learner for a task with ``state_dim``, ``action_values``, ``hidden``, ``gamma``, ``hint_states``."""

    kind = "nfq"

    def __init__(self, state_dim, action_values, hidden=(10, 10), gamma=1.0, rule="qbatch", inner_loops=10,
                 epochs=300, hint_states=None, qmin=False, reinit=False, epsilon=0.0, seed=0, skill=""):
        if rule not in RULES:
            raise ValueError(f"unknown update rule {rule!r}; known rules: {', '.join(RULES)}")
        for name, v in (("inner_loops", inner_loops), ("epochs", epochs)):
            if isinstance(v, bool) or not isinstance(v, int) or v < 1:
                raise ValueError(f"{name} must be a whole number >= 1, got {v!r}")
        if not 0.0 < gamma <= 1.0:
            raise ValueError(f"gamma must be in (0, 1], got {gamma!r}")
        if not 0.0 <= epsilon <= 1.0:
            raise ValueError(f"epsilon must be in [0, 1], got {epsilon!r}")
        self.action_values = np.asarray(action_values, dtype=np.float64).reshape(len(action_values), -1)
        self.state_dim = int(state_dim)
        hint = np.zeros((0, self.state_dim)) if hint_states is None else np.asarray(hint_states, dtype=np.float64)
        if hint.ndim != 2 or hint.shape[1] != self.state_dim:
            raise ValueError(f"hint states must have {self.state_dim} values each, got shape {hint.shape}")
        self.hint_states = hint
        self.hidden, self.gamma, self.rule = tuple(int(h) for h in hidden), float(gamma), rule
        self.inner_loops, self.epochs, self.qmin, self.reinit, self.epsilon = inner_loops, epochs, bool(qmin), bool(reinit), float(epsilon)
        self.skill, self.seed = skill, int(seed)
        self.rng = np.random.default_rng(seed)
        self.net = MLP((self.n_inputs, *self.hidden, 1), self.rng)
        self.x_low, self.x_high, self.target_scale = -np.ones(self.n_inputs), np.ones(self.n_inputs), 1.0
        self.experience = []  # every episode gathered so far (the experience set D)
        self.iterations = 0

    @classmethod
    def build(cls, task, seed=0, **options):
        """A fresh learner for ``task`` with the thesis's settings for it (options override them)."""
        settings = dict(hidden=task.hidden, gamma=task.gamma, hint_states=task.hint_states)
        settings.update(options)
        return cls(task.state_dim, task.action_values, seed=seed, skill=task.name, **settings)

    @property
    def n_inputs(self) -> int:
        return self.state_dim + self.action_values.shape[1]

    @property
    def n_actions(self) -> int:
        return self.action_values.shape[0]

    # ---- Q and the policy
    def _inputs(self, states):
        """Network inputs ``(n * n_actions, inputs)``: every state with every action, raw (unscaled)."""
        states = np.asarray(states, dtype=np.float64).reshape(-1, self.state_dim)
        n = states.shape[0]
        return np.hstack([np.repeat(states, self.n_actions, axis=0), np.tile(self.action_values, (n, 1))])

    def _scale(self, raw):
        span = np.where(self.x_high > self.x_low, self.x_high - self.x_low, 1.0)
        return 2.0 * (raw - self.x_low) / span - 1.0

    def q_values(self, states) -> np.ndarray:
        """Q_k(s, a) for every state and action: ``(n, n_actions)``, in cost units."""
        out = self.net.forward(self._scale(self._inputs(states)))
        return out.reshape(-1, self.n_actions) * self.target_scale

    def act(self, state) -> int:
        """argmin_a Q(s, a), ties at random; a random action with probability epsilon."""
        if self.epsilon and self.rng.random() < self.epsilon:
            return int(self.rng.integers(self.n_actions))
        q = self.q_values(state)[0]
        best = np.flatnonzero(q <= q.min() + 1e-12)
        return int(best[0] if best.size == 1 else self.rng.choice(best))

    # ---- Algorithm 3
    def iterate(self, gather) -> list:
        """One outer iteration of Algorithm 3; ``gather(policy)`` returns a batch of episodes (see ``Episode``)."""
        batch = gather(self.act)  # 1. gather a batch with the current Q
        self.experience.extend(batch)  # 2. D <- D + batch: every past tuple is kept
        states = np.concatenate([ep.states[:-1] for ep in self.experience])
        next_states = np.concatenate([ep.states[1:] for ep in self.experience])
        actions = np.concatenate([ep.actions for ep in self.experience])
        costs = np.concatenate([ep.costs for ep in self.experience])
        episode_ends = np.cumsum([len(ep) for ep in self.experience])
        terminal = np.array([ep.terminal for ep in self.experience], dtype=np.bool_)
        x_tuples = np.hstack([states, self.action_values[actions]])
        hint_x = self._inputs(np.repeat(self.hint_states, HINT_COPIES, axis=0))
        for _ in range(self.inner_loops):  # 3. N inner loops
            min_q_next = self.q_values(next_states).min(axis=1)  # with Q_k
            rule = qbatch_targets if self.rule == "qbatch" else qlearning_targets
            targets = rule(costs, min_q_next, episode_ends, terminal, self.gamma)
            if self.qmin:  # Q-min: the pattern set always holds a 0
                targets = targets - targets.min()
            x = np.vstack([x_tuples, hint_x])  # the hint-to-goal patterns: target 0
            y = np.concatenate([targets, np.zeros(len(hint_x))])
            self.x_low, self.x_high = x.min(axis=0), x.max(axis=0)  # "scale pattern values": inputs to [-1, 1]
            self.target_scale = max(float(y.max()), 1e-12)  # "normalize target values": targets to [0, 1]
            if self.reinit:
                self.net = MLP(self.net.sizes, self.rng)
            irprop_minus(self.net, self._scale(x), y / self.target_scale, self.epochs)  # Q_{k+1}
        self.iterations += 1
        return batch

    # ---- files
    def metadata(self) -> dict:
        return {"kind": self.kind, "skill": self.skill, "state_dim": self.state_dim, "hidden": list(self.hidden),
                "gamma": self.gamma, "rule": self.rule, "inner_loops": self.inner_loops, "epochs": self.epochs,
                "qmin": self.qmin, "reinit": self.reinit, "epsilon": self.epsilon, "iterations": self.iterations, "seed": self.seed}

    def save(self, path) -> Path:
        """The network, its input scaler and target scale, and the settings, as an ``.npz`` (no pickle)."""
        path = Path(path)
        arrays = {f"W{k}": W for k, W in enumerate(self.net.weights)} | {f"b{k}": b for k, b in enumerate(self.net.biases)}
        arrays |= {"x_low": self.x_low, "x_high": self.x_high, "target_scale": np.array(self.target_scale),
                   "action_values": self.action_values, "hint_states": self.hint_states,
                   "__metadata__": np.array(json.dumps(self.metadata()))}
        np.savez(path, **arrays)
        return path if path.suffix == ".npz" else path.with_name(path.name + ".npz")

    @classmethod
    def from_file(cls, path, skill: str | None = None) -> "NFQ":
        """A saved learner; ``skill`` refuses a network of another skill in one line."""
        a = read_npz(path, "NFQ network file")
        if "__metadata__" not in a:
            raise ValueError(f"{path} is not an NFQ network file (no metadata)")
        m = json.loads(str(a["__metadata__"][()]))
        if m.get("kind") != cls.kind:
            raise ValueError(f"{path} is not an NFQ network file (kind {m.get('kind')!r})")
        if skill is not None and m["skill"] != skill:
            raise ValueError(f"{path} is a network of the {m['skill']!r} skill, not {skill!r}")
        self = cls(m["state_dim"], a["action_values"], hidden=m["hidden"], gamma=m["gamma"], rule=m["rule"],
                   inner_loops=m["inner_loops"], epochs=m["epochs"], hint_states=a["hint_states"], qmin=m["qmin"],
                   reinit=m["reinit"], epsilon=m["epsilon"], seed=m["seed"], skill=m["skill"])
        n = len(self.net.weights)
        self.net.weights = [a[f"W{k}"] for k in range(n)]
        self.net.biases = [a[f"b{k}"] for k in range(n)]
        self.x_low, self.x_high, self.target_scale = a["x_low"], a["x_high"], float(a["target_scale"])
        self.iterations = m["iterations"]
        return self


def build(task, seed=0, **options) -> NFQ:
    return NFQ.build(task, seed=seed, **options)


def load(path) -> NFQ:
    return NFQ.from_file(path)


def use_qlearning(learner: NFQ, seed=0) -> None:
    """The ``qlearning`` control of the learner registry: train with the Q-learning rule (eq 3.14-3.15)."""
    learner.rule = "qlearning"


def use_qbatch(learner: NFQ, seed=0) -> None:
    """The ``qbatch`` control of the learner registry: train with the Q-Batch rule (eq 3.16-3.18)."""
    learner.rule = "qbatch"
