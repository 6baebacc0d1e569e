"""Parameterized-action DDPG (Hausknecht & Stone 2016), as seed 004 trains its HFO striker.

One module with the loop in view (CleanRL's style).  The learner acts in a
parameterized action space: ``K`` discrete actions (HFO: Dash, Turn, Tackle,
Kick), each with continuous parameters, all ``P`` parameters in one vector.

Networks (seed 004 §3.4)::

    actor   mu(s)    = [scores (K) | parameters (P)]     s -> 1024-512-256-128 -> two linear heads
    critic  Q(s, a)  over a = all K + P actor outputs    [s, a] -> 1024-512-256-128 -> 1

with leaky ReLU (slope 0.01) after every hidden layer.  The action taken is
``argmax`` of the scores (Tackle masked, as dqn-hfo does) with that action's
slice of the parameters; the *whole* 10-vector is what the critic and the
replay memory see.

Update (one minibatch of N transitions (s, a, r, G, s', done))::

    y        = beta * G + (1 - beta) * (r + gamma * (1 - done) * Q'(s', mu'(s')))      on/off-policy mix
    L_critic = 1/2 mean_N (Q(s, a) - y)^2
    g        = dQ(s, mu(s)) / d mu(s)        (the actor ascends sum_N Q, dqn-hfo's top diff of -1 per sample)
    g_p     <- g_p * (p_max - p) / (p_max - p_min)   if g_p > 0 (it would raise p)
               g_p * (p - p_min) / (p_max - p_min)   otherwise                        inverting gradients
    actor  <- actor  + Adam(1e-5; g back-propagated),   critic <- critic - Adam(1e-3; grad L_critic)
    targets <- tau * online + (1 - tau) * targets       (tau = 0.001, after every update)

``G`` is the on-policy Monte-Carlo return, labelled backwards when an episode
ends (G_T = r_T, G_t = r_t + gamma G_{t+1}) and stored with each transition.
A time-limit end is terminal (no bootstrap), as in the authors' code.

Where the paper is silent the values are dqn-hfo's (HEAD c7b0a73 and the
first author's fork, research notes ``seed_004_hfo_pddpg.md`` §2), each named
in :class:`PDDPGConfig` with its source.  The network library is PyTorch
(the ``deep`` extra): a well-kept autograd is worth more here than a
hand-written one.  ``torch.set_num_threads(1)``: two BLAS threads were slower
than one on the 2-core machines this project runs on.

Saved as one ``.npz`` of plain arrays (weights, targets, Adam state, replay
memory, counters; the config as JSON), never pickle, so that a curriculum can
carry the replay memory from phase to phase and a killed run can resume.
"""

from __future__ import annotations

import copy
import dataclasses
import json
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from intertask._npz import json_entry, read_npz

FORMAT = "intertask-pddpg-1"


