"""The compiled SJS kernels: the queue, the state, serving a job, and whole episodes of a policy.

Layout.  An episode serves exactly ``n_jobs = initial_jobs + arrival_steps``
jobs (200), one per timestep, so its whole job list is known at reset: job
``j`` has a type ``job_type[e, j]`` (drawn from the episode's job stream) and
a creation time ``created[j]`` -- 0 for the ``initial_jobs`` preloaded jobs,
``i + 1`` for the job that arrives at the end of timestep ``i``.  Queue order
is index order (arrivals join the back), and creation times never decrease
along it, so the first unserved job of a bin is the oldest of the bin and the
first unserved job of the queue is the oldest of all.  ``served[e, j]`` marks
the jobs already processed; at timestep ``k`` the queue holds the unserved
jobs among the first ``initial_jobs + min(k, arrival_steps)``.

Timing.  During timestep ``k`` (0-based) the agent sees the queue, picks a
bin, the server processes that bin's oldest job, which completes at the end
of the timestep: its completion time is ``k + 1 - created`` (1 for a job
served the step it was created, 200 for a preloaded job served last), and its
reward is ``u_type(completion time)``.  Then, during the first
``arrival_steps`` timesteps, one job arrives.  A queued job's age at timestep
``k`` is ``k - created`` (0..199) and its age range ``age // range_width``.

Random numbers.  Each episode owns two SplitMix64 streams
(:mod:`intertask.rng`): the **job stream**, from ``world_seeds(seed, ...)``
at the episode's index, draws all the episode's job types at reset; the
**policy stream**, a hash of the job stream's seed, serves the random policy
and random tie breaks.  So an episode's jobs depend only on (seed, episode
index) -- never on the policy, the batch size or the worker count -- and two
policies evaluated on the same seed meet the same jobs (common random
numbers: their difference has far less variance than either score).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from intertask.networks import ACT_IDENTITY, ACT_RELU, ACT_SIGMOID, ACT_TANH, ACTIVATIONS, network_outputs  # noqa: F401  (ACTIVATIONS: re-exported)
from intertask.rng import mix64, randint, uniform01

# policies of the compiled episode loop
POLICY_RANDOM = 0  # uniform over the non-empty bins
POLICY_FIFO = 1  # the oldest queued job (the head of the queue)
POLICY_GREEDY = 2  # the job whose utility would fall most if it waited one more step
POLICY_NETWORK = 3  # a feed-forward network per episode: argmax of its outputs over the non-empty bins
POLICIES = {"random": POLICY_RANDOM, "fifo": POLICY_FIFO, "greedy": POLICY_GREEDY}

# node activations of POLICY_NETWORK are the codes of the shared phenotype, intertask.networks.ACTIVATIONS

_POLICY_SALT = np.uint64(0x5D1B5E3A9C0F7A11)  # separates an episode's policy stream from its job stream


def creation_times(initial_jobs: int, arrival_steps: int) -> np.ndarray:
    """``created[j]`` for the jobs of an episode in queue order (0 for preloaded jobs, i + 1 for arrival i)."""
    return np.concatenate([np.zeros(initial_jobs, np.int64), np.arange(1, arrival_steps + 1, dtype=np.int64)])


def range_table(age_ranges: int, range_width: int, horizon: int) -> np.ndarray:
    """The age range of every age 0..horizon (a table: an integer division per queued job costs more)."""
    return np.minimum(np.arange(horizon + 1) // range_width, age_ranges - 1).astype(np.int64)


@njit(cache=True)
def draw_jobs(job_streams, job_types, job_type_out):
    """Draw every episode's job types (uniform over ``job_types``) from its job stream."""
    n, n_jobs = job_type_out.shape
    for e in range(n):
        for j in range(n_jobs):
            job_type_out[e, j] = randint(job_streams, e, job_types)


@njit(cache=True)
def policy_streams(job_seeds, out):
    """Each episode's policy stream seed: a hash of its job stream seed."""
    for e in range(job_seeds.shape[0]):
        out[e] = mix64(job_seeds[e] ^ _POLICY_SALT)


