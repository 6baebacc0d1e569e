"""CMAC tile coding: tile indices, tile ranges, memory addressing."""

import math

import numpy as np
import pytest

from intertask.learners.cmac import CMACSarsa
from intertask.learners.spec import TaskSpec
from intertask.learners.tile_coding import tile_range

MASK = (1 << 64) - 1


def spec1(width=2.0, max_value=30.0, n_actions=2, n_agents=1):
    return TaskSpec("one-var", ["d"], [width], [max_value], n_actions, n_agents=n_agents)


def tiles_of(learner, value):
    """Tile of each tiling for ``value`` of variable 0, read back from the features."""
    idx, _ = learner.features([value], a=0)
    tiles = {}
    lo, hi = learner.tile_range(0)
    for j in range(learner.kernel.num_tilings):
        hits = [t for t in range(lo - 2, hi + 3) if learner.index(0, j, t, 0) in set(idx)]
        assert len(hits) == 1, (j, hits)
        tiles[j] = hits[0]
    return tiles


def test_tiles_of_3_1_with_width_2():
    # x = 3.1 / 2 = 1.55, q = floor(1.55 * 32) = 49.  The benchmark's coordinate
    # of tiling j is q - ((q - j) mod 32) = 32 t + j:
    #   j = 0: 49 - 17 = 32 -> t = 1;   j = 17: 49 - 0 = 49 -> t = 1
    #   j = 18: 49 - 31 = 18 -> t = 0;  j = 31: 49 - 18 = 31 -> t = 0
    L = CMACSarsa(spec1(), memory="dense")
    tiles = tiles_of(L, 3.1)
    assert tiles[0] == 1 and tiles[5] == 1 and tiles[17] == 1
    assert tiles[18] == 0 and tiles[25] == 0 and tiles[31] == 0
    assert [j for j in range(32) if tiles[j] == 1] == list(range(18))


def test_tiles_of_3_1_match_benchmark_coordinate_formula():
    L = CMACSarsa(spec1(), memory="dense")
    tiles = tiles_of(L, 3.1)
    q = 49
    for j in range(32):
        coordinate = q - ((q - j) % 32)  # Python % is the non-negative remainder here
        assert coordinate == 32 * tiles[j] + j


def test_tiles_of_negative_value():
    # -0.1 / 2 * 32 = -1.6 -> q = -2: tilings 0..30 are in tile (-2 - j) // 32 = -1,
    # tiling 31 in tile -33 // 32 = -2 (coordinate -2 - ((-33) mod 32) = -33 = 32 * -2 + 31)
    L = CMACSarsa(spec1(), memory="hashed")
    tiles = tiles_of(L, -0.1)
    assert [tiles[j] for j in range(31)] == [-1] * 31 and tiles[31] == -2


def test_tile_of_the_upper_edge_value():
    # 2.0 / 2 = 1 exactly: q = 32 -> tiling 0 enters tile 1, tilings 1..31 stay in tile 0
    L = CMACSarsa(spec1(), memory="dense")
    tiles = tiles_of(L, 2.0)
    assert tiles[0] == 1 and all(tiles[j] == 0 for j in range(1, 32))


def test_tile_bounds_cover_the_value():
    L = CMACSarsa(spec1())
    tiles = tiles_of(L, 3.1)
    for j, t in tiles.items():
        lo, hi = L.tile_bounds(0, j, t)
        assert lo <= 3.1 < hi
        assert hi - lo == pytest.approx(2.0)
    assert L.tile_bounds(0, 16, 1) == pytest.approx((3.0, 5.0))  # 2 * (1 + 16/32)


def test_tile_range():
    # values 0..30 with width 2: q from 0 to 480; lowest tile (0 - 31) // 32 = -1,
    # highest 480 // 32 = 15.
    assert tile_range(2.0, 0.0, 30.0, 32) == (-1, 15)
    assert tile_range(2.0, 0.0, 30.0, 32, radius=1) == (-2, 16)
    assert tile_range(10.0, 0.0, 180.0, 32) == (-1, 18)
    L = CMACSarsa(TaskSpec("t", ["a", "b"], [2.0, 10.0], [30.0, 180.0], 3))
    assert L.tile_ranges() == [(-1, 15), (-1, 18)]


