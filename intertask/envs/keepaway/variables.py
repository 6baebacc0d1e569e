"""The learner-facing state variables and actions of Keepaway N vs M.

The keeper with the ball (K1) describes the field with ``4N + 2M - 3``
distances and angles, in the order of the benchmark players
(``WorldModel::keeperStateVars`` in keepaway 0.6):

==========  ======================  =========================================
count       name                    meaning
==========  ======================  =========================================
1           ``dist(K1,C)``          K1 to the centre C of the region
N-1         ``dist(K1,Ki)``         K1 to teammate Ki, i = 2..N
M           ``dist(K1,Tj)``         K1 to taker Tj, j = 1..M
N-1         ``dist(Ki,C)``          Ki to the centre
M           ``dist(Tj,C)``          Tj to the centre
N-1         ``min_dist(Ki,T)``      Ki to its closest taker
N-1         ``min_ang(Ki,K1,T)``    smallest angle at K1 between Ki and a taker
==========  ======================  =========================================

K2..KN are the other keepers sorted by distance to K1, T1..TM the takers
sorted by distance to K1.  Angles are degrees in [0, 180].  That gives 13
variables for 3v2, 19 for 4v3 and 25 for 5v4.  Actions are ``hold`` and
``pass(Ki)`` to the i-th closest teammate, i = 2..N.

The tile widths ("resolutions") are those of
``WorldModel::keeperStateRangesAndResolutions``.  The benchmark computes two
of them with C integer division, which truncates towards zero::

    dist(K1,Ki), dist(Ki,C):  2.0 + (i-1)/(N-2)   for i = 1..N-1  (int division)
    dist(K1,Tj):              3.0 + (j-1)/(M-1)   for j = 0..M-1  (int division)

so for 3v2 the first taker distance gets width 2.0 (``-1/1 == -1``) and the
second 3.0, and for 4v3 the keeper distances get 2, 2, 3.  ``published=True``
gives the round widths of the papers' text instead (3 m for every distance,
10 degrees for every angle).

:func:`keeper_state_vars` computes the variables (compiled) from a player's
view of the field; the rest of the module describes them.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from intertask._jit import kernel
from intertask.players.predict import hypot
from intertask.players.skills import closest_in_range, sort_closest_to
from intertask.sim.rcss.geometry import angle_between

# variable kinds
KIND_DIST = 0
KIND_ANGLE = 1


def _c_div(a: int, b: int) -> int:
    """C integer division (truncates towards zero), as the benchmark's code does."""
    q = abs(a) // abs(b)
    return q if (a >= 0) == (b > 0) else -q


@dataclass(frozen=True)
class StateVariable:
    """One learner-facing state variable: its name and the objects it describes."""

    index: int
    name: str
    kind: int  # KIND_DIST or KIND_ANGLE
    objects: tuple[str, ...]  # e.g. ("K1", "T2")
    tile_width: float
    max_value: float

    @property
    def unit(self) -> str:
        return "deg" if self.kind == KIND_ANGLE else "m"


