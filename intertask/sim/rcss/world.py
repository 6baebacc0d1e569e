"""Batched state of the soccer world.

A :class:`World` holds ``n_worlds`` independent fields as numpy arrays whose
first axis is the world index.  Players are numbered ``0 .. n_players - 1``;
a task decides which of them form which team.  Angles are degrees (the
server's unit), positions metres in the server's frame (x to the right, y
down the screen as in rcssserver; for a symmetric task the sign of y does not
matter), velocities metres per cycle.

The arrays are plain numpy so that they can be read, copied or stored by any
tool; the compiled kernels take the whole namedtuple.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from intertask.rng import world_seeds
from intertask.sim.rcss.params import ServerParams


class World(NamedTuple):
    ball_pos: np.ndarray  # (B, 2)
    ball_vel: np.ndarray  # (B, 2)
    ball_acc: np.ndarray  # (B, 2) accumulated kick accelerations of this cycle
    pos: np.ndarray  # (B, P, 2)
    vel: np.ndarray  # (B, P, 2)
    acc: np.ndarray  # (B, P, 2) dash acceleration of this cycle
    body: np.ndarray  # (B, P) body direction, degrees in (-180, 180]
    stamina: np.ndarray  # (B, P)
    effort: np.ndarray  # (B, P)
    recovery: np.ndarray  # (B, P)
    capacity: np.ndarray  # (B, P) stamina capacity left (v13+); unused when < 0
    rng: np.ndarray  # (B,) uint64 SplitMix64 state per world
    cycle: np.ndarray  # (B,) int64 simulated cycles so far

    @property
    def n_worlds(self) -> int:
        return self.ball_pos.shape[0]

    @property
    def n_players(self) -> int:
        return self.pos.shape[1]


def make_world(params: ServerParams, n_worlds: int, n_players: int, seed: int = 0, first_world: int = 0) -> World:
    """A batch of empty fields: ball and players at the origin, at rest, full stamina."""
    if n_worlds < 1:
        raise ValueError(f"n_worlds must be at least 1, got {n_worlds}")
    if n_players < 1:
        raise ValueError(f"n_players must be at least 1, got {n_players}")
    B, P = n_worlds, n_players
    return World(
        ball_pos=np.zeros((B, 2)),
        ball_vel=np.zeros((B, 2)),
        ball_acc=np.zeros((B, 2)),
        pos=np.zeros((B, P, 2)),
        vel=np.zeros((B, P, 2)),
        acc=np.zeros((B, P, 2)),
        body=np.zeros((B, P)),
        stamina=np.full((B, P), params.stamina_max),
        effort=np.full((B, P), params.effort_init),
        recovery=np.ones((B, P)),
        capacity=np.full((B, P), params.stamina_capacity),
        rng=world_seeds(seed, B, first_world),
        cycle=np.zeros(B, dtype=np.int64),
    )


def copy_world(w: World) -> World:
    return World(*(a.copy() for a in w))