@dataclass(frozen=True)
class PDDPGConfig:
    """P-DDPG's settings; every value is the paper's or names its source."""

    hidden: tuple[int, ...] = (1024, 512, 256, 128)  # seed 004 §3.4
    leaky_slope: float = 0.01  # seed 004 §3.4
    actor_lr: float = 1e-5  # seed 004 §3.4
    critic_lr: float = 1e-3  # seed 004 §3.4
    beta: float = 0.2  # seed 004 §3.4: "20% on-policy updates"
    tau: float = 0.001  # seed 004 §3.4
    gamma: float = 0.99  # seed 004 §3.4
    epsilon_start: float = 1.0  # seed 004 §3.4: "at initialization ... all actions at random"
    epsilon_end: float = 0.1  # seed 004 §3.4: "... to 10%"
    epsilon_actions: int = 10_000  # seed 004 §3.4: "over the first 10,000 actions" (agent actions; reset only by restart_phase)
    batch_size: int = 32  # dqn-hfo kMinibatchSize
    replay_capacity: int = 500_000  # dqn-hfo memory size, FIFO
    learning_starts: int = 1_000  # dqn-hfo HEAD memory_threshold
    # dqn-hfo HEAD: 0.1 updates per episode step, run after each episode.  dqn-hfo floors each episode's
    # share (an episode under 10 steps earns none); we carry the fraction over, so once learning has
    # started (learning_starts) updates come at exactly one per 10 steps.
    update_ratio: float = 0.1
    adam_beta1: float = 0.95  # dqn-hfo solver momentum
    adam_beta2: float = 0.999  # dqn-hfo solver momentum2
    adam_eps: float = 1e-8  # Caffe's delta
    grad_clip: float = 10.0  # dqn-hfo clip_gradients: global L2 norm per net
    init_std: float = 0.01  # dqn-hfo: Gaussian weights, std 0.01 (biases 0, Caffe's default)
    mask_tackle: bool = True  # dqn-hfo GetAction: Tackle's score set to -99999

    def to_dict(self) -> dict:
        d = dataclasses.asdict(self)
        d["hidden"] = list(self.hidden)
        return d

    @classmethod
    def from_dict(cls, d: dict) -> PDDPGConfig:
        unknown = set(d) - {f.name for f in dataclasses.fields(cls)}
        if unknown:
            raise ValueError(f"unknown P-DDPG options {sorted(unknown)}; known: {', '.join(f.name for f in dataclasses.fields(cls))}")
        d = dict(d)
        if "hidden" in d:
            d["hidden"] = tuple(int(h) for h in d["hidden"])
        return cls(**d)


# HFO's actor outputs and their bounds for inverting gradients (dqn-hfo): scores [-1, 1], powers [0, 100], directions [-180, 180]
HFO_ACTIONS = ("Dash", "Turn", "Tackle", "Kick")
HFO_OUTPUT_LOW = np.array([-1, -1, -1, -1, 0, -180, -180, -180, 0, -180], np.float32)
HFO_OUTPUT_HIGH = np.array([1, 1, 1, 1, 100, 180, 180, 180, 100, 180], np.float32)
# dqn-hfo GetRandomActorOutput: scores U(-1, 1), dash power U(-100, 100) (wider than its gradient bound), angles, kick power U(0, 100)
HFO_RANDOM_LOW = np.array([-1, -1, -1, -1, -100, -180, -180, -180, 0, -180], np.float32)
HFO_RANDOM_HIGH = HFO_OUTPUT_HIGH
HFO_TACKLE = 2


def _torch():
    try:
        import torch
    except ImportError:  # the 'deep' extra
        raise ImportError("P-DDPG needs PyTorch: pip install 'intertask[deep]'") from None
    torch.set_num_threads(1)
    return torch


def _mlp(torch, n_in: int, hidden, n_out: int, slope: float, std: float):
    nn = torch.nn
    layers, n = [], n_in
    for h in hidden:
        layers += [nn.Linear(n, h), nn.LeakyReLU(slope)]
        n = h
    layers.append(nn.Linear(n, n_out))
    net = nn.Sequential(*layers)
    for m in net:
        if isinstance(m, nn.Linear):
            nn.init.normal_(m.weight, 0.0, std)
            nn.init.zeros_(m.bias)
    return net


def _adam(torch, net, lr: float, cfg: PDDPGConfig):
    """Adam with dqn-hfo's momenta, fused where this torch has a fused CPU step (2.4 and later).

    The fused step is the same update as torch's per-tensor loop, to float rounding
    (``tests/test_hfo.py`` holds them side by side); with the one-pass soft update it took a
    full-size update from 19.7 to 15.7 ms on the loaded 2-core machine
    (``benchmarks/pddpg_update.py --reference``).  torch 2.2-2.3 refuse a fused CPU Adam when
    it is built, which the fallback catches; later ones have the kernel.
    """
    kw = {"lr": lr, "betas": (cfg.adam_beta1, cfg.adam_beta2), "eps": cfg.adam_eps}
    try:
        return torch.optim.Adam(net.parameters(), fused=True, **kw)
    except (RuntimeError, TypeError):  # a torch without the fused CPU kernel
        return torch.optim.Adam(net.parameters(), **kw)


