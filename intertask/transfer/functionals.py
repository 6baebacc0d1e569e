"""Transfer functionals rho: a trained source learner -> an initial target learner.

As seed 000 (Taylor, Stone & Liu's behaviour transfer for value functions)
describes them, for each function approximator:

**CMAC** (:func:`rho_linear`).  "The weights corresponding to the tiles that
are activated for the 'pass to teammate 2' action are copied into the
weights for the tiles that are activated to evaluate the 'pass to teammate 3'
action ... weights for tiles activated by the six new 4 vs. 3 state variables
are initialized to values of weights activated by similar 3 vs. 2 state
variables ... As a final step, any weights which have not been initialized
are set to the average value of all initialized weights."  So target weight
``(v, j, t, a)`` takes the value of source weight ``(chi_X(v), j, t', chi_A(a))``
where ``t'`` is the source tile of tiling ``j`` that contains the centre of
target tile ``t`` (the same tile when the two variables have the same width;
3v2 and 4v3 give some variables different benchmark widths).  A weight is
*initialized* when its source weight was ever trained (non-zero; the source
starts from zeros) -- the paper's reason for the final step is that "the 3 vs.
2 training was not exhaustive and therefore some weights which may be utilized
in 4 vs. 3 would otherwise remain uninitialized".  Target weights without a
source (unmapped variables or actions, untrained source tiles) get the mean of
the initialized ones.

**RBF**: "we thus copy weights from actions and states ... analogous to rho_CMAC";
the RBF weights are addressed exactly like the CMAC's, so the same function
serves.

**Neural network** (:func:`rho_neural`), read closely: "The 13-20-4 network is
augmented by adding 6 inputs, 10 hidden nodes, and 1 output node.  The weights
connecting inputs 1-13 to hidden nodes 1-20 are copied over from the 13-20-4
network.  Likewise, the weights from hidden nodes 1-20 to outputs 1-4 are
copied over.  The new weights between the input and hidden layers ... are set
to the average learned weight from the input to hidden layer.  Similarly, the
new weights between the hidden and output layers are set to the average
learned weights from the hidden to output layer" and "Because rho_NN copies
the average into the weights from the input to hidden layer, it is in some
sense simpler than rho_CMAC, which initializes the weights for the new state
variables to similar old state variables."  Our reading:

* inputs 1-13 are the 3v2 variables, which the 4v3 state contains under the
  same names (the two states order them differently, so we match by name, not
  by position); the 6 new inputs (K4's and T3's variables) do *not* borrow from
  similar variables -- that is what makes rho_NN "simpler";
* hidden nodes 1-20 keep their weights from the copied inputs and their bias;
  hidden nodes 21-30 are new: all their incoming weights are new weights;
* outputs 1-4 (hold, pass K2, pass K3 and the extra, never-legal output of the
  13-20-4 reading in :mod:`intertask.learners.neural`) keep their weights from
  hidden nodes 1-20; the new output (pass K4) and all weights from the new
  hidden nodes are new weights;
* every new input->hidden weight is the mean of the trained source's W1, every
  new hidden->output weight the mean of its W2; biases of new nodes are the
  mean of the source's biases of that layer ("every weight in the 19-30-5
  network is set to an initial value based on the trained 13-20-4 network").

``mode="mapping"`` instead copies every target input / output from its
chi_X / chi_A source (as rho_CMAC does), for experiments beyond the paper.

**Controls** (seed 000: "we initialized CMAC weights uniformly to 1.0 in one
set of experiments and then to random numbers from 0.0-0.5 in a second"):
:func:`init_constant` and :func:`init_random`.

In every case the source knowledge of one keeper initialises every target
keeper ("we do so under the hypothesis that the policy of a single keeper
represents all of the keepers' learned knowledge"; ``source_agent``, 0 by
default).  Chains (3v2 -> 4v3 -> 5v4) apply the same functions twice.
"""

from __future__ import annotations

import numpy as np

