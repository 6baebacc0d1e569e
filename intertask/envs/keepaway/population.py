"""Keepaway played by a population of networks, compiled: NEAT's fitness loop and its trainer (seeds 001, 002).

Seeds 001 and 002 evolve one network for the whole team: "copies of the same
neural network control all three keepers" (seed 001 §6).  Only the keeper
with the ball asks it, choosing between hold and pass(Ki); the others play
the benchmark's Receive / Get Open, the takers the benchmark's hand-coded
policy.  The action is the output with the highest activation, ties broken
at random (seed 002 §5).

The network's inputs are the task's ``4N + 2M - 3`` state variables
(:mod:`.variables`) times fixed constants -- distances / ``DISTANCE_UNIT``
(25 m, the papers' region side), angles / 180 degrees -- the same for every
task size, so a weight copied from 3v2 into 4v3 by rho sees inputs of the
same scale.  The "bias input" of the papers is neat-python's per-node bias
(:mod:`intertask.learners.neat`).

:func:`play_networks` plays every world of a batch to its quota of episodes
in one compiled call, driving :func:`.cycle.advance` and evaluating the
world's network with the shared evaluator
:func:`intertask.networks.network_outputs` at each decision: no Python
between cycles.  A generation is one batch, one world per genome (world
``p`` plays genome ``p``'s episodes one after another).  The same loop plays
a uniform-random team (``MODE_RANDOM``) and records decisions for learned
mappings (:func:`record_decisions`).

The generational trainer of seeds 001 / 002 that calls it is
:mod:`.generations` (kept apart so that editing the protocol does not
recompile the loop).  Ties draw from a stream of their own
(:data:`TIE_STREAM`), so a world's episodes never depend on the batch layout.
"""

from __future__ import annotations

import time as _time
from dataclasses import dataclass

import numpy as np
from numba import njit

from intertask.envs.keepaway import cycle
from intertask.envs.keepaway.policies import POLICY_EXTERNAL, POLICY_HAND
from intertask.envs.keepaway.variables import KIND_ANGLE
from intertask.networks import FeedForwardNetworks, network_outputs
from intertask.rng import argmax_random_ties, randint, world_seeds

DISTANCE_UNIT = 25.0  # metres: network inputs are distances / 25 m (the papers' region side), for every task size
ANGLE_UNIT = 180.0  # degrees: angles / 180
TIE_STREAM = 1 << 50  # first world stream of the tie-breaking generators (far from every world's own)
RUN_LIMIT = 1 << 60  # cycles one advance may run; episodes end long before (the max_episode_s guard)

MODE_NETWORK = 0  # each world's network decides
MODE_RANDOM = 1  # a uniform-random team (recording target tuples for learned mappings)

ERR_NONE = -1


def input_scale(task) -> np.ndarray:
    """The fixed constant each state variable is multiplied by before it enters a network."""
    return np.array([1.0 / ANGLE_UNIT if v.kind == KIND_ANGLE else 1.0 / DISTANCE_UNIT for v in task.variables])


@njit(cache=True)
def play_networks(
    p, cfg, S, mode, network_of_world, episodes_of_world, scale, tie_rng,
    eval_start, eval_node, eval_bias, eval_response, eval_activation, link_start, link_src, link_weight,
    inputs, values, outputs, durations, endings,
    rec_world, rec_episode, rec_cycle, rec_action, rec_obs, rec_every, rec_count,
):
    """Play world ``b`` of the batch for ``episodes_of_world[b]`` episodes, its network ``network_of_world[b]`` deciding.

    Writes episode ``e`` of world ``b`` to ``durations[b, e]`` (cycles) and
    ``endings[b, e]`` (``cycle.ENDED_*``).  ``mode`` MODE_RANDOM plays a
    uniform-random team instead (the network arrays are then not read).

    Decisions are recorded while there is room in ``rec_*`` (length 0: none):
    every ``rec_every``-th decision of the batch, its world, the episode it
    belongs to (``S.episodes[b]`` at the time), cycle, action and the state
    variables; ``rec_count[0]`` is set to the rows written.  Returns
    ERR_NONE, or the world whose core reported an unexpected event.
    """
    N = cfg.n_keepers
    n_in = inputs.shape[0]
    n_rec = 0
    seen = 0
    for b in range(S.ball_pos.shape[0]):
        net = network_of_world[b]
        done = 0
        action = -1
        while done < episodes_of_world[b]:
            ev = cycle.advance(p, cfg, S, b, action, RUN_LIMIT)
            action = -1
            if ev == cycle.EV_DECISION:
                if mode == MODE_RANDOM:
                    action = randint(tie_rng, b, N)
                else:
                    for i in range(n_in):
                        inputs[i] = S.obs[b, i] * scale[i]
                    network_outputs(net, inputs, 1.0, N, eval_start, eval_node, eval_bias, eval_response, eval_activation,
                                    link_start, link_src, link_weight, values, outputs)
                    action = argmax_random_ties(outputs, N, tie_rng, b)
                if n_rec < rec_action.shape[0]:
                    if seen % rec_every == 0:
                        rec_world[n_rec] = b
                        rec_episode[n_rec] = S.episodes[b]
                        rec_cycle[n_rec] = S.cycle[b]
                        rec_action[n_rec] = action
                        for i in range(n_in):
                            rec_obs[n_rec, i] = S.obs[b, i]
                        n_rec += 1
                        rec_count[0] = n_rec
                    seen += 1
            elif ev == cycle.EV_EPISODE_END:
                durations[b, done] = S.last_duration[b]
                endings[b, done] = S.last_taken[b]
                done += 1
            else:
                return b
    return ERR_NONE


