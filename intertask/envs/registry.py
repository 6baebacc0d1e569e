"""The task seam: every task registers what the experiment harness needs of it.

The harness (:mod:`intertask.experiments`) imports no task by name.  A task
family -- Keepaway, Server Job Scheduling, a robot skill, Half Field Offense --
registers one :class:`TaskFamily`, and specs, trials, reports and the CLI read
everything task-specific from it:

* the **spec schema**: the fields of a spec's ``[source]`` / ``[target]``
  section (Keepaway: ``keepers``, ``takers``, ``field``) and the task options
  read from ``[protocol]`` (Keepaway: ``server``, ``observation``,
  ``turnover``, ``synch_mode``), with their types and defaults;
* the **factory** ``make(section, options, seed)`` that builds a task object;
* the **trainers**: for each kind of learner the task can train (see
  :data:`intertask.learners.registry.KINDS`), a factory
  ``trainer(task, learner, seed)`` returning an object with the
  :class:`Trainer` protocol below;
* the **objects** of inter-task mappings (Keepaway's keepers and takers,
  HFO's offense players and goalie, SJS's job types) and the task's own
  mappings between two task sizes, ``mapping(source, target, kind)``;
* the **metric**, with its unit and direction (Keepaway's hold time: higher is
  better; an SJS utility is negative, and still higher is better; a skill's
  time to goal would be lower is better), and the unit of training time.

A trainer, whatever the learner inside it, offers::

    trainer.run(time=None, episodes=None)   # train on; at most `time` more units / `episodes` more episodes
    trainer.time                            # training time so far, in the family's time unit
    trainer.log                             # .scores and .times: one entry per scored point (episode, generation)

and the harness finds the time to a threshold from ``log`` alone (the first
point whose ``window``-point average reaches it, in the metric's direction:
:func:`intertask.experiments.metrics.time_to_threshold`).

Entries name their functions as ``"module:attribute"`` strings, resolved on
first use, so that registering a task imports nothing heavy (numba kernels,
torch) until the task is used.
"""

from __future__ import annotations

import importlib
import math
from dataclasses import dataclass, field
from typing import Callable

from intertask._lazy import resolve
from intertask.schema import Field


@dataclass(frozen=True)
class Metric:
    """What a task's learning curve measures.

    ``higher_is_better`` decides what "reaching a threshold" means: the
    average rises to it (hold time, utility) or falls to it (time to goal).
    ``bounds`` are the values the metric can take at all (a threshold outside
    them can never be reached and is refused by the spec).
    """

    name: str  # "hold time"
    unit: str  # "s"
    higher_is_better: bool = True
    bounds: tuple[float, float] = (-math.inf, math.inf)

    def reached(self, value: float, threshold: float) -> bool:
        return value >= threshold if self.higher_is_better else value <= threshold

    def check_threshold(self, threshold) -> str | None:
        """Why ``threshold`` is not a usable threshold, or None."""
        if isinstance(threshold, bool) or not isinstance(threshold, (int, float)):
            return f"must be a number ({self.unit}), got {threshold!r}"
        if not math.isfinite(threshold):
            return f"must be finite, got {threshold!r}"
        lo, hi = self.bounds
        if not lo < threshold < hi:
            return f"{self.name} lies in ({lo:g}, {hi:g}) {self.unit}, so {threshold!r} can never be reached"
        return None


@dataclass(frozen=True)
class TaskFamily:
    """What the harness knows of a task (see the module docstring)."""

    name: str
    title: str
    section: dict[str, Field]
    make: str | Callable
    metric: Metric
    time_unit: str = "simulated hours"
    time_symbol: str = ""  # the unit in table headers ("h"); the time unit itself when empty
    options: dict[str, Field] = field(default_factory=dict)
    trainers: dict[str, str | Callable] = field(default_factory=dict)
    mappings: tuple[str, ...] = ()
    mapping: str | Callable | None = None
    objects: str | Callable | None = None
    check_pair: str | Callable | None = None
    describe: str | Callable | None = None  # describe(section, options) -> "3v2 25 m, server 9, noisy observation"

    def __post_init__(self):
        if not self.time_symbol:
            object.__setattr__(self, "time_symbol", self.time_unit)

    def build(self, section: dict, options: dict | None = None, seed: int = 0):
        """A task object from a spec section and the task options (defaults filled in)."""
        return resolve(self.make)(dict(section), self.options_with_defaults(options or {}), int(seed))

    def options_with_defaults(self, options: dict) -> dict:
        out = {k: f.default for k, f in self.options.items()}
        out.update({k: v for k, v in options.items() if k in self.options})
        return out

    def trainer(self, task, learner, seed: int, learner_kind: str):
        """The trainer for a learner of ``learner_kind`` on ``task``; ValueError if the task has none."""
        if learner_kind not in self.trainers:
            have = ", ".join(sorted(self.trainers)) or "none"
            raise ValueError(f"task {self.name!r} cannot train a learner of kind {learner_kind!r} (it trains: {have})")
        return resolve(self.trainers[learner_kind])(task, learner, seed)

    def build_mapping(self, source_task, target_task, kind: str):
        """The task's own inter-task mapping of this ``kind`` between two of its tasks."""
        if self.mapping is None or kind not in self.mappings:
            have = ", ".join(self.mappings) or "none"
            raise ValueError(f"task {self.name!r} has no mapping {kind!r} (it has: {have})")
        return resolve(self.mapping)(source_task, target_task, kind)

    def description(self, section: dict, options: dict | None = None) -> str:
        """One line naming a spec section's task, for reports."""
        if self.describe is None:
            return f"{self.name} " + ", ".join(f"{k} {v}" for k, v in section.items() if k != "task")
        return resolve(self.describe)(section, self.options_with_defaults(options or {}))

    def object_names(self, task) -> dict[str, tuple[str, ...]]:
        """The objects of inter-task mappings, by type (e.g. ``{"keeper": ("K1", ...), "taker": (...)}``)."""
        return {} if self.objects is None else resolve(self.objects)(task)


TASKS: dict[str, TaskFamily] = {}


def register_task(family: TaskFamily) -> TaskFamily:
    """Add a task family (a second registration under the same name is refused)."""
    if family.name in TASKS and TASKS[family.name] is not family:
        raise ValueError(f"a task named {family.name!r} is already registered")
    TASKS[family.name] = family
    return family


def get_task(name: str) -> TaskFamily:
    """The registered task family ``name``; ValueError naming the known ones otherwise."""
    _register_builtin()
    if name not in TASKS:
        raise ValueError(f"unknown task {name!r}; known tasks: {', '.join(sorted(TASKS))}")
    return TASKS[name]


def task_names() -> tuple[str, ...]:
    _register_builtin()
    return tuple(sorted(TASKS))


_BUILTIN = ("intertask.envs.keepaway.task", "intertask.envs.sjs.task", "intertask.envs.msl.task", "intertask.envs.hfo.task")


def _register_builtin() -> None:
    """Import the built-in tasks' registration modules (cheap: they hold only the entries)."""
    for module in _BUILTIN:
        try:
            importlib.import_module(module)
        except ModuleNotFoundError as exc:  # a task not built yet
            if not exc.name or not (module == exc.name or module.startswith(exc.name + ".")):
                raise
