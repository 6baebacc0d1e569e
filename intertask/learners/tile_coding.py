"""CMAC tile coding as the Keepaway benchmark learner lays it out.

Each state variable ``v`` gets its own group of ``J = 32`` one-dimensional
tilings, separately for each action ``a`` (the benchmark's
``GetTiles1(tiles, 32, colTab, state[v] / width[v], a, v)``).  With

    x = s_v / width_v,    q = floor(J * x),

tiling ``j`` (0 <= j < J) puts ``x`` in the tile whose benchmark coordinate is
``q - ((q - j) mod J)`` (``mod`` the mathematical, non-negative remainder).
Those coordinates are ``J * t + j``; we call the integer

    t = floor((q - j) / J)

the *tile* of tiling ``j``.  Tile ``t`` of tiling ``j`` covers the values
``[width * (t + j/J), width * (t + 1 + j/J))`` and has its centre at
``width * (t + j/J + 1/2)``: the tilings are offset from each other by
``width / J``.  For ``r = q mod J`` and ``t0 = floor(q / J)``, tilings
``j <= r`` are in tile ``t0`` and tilings ``j > r`` in tile ``t0 - 1``.

A weight is addressed by ``(v, j, t, a)``.  Two memories are offered:

* **hashed** (the default, as the benchmark): a fixed memory of
  ``memory_size = 2**20`` weights per agent.  The 32 tilings of one tile sit
  side by side in a *block* of ``J`` weights, and the block is chosen by our
  own hash of ``(a, v, t)``::

      key   = a << 48 | v << 32 | (t mod 2**32)          (injective for a, v < 2**16)
      h     = splitmix64_finalizer(key + 0x9E3779B97F4A7C15)   (a bijection of 64-bit words)
      block = ((h >> 32) * n_blocks) >> 32                 (n_blocks = memory_size / J)
      index = block * J + j

  Collisions come only from the last reduction, and then a whole tile's 32
  weights share storage with another tile's (the same expected fraction of
  colliding weights as hashing every weight alone, ``~ n_used / memory_size``).
  Keeping a tile's tilings together means a decision reads two contiguous
  blocks per variable and action instead of 32 scattered words, which is
  what makes a decision take microseconds.  (The benchmark's UNH hash with a
  collision table is not reproduced; this is a different, deterministic hash.)
* **dense** (exact, collision free): tiles are bounded by the variable's value
  range and indices clipped into it; the memory has shape
  ``(action, variable, tile, tiling)`` and :func:`dense_view` shows it as
  ``(action, variable, tiling, tile)``.

:func:`tile_range` enumerates the tiles that values in ``[min_v, max_v]``
reach, and :func:`feature_index` gives the memory index of ``(v, j, t, a)`` in
either memory, so that a transfer functional can copy weights tile for tile.

The layout fields live directly in each learner's kernel NamedTuple
(``num_tilings, n_vars, n_actions, tile_width, tile_lo, tile_hi, hashed,
n_blocks, n_tiles, tile_origin``); the functions here read them from it.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from intertask.learners.base import is_whole
from intertask.rng import mix64

_GOLDEN = np.uint64(0x9E3779B97F4A7C15)
_S32 = np.uint64(32)
_S48 = np.uint64(48)
_LOW32 = np.int64(0xFFFFFFFF)

HASHED = 1
DENSE = 0
MAX_HASH_BLOCKS = 1 << 32


@njit(cache=True, inline="always")
def hash_block(a, v, t, n_blocks):
    """Block of the hashed memory holding tile ``t`` of variable ``v`` for action ``a``."""
    key = (
        (np.uint64(a) << _S48)
        | (np.uint64(v) << _S32)
        | np.uint64(np.int64(t) & _LOW32)
    )
    h = mix64(key + _GOLDEN)
    return np.int64(((h >> _S32) * np.uint64(n_blocks)) >> _S32)


@njit(cache=True, inline="always")
def quantize(L, v, value):
    """``q = floor(J * value / width_v)``."""
    return np.int64(math.floor(value / L.tile_width[v] * L.num_tilings))


@njit(cache=True, inline="always")
def tile_of(q, j, num_tilings):
    """Tile of tiling ``j`` for quantized value ``q``: ``floor((q - j) / J)``."""
    return (q - j) // num_tilings


@njit(cache=True, inline="always")
def block_of(L, a, v, t):
    """Block (a run of ``J`` weights, one per tiling) of tile ``t``, variable ``v``, action ``a``."""
    if L.hashed:
        return hash_block(a, v, t, L.n_blocks)
    if t < L.tile_lo[v]:
        t = L.tile_lo[v]
    elif t > L.tile_hi[v]:
        t = L.tile_hi[v]
    return (a * L.n_vars + v) * L.n_tiles + (t - L.tile_origin)


@njit(cache=True)
def feature_index(L, v, j, t, a):
    """Memory index of the weight of tiling ``j``, tile ``t``, variable ``v``, action ``a``."""
    return block_of(L, a, v, t) * L.num_tilings + j


@njit(cache=True)
def feature_indices(L, v, j, t, a, out):
    """Vectorised :func:`feature_index` over equal-length int arrays."""
    for i in range(out.shape[0]):
        out[i] = block_of(L, a[i], v[i], t[i]) * L.num_tilings + j[i]
    return out


def tile_range(width: float, min_value: float, max_value: float,
               num_tilings: int, radius: int = 0) -> tuple[int, int]:
    """Lowest and highest tile (inclusive) any tiling gives to values in [min, max].

    ``radius`` widens the range by that many neighbour tiles each side (RBF).
    """
    q_lo = math.floor(min_value / width * num_tilings)
    q_hi = math.floor(max_value / width * num_tilings)
    return (q_lo - (num_tilings - 1)) // num_tilings - radius, q_hi // num_tilings + radius


def tile_bounds(width: float, j: int, t: int, num_tilings: int) -> tuple[float, float]:
    """Value interval ``[lo, hi)`` covered by tile ``t`` of tiling ``j``."""
    return width * (t + j / num_tilings), width * (t + 1 + j / num_tilings)


def tile_centre(width: float, j: int, t: int, num_tilings: int) -> float:
    """Centre of tile ``t`` of tiling ``j``, in the variable's units."""
    return width * (t + j / num_tilings + 0.5)


