"""What the learner classes share: the Python wrapper around a kernel, npz files.

:class:`Learner` is what any array-based learner shares (a kernel of arrays,
metadata, weight files); :class:`SarsaLearner` adds what the online SMDP
Sarsa(lambda) learners share.  Every Sarsa module (``cmac``, ``rbf``,
``neural``) defines

* a ``NamedTuple`` *kernel* of numpy arrays and scalars, the state that the
  compiled functions read and write (a NamedTuple, not a jitclass, so that
  ``@njit(cache=True)`` functions can take it);
* module-level compiled functions with the same names and signatures::

      start_episode(L, agent, state, rng, rng_i) -> action
      step(L, agent, reward, state, rng, rng_i)  -> action
      end_episode(L, agent, reward)
      greedy_action(L, agent, state, rng, rng_i) -> action
      q_values(L, agent, state)                  -> Q of every action (a view)

  so that one compiled training loop per family can drive any of them;
* a class wrapping the kernel, built from a task description, with the same
  methods for use from Python and ``save`` / ``load`` / ``from_file``.

Weight files are ``.npz`` archives read with ``allow_pickle=False``: the
weight arrays plus a JSON metadata string (learner kind, task name, variable
names, sizes, hyper-parameters).  ``load`` refuses a file whose metadata
differ from the learner's and says which entries differ.
"""

from __future__ import annotations

import json
import math
import os
from pathlib import Path

import numpy as np

from intertask._npz import json_entry, read_npz
from intertask.learners.spec import TaskSpec, check_state

FORMAT_VERSION = 1
_META_KEY = "__metadata__"
# Files written before the one vocabulary of intertask.learners.registry named the kinds so.
LEGACY_KINDS = {"cmac-sarsa": "cmac", "rbf-sarsa": "rbf", "neural-sarsa": "nn"}


def check_hyperparameters(alpha, gamma, lam, epsilon, min_trace=None):
    """Raise ValueError for Sarsa parameters outside their ranges."""
    for name, value in (("alpha", alpha), ("gamma", gamma), ("lam", lam), ("epsilon", epsilon)):
        if not isinstance(value, (int, float, np.floating, np.integer)) or not math.isfinite(value):
            raise ValueError(f"{name} must be a finite number, got {value!r}")
    if alpha <= 0.0:
        raise ValueError(f"alpha must be > 0, got {alpha}")
    if not 0.0 <= gamma <= 1.0:
        raise ValueError(f"gamma must be in [0, 1], got {gamma}")
    if not 0.0 <= lam <= 1.0:
        raise ValueError(f"lam (lambda) must be in [0, 1], got {lam}")
    if not 0.0 <= epsilon <= 1.0:
        raise ValueError(f"epsilon must be in [0, 1], got {epsilon}")
    if min_trace is not None and not 0.0 <= min_trace < 1.0:
        raise ValueError(f"min_trace must be in [0, 1), got {min_trace}")


def is_whole(x) -> bool:
    """A finite whole number (``20`` or ``20.0``; not ``True``, ``"20"``, ``inf`` or ``nan``)."""
    return isinstance(x, (int, float, np.integer, np.floating)) and not isinstance(x, bool) and math.isfinite(x) and int(x) == x


def memory_limit_bytes() -> int:
    """The machine's physical memory: a learner larger than it can never be trained here."""
    try:
        return int(os.sysconf("SC_PAGE_SIZE") * os.sysconf("SC_PHYS_PAGES"))
    except (AttributeError, ValueError, OSError):  # pragma: no cover - no sysconf: a generous fixed bound
        return 64 << 30


def check_memory(what: str, n_bytes: float) -> None:
    """Refuse, before allocating, a learner whose arrays would not fit in this machine's memory.

    Without it, an option such as ``memory_size = 100000000000`` asks numpy for 800 GB, which either
    fails with a MemoryError deep in the constructor or, with lazy allocation, succeeds and is killed
    later by the operating system.
    """
    limit = memory_limit_bytes()
    if n_bytes > limit:
        raise ValueError(
            f"{what} would need {n_bytes / 2**30:,.1f} GiB of memory, more than this machine's {limit / 2**30:,.1f} GiB; "
            f"choose smaller sizes"
        )


