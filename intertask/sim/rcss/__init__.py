"""The 2D soccer world, modelled on the RoboCup Soccer Server (rcssserver).

* :mod:`~intertask.sim.rcss.params` -- :class:`ServerParams` and the named sets
  :data:`SERVER_9` (the papers' 9.4.5-era server) and :data:`SERVER_19`.
* :mod:`~intertask.sim.rcss.world` -- the batched state (:class:`World`).
* :mod:`~intertask.sim.rcss.physics` -- the compiled per-cycle kernels.
* :mod:`~intertask.sim.rcss.geometry` -- angle helpers in the server's conventions.

What a task's players believe and do is not here: the soccer-server client
models (world model, predictions, skills) are :mod:`intertask.players`.
"""

from intertask.sim.rcss.params import PARAMETER_SETS, SERVER_9, SERVER_19, ServerParams, server_params
from intertask.sim.rcss.world import World, copy_world, make_world

__all__ = ["ServerParams", "SERVER_9", "SERVER_19", "PARAMETER_SETS", "server_params", "World", "make_world", "copy_world"]