def test_dense_index_layout_by_hand():
    # dense memory is [a, v, tile - origin, j]; here V = 2, T = 20 (tiles -1..18), J = 32
    L = CMACSarsa(TaskSpec("t", ["a", "b"], [2.0, 10.0], [30.0, 180.0], 3), memory="dense")
    assert L.tile_origin == -1 and L.kernel.n_tiles == 20
    assert L.weights.shape == (1, 3 * 2 * 20 * 32)
    assert L.index(0, 0, -1, 0) == 0
    assert L.index(1, 5, 3, 2) == ((2 * 2 + 1) * 20 + (3 + 1)) * 32 + 5
    # clipped outside the range
    assert L.index(0, 7, 99, 1) == L.index(0, 7, 15, 1)
    assert L.index(0, 7, -9, 1) == L.index(0, 7, -1, 1)
    view = L.dense_view()
    assert view.shape == (1, 3, 2, 32, 20)
    view[0, 2, 1, 5, 4] = 7.0  # (a=2, v=1, j=5, tile 3)
    assert L.weights[0, L.index(1, 5, 3, 2)] == 7.0
    assert np.count_nonzero(L.weights) == 1


def _splitmix_finalizer(x):
    x = ((x ^ (x >> 30)) * 0xBF58476D1CE4E5B9) & MASK
    x = ((x ^ (x >> 27)) * 0x94D049BB133111EB) & MASK
    return x ^ (x >> 31)


def _expected_hashed_index(a, v, t, j, memory_size=2**20, J=32):
    key = (a << 48) | (v << 32) | (t & 0xFFFFFFFF)
    h = _splitmix_finalizer((key + 0x9E3779B97F4A7C15) & MASK)
    block = ((h >> 32) * (memory_size // J)) >> 32
    return block * J + j


@pytest.mark.parametrize("a,v,t,j", [(0, 0, 0, 0), (1, 3, -1, 31), (3, 18, 17, 5), (2, 7, 250, 16)])
def test_hashed_index_is_the_documented_hash(a, v, t, j):
    spec = TaskSpec("t", [f"s{i}" for i in range(19)], [3.0] * 19, [40.0] * 19, 4)
    L = CMACSarsa(spec)
    assert L.index(v, j, t, a) == _expected_hashed_index(a, v, t, j)


def test_hashed_memory_blocks_keep_tilings_together_and_spread_tiles():
    spec = TaskSpec("t", [f"s{i}" for i in range(19)], [3.0] * 19, [40.0] * 19, 4)
    L = CMACSarsa(spec)
    base = L.index(4, 0, 6, 2)
    assert base % 32 == 0
    assert [L.index(4, j, 6, 2) for j in range(32)] == list(range(base, base + 32))
    blocks = {L.index(v, 0, t, a) for a in range(4) for v in range(19) for t in range(-1, 15)}
    # 1216 keys into 32768 blocks: a few dozen collisions at most, far from clustering
    assert len(blocks) > 1216 - 60
    n_keys, shared = L.block_collisions()
    assert n_keys == 4 * 19 * 15  # tiles -1..13 for values 0..40 with width 3
    assert shared < 0.1 * n_keys


def test_indices_vectorised_equals_index():
    L = CMACSarsa(TaskSpec("t", ["a", "b"], [2.0, 10.0], [30.0, 180.0], 3))
    v = np.array([0, 1, 1])
    j = np.array([3, 0, 31])
    t = np.array([-1, 4, 18])
    a = np.array([2, 0, 1])
    assert list(L.indices(v, j, t, a)) == [L.index(*args) for args in zip(v, j, t, a)]


def test_features_are_one_weight_per_tiling_and_variable():
    spec = TaskSpec("t", ["a", "b", "c"], [2.0, 3.0, 10.0], [30.0, 30.0, 180.0], 2)
    L = CMACSarsa(spec)
    idx, phi = L.features([3.1, 7.7, 95.0], a=1)
    assert idx.shape == (96,) and np.all(phi == 1.0)
    expected = set()
    for v, value in enumerate([3.1, 7.7, 95.0]):
        q = math.floor(value / spec.tile_widths[v] * 32)
        for j in range(32):
            expected.add(L.index(v, j, (q - j) // 32, 1))
    assert set(idx) == expected


def test_index_argument_errors():
    L = CMACSarsa(spec1())
    with pytest.raises(ValueError, match="variable"):
        L.index(1, 0, 0, 0)
    with pytest.raises(ValueError, match="tiling"):
        L.index(0, 32, 0, 0)
    with pytest.raises(ValueError, match="action"):
        L.index(0, 0, 0, 2)
    with pytest.raises(ValueError, match="dense"):
        L.dense_view()