def agent_weight_sets(n_agents: int, shared_weights: bool) -> np.ndarray:
    """Weight set of each agent: its own (default) or one shared by all."""
    if shared_weights:
        return np.zeros(n_agents, dtype=np.int64)
    return np.arange(n_agents, dtype=np.int64)


def _differences(expected: dict, found: dict, keys) -> list[str]:
    out = []
    for k in keys:
        e, f = expected.get(k, "<absent>"), found.get(k, "<absent>")
        if e != f:
            out.append(f"{k}: file has {f!r}, learner has {e!r}")
    return out


class Learner:
    """Base of the learner classes: a kernel of arrays, metadata, ``.npz`` files (see the module docstring).

    Nothing here is particular to one algorithm; :class:`SarsaLearner` adds
    the online decisions and Sarsa's parameters.
    """

    kind = ""
    _module = None  # the learner's module, whose compiled functions take the kernel
    _structure_keys: tuple[str, ...] = ()
    _hyper_keys: tuple[str, ...] = ()
    _check_only_keys: tuple[str, ...] = ("n_weights",)
    _info_keys: tuple[str, ...] = ()
    _weight_fields: tuple[str, ...] = ()

    spec: TaskSpec
    kernel: tuple

    # ---- files --------------------------------------------------------------
    def metadata(self) -> dict:
        meta = {"kind": self.kind, "format": FORMAT_VERSION}
        meta.update(self.spec.as_metadata())
        meta.update(self._extra_metadata())
        return meta

    def _extra_metadata(self) -> dict:  # pragma: no cover - overridden
        return {}

    def save(self, path) -> Path:
        """Write weights and metadata to ``path`` (``.npz`` appended if missing)."""
        path = Path(path)
        if path.suffix != ".npz":
            path = path.with_name(path.name + ".npz")
        arrays = {name: getattr(self.kernel, name) for name in self._weight_fields}
        meta = np.array(json.dumps(self.metadata(), sort_keys=True))
        np.savez_compressed(path, **{_META_KEY: meta}, **arrays)
        return path

    @staticmethod
    def read_file(path) -> tuple[dict, dict]:
        """(metadata, arrays) of a weight file, without pickle.

        Raises FileNotFoundError when there is no such file and ValueError, naming the file and the
        problem, for anything that is not a learner file: not an npz archive (random bytes, a renamed
        text file), a truncated or damaged archive, an array that is not plain numbers (a pickled
        object array is refused, never loaded), missing or malformed metadata.
        """
        arrays = read_npz(path, "learner file")
        meta = json_entry(arrays, _META_KEY, path, "learner file")
        if not isinstance(meta.get("kind"), str):
            raise ValueError(f"{path} is not an intertask learner file (its metadata name no learner kind)")
        if meta["kind"] in LEGACY_KINDS:
            meta["kind"] = LEGACY_KINDS[meta["kind"]]
        for name, a in arrays.items():
            if a.dtype.kind not in "fiub":
                raise ValueError(f"{path}: array {name!r} holds {a.dtype} values, not numbers")
        return meta, arrays

    def load(self, path, check_hyperparameters: bool = True) -> "Learner":
        """Read weights saved by :meth:`save` into this learner.

        Raises ValueError, naming the entries that differ, when the file was
        written by another kind of learner, for another task, with other sizes
        or (unless ``check_hyperparameters=False``) other hyper-parameters, and
        when a weight is NaN or infinite.  Every array is checked before any is
        copied in: a file that is refused leaves the learner as it was.
        """
        meta, arrays = self.read_file(path)
        mine = self.metadata()
        keys = ["kind", "format", "task", "variable_names", "tile_widths", "max_values",
                "min_values", "n_actions", "n_agents", *self._structure_keys,
                *self._check_only_keys]
        if check_hyperparameters:
            keys += list(self._hyper_keys)
        diff = _differences(mine, meta, keys)
        if diff:
            raise ValueError(f"{path} does not match this learner: " + "; ".join(diff))
        checked = {}
        for name in self._weight_fields:
            target = getattr(self.kernel, name)
            if name not in arrays:
                raise ValueError(f"{path} lacks the array {name!r}")
            a = arrays[name]
            if a.shape != target.shape:
                raise ValueError(
                    f"{path}: array {name!r} has shape {a.shape}, "
                    f"learner expects {target.shape}"
                )
            if not np.isfinite(a).all():
                raise ValueError(f"{path}: array {name!r} holds NaN or infinite weights")
            checked[name] = a
        for name, a in checked.items():  # nothing below can fail: shapes and values were checked
            getattr(self.kernel, name)[...] = a
        self.reset_episodes()
        return self

    @classmethod
    def build(cls, task, seed: int = 0, **options) -> "Learner":
        """A fresh learner for ``task`` (the registry's factory; ``seed`` for families that draw initial weights)."""
        return cls(task, **options)

    @classmethod
    def from_file(cls, path) -> "Learner":
        """A new learner built from a file's metadata, with the file's weights.

        The metadata are checked before anything is built from them: a missing entry, a value of the
        wrong type, or sizes that the file's own arrays contradict (``n_agents`` of a billion beside
        weights for three) are refused with a ValueError naming the file, before any allocation.
        """
        meta, arrays = cls.read_file(path)
        if meta.get("kind") != cls.kind:
            raise ValueError(f"{path} holds a {meta.get('kind')!r} learner, not {cls.kind!r}")
        needed = ["task", "variable_names", "max_values", "min_values", "n_actions", "n_agents", *cls._constructor_keys()]
        missing = [k for k in needed if k not in meta]
        if missing:
            raise ValueError(f"{path} is not a complete {cls.kind} learner file: its metadata lack {', '.join(missing)}")
        for k in ("n_actions", "n_agents"):
            if not isinstance(meta[k], int) or isinstance(meta[k], bool) or meta[k] < 1:
                raise ValueError(f"{path}: metadata {k} must be a positive whole number, got {meta[k]!r}")
        # Every weight array has one row per weight set: check the sizes against the arrays actually there.
        sets = 1 if meta.get("shared_weights") else meta["n_agents"]
        for name in cls._weight_fields:
            a = arrays.get(name)
            if a is None:
                raise ValueError(f"{path} lacks the array {name!r}")
            if a.ndim < 1 or a.shape[0] != sets:
                raise ValueError(
                    f"{path}: array {name!r} has shape {a.shape}, but the metadata say {sets} weight set(s) "
                    f"(n_agents {meta['n_agents']}, shared_weights {bool(meta.get('shared_weights'))})"
                )
        try:
            spec = TaskSpec(
                name=meta["task"],
                variable_names=tuple(meta["variable_names"]),
                tile_widths=None if meta.get("tile_widths") is None else tuple(meta["tile_widths"]),
                max_values=tuple(meta["max_values"]),
                min_values=tuple(meta["min_values"]),
                n_actions=meta["n_actions"],
                n_agents=meta["n_agents"],
                task_options=meta.get("task_options"),
            )
            kwargs = {k: meta[k] for k in cls._constructor_keys()}
            learner = cls(spec, **kwargs)
        except (TypeError, ValueError, OverflowError) as exc:
            raise ValueError(f"{path}: its metadata do not describe a valid {cls.kind} learner ({exc})") from None
        return learner.load(path)

    @classmethod
    def _constructor_keys(cls) -> tuple[str, ...]:
        return (*cls._structure_keys, *cls._hyper_keys, *cls._info_keys)

    def reset_episodes(self) -> None:
        """Forget any episode in progress (weights are kept); a learner with episode state overrides it."""


