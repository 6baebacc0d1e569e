"""What a task tells a learner about itself.

A learner never imports a task.  A task hands the learner this description:
how many state variables there are and what they are called, the CMAC tile
width of each (the benchmark's "resolutions"), the range of values each takes,
how many actions there are and how many agents learn.  The learners build
their function approximators from it, and save it with their weights so that a
weight file can only be loaded into a learner for the same task.

Any object with the attributes below can be passed where a :class:`TaskSpec`
is expected; :meth:`TaskSpec.coerce` copies and checks it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Sequence

import numpy as np


@dataclass(frozen=True)
class TaskSpec:
    """State and action sizes of a task, as a learner needs them.

    Attributes
    ----------
    name : a task name string, stored in weight files (e.g. ``"keepaway-3v2"``).
    variable_names : one name per state variable, in state-vector order.
    tile_widths : CMAC tile width of each variable, in the variable's units
        (only the tile-coding and RBF learners need them; ``None`` otherwise).
    max_values : largest value each variable takes (bounds the dense CMAC
        tile range and scales the neural network's inputs).
    n_actions : number of actions (Keepaway: hold + one pass per teammate).
    n_agents : number of independent learners (Keepaway: the keepers).
    min_values : smallest value of each variable (default all 0: Keepaway's
        distances and angles are non-negative).
    action_names : optional names of the actions.
    task_options : optional JSON-ready settings of the task the learner was
        made for (Keepaway: keepers, takers, field, server, ...), stored in
        weight files so that a replay or an evaluation can rebuild the task.
    """

    name: str
    variable_names: tuple[str, ...]
    tile_widths: tuple[float, ...] | None
    max_values: tuple[float, ...]
    n_actions: int
    n_agents: int = 1
    min_values: tuple[float, ...] | None = None
    action_names: tuple[str, ...] | None = None
    task_options: dict | None = None

    def __post_init__(self):
        names = tuple(str(n) for n in self.variable_names)
        object.__setattr__(self, "variable_names", names)
        n = len(names)
        if n == 0:
            raise ValueError("TaskSpec needs at least one state variable")
        if len(set(names)) != n:
            raise ValueError(f"variable names must be unique, got {names}")
        for field in ("tile_widths", "max_values", "min_values"):
            value = getattr(self, field)
            if value is None:
                if field == "tile_widths":
                    continue
                if field != "min_values":
                    raise ValueError(f"TaskSpec.{field} is required")
                value = (0.0,) * n
            value = tuple(float(x) for x in np.asarray(value, dtype=float).ravel())
            if len(value) != n:
                raise ValueError(
                    f"TaskSpec.{field} has {len(value)} entries but there are "
                    f"{n} state variables"
                )
            if not all(math.isfinite(x) for x in value):
                raise ValueError(f"TaskSpec.{field} must be finite, got {value}")
            object.__setattr__(self, field, value)
        for v, w in enumerate(self.tile_widths or ()):
            if w <= 0.0:
                raise ValueError(
                    f"tile width of variable {names[v]!r} must be > 0, got {w}"
                )
        for v in range(n):
            if self.max_values[v] <= self.min_values[v]:
                raise ValueError(
                    f"max value of variable {names[v]!r} ({self.max_values[v]}) must "
                    f"exceed its min value ({self.min_values[v]})"
                )
        if int(self.n_actions) != self.n_actions or self.n_actions < 1:
            raise ValueError(f"n_actions must be a positive integer, got {self.n_actions}")
        if int(self.n_agents) != self.n_agents or self.n_agents < 1:
            raise ValueError(f"n_agents must be a positive integer, got {self.n_agents}")
        object.__setattr__(self, "n_actions", int(self.n_actions))
        object.__setattr__(self, "n_agents", int(self.n_agents))
        object.__setattr__(self, "name", str(self.name))
        if self.action_names is not None:
            an = tuple(str(a) for a in self.action_names)
            if len(an) != self.n_actions:
                raise ValueError(
                    f"{len(an)} action names given for {self.n_actions} actions"
                )
            object.__setattr__(self, "action_names", an)

    @property
    def n_vars(self) -> int:
        return len(self.variable_names)

    @classmethod
    def coerce(cls, task, n_agents: int | None = None) -> "TaskSpec":
        """A checked TaskSpec from ``task`` (a TaskSpec or any object with its fields)."""
        if isinstance(task, TaskSpec) and n_agents is None:
            return task
        get = lambda k, d=None: getattr(task, k, d)  # noqa: E731
        missing = [
            k
            for k in ("name", "variable_names", "max_values", "n_actions")
            if get(k) is None
        ]
        if missing:
            raise ValueError(f"task description lacks {', '.join(missing)}")
        return cls(
            name=get("name"),
            variable_names=tuple(get("variable_names")),
            tile_widths=None if get("tile_widths") is None else tuple(get("tile_widths")),
            max_values=tuple(get("max_values")),
            n_actions=get("n_actions"),
            n_agents=n_agents if n_agents is not None else get("n_agents", 1),
            min_values=get("min_values"),
            action_names=get("action_names"),
            task_options=get("task_options"),
        )

    def as_metadata(self) -> dict:
        return {
            "task": self.name,
            "variable_names": list(self.variable_names),
            "tile_widths": None if self.tile_widths is None else list(self.tile_widths),
            "max_values": list(self.max_values),
            "min_values": list(self.min_values),
            "n_actions": self.n_actions,
            "n_agents": self.n_agents,
            "task_options": self.task_options,
        }


def check_state(state: Sequence[float] | np.ndarray, n_vars: int) -> np.ndarray:
    """``state`` as a contiguous float64 vector of ``n_vars`` finite values."""
    s = np.ascontiguousarray(state, dtype=np.float64)
    if s.ndim != 1 or s.shape[0] != n_vars:
        raise ValueError(f"state must be a vector of {n_vars} values, got shape {s.shape}")
    if not np.all(np.isfinite(s)):
        raise ValueError(f"state values must be finite, got {s}")
    return s
