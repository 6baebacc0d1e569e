"""The Middle Size League robot world of seed 003 (CAMBADA): a holonomic robot, a ball and a grabber.

* :mod:`~intertask.sim.msl.params` -- :class:`MSLParams`, each constant with its source.
* :mod:`~intertask.sim.msl.physics` -- the compiled per-cycle step (acceleration clip, wheel saturation, ball, grabber).
* :mod:`~intertask.sim.msl.world` -- the batched state (:class:`MSLWorld`).

It shares no physics with the rcssserver world (:mod:`intertask.sim.rcss`).
"""

from intertask.sim.msl.params import DEFAULT, MSLParams
from intertask.sim.msl.world import MSLWorld, make_world

__all__ = ["MSLParams", "DEFAULT", "MSLWorld", "make_world"]