class SarsaLearner(Learner):
    """An online SMDP learner of the Sarsa(lambda) family (kind ``online-smdp``).

    What only these learners have: a decision at each SMDP step through the
    compiled functions of their module, and Sarsa's alpha, gamma, lambda and
    epsilon (:meth:`set_hyperparameters`).  The tile widths they may need
    come from the task's :class:`TaskSpec`.
    """

    # ---- decisions (thin wrappers over the compiled functions) -------------
    def _agent(self, agent) -> int:
        n = self.spec.n_agents
        if int(agent) != agent or not 0 <= agent < n:
            raise ValueError(f"agent must be an integer in [0, {n}), got {agent!r}")
        return int(agent)

    @staticmethod
    def _rng(rng, rng_i):
        if not (isinstance(rng, np.ndarray) and rng.dtype == np.uint64 and rng.ndim == 1):
            raise ValueError("rng must be a 1-d uint64 array from intertask.rng.world_seeds")
        if int(rng_i) != rng_i or not 0 <= rng_i < rng.shape[0]:
            raise ValueError(f"rng_i must index rng (length {rng.shape[0]}), got {rng_i!r}")
        return int(rng_i)

    def start_episode(self, agent, state, rng, rng_i=0) -> int:
        agent, rng_i = self._agent(agent), self._rng(rng, rng_i)
        s = check_state(state, self.spec.n_vars)
        return int(self._module.start_episode(self.kernel, agent, s, rng, rng_i))

    def step(self, agent, reward, state, rng, rng_i=0) -> int:
        agent, rng_i = self._agent(agent), self._rng(rng, rng_i)
        s = check_state(state, self.spec.n_vars)
        if not self.kernel.in_episode[agent]:
            raise ValueError(f"step() for agent {agent} before its start_episode()")
        return int(self._module.step(self.kernel, agent, float(reward), s, rng, rng_i))

    def end_episode(self, agent, reward) -> None:
        self._module.end_episode(self.kernel, self._agent(agent), float(reward))

    def greedy_action(self, agent, state, rng, rng_i=0) -> int:
        agent, rng_i = self._agent(agent), self._rng(rng, rng_i)
        s = check_state(state, self.spec.n_vars)
        return int(self._module.greedy_action(self.kernel, agent, s, rng, rng_i))

    def q_values(self, agent, state) -> np.ndarray:
        """Q(s, a) of every action for ``agent`` (no learning, no random numbers)."""
        s = check_state(state, self.spec.n_vars)
        return np.array(self._module.q_values(self.kernel, self._agent(agent), s))

    # ---- hyper-parameters ---------------------------------------------------
    def set_hyperparameters(self, **changes) -> None:
        """Change Sarsa parameters in place (e.g. ``epsilon=0`` to evaluate)."""
        allowed = {"alpha", "gamma", "lam", "epsilon"}
        unknown = set(changes) - allowed
        if unknown:
            raise ValueError(f"cannot change {sorted(unknown)}; changeable: {sorted(allowed)}")
        if "lam" in changes and (changes["lam"] > 0) != (self.kernel.lam > 0):
            raise ValueError("lam cannot be switched between 0 and > 0 after construction")
        new = {k: getattr(self.kernel, k) for k in allowed}
        new.update({k: float(v) for k, v in changes.items()})
        check_hyperparameters(new["alpha"], new["gamma"], new["lam"], new["epsilon"])
        self.kernel = self.kernel._replace(**{k: float(v) for k, v in changes.items()})

    def reset_episodes(self) -> None:
        """Forget every agent's current episode (weights are kept)."""
        self.kernel.in_episode[:] = 0
        for name in ("n_traces",):
            if hasattr(self.kernel, name):
                getattr(self.kernel, name)[:] = 0
        if hasattr(self.kernel, "trace_slot"):
            self.kernel.trace_slot[...] = -1