def invert_gradients(grad, value, low, high):
    """Inverting gradients (Hausknecht & Stone 2016, eq. 4) on ascent directions ``grad`` of outputs ``value``.

    ``grad`` > 0 (raise p) is scaled by (high - p) / (high - low), otherwise by (p - low) / (high - low):
    the step shrinks as p nears a bound and points back once p is past it.  Works on torch tensors.
    """
    width = high - low
    up = grad > 0
    return grad * ((high - value) / width * up + (value - low) / width * (~up))


class ReplayMemory:
    """FIFO replay of (s, a, r, G, s', done), plain numpy arrays (so that it can be saved and carried)."""

    def __init__(self, capacity: int, n_features: int, n_outputs: int):
        self.capacity = int(capacity)
        self.s = np.zeros((capacity, n_features), np.float32)
        self.a = np.zeros((capacity, n_outputs), np.float32)
        self.r = np.zeros(capacity, np.float32)
        self.G = np.zeros(capacity, np.float32)
        self.s2 = np.zeros((capacity, n_features), np.float32)
        self.done = np.zeros(capacity, np.bool_)
        self.size = 0
        self.head = 0  # the next slot to write

    def add_episode(self, s, a, r, s2, done, gamma: float) -> None:
        """Store one finished episode, each transition labelled with its Monte-Carlo return."""
        G = np.zeros(len(r), np.float32)
        g = 0.0
        for t in range(len(r) - 1, -1, -1):
            g = r[t] + gamma * g
            G[t] = g
        for t in range(len(r)):
            i = self.head
            self.s[i], self.a[i], self.r[i], self.G[i], self.s2[i], self.done[i] = s[t], a[t], r[t], G[t], s2[t], done[t]
            self.head = (i + 1) % self.capacity
            self.size = min(self.size + 1, self.capacity)

    def sample(self, rng: np.random.Generator, n: int):
        idx = rng.integers(0, self.size, n)
        return self.s[idx], self.a[idx], self.r[idx], self.G[idx], self.s2[idx], self.done[idx]

    def arrays(self) -> dict:
        """The filled part, oldest first."""
        order = np.arange(self.size) if self.size < self.capacity else (np.arange(self.capacity) + self.head) % self.capacity
        return {"s": self.s[order], "a": self.a[order], "r": self.r[order], "G": self.G[order], "s2": self.s2[order], "done": self.done[order]}

    def load_arrays(self, d: dict, head: int | None = None) -> None:
        """Refill from :meth:`arrays` (oldest first; the newest ``capacity`` when there are more).

        ``head``: the saving memory's next slot.  A full memory of this capacity goes back into the slots it
        came from, so that a sampled index names the transition it named before the save (a resumed run then
        samples as the unbroken one); otherwise the transitions fill the first slots, oldest first."""
        n = min(len(d["r"]), self.capacity)
        slots = np.arange(n)
        if head is not None and n == len(d["r"]) == self.capacity:
            slots = (slots + int(head)) % self.capacity
        for k in ("s", "a", "r", "G", "s2", "done"):
            getattr(self, k)[slots] = d[k][len(d[k]) - n:]
        self.size = n
        self.head = int(head) % self.capacity if head is not None and n == self.capacity == len(d["r"]) else n % self.capacity


