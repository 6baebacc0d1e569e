"""A batch of Middle Size League worlds: one robot and one ball each (see :mod:`.physics`)."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from intertask.sim.msl.params import DEFAULT, MSLParams
from intertask.sim.msl.physics import kernel_constants, step_cycle


@dataclass
class MSLWorld:
    """``robot (B, 6)``: x, y, heading, v_x, v_y, omega; ``ball (B, 4)``: x, y, v_x, v_y; ``engaged (B,)``."""

    robot: np.ndarray
    ball: np.ndarray
    engaged: np.ndarray
    params: MSLParams = DEFAULT
    trace: list | None = None  # when a list, every step appends (robot, ball, engaged) copies: a replay's frames
    _kernel_args: tuple = field(default=None, repr=False)

    def __post_init__(self):
        self._kernel_args = kernel_constants(self.params)

    @property
    def n_worlds(self) -> int:
        return self.robot.shape[0]

    def step(self, command) -> None:
        """One control cycle under ``command (B, 3)``: (v_x, v_y, omega) in each robot's frame."""
        command = np.ascontiguousarray(command, dtype=np.float64).reshape(self.n_worlds, 3)
        step_cycle(self.robot, self.ball, self.engaged, command, *self._kernel_args)
        if self.trace is not None:
            self.trace.append((self.robot.copy(), self.ball.copy(), self.engaged.copy()))


def make_world(n_worlds: int = 1, params: MSLParams = DEFAULT) -> MSLWorld:
    """``n_worlds`` worlds at rest: robots at the origin facing +x, balls far away (at (100, 0)) and free."""
    if n_worlds < 1:
        raise ValueError(f"n_worlds must be >= 1, got {n_worlds}")
    ball = np.zeros((n_worlds, 4))
    ball[:, 0] = 100.0
    return MSLWorld(np.zeros((n_worlds, 6)), ball, np.zeros(n_worlds, dtype=np.int64), params)