@njit(cache=True, inline="always")
def observe_one(k, types_row, served_row, created, head, n_visible, age_ranges, range_of_age, counts, oldest):
    """The state of one episode at timestep ``k``: queued jobs per bin, and each bin's oldest job (-1: empty).

    Bin ``b = type * age_ranges + range`` (0-based), the order of the state
    variables and the actions.  ``range_of_age`` is :func:`range_table`.
    """
    counts[:] = 0
    oldest[:] = -1
    for j in range(head, n_visible):
        if served_row[j]:
            continue
        b = types_row[j] * age_ranges + range_of_age[k - created[j]]
        counts[b] += 1
        if oldest[b] < 0:
            oldest[b] = j


@njit(cache=True, inline="always")
def serve_one(job, k, types_row, served_row, created, utility):
    """Process ``job`` at timestep ``k``; returns its reward u_type(k + 1 - created)."""
    served_row[job] = 1
    return utility[types_row[job], k + 1 - created[job]]


# network_outputs: the shared compiled evaluator of intertask.networks (imported above)


@njit(cache=True, inline="always")
def choose(policy, e, k, counts, oldest, types_row, created, utility, policy_stream, outputs):
    """The bin that ``policy`` serves (the state has at least one non-empty bin).

    random: uniform over the non-empty bins.  fifo: the bin of the oldest
    queued job (queue order breaks ties between equally old jobs).  greedy:
    the bin whose oldest job loses most utility if it waits one more step,
    ``u(c) - u(c + 1)`` with ``c`` its completion time if served now; ties go
    to the older job (so greedy is FIFO among equally urgent jobs).  network:
    the non-empty bin of the largest output, ties broken uniformly at random.
    """
    n_bins = counts.shape[0]
    horizon = utility.shape[1] - 1
    best = -1
    if policy == POLICY_RANDOM:
        n_open = 0
        for b in range(n_bins):
            if counts[b] > 0:
                n_open += 1
        pick = randint(policy_stream, e, n_open)
        for b in range(n_bins):
            if counts[b] > 0:
                if pick == 0:
                    return b
                pick -= 1
    elif policy == POLICY_FIFO:
        for b in range(n_bins):
            if counts[b] > 0 and (best < 0 or oldest[b] < oldest[best]):
                best = b
    elif policy == POLICY_GREEDY:
        best_drop = -1.0
        for b in range(n_bins):
            if counts[b] == 0:
                continue
            j = oldest[b]
            c = k + 1 - created[j]
            drop = utility[types_row[j], c] - utility[types_row[j], min(c + 1, horizon)]
            if best < 0 or drop > best_drop or (drop == best_drop and j < oldest[best]):
                best, best_drop = b, drop
    else:
        best_out = -math.inf
        ties = 0
        for b in range(n_bins):
            if counts[b] == 0:
                continue
            v = outputs[b]
            if best < 0 or v > best_out:
                best, best_out, ties = b, v, 1
            elif v == best_out:
                ties += 1
                if uniform01(policy_stream, e) * ties < 1.0:  # reservoir: each tied bin with probability 1/ties
                    best = b
    return best