class PDDPG:
    """A P-DDPG learner for a task with ``n_features`` inputs and HFO's 4 actions / 6 parameters."""

    family = "pddpg"

    def __init__(self, n_features: int, seed: int = 0, config: PDDPGConfig | None = None, task_options: dict | None = None):
        torch = _torch()
        self.torch = torch
        self.config = cfg = config or PDDPGConfig()
        if isinstance(n_features, bool) or not isinstance(n_features, (int, np.integer)) or n_features < 1:
            raise ValueError(f"n_features must be a positive integer, got {n_features!r}")
        self.n_features = int(n_features)
        self.n_actions = len(HFO_ACTIONS)
        self.n_outputs = len(HFO_OUTPUT_LOW)
        self.seed = int(seed)
        self.task_options = dict(task_options or {})
        torch.manual_seed(self.seed)
        self.rng = np.random.default_rng(self.seed)
        self.actor = _mlp(torch, self.n_features, cfg.hidden, self.n_outputs, cfg.leaky_slope, cfg.init_std)
        self.critic = _mlp(torch, self.n_features + self.n_outputs, cfg.hidden, 1, cfg.leaky_slope, cfg.init_std)
        self.actor_target = _mlp(torch, self.n_features, cfg.hidden, self.n_outputs, cfg.leaky_slope, cfg.init_std)
        self.critic_target = _mlp(torch, self.n_features + self.n_outputs, cfg.hidden, 1, cfg.leaky_slope, cfg.init_std)
        self.actor_target.load_state_dict(self.actor.state_dict())
        self.critic_target.load_state_dict(self.critic.state_dict())
        self.actor_opt = _adam(torch, self.actor, cfg.actor_lr, cfg)
        self.critic_opt = _adam(torch, self.critic, cfg.critic_lr, cfg)
        self.low = torch.tensor(HFO_OUTPUT_LOW)
        self.high = torch.tensor(HFO_OUTPUT_HIGH)
        self.replay = ReplayMemory(cfg.replay_capacity, self.n_features, self.n_outputs)
        self.n_steps = 0  # agent actions taken while exploring (seed 004's "iterations")
        self.n_updates = 0  # minibatch updates (dqn-hfo's "iterations")
        self.update_credit = 0.0  # fractional updates owed (update_ratio x steps)
        self.saved_extra = None  # what save(extra=...) stored, for a learner read back by from_file

    # ---- acting ------------------------------------------------------------------------
    @property
    def epsilon(self) -> float:
        c = self.config
        frac = min(1.0, self.n_steps / c.epsilon_actions) if c.epsilon_actions > 0 else 1.0
        return c.epsilon_start + frac * (c.epsilon_end - c.epsilon_start)

    def actor_outputs(self, obs) -> np.ndarray:
        """mu(s) for a batch of observations (N, F) -> (N, 10)."""
        with self.torch.no_grad():
            return self.actor(self.torch.as_tensor(np.asarray(obs, np.float32))).numpy()

    def choose(self, outputs: np.ndarray) -> np.ndarray:
        """The action of each row of actor outputs: argmax of the scores, Tackle masked."""
        scores = outputs[:, : self.n_actions].copy()
        if self.config.mask_tackle:
            scores[:, HFO_TACKLE] = -99999.0
        return scores.argmax(axis=1)

    def act(self, obs, explore: bool = True):
        """``(kinds (N,), parameters (N, 6), outputs (N, 10))`` for observations (N, F); counts exploring steps."""
        obs = np.atleast_2d(obs)
        out = self.actor_outputs(obs)
        if explore:
            eps = self.epsilon
            rand = self.rng.random(len(obs)) < eps
            if rand.any():
                out[rand] = self.rng.uniform(HFO_RANDOM_LOW, HFO_RANDOM_HIGH, (int(rand.sum()), self.n_outputs)).astype(np.float32)
            self.n_steps += len(obs)
        return self.choose(out), out[:, self.n_actions:].astype(np.float64), out

    def restart_phase(self) -> None:
        """The 2020 dqn-hfo re-run's phase change: keep weights and replay; targets re-cloned, Adam and epsilon anew.

        The first author's re-run loads the actor and critic weights and the replay memory into a fresh
        solver at every phase (research notes ``seed_004_hfo_pddpg.md`` §3.1), so its targets start as
        copies of the online networks, its Adam moments at zero and its exploration at epsilon 1.0.
        ``n_updates`` and the fractional update credit go on: they count, they do not steer.
        """
        torch, cfg = self.torch, self.config
        self.actor_target.load_state_dict(self.actor.state_dict())
        self.critic_target.load_state_dict(self.critic.state_dict())
        self.actor_opt = _adam(torch, self.actor, cfg.actor_lr, cfg)
        self.critic_opt = _adam(torch, self.critic, cfg.critic_lr, cfg)
        self.n_steps = 0

    # ---- learning ----------------------------------------------------------------------
    def end_episode(self, s, a, r, s2, done) -> int:
        """Store a finished episode and run the updates it earns (update_ratio x its steps); returns how many ran."""
        self.replay.add_episode(s, a, r, s2, done, self.config.gamma)
        self.update_credit += self.config.update_ratio * len(r)
        n = int(math.floor(self.update_credit))
        self.update_credit -= n
        if self.replay.size < self.config.learning_starts:
            return 0
        for _ in range(n):
            self.update()
        return n

    def update(self) -> dict:
        """One minibatch update of critic, actor and targets (the module docstring's equations)."""
        torch, cfg = self.torch, self.config
        s, a, r, G, s2, done = (torch.as_tensor(x) for x in self.replay.sample(self.rng, cfg.batch_size))
        # critic: the on/off-policy mixed target
        with torch.no_grad():
            q_next = self.critic_target(torch.cat([s2, self.actor_target(s2)], 1)).squeeze(1)
            y = cfg.beta * G + (1.0 - cfg.beta) * (r + cfg.gamma * (~done).float() * q_next)
        q = self.critic(torch.cat([s, a], 1)).squeeze(1)
        critic_loss = 0.5 * ((q - y) ** 2).mean()
        self.critic_opt.zero_grad()
        critic_loss.backward()
        torch.nn.utils.clip_grad_norm_(self.critic.parameters(), cfg.grad_clip, foreach=True)
        self.critic_opt.step()
        # actor: dQ/d(outputs), bounded by inverting gradients, back-propagated into the actor
        out = self.actor(s)
        out_d = out.detach().requires_grad_(True)
        q_pi = self.critic(torch.cat([s, out_d], 1)).sum()
        (dq,) = torch.autograd.grad(q_pi, out_d)
        dq = invert_gradients(dq, out_d.detach(), self.low, self.high)
        self.actor_opt.zero_grad()
        out.backward(-dq)  # ascend Q
        torch.nn.utils.clip_grad_norm_(self.actor.parameters(), cfg.grad_clip, foreach=True)
        self.actor_opt.step()
        # soft target updates: target <- target + tau (online - target), one pass over all tensors
        with torch.no_grad():
            for net, tgt in ((self.actor, self.actor_target), (self.critic, self.critic_target)):
                torch._foreach_lerp_(list(tgt.parameters()), list(net.parameters()), cfg.tau)
        self.n_updates += 1
        return {"critic_loss": float(critic_loss.detach()), "q": float(q.detach().mean())}

    # ---- saving ------------------------------------------------------------------------
    def _nets(self):
        return {"actor": self.actor, "critic": self.critic, "actor_target": self.actor_target, "critic_target": self.critic_target}

    def save(self, path, replay: bool = True, extra: dict | None = None) -> Path:
        """Write one .npz: weights, targets, Adam state, counters, the RNG and (by default) the replay memory.

        ``extra`` (JSON) is stored beside them and comes back as ``saved_extra`` from :meth:`from_file`:
        a trainer's state written in the same file can never disagree with the learner's.
        """
        path = Path(path)
        arrays = {}
        for name, net in self._nets().items():
            for k, v in net.state_dict().items():
                arrays[f"{name}/{k}"] = v.numpy()
        for name, opt in (("actor_opt", self.actor_opt), ("critic_opt", self.critic_opt)):
            for i, st in opt.state_dict()["state"].items():
                for k, v in st.items():
                    arrays[f"{name}/{i}/{k}"] = v.numpy() if hasattr(v, "numpy") else np.asarray(v)
        if replay:
            for k, v in self.replay.arrays().items():
                arrays[f"replay/{k}"] = v
        meta = {
            "format": FORMAT, "family": self.family, "n_features": self.n_features, "seed": self.seed, "config": self.config.to_dict(),
            "task_options": self.task_options, "n_steps": self.n_steps, "n_updates": self.n_updates, "update_credit": self.update_credit,
            "rng": self.rng.bit_generator.state, "torch_rng": None, "has_replay": bool(replay), "replay_head": int(self.replay.head), "extra": extra,
        }
        arrays["torch_rng"] = self.torch.get_rng_state().numpy()
        arrays["meta"] = np.array(json.dumps(meta))
        path.parent.mkdir(parents=True, exist_ok=True)
        tmp = path.with_name(path.name + ".tmp.npz")
        np.savez(tmp, **arrays)
        tmp.replace(path)
        return path

    @classmethod
    def from_file(cls, path, n_features: int | None = None) -> PDDPG:
        """A learner saved by :meth:`save`; ``n_features`` (when given) must match the saved one."""
        arrays = read_npz(path, "P-DDPG learner file")
        meta = json_entry(arrays, "meta", path, "P-DDPG learner file")
        if meta.get("format") != FORMAT:
            raise ValueError(f"{path} is not a P-DDPG learner file (format {meta.get('format')!r}, expected {FORMAT!r})")
        if n_features is not None and int(n_features) != meta["n_features"]:
            raise ValueError(f"{path} holds a learner of {meta['n_features']} features; this task has {n_features}")
        self = cls(meta["n_features"], seed=meta["seed"], config=PDDPGConfig.from_dict(meta["config"]), task_options=meta.get("task_options"))
        torch = self.torch
        for name, net in self._nets().items():
            sd = {k: torch.as_tensor(arrays[f"{name}/{k}"]) for k in net.state_dict()}
            net.load_state_dict(sd)
        for name, opt in (("actor_opt", self.actor_opt), ("critic_opt", self.critic_opt)):
            sd = opt.state_dict()
            state = {}
            prefix = f"{name}/"
            for key in arrays:
                if key.startswith(prefix):
                    i, k = key[len(prefix):].split("/", 1)
                    state.setdefault(int(i), {})[k] = torch.as_tensor(arrays[key])
            sd["state"] = state
            opt.load_state_dict(sd)
        if meta.get("has_replay"):
            self.replay.load_arrays({k: arrays[f"replay/{k}"] for k in ("s", "a", "r", "G", "s2", "done")}, head=meta.get("replay_head"))
        self.n_steps, self.n_updates, self.update_credit = meta["n_steps"], meta["n_updates"], meta["update_credit"]
        self.rng.bit_generator.state = meta["rng"]
        torch.set_rng_state(torch.as_tensor(arrays["torch_rng"]))
        self.saved_extra = meta.get("extra")
        return self