def linear_learner_bytes(n_agents: int, n_sets: int, n_actions: int, n_vars: int, n_blk: int,
                         num_tilings: int, n_active: int, n_weights: int, lam: float) -> float:
    """Bytes of the arrays :func:`intertask.learners.linear_sarsa.allocate` makes (checked before it runs)."""
    per_agent = (n_actions * n_vars * n_blk * 8 + 2 * n_vars * n_blk * num_tilings * 8
                 + n_vars * n_blk * 8 + n_actions * 8)
    if lam > 0:  # a trace slot per weight, and at most 202 decisions' worth of active traces
        per_agent += n_weights * 4 + n_active * 202 * 16
    return float(n_sets) * n_weights * 8 + float(n_agents) * per_agent


def make_layout(spec, num_tilings: int, memory: str, memory_size: int,
                radius: int = 0) -> dict:
    """Layout fields for a kernel, from a :class:`~intertask.learners.spec.TaskSpec`.

    Returns the fields plus ``n_weights`` (memory length per weight set).
    """
    if not is_whole(num_tilings) or num_tilings < 1:
        raise ValueError(f"num_tilings must be a positive integer, got {num_tilings!r}")
    num_tilings = int(num_tilings)
    if memory not in ("hashed", "dense"):
        raise ValueError(f"memory must be 'hashed' or 'dense', got {memory!r}")
    if spec.n_vars >= 1 << 16 or spec.n_actions >= 1 << 16:
        raise ValueError("the hashed key supports fewer than 65536 variables and actions")
    lo = np.empty(spec.n_vars, dtype=np.int64)
    hi = np.empty(spec.n_vars, dtype=np.int64)
    for v in range(spec.n_vars):
        lo[v], hi[v] = tile_range(spec.tile_widths[v], spec.min_values[v],
                                  spec.max_values[v], num_tilings, radius)
    origin = int(lo.min())
    n_tiles = int((hi - origin).max() + 1)
    if memory == "hashed":
        if not is_whole(memory_size) or memory_size < num_tilings:
            raise ValueError(f"memory_size must be an integer >= num_tilings, got {memory_size!r}")
        memory_size = int(memory_size)
        if memory_size % num_tilings:
            raise ValueError(
                f"memory_size ({memory_size}) must be a multiple of num_tilings "
                f"({num_tilings}): the memory is made of blocks of one weight per tiling"
            )
        n_blocks = memory_size // num_tilings
        if n_blocks > MAX_HASH_BLOCKS:
            raise ValueError(f"memory_size too large (at most {MAX_HASH_BLOCKS * num_tilings})")
        n_weights = memory_size
    else:
        n_blocks = spec.n_actions * spec.n_vars * n_tiles
        n_weights = n_blocks * num_tilings
    return dict(
        num_tilings=num_tilings,
        n_vars=spec.n_vars,
        n_actions=spec.n_actions,
        tile_width=np.asarray(spec.tile_widths, dtype=np.float64),
        tile_lo=lo,
        tile_hi=hi,
        hashed=HASHED if memory == "hashed" else DENSE,
        n_blocks=int(n_blocks),
        n_tiles=n_tiles,
        tile_origin=origin,
        n_weights=int(n_weights),
    )


def dense_view(L, w: np.ndarray) -> np.ndarray:
    """Dense weights ``w[set, index]`` as a writable view ``[set, a, v, j, t - tile_origin]``."""
    if L.hashed:
        raise ValueError("dense_view() needs memory='dense'; use index() with hashed memory")
    shaped = w.reshape(w.shape[0], L.n_actions, L.n_vars, L.n_tiles, L.num_tilings)
    return shaped.transpose(0, 1, 2, 4, 3)


@njit(cache=True)
def _count_shared_blocks(L):
    seen = np.zeros(L.n_blocks, dtype=np.int64)
    n_keys = 0
    for a in range(L.n_actions):
        for v in range(L.n_vars):
            for t in range(L.tile_lo[v], L.tile_hi[v] + 1):
                seen[block_of(L, a, v, t)] += 1
                n_keys += 1
    shared = 0
    for b in range(L.n_blocks):
        if seen[b] > 1:
            shared += seen[b]
    return n_keys, shared


def block_collisions(L) -> tuple[int, int]:
    """(tiles in range, tiles whose block is shared with another) over all (a, v, t)."""
    n_keys, shared = _count_shared_blocks(L)
    return int(n_keys), int(shared)
