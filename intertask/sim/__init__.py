"""Simulated worlds, batched and compiled (numba).

* :mod:`intertask.sim.rcss` -- the 2D soccer world of the RoboCup Soccer
  Server (rcssserver): physics, parameter sets, the batched state.

The soccer world's public names are re-exported here, so that
``from intertask.sim import ServerParams, SERVER_9, make_world`` keeps working.
"""

from intertask.sim.rcss import PARAMETER_SETS, SERVER_9, SERVER_19, ServerParams, World, copy_world, make_world, server_params

__all__ = ["ServerParams", "SERVER_9", "SERVER_19", "PARAMETER_SETS", "server_params", "World", "make_world", "copy_world"]
