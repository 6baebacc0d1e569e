"""Per-world random numbers for the compiled kernels.

Every world of a batch owns one 64-bit SplitMix64 state.  A world's stream
depends only on the trial seed and the world's index, never on how many other
worlds share the batch or in which order they are stepped, so world ``b`` of a
batch of 1,024 replays exactly like the same world simulated alone.  SplitMix64
(Steele, Lea & Flood 2014) passes BigCrush, needs a single word of state and
compiles to a handful of instructions, which matters in the inner loop.
"""

from __future__ import annotations

import numpy as np
from numba import njit

_GOLDEN = np.uint64(0x9E3779B97F4A7C15)
_MIX1 = np.uint64(0xBF58476D1CE4E5B9)
_MIX2 = np.uint64(0x94D049BB133111EB)
_S30 = np.uint64(30)
_S27 = np.uint64(27)
_S31 = np.uint64(31)
_S11 = np.uint64(11)
_INV_2_53 = 1.0 / 9007199254740992.0
_MASK64 = (1 << 64) - 1


def _splitmix64_py(x: int) -> int:
    x = (x + 0x9E3779B97F4A7C15) & _MASK64
    x = ((x ^ (x >> 30)) * 0xBF58476D1CE4E5B9) & _MASK64
    x = ((x ^ (x >> 27)) * 0x94D049BB133111EB) & _MASK64
    return x ^ (x >> 31)


def world_seeds(seed: int, n_worlds: int, first_world: int = 0) -> np.ndarray:
    """Initial RNG states for worlds ``first_world .. first_world + n_worlds - 1``.

    The state of world ``b`` is a hash of ``(seed, b)``: independent of the
    batch size, and distinct for distinct seeds.
    """
    if seed < 0:
        raise ValueError(f"seed must be a non-negative integer, got {seed}")
    base = _splitmix64_py(int(seed) & _MASK64)
    out = np.empty(n_worlds, dtype=np.uint64)
    for i in range(n_worlds):
        out[i] = _splitmix64_py(base ^ _splitmix64_py(first_world + i + 1))
    return out


@njit(cache=True, inline="always")
def mix64(z):
    """The SplitMix64 output finalizer: a bijection of 64-bit words (also the learners' tile hash)."""
    z = (z ^ (z >> _S30)) * _MIX1
    z = (z ^ (z >> _S27)) * _MIX2
    return z ^ (z >> _S31)


@njit(cache=True, inline="always")
def next_u64(state, b):
    """Advance world ``b``'s generator and return 64 random bits."""
    z = state[b] + _GOLDEN
    state[b] = z
    return mix64(z)


@njit(cache=True, inline="always")
def uniform01(state, b):
    """A double uniform in [0, 1)."""
    return float(next_u64(state, b) >> _S11) * _INV_2_53


@njit(cache=True, inline="always")
def uniform(state, b, low, high):
    """A double uniform in [low, high)."""
    return low + (high - low) * uniform01(state, b)


@njit(cache=True, inline="always")
def randint(state, b, n):
    """An integer uniform in {0, ..., n - 1} (n >= 1)."""
    k = int(uniform01(state, b) * n)
    return k if k < n else n - 1


@njit(cache=True)
def argmax_random_ties(values, n, state, b):
    """Index of the largest of ``values[0:n]``; exact ties broken uniformly from stream ``b``.

    No number is drawn when the maximum is unique.  Shared by the Sarsa
    learners' greedy choice and the NEAT keepers' highest-output choice.
    """
    best = values[0]
    n_ties = 1
    for a in range(1, n):
        if values[a] > best:
            best = values[a]
            n_ties = 1
        elif values[a] == best:
            n_ties += 1
    if n_ties == 1:
        for a in range(n):
            if values[a] == best:
                return a
    k = randint(state, b, n_ties)
    for a in range(n):
        if values[a] == best:
            if k == 0:
                return a
            k -= 1
    return n - 1  # not reached