def state_variables(keepers: int, takers: int, field_length: float = 20.0, field_width: float = 20.0, published: bool = False) -> tuple[StateVariable, ...]:
    """The ``4N + 2M - 3`` state variables of N vs M Keepaway, in benchmark order."""
    n, m = keepers, takers
    if n < 2:
        raise ValueError(f"Keepaway needs at least 2 keepers, got {n}")
    if m < 1:
        raise ValueError(f"Keepaway needs at least 1 taker, got {m}")
    diag = float(np.hypot(field_length, field_width))
    half_diag = diag / 2.0

    def keeper_width(i: int) -> float:  # i = 1..n-1 (teammate K_{i+1})
        if published:
            return 3.0
        return 2.0 + (_c_div(i - 1, n - 2) if n > 2 else 0)

    def taker_width(j: int) -> float:  # j = 0..m-1 (taker T_{j+1})
        if published:
            return 3.0
        return 3.0 + (_c_div(j - 1, m - 1) if m > 1 else 0)

    out: list[StateVariable] = []

    def add(name, kind, objects, width, vmax):
        out.append(StateVariable(len(out), name, kind, tuple(objects), float(width), float(vmax)))

    add("dist(K1,C)", KIND_DIST, ("K1", "C"), 3.0 if published else 2.0, half_diag)
    for i in range(1, n):
        add(f"dist(K1,K{i + 1})", KIND_DIST, ("K1", f"K{i + 1}"), keeper_width(i), diag)
    for j in range(m):
        add(f"dist(K1,T{j + 1})", KIND_DIST, ("K1", f"T{j + 1}"), taker_width(j), diag)
    for i in range(1, n):
        add(f"dist(K{i + 1},C)", KIND_DIST, (f"K{i + 1}", "C"), keeper_width(i), half_diag)
    for j in range(m):
        add(f"dist(T{j + 1},C)", KIND_DIST, (f"T{j + 1}", "C"), 3.0, half_diag)
    for i in range(1, n):
        add(f"min_dist(K{i + 1},T)", KIND_DIST, (f"K{i + 1}", "T"), 3.0 if published else 4.0, diag)
    for i in range(1, n):
        add(f"min_ang(K{i + 1},K1,T)", KIND_ANGLE, (f"K{i + 1}", "K1", "T"), 10.0, 180.0)
    assert len(out) == 4 * n + 2 * m - 3
    return tuple(out)


def action_names(keepers: int) -> tuple[str, ...]:
    """``hold`` then ``pass(K2)`` .. ``pass(KN)`` (teammates by distance)."""
    return ("hold",) + tuple(f"pass(K{i})" for i in range(2, keepers + 1))


@kernel
def keeper_state_vars(V, vb, n_keepers, n_takers, out, kidx, tidx, dk, dt):
    """WorldModel::keeperStateVars: the 4N + 2M - 3 variables seen by the keeper with the ball.

    Returns the index of K1, the keeper closest to the ball.  ``kidx``,
    ``tidx``, ``dk``, ``dt`` are scratch arrays of length N and M; on return
    ``kidx`` holds K1..KN and ``tidx`` T1..TM.
    """
    n = n_keepers
    m = n_takers
    bx = V.ball_pos[vb, 0]
    by = V.ball_pos[vb, 1]
    pb, _ = closest_in_range(V, vb, 0, n, bx, by, -1)
    px = V.pos[vb, pb, 0]
    py = V.pos[vb, pb, 1]
    for i in range(n):
        kidx[i] = i
    for j in range(m):
        tidx[j] = n + j
    sort_closest_to(V, vb, kidx, n, px, py, dk)
    sort_closest_to(V, vb, tidx, m, px, py, dt)
    c = 0
    out[c] = hypot(px, py)
    c += 1
    for i in range(1, n):
        out[c] = dk[i]
        c += 1
    for j in range(m):
        out[c] = dt[j]
        c += 1
    for i in range(1, n):
        out[c] = hypot(V.pos[vb, kidx[i], 0], V.pos[vb, kidx[i], 1])
        c += 1
    for j in range(m):
        out[c] = hypot(V.pos[vb, tidx[j], 0], V.pos[vb, tidx[j], 1])
        c += 1
    for i in range(1, n):
        kx = V.pos[vb, kidx[i], 0]
        ky = V.pos[vb, kidx[i], 1]
        best = hypot(V.pos[vb, tidx[0], 0] - kx, V.pos[vb, tidx[0], 1] - ky)
        for j in range(1, m):
            d = hypot(V.pos[vb, tidx[j], 0] - kx, V.pos[vb, tidx[j], 1] - ky)
            if d < best:
                best = d
        out[c] = best
        c += 1
    for i in range(1, n):
        kx = V.pos[vb, kidx[i], 0] - px
        ky = V.pos[vb, kidx[i], 1] - py
        best = angle_between(kx, ky, V.pos[vb, tidx[0], 0] - px, V.pos[vb, tidx[0], 1] - py)
        for j in range(1, m):
            a = angle_between(kx, ky, V.pos[vb, tidx[j], 0] - px, V.pos[vb, tidx[j], 1] - py)
            if a < best:
                best = a
        out[c] = best
        c += 1
    return pb
