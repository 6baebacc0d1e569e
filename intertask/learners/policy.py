"""Action selection shared by the learners: argmax with random ties, epsilon-greedy.

The benchmark learner (``LinearSarsaAgent``) picks, with probability epsilon, an
action uniformly at random from *all* actions, and otherwise the action with the
largest Q, breaking exact ties uniformly at random.  With all weights zero every
action ties, so an untrained learner behaves like the Random benchmark policy.

Random numbers come from :mod:`intertask.rng` (world ``rng_i`` of the state
array ``rng``), so a seed fixes every choice.  No number is drawn for the tie
break when the maximum is unique, nor for exploration when epsilon is 0.
"""

from __future__ import annotations

from numba import njit

from intertask.rng import argmax_random_ties, randint, uniform01


@njit(cache=True)
def epsilon_greedy(q, n, epsilon, rng, rng_i):
    """With probability ``epsilon`` a uniform action in 0..n-1, else the greedy one."""
    if epsilon > 0.0 and uniform01(rng, rng_i) < epsilon:
        return randint(rng, rng_i, n)
    return argmax_random_ties(q, n, rng, rng_i)