@njit(cache=True)
def play_episodes(
    job_type, created, arrival_steps, age_ranges, range_width, utility, policy, policy_stream,
    network_of_episode, input_scale, eval_start, eval_node, eval_bias, eval_response, eval_activation,
    link_start, link_src, link_weight, max_nodes, scores,
):
    """Play every episode of a batch to its end under ``policy``; ``scores[e]`` = the sum of its rewards.

    The queue is kept as one FIFO per bin: a job enters a bin at its young
    end (arriving, or ageing out of the range below) and leaves at its old
    end (served as the bin's oldest, or ageing into the range above), so a
    timestep costs O(bins) instead of a pass over the queue.  It plays
    exactly the episodes of :func:`observe_one` / :class:`SJSBatch`'s scan
    (a test checks they agree).

    With ``POLICY_NETWORK`` episode ``e`` is played by network
    ``network_of_episode[e]`` of the flattened population (see
    :func:`network_outputs`); the other policies ignore those arrays.
    """
    n, n_jobs = job_type.shape
    initial_jobs = n_jobs - arrival_steps
    n_types = utility.shape[0]
    n_bins = n_types * age_ranges
    queue = np.zeros((n_bins, n_jobs), np.int64)  # queue[b, front[b] .. back[b] - 1]: bin b's jobs, oldest first
    front = np.zeros(n_bins, np.int64)
    back = np.zeros(n_bins, np.int64)
    counts = np.zeros(n_bins, np.int64)
    oldest = np.zeros(n_bins, np.int64)
    inputs = np.zeros(n_bins, np.float64)
    outputs = np.zeros(n_bins, np.float64)
    values = np.zeros(max(max_nodes, 1), np.float64)
    for e in range(n):
        types_row = job_type[e]
        front[:] = 0
        back[:] = 0
        for j in range(initial_jobs):  # preloaded jobs: age 0, the youngest range
            b = types_row[j] * age_ranges
            queue[b, back[b]] = j
            back[b] += 1
        total = 0.0
        for k in range(n_jobs):
            # ageing: a job whose age reaches a range's lower bound leaves the front of the range below
            for t in range(n_types):
                for r in range(age_ranges - 1, 0, -1):
                    lower = t * age_ranges + r - 1
                    upper = lower + 1
                    while front[lower] < back[lower] and k - created[queue[lower, front[lower]]] >= r * range_width:
                        queue[upper, back[upper]] = queue[lower, front[lower]]
                        back[upper] += 1
                        front[lower] += 1
            for b in range(n_bins):
                counts[b] = back[b] - front[b]
                oldest[b] = queue[b, front[b]] if counts[b] > 0 else -1
            if policy == POLICY_NETWORK:
                for b in range(n_bins):
                    inputs[b] = counts[b]
                network_outputs(network_of_episode[e], inputs, input_scale, n_bins, eval_start, eval_node, eval_bias,
                                eval_response, eval_activation, link_start, link_src, link_weight, values, outputs)
            b = choose(policy, e, k, counts, oldest, types_row, created, utility, policy_stream, outputs)
            job = queue[b, front[b]]
            front[b] += 1
            total += utility[types_row[job], k + 1 - created[job]]
            if k < arrival_steps:  # the new job joins the back of the queue, age 0
                job = initial_jobs + k
                b = types_row[job] * age_ranges
                queue[b, back[b]] = job
                back[b] += 1
        scores[e] = total


@njit(cache=True)
def batch_observe(step, job_type, served, head, created, arrival_steps, age_ranges, range_of_age, counts, oldest):
    """The state of every episode of a batch at its current timestep (a finished episode: all bins empty)."""
    n, n_jobs = job_type.shape
    initial_jobs = n_jobs - arrival_steps
    for e in range(n):
        k = step[e]
        if k >= n_jobs:
            counts[e, :] = 0
            oldest[e, :] = -1
            continue
        n_visible = initial_jobs + min(k, arrival_steps)
        observe_one(k, job_type[e], served[e], created, head[e], n_visible, age_ranges, range_of_age, counts[e], oldest[e])


@njit(cache=True)
def batch_serve(actions, oldest, step, job_type, served, head, created, utility, rewards, completion):
    """Serve the oldest job of bin ``actions[e]`` in every episode (callers check the bins are non-empty)."""
    n, n_jobs = job_type.shape
    for e in range(n):
        j = oldest[e, actions[e]]
        k = step[e]
        completion[e] = k + 1 - created[j]
        rewards[e] = serve_one(j, k, job_type[e], served[e], created, utility)
        h = head[e]
        while h < n_jobs and served[e, h]:
            h += 1
        head[e] = h
        step[e] = k + 1
