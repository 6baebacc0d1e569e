"""A population of feed-forward networks as flat arrays: the phenotype that tasks and learners share.

A policy search (NEAT) evaluates a whole generation at once: a task's
compiled loop (SJS: :func:`intertask.envs.sjs.evaluate.evaluate_networks`)
plays every network's episodes inside one compiled call.  The learner
exports its genomes as these arrays (:mod:`intertask.learners.neat`), the
task reads them; neither imports the other, both import this module.  The networks travel as the arrays of
:class:`FeedForwardNetworks`, one layout for any topology -- direct links
only, hidden nodes, whatever structure NEAT grew -- as long as the network is
feed-forward (nodes can be evaluated in an order where every link comes from
an input or an earlier node).

Each network ``p`` has local node ids: the task's inputs ``0 .. n_in - 1``
(the bin counts, times ``input_scale``), its outputs ``n_in .. n_in + n_out
- 1`` (one per action), hidden nodes from ``n_in + n_out`` on.  Its entries
``eval_start[p] .. eval_start[p + 1] - 1`` list the nodes to compute, in
order; entry ``q`` computes node ``eval_node[q]`` as::

    act[q]( bias[q] + response[q] * sum(link_weight[l] * value[link_src[l]]
                                        for l in link_start[q] .. link_start[q + 1] - 1) )

which is neat-python's ``FeedForwardNetwork`` with sum aggregation; the
activations are neat-python's ``identity``, ``sigmoid`` (of 5z), ``tanh``
(of 2.5z) and ``relu`` (codes :data:`ACTIVATIONS`; the compiled kernels
branch on them).  An output with no entry reads 0.  What a task does with
the outputs is the task's business (SJS serves the non-empty bin of the
largest output, ties at random).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numba import njit

# node activations (the functions neat-python gives these names), as the codes compiled kernels branch on
ACT_IDENTITY = 0
ACT_SIGMOID = 1  # 1 / (1 + exp(-5 z)), z clamped to +-12 (i.e. 5z to +-60)
ACT_TANH = 2  # tanh(2.5 z), 2.5z clamped to +-60
ACT_RELU = 3
ACTIVATIONS = {"identity": ACT_IDENTITY, "sigmoid": ACT_SIGMOID, "tanh": ACT_TANH, "relu": ACT_RELU}


@dataclass(frozen=True)
class FeedForwardNetworks:
    """``size`` feed-forward networks with ``n_inputs`` inputs and ``n_outputs`` outputs, flattened."""

    n_inputs: int
    n_outputs: int
    n_nodes: np.ndarray  # (P,) local nodes of each network (inputs + outputs + hidden)
    eval_start: np.ndarray  # (P + 1,) first entry of each network
    eval_node: np.ndarray  # (Q,) the local node an entry computes
    eval_bias: np.ndarray  # (Q,)
    eval_response: np.ndarray  # (Q,)
    eval_activation: np.ndarray  # (Q,) codes of ACTIVATIONS
    link_start: np.ndarray  # (Q + 1,) first incoming link of each entry
    link_src: np.ndarray  # (L,) local source node
    link_weight: np.ndarray  # (L,)

    def __post_init__(self):
        P = self.n_nodes.shape[0]
        Q = self.eval_node.shape[0]
        if self.eval_start.shape != (P + 1,) or self.eval_start[0] != 0 or self.eval_start[-1] != Q or np.any(np.diff(self.eval_start) < 0):
            raise ValueError("eval_start must rise from 0 to the number of entries, one more value than networks")
        if self.link_start.shape != (Q + 1,) or self.link_start[0] != 0 or self.link_start[-1] != self.link_src.shape[0] or np.any(np.diff(self.link_start) < 0):
            raise ValueError("link_start must rise from 0 to the number of links, one more value than entries")
        for name in ("eval_bias", "eval_response", "eval_activation"):
            if getattr(self, name).shape != (Q,):
                raise ValueError(f"{name} must have one value per entry ({Q})")
        if self.link_weight.shape != self.link_src.shape:
            raise ValueError("link_weight must have one value per link")
        if np.any(self.n_nodes < self.n_inputs + self.n_outputs):
            raise ValueError("every network has at least its inputs and outputs as nodes")
        owner = np.repeat(np.arange(P), np.diff(self.eval_start))
        if Q and (np.any(self.eval_node < self.n_inputs) or np.any(self.eval_node >= self.n_nodes[owner])):
            raise ValueError("an entry computes an input node or a node outside its network")
        link_owner = np.repeat(owner, np.diff(self.link_start))
        if self.link_src.size and (np.any(self.link_src < 0) or np.any(self.link_src >= self.n_nodes[link_owner])):
            raise ValueError("a link comes from a node outside its network")
        if np.any((self.eval_activation < 0) | (self.eval_activation >= len(ACTIVATIONS))):
            raise ValueError(f"activation codes are 0..{len(ACTIVATIONS) - 1} ({', '.join(ACTIVATIONS)})")

    @property
    def size(self) -> int:
        return int(self.n_nodes.shape[0])

    @classmethod
    def from_linear(cls, weights, biases=None, activation: str = "identity") -> FeedForwardNetworks:
        """Networks of direct input -> output links only: ``outputs = act(biases + weights @ inputs)``.

        ``weights`` is ``(P, n_out, n_in)`` (or one ``(n_out, n_in)``
        matrix); ``biases`` ``(P, n_out)``, zero by default.  This is also the
        shape of a minimal NEAT genome, before any hidden node is grown.
        """
        w = np.asarray(weights, np.float64)
        if w.ndim == 2:
            w = w[None]
        if w.ndim != 3:
            raise ValueError(f"weights must be (networks, outputs, inputs), got shape {w.shape}")
        P, n_out, n_in = w.shape
        b = np.zeros((P, n_out)) if biases is None else np.asarray(biases, np.float64).reshape(P, n_out)
        if activation not in ACTIVATIONS:
            raise ValueError(f"unknown activation {activation!r}; choose one of: {', '.join(ACTIVATIONS)}")
        Q = P * n_out
        return cls(
            n_inputs=n_in,
            n_outputs=n_out,
            n_nodes=np.full(P, n_in + n_out, np.int64),
            eval_start=np.arange(0, Q + 1, n_out, dtype=np.int64),
            eval_node=np.tile(np.arange(n_in, n_in + n_out, dtype=np.int64), P),
            eval_bias=b.reshape(Q).copy(),
            eval_response=np.ones(Q),
            eval_activation=np.full(Q, ACTIVATIONS[activation], np.int64),
            link_start=np.arange(0, Q * n_in + 1, n_in, dtype=np.int64),
            link_src=np.tile(np.arange(n_in, dtype=np.int64), Q),
            link_weight=w.reshape(Q * n_in).copy(),
        )

    @classmethod
    def from_entries(cls, n_inputs: int, n_outputs: int, networks) -> FeedForwardNetworks:
        """Networks from per-network lists of entries, in evaluation order.

        ``networks[p]`` is ``(n_nodes, entries)``; each entry is ``(node,
        bias, response, activation_name, [(source_node, weight), ...])``
        with local node ids as in the module docstring.  This is what a
        genome's phenotype is: the learner orders its nodes, the arrays carry
        them.
        """
        n_nodes, eval_start, eval_node, bias, response, act, link_start, link_src, link_weight = [], [0], [], [], [], [], [0], [], []
        for count, entries in networks:
            n_nodes.append(int(count))
            for node, b, r, a, links in entries:
                if a not in ACTIVATIONS:
                    raise ValueError(f"unknown activation {a!r}; choose one of: {', '.join(ACTIVATIONS)}")
                eval_node.append(int(node))
                bias.append(float(b))
                response.append(float(r))
                act.append(ACTIVATIONS[a])
                for src, w in links:
                    link_src.append(int(src))
                    link_weight.append(float(w))
                link_start.append(len(link_src))
            eval_start.append(len(eval_node))
        return cls(
            n_inputs=int(n_inputs),
            n_outputs=int(n_outputs),
            n_nodes=np.asarray(n_nodes, np.int64),
            eval_start=np.asarray(eval_start, np.int64),
            eval_node=np.asarray(eval_node, np.int64),
            eval_bias=np.asarray(bias, np.float64),
            eval_response=np.asarray(response, np.float64),
            eval_activation=np.asarray(act, np.int64),
            link_start=np.asarray(link_start, np.int64),
            link_src=np.asarray(link_src, np.int64),
            link_weight=np.asarray(link_weight, np.float64),
        )

    def take(self, indices) -> FeedForwardNetworks:
        """The networks ``indices`` (in that order) as a population of their own (e.g. a generation's champion)."""
        idx = np.atleast_1d(np.asarray(indices, np.int64))
        if idx.size == 0 or np.any((idx < 0) | (idx >= self.size)):
            raise ValueError(f"network indices must be in 0..{self.size - 1}, got {idx.tolist()}")
        entries = [np.arange(self.eval_start[p], self.eval_start[p + 1]) for p in idx]
        q = np.concatenate(entries)
        links = np.concatenate([np.arange(self.link_start[e], self.link_start[e + 1]) for e in q]) if q.size else np.zeros(0, np.int64)
        per_entry_links = self.link_start[q + 1] - self.link_start[q]
        return FeedForwardNetworks(
            n_inputs=self.n_inputs,
            n_outputs=self.n_outputs,
            n_nodes=self.n_nodes[idx].copy(),
            eval_start=np.concatenate([[0], np.cumsum([e.size for e in entries])]).astype(np.int64),
            eval_node=self.eval_node[q].copy(),
            eval_bias=self.eval_bias[q].copy(),
            eval_response=self.eval_response[q].copy(),
            eval_activation=self.eval_activation[q].copy(),
            link_start=np.concatenate([[0], np.cumsum(per_entry_links)]).astype(np.int64),
            link_src=self.link_src[links].astype(np.int64),
            link_weight=self.link_weight[links].astype(np.float64),
        )

    def activate(self, p: int, inputs) -> np.ndarray:
        """Network ``p``'s outputs for one input vector, in plain numpy (a reference for tests, not a fast path)."""
        values = np.zeros(int(self.n_nodes[p]))
        values[: self.n_inputs] = np.asarray(inputs, np.float64)
        for q in range(self.eval_start[p], self.eval_start[p + 1]):
            s = sum(self.link_weight[link] * values[self.link_src[link]] for link in range(self.link_start[q], self.link_start[q + 1]))
            z = self.eval_bias[q] + self.eval_response[q] * s
            code = self.eval_activation[q]
            if code == ACT_SIGMOID:
                z = 1.0 / (1.0 + np.exp(-5.0 * max(-12.0, min(12.0, z))))
            elif code == ACT_TANH:
                z = np.tanh(2.5 * max(-24.0, min(24.0, z)))
            elif code == ACT_RELU:
                z = max(0.0, z)
            values[self.eval_node[q]] = z
        return values[self.n_inputs : self.n_inputs + self.n_outputs].copy()


# ---- the compiled evaluator every task's loop calls -------------------------
# One evaluator for every task (SJS's episode loop, Keepaway's population loop):
# compiled inline into the caller, so a decision costs a few hundred flops and
# no Python.  :meth:`FeedForwardNetworks.activate` is its plain-numpy reference.


@njit(cache=True, inline="always")
def activate(code, z):
    """Node activation ``code`` (:data:`ACTIVATIONS`) of ``z``, as neat-python computes it."""
    if code == ACT_SIGMOID:
        z = max(-12.0, min(12.0, z))
        return 1.0 / (1.0 + math.exp(-5.0 * z))
    if code == ACT_TANH:
        z = max(-24.0, min(24.0, z))
        return math.tanh(2.5 * z)
    if code == ACT_RELU:
        return max(0.0, z)
    return z


@njit(cache=True, inline="always")
def network_outputs(p, inputs, input_scale, n_outputs, eval_start, eval_node, eval_bias, eval_response, eval_activation, link_start, link_src, link_weight, values, outputs):
    """Evaluate feed-forward network ``p`` of a flattened population on ``inputs * input_scale``.

    Node ids are local to the network: inputs ``0 .. n_in - 1``, outputs
    ``n_in .. n_in + n_out - 1``, hidden nodes after.  Nodes are evaluated in
    the order of their entries ``eval_start[p] .. eval_start[p + 1] - 1``:
    ``value = act(bias + response * sum(weight * value[src]))``, as
    neat-python's ``FeedForwardNetwork`` does; a node without an entry is 0.
    ``values`` is scratch of at least the network's node count; the outputs
    are written to ``outputs[:n_outputs]``.
    """
    n_in = inputs.shape[0]
    values[:] = 0.0
    for i in range(n_in):
        values[i] = inputs[i] * input_scale
    for q in range(eval_start[p], eval_start[p + 1]):
        s = 0.0
        for link in range(link_start[q], link_start[q + 1]):
            s += link_weight[link] * values[link_src[link]]
        values[eval_node[q]] = activate(eval_activation[q], eval_bias[q] + eval_response[q] * s)
    for o in range(n_outputs):
        outputs[o] = values[n_in + o]
