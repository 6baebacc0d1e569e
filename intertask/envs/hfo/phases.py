"""The start positions of seed 004's curriculum (Watkinson & Camp, Table 2).

Table 2 gives, per phase, the ball's distance from the goal line (``Ball_x``),
its distance from the line bisecting the goal (``Ball_y``), both in metres,
and the striker's distance from the ball *beyond the kickable range*
(``Dist``; "~" for HFO's default placement, which ignores where the ball is):

=====  ==============  ===============  ======
phase  Ball_x (m)      Ball_y (m)       Dist
=====  ==============  ===============  ======
1      1.6             [-13.6, 13.6]    0.0
2      [10.5, 26.3]    [-20.4, 20.4]    0.0
3      [10.5, 26.3]    [-20.4, 20.4]    0.1
4      [10.5, 26.3]    [-20.4, 20.4]    5.0
5-10   [42, 52.5]      [-27.2, 27.2]    ~
=====  ==============  ===============  ======

Phases 6-10 differ from 5 in the goalie's capacity (experiment 2) or the
observation (experiment 1's Phase 6), not in the start.

**The y ranges.**  The first author's own HFO flags for Phases 1-4 were
``--ball_y ±0.2`` and ``±0.3``, which HFO's referee turns into
``f * 34`` = ±6.8 and ±10.2 m: exactly half of Table 2's metres (which equal
``f * 68``).  Table 2's metres are the default (``y_reading="table"``); the
other reading is ``y_reading="hfo_flags"``.  Phase 5's ±27.2 m is HFO's
default ±0.8 under either reading.

**Placement** (seed 004 is silent; research notes §5 item 7):

* ``Dist`` 0 is HFO's ``--offense-on-ball``: the striker at (ball_x - 0.1, ball_y);
* ``Dist`` d > 0: on the -x side of the ball, at kickable area + d (1.085 + d m)
  from its centre (HFO's on-ball convention extended);
* "~": HFO's ``resetField`` rule: ball + 10.5 * (U(0, 1) + o) per axis, o one
  of ten offsets drawn at random, clipped to x in [-0.1, 52.5], |y| <= 27.2;
* the body direction is uniform in (-180, 180] (HFO keeps the last episode's).
"""

from __future__ import annotations

from typing import NamedTuple

GOAL_LINE_X = 52.5  # the HFO half field is x in [0, 52.5], |y| <= 34
HALF_WIDTH = 34.0
GOAL_HALF_WIDTH = 7.01  # goal_width 14.02
DEFAULT_PLACEMENT = -1.0  # "~" in Table 2


class StartRegion(NamedTuple):
    """Where a phase's episodes start, in the server's frame (x from the halfway line)."""

    ball_x_lo: float
    ball_x_hi: float
    ball_y_lo: float
    ball_y_hi: float
    striker_dist: float  # metres beyond the kickable area; DEFAULT_PLACEMENT for "~"


# Table 2, as printed: (Ball_x from the goal line, Ball_y, Dist)
TABLE2 = {
    1: ((1.6, 1.6), (-13.6, 13.6), 0.0),
    2: ((10.5, 26.3), (-20.4, 20.4), 0.0),
    3: ((10.5, 26.3), (-20.4, 20.4), 0.1),
    4: ((10.5, 26.3), (-20.4, 20.4), 5.0),
    5: ((42.0, 52.5), (-27.2, 27.2), None),
}
for _k in range(6, 11):
    TABLE2[_k] = TABLE2[5]
PHASES = tuple(sorted(TABLE2))
Y_READINGS = ("table", "hfo_flags")


def start_region(phase: int, y_reading: str = "table") -> StartRegion:
    """The start region of a Table 2 phase (1..10) under a reading of its y column."""
    if isinstance(phase, bool) or phase not in TABLE2:
        raise ValueError(f"unknown phase {phase!r}; seed 004 Table 2 has phases {PHASES[0]}..{PHASES[-1]}")
    if y_reading not in Y_READINGS:
        raise ValueError(f"unknown y_reading {y_reading!r}; choose one of: {', '.join(Y_READINGS)}")
    (gx_lo, gx_hi), (y_lo, y_hi), dist = TABLE2[phase]
    if y_reading == "hfo_flags" and phase <= 4:
        y_lo, y_hi = y_lo / 2.0, y_hi / 2.0  # the author's f * 34, not Table 2's f * 68
    # metres from the goal line -> x in the server's frame
    return StartRegion(GOAL_LINE_X - gx_hi, GOAL_LINE_X - gx_lo, y_lo, y_hi, DEFAULT_PLACEMENT if dist is None else dist)