from intertask.learners.linear_sarsa import LinearLearner
from intertask.learners.neural import NeuralSarsa
from intertask.rng import world_seeds
from intertask.transfer.mapping import InterTaskMapping


def _check_pair(source, target, mapping: InterTaskMapping):
    mapping.check_tasks(source.spec, target.spec)


def rho_linear(source: LinearLearner, target: LinearLearner, mapping: InterTaskMapping, source_agent: int = 0) -> dict:
    """rho_CMAC / rho_RBF: fill ``target``'s weights from ``source`` through ``mapping`` (in place).

    Returns counts: weights copied from a trained source weight, and weights
    given the average.
    """
    if not isinstance(source, LinearLearner) or not isinstance(target, LinearLearner):
        raise TypeError("rho_linear transfers between CMAC or RBF learners")
    if type(source) is not type(target):
        raise TypeError(f"cannot transfer a {source.kind} learner into a {target.kind} learner")
    _check_pair(source, target, mapping)
    J = target.kernel.num_tilings
    if source.kernel.num_tilings != J:
        raise ValueError(f"source has {source.kernel.num_tilings} tilings per variable, target {J}")
    w_src = source.weights[source.weight_set(source_agent)]
    var_map = mapping.variable_index_map()
    act_map = mapping.action_index_map()
    # one pass over all (v, j, t, a) of the target: source index or -1
    tgt_idx = []
    src_idx = []
    for v, sv in enumerate(var_map):
        lo, hi = target.tile_range(v)
        tiles = np.arange(lo, hi + 1)
        jj, tt = np.meshgrid(np.arange(J), tiles, indexing="ij")
        jj = jj.ravel()
        tt = tt.ravel()
        if sv is not None:
            w_t = target.spec.tile_widths[v]
            w_s = source.spec.tile_widths[sv]
            centre = w_t * (tt + jj / J + 0.5)
            ts = np.floor(centre / w_s - jj / J).astype(np.int64)
            slo, shi = source.tile_range(sv)
            ok = (ts >= slo) & (ts <= shi)
        for a, sa in enumerate(act_map):
            tgt_idx.append(target.indices(v, jj, tt, a))
            if sv is None or sa is None:
                src_idx.append(np.full(jj.size, -1, dtype=np.int64))
            else:
                si = np.full(jj.size, -1, dtype=np.int64)
                si[ok] = source.indices(sv, jj[ok], ts[ok], sa)
                src_idx.append(si)
    tgt_idx = np.concatenate(tgt_idx)
    src_idx = np.concatenate(src_idx)
    values = np.zeros(tgt_idx.size)
    has_src = src_idx >= 0
    values[has_src] = w_src[src_idx[has_src]]
    initialised = has_src & (values != 0.0)
    fill = float(values[initialised].mean()) if initialised.any() else 0.0
    values[~initialised] = fill
    for ws in np.unique(target.kernel.weight_set):
        target.weights[ws, :] = 0.0
        target.weights[ws, tgt_idx] = values
    target.reset_episodes()
    return {"copied": int(initialised.sum()), "averaged": int((~initialised).sum()), "average": fill}