def saved_extra(path) -> dict | None:
    """The ``extra`` a learner file was saved with (None if none), read without loading its arrays."""
    return json_entry(read_npz(path, "P-DDPG learner file", keys=("meta",)), "meta", path, "P-DDPG learner file").get("extra")


# ---- the learner registry's entry points ----------------------------------------------------
def build(task, seed: int = 0, **options) -> PDDPG:
    """A fresh P-DDPG learner for a task with ``n_features``; options are :class:`PDDPGConfig` fields."""
    return PDDPG(task.n_features, seed=seed, config=PDDPGConfig.from_dict(options), task_options=getattr(task, "options", None))


def load(path) -> PDDPG:
    return PDDPG.from_file(path)


def rho_carry(source: PDDPG, target: PDDPG, mapping=None, replay: bool = True) -> dict:
    """Seed 004's transfer between phases: the target continues the source (weights, targets, Adam, counters, replay)."""
    if source.n_features != target.n_features:
        raise ValueError(f"cannot carry a P-DDPG learner of {source.n_features} features into a task of {target.n_features}")
    for name, net in target._nets().items():
        net.load_state_dict(source._nets()[name].state_dict())
    # deep copies: load_state_dict would otherwise share the source's Adam moments with the target
    target.actor_opt.load_state_dict(copy.deepcopy(source.actor_opt.state_dict()))
    target.critic_opt.load_state_dict(copy.deepcopy(source.critic_opt.state_dict()))
    if replay:
        target.replay.load_arrays(source.replay.arrays(), head=source.replay.head)
    target.n_steps, target.n_updates, target.update_credit = source.n_steps, source.n_updates, source.update_credit
    return {"carried": ["weights", "targets", "adam"] + (["replay"] if replay else []), "replay_size": int(target.replay.size)}
