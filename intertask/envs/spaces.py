"""Action sets that may carry parameters, for the tasks, the faces and the mappings.

Keepaway's macro-actions are plain choices (hold, pass to K2, ...).  Half
Field Offense's striker chooses an action *and its continuous parameters*
(``Dash(power, direction)``, ``Kick(power, direction)``, ``Turn(direction)``):
a parameterized action space.  :class:`ActionSet` describes either:

* the action names, in index order;
* for each action, its parameters as :class:`Parameter` (name, low, high);
  none for a plain action.

An action is then an integer (an index) when no action has parameters, and
a pair ``(index, parameters)`` otherwise, where ``parameters`` is the flat
vector of *all* actions' parameters in action order -- the layout of
Gymnasium's ``Tuple(Discrete(n), Box(low, high))`` that HFO's Gymnasium ports
use, where only the chosen action's slice is read.  :meth:`ActionSet.check`
turns either form into ``(index, that action's parameters)`` or refuses it
with one line that names the problem.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np


@dataclass(frozen=True)
class Parameter:
    """One continuous parameter of an action, with its range (the server's units: power, degrees)."""

    name: str
    low: float
    high: float

    def __post_init__(self):
        if not (math.isfinite(self.low) and math.isfinite(self.high) and self.low < self.high):
            raise ValueError(f"parameter {self.name!r} needs finite low < high, got [{self.low}, {self.high}]")


@dataclass(frozen=True)
class ActionSet:
    """The actions of a task: names and, per action, its parameters (see the module docstring)."""

    names: tuple[str, ...]
    parameters: dict[str, tuple[Parameter, ...]] = field(default_factory=dict)

    def __post_init__(self):
        names = tuple(str(n) for n in self.names)
        object.__setattr__(self, "names", names)
        if not names:
            raise ValueError("an action set needs at least one action")
        if len(set(names)) != len(names):
            raise ValueError(f"action names must be unique, got {names}")
        for a, params in self.parameters.items():
            if a not in names:
                raise ValueError(f"parameters given for {a!r}, which is not an action (actions: {', '.join(names)})")
            pn = [p.name for p in params]
            if len(set(pn)) != len(pn):
                raise ValueError(f"action {a!r} repeats a parameter name: {pn}")
        object.__setattr__(self, "parameters", {a: tuple(self.parameters.get(a, ())) for a in names})

    # ---- description --------------------------------------------------------
    @property
    def n(self) -> int:
        return len(self.names)

    @property
    def parameterized(self) -> bool:
        return any(self.parameters[a] for a in self.names)

    def parameter_names(self, action: str) -> tuple[str, ...]:
        return tuple(p.name for p in self.parameters[action])

    def _slices(self) -> list[slice]:
        out, start = [], 0
        for a in self.names:
            k = len(self.parameters[a])
            out.append(slice(start, start + k))
            start += k
        return out

    @property
    def bounds(self) -> tuple[np.ndarray, np.ndarray]:
        """Low and high of the flat parameter vector (all actions' parameters in action order)."""
        ps = [p for a in self.names for p in self.parameters[a]]
        return np.array([p.low for p in ps], np.float32), np.array([p.high for p in ps], np.float32)

    def gymnasium_space(self):
        """``Discrete(n)``, or ``Tuple(Discrete(n), Box(low, high))`` when an action has parameters."""
        from gymnasium import spaces

        if not self.parameterized:
            return spaces.Discrete(self.n)
        low, high = self.bounds
        return spaces.Tuple((spaces.Discrete(self.n), spaces.Box(low, high, dtype=np.float32)))

    # ---- checking an action -------------------------------------------------
    def check(self, action) -> tuple[int, np.ndarray]:
        """``(index, the chosen action's parameters)`` of an action, or ValueError naming what is wrong."""
        if self.parameterized:
            if not (isinstance(action, (tuple, list)) and len(action) == 2):
                raise ValueError(f"a parameterized action is a pair (index, parameters), got {action!r}")
            index, params = action
        else:
            index, params = action, None
        if isinstance(index, (bool, np.bool_)) or not isinstance(index, (int, np.integer)) or not 0 <= index < self.n:
            raise ValueError(f"action must be an integer in [0, {self.n}) ({', '.join(self.names)}), got {index!r}")
        index = int(index)
        if params is None:
            return index, np.zeros(0)
        low, high = self.bounds
        p = np.asarray(params, dtype=float).ravel()
        if p.shape != low.shape:
            raise ValueError(f"action parameters must be a vector of {low.size} values (every action's, in order), got shape {p.shape}")
        mine = p[self._slices()[index]]
        for par, v in zip(self.parameters[self.names[index]], mine):
            if not (math.isfinite(v) and par.low <= v <= par.high):
                raise ValueError(f"{self.names[index]}: parameter {par.name} must lie in [{par.low:g}, {par.high:g}], got {v!r}")
        return index, mine


def action_set_of(task) -> ActionSet:
    """The task's :class:`ActionSet`: its own ``action_set``, else its ``action_names`` as plain actions."""
    own = getattr(task, "action_set", None)
    if isinstance(own, ActionSet):
        return own
    names = getattr(task, "action_names", None)
    if names is None:
        raise TypeError(f"{type(task).__name__} has neither action_set nor action_names")
    return ActionSet(tuple(names))
