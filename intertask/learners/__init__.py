"""Learners: SMDP Sarsa(lambda) with CMAC, RBF and neural-network function approximation.

Each learner module has a NamedTuple kernel and compiled functions of the same
names, so a compiled training loop can be written once per family::

    from intertask.learners import cmac          # or rbf, neural
    a = cmac.start_episode(L, agent, state, rng, rng_i)
    a = cmac.step(L, agent, reward, state, rng, rng_i)
    cmac.end_episode(L, agent, reward)
    a = cmac.greedy_action(L, agent, state, rng, rng_i)

and a class that builds the kernel from a :class:`TaskSpec` (``.kernel``) and
saves / loads it as ``.npz``.

Every family is registered once in :mod:`intertask.learners.registry` under
the one name that specs, the CLI and weight files use (``cmac``, ``rbf``,
``nn``): ``get_learner("cmac").new(task)`` builds one, ``LEARNERS`` lists them.

Note for developers: numba's on-disk cache (``cache=True``) is keyed on the
file that defines a function, not on the files it calls.  ``cmac.step``
compiles ``linear_sarsa`` and ``tile_coding`` code into itself, so after
editing one of those modules delete the ``*.nbi`` / ``*.nbc`` files under
``intertask/learners/__pycache__`` or the old code keeps running.
"""

from intertask.learners.cmac import CMACKernel, CMACSarsa
from intertask.learners.neural import NeuralKernel, NeuralSarsa
from intertask.learners.rbf import RBFKernel, RBFSarsa
from intertask.learners.registry import LEARNERS, LearnerFamily, get_learner, register_learner
from intertask.learners.spec import TaskSpec

__all__ = [
    "TaskSpec",
    "CMACSarsa",
    "CMACKernel",
    "RBFSarsa",
    "RBFKernel",
    "NeuralSarsa",
    "NeuralKernel",
    "LEARNERS",
    "LearnerFamily",
    "get_learner",
    "register_learner",
]
