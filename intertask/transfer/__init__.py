"""Transfer between tasks whose state and action spaces differ.

* :mod:`~intertask.transfer.mapping` -- inter-task mappings chi_X / chi_A in the
  tasks' own names, and the papers' Keepaway mappings.
* :mod:`~intertask.transfer.functionals` -- the transfer functionals rho for
  CMAC, RBF and neural-network learners, and the control initialisations.
* :mod:`~intertask.transfer.neat` -- rho for NEAT populations (Algorithm 1 of seed 001;
  seed 002's rho_H, rho_I and half-links); imported on use (it needs neat-python).
"""

from intertask.transfer.functionals import init_constant, init_random, rho_linear, rho_neural, transfer
from intertask.transfer.mapping import InterTaskMapping, keepaway_mapping, keepaway_object_map

__all__ = ["InterTaskMapping", "keepaway_mapping", "keepaway_object_map", "rho_linear", "rho_neural", "transfer", "init_constant", "init_random"]