def rho_neural(source: NeuralSarsa, target: NeuralSarsa, mapping: InterTaskMapping, source_agent: int = 0, mode: str = "paper") -> dict:
    """rho_NN (see the module docstring for the reading of the paper); in place."""
    if not isinstance(source, NeuralSarsa) or not isinstance(target, NeuralSarsa):
        raise TypeError("rho_neural transfers between neural-network learners")
    if mode not in ("paper", "mapping"):
        raise ValueError(f"mode must be 'paper' or 'mapping', got {mode!r}")
    _check_pair(source, target, mapping)
    src = source.network(source_agent)
    Hs = src["W1"].shape[0]
    Ht = target.kernel.n_hidden
    if Ht < Hs:
        raise ValueError(f"the target network has fewer hidden units ({Ht}) than the source ({Hs})")
    mean_w1 = float(src["W1"].mean())
    mean_b1 = float(src["b1"].mean())
    mean_w2 = float(src["W2"].mean())
    mean_b2 = float(src["b2"].mean())
    sv_names = mapping.source_variables
    # input i of the target <- input of the source (None: new)
    if mode == "paper":
        in_map = [sv_names.index(t) if t in sv_names and mapping.chi_x.get(t) == t else None for t in mapping.target_variables]
    else:
        in_map = mapping.variable_index_map()
    # outputs: legal actions through the action names, extra outputs one to one
    sa_names = mapping.source_actions
    if mode == "paper":
        out_map = [sa_names.index(t) if t in sa_names and mapping.chi_a.get(t) == t else None for t in mapping.target_actions]
    else:
        out_map = mapping.action_index_map()
    n_extra_s = source.kernel.n_outputs - source.kernel.n_actions
    n_extra_t = target.kernel.n_outputs - target.kernel.n_actions
    for k in range(n_extra_t):
        out_map.append(source.kernel.n_actions + k if k < n_extra_s else None)
    W1 = np.full((Ht, len(in_map)), mean_w1)
    b1 = np.full(Ht, mean_b1)
    W2 = np.full((len(out_map), Ht), mean_w2)
    b2 = np.full(len(out_map), mean_b2)
    b1[:Hs] = src["b1"]
    for i, si in enumerate(in_map):
        if si is not None:
            W1[:Hs, i] = src["W1"][:, si]
    for o, so in enumerate(out_map):
        if so is not None:
            W2[o, :Hs] = src["W2"][so, :]
            b2[o] = src["b2"][so]
    for agent in range(target.spec.n_agents):
        net = target.network(agent)
        net["W1"][...] = W1
        net["b1"][...] = b1
        net["W2"][...] = W2
        net["b2"][...] = b2
    target.reset_episodes()
    copied_in = sum(si is not None for si in in_map)
    copied_out = sum(so is not None for so in out_map)
    return {"copied_inputs": copied_in, "new_inputs": len(in_map) - copied_in, "copied_outputs": copied_out, "new_outputs": len(out_map) - copied_out, "new_hidden": Ht - Hs}


def transfer(source, target, mapping: InterTaskMapping, source_agent: int = 0, **kwargs) -> dict:
    """The functional that fits the learners: :func:`rho_linear` or :func:`rho_neural`."""
    if isinstance(target, NeuralSarsa):
        return rho_neural(source, target, mapping, source_agent, **kwargs)
    return rho_linear(source, target, mapping, source_agent)


def init_constant(learner, value: float = 1.0) -> None:
    """Control: every weight (and bias) set to ``value``."""
    for name in learner._weight_fields:
        getattr(learner.kernel, name)[...] = float(value)
    learner.reset_episodes()


def init_random(learner, low: float = 0.0, high: float = 0.5, seed: int = 0) -> None:
    """Control: every weight (and bias) uniform in [low, high), drawn from ``seed``."""
    if not high > low:
        raise ValueError(f"init_random needs low < high, got [{low}, {high})")
    rng = np.random.default_rng(np.frombuffer(world_seeds(seed, 1).tobytes(), dtype=np.uint64))
    for name in learner._weight_fields:
        arr = getattr(learner.kernel, name)
        arr[...] = rng.uniform(low, high, size=arr.shape)
    learner.reset_episodes()




# The control initialisations as the learner registry calls them (``controls`` of a family):
# f(learner, seed=..., **the control's values).
def init_constant_control(learner, seed: int = 0, value: float = 1.0) -> None:
    init_constant(learner, value)


def init_random_control(learner, seed: int = 0, low: float = 0.0, high: float = 0.5) -> None:
    init_random(learner, low, high, seed=seed)


def check_random_control(values: dict) -> str | None:
    """Why a random control's [low, high) is unusable, or None."""
    import math

    low, high = values.get("low", 0.0), values.get("high", 0.5)
    if not (math.isfinite(low) and math.isfinite(high)):
        return f"low and high must be finite, got [{low}, {high})"
    if not high > low:
        return "high must be greater than low"
    return None