@dataclass
class Played:
    """What a batch played: per-world episode durations (cycles) and endings, and the decisions recorded."""

    durations: np.ndarray  # (B, max episodes); only the first episodes_of_world[b] of row b are played
    endings: np.ndarray
    episodes_of_world: np.ndarray
    decisions: dict  # world, episode, cycle, action (R,), obs (R, n_vars)
    wall_s: float

    def hold_s(self, world: int) -> np.ndarray:
        return self.durations[world, : self.episodes_of_world[world]] / 10.0

    @property
    def cycles(self) -> int:
        return int(sum(self.durations[b, : n].sum() for b, n in enumerate(self.episodes_of_world)))


def _network_arrays(nets: FeedForwardNetworks):
    return (nets.eval_start, nets.eval_node, nets.eval_bias, nets.eval_response, nets.eval_activation,
            nets.link_start, nets.link_src, nets.link_weight)


def _no_network(n_inputs: int, n_outputs: int) -> FeedForwardNetworks:
    return FeedForwardNetworks.from_linear(np.zeros((1, n_outputs, n_inputs)))


def play(task, networks: FeedForwardNetworks | None, network_of_world, episodes_of_world, seed: int, first_world: int,
         record: int = 0, record_every: int = 1) -> Played:
    """Play a batch of worlds of ``task``'s size (world ``b``: stream ``first_world + b`` of ``seed``).

    ``networks`` None plays a uniform-random team.  ``record`` decisions at
    most are kept (every ``record_every``-th).
    """
    network_of_world = np.asarray(network_of_world, np.int64)
    episodes_of_world = np.asarray(episodes_of_world, np.int64)
    B = network_of_world.size
    N, n_vars = task.keepers, len(task.variables)
    if networks is not None:
        if networks.n_inputs != n_vars or networks.n_outputs != N:
            raise ValueError(f"{task.name} networks need {n_vars} inputs and {N} outputs, got {networks.n_inputs} and {networks.n_outputs}")
        if np.any((network_of_world < 0) | (network_of_world >= networks.size)):
            raise ValueError(f"network_of_world must index the {networks.size} networks")
    mode = MODE_RANDOM if networks is None else MODE_NETWORK
    nets = networks if networks is not None else _no_network(n_vars, N)
    S = cycle.make_state(task.params, task.config, B, int(seed), [POLICY_EXTERNAL] * N, int(first_world))
    tie_rng = world_seeds(int(seed), B, first_world=TIE_STREAM + int(first_world))
    width = int(max(1, episodes_of_world.max(initial=1)))
    durations = np.zeros((B, width), np.int64)
    endings = np.zeros((B, width), np.int64)
    rec = {
        "world": np.zeros(record, np.int64), "episode": np.zeros(record, np.int64), "cycle": np.zeros(record, np.int64),
        "action": np.zeros(record, np.int64), "obs": np.zeros((record, n_vars)),
    }
    count = np.zeros(1, np.int64)
    t0 = _time.perf_counter()
    err = play_networks(
        task.params, task.config, S, mode, network_of_world, episodes_of_world, input_scale(task), tie_rng,
        *_network_arrays(nets), np.zeros(n_vars), np.zeros(int(nets.n_nodes.max())), np.zeros(N), durations, endings,
        rec["world"], rec["episode"], rec["cycle"], rec["action"], rec["obs"], max(1, int(record_every)), count,
    )
    wall = _time.perf_counter() - t0
    if err != ERR_NONE:  # pragma: no cover - every advance ends at a decision or an episode end
        raise RuntimeError(f"the Keepaway core stopped world {err} without a decision or an episode end")
    decisions = {k: v[: int(count[0])] for k, v in rec.items()}
    return Played(durations, endings, episodes_of_world, decisions, wall)


def play_hand_coded(task, episodes_of_world, seed: int, first_world: int) -> Played:
    """The same batch with the benchmark's hand-coded keepers (the speed benchmark's baseline)."""
    episodes_of_world = np.asarray(episodes_of_world, np.int64)
    B = episodes_of_world.size
    width = int(episodes_of_world.max())
    if np.any(episodes_of_world != width):
        raise ValueError("the hand-coded batch plays the same number of episodes in every world")
    S = cycle.make_state(task.params, task.config, B, int(seed), [POLICY_HAND] * task.keepers, int(first_world))
    durations = np.zeros((B, width), np.int64)
    endings = np.zeros((B, width), np.int64)
    t0 = _time.perf_counter()
    cycle.run_episodes(task.params, task.config, S, width, durations, endings, RUN_LIMIT)
    return Played(durations, endings, episodes_of_world, {}, _time.perf_counter() - t0)


def python_choice(networks: FeedForwardNetworks, p: int, obs, scale) -> list[int]:
    """The actions network ``p`` may choose on ``obs`` (every output of the largest activation), in plain numpy.

    The reference the compiled loop is tested against: one action unless
    outputs tie exactly, then the compiled loop picks one of them at random.
    """
    out = networks.activate(p, np.asarray(obs, np.float64) * scale)
    return [int(a) for a in np.nonzero(out == out.max())[0]]
