"""Inter-task mappings, written in the tasks' own variable and action names.

An :class:`InterTaskMapping` from a source task to a target task holds

* ``chi_x``: for each target state variable, the source state variable it
  corresponds to, or ``None``;
* ``chi_a``: for each target action, the source action, or ``None``;
* ``chi_p``, where actions carry continuous parameters (HFO's
  ``Dash(power, direction)``; :mod:`intertask.envs.spaces`): for each
  parameter of a mapped target action, the parameter of its source action,
  by default the one of the same name (``None`` where the source action has
  no such parameter).  Integer actions have none and need nothing.

A mapping may be partial (an *incomplete* mapping): target variables or
actions left out, or mapped to ``None``, have no source.  Names are checked
against both tasks when the mapping is built; a name that a task does not
have is refused with a message that names it.

:func:`keepaway_mapping` builds the papers' hand-coded mappings between
Keepaway N v M and N' v M' (N' >= N, M' >= M): every target object keeps its
name if the source has it, a new keeper maps to the last source keeper and a
new taker to the last source taker (seed 000 Table 1, seed 002 Table 4
``chi_H``), and "pass to a new keeper" maps to "pass to the last keeper".  The
``incomplete`` variant (seed 002 ``chi_I``) leaves the new objects unmapped.
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field


def _names(task, attr: str) -> tuple[str, ...]:
    names = getattr(task, attr, None)
    if names is None:
        raise TypeError(f"{type(task).__name__} has no {attr}; pass a task or a learner TaskSpec")
    return tuple(str(n) for n in names)


@dataclass(frozen=True)
class InterTaskMapping:
    """chi_X and chi_A between two tasks (see the module docstring)."""

    source_variables: tuple[str, ...]
    target_variables: tuple[str, ...]
    source_actions: tuple[str, ...]
    target_actions: tuple[str, ...]
    chi_x: dict = field(default_factory=dict)
    chi_a: dict = field(default_factory=dict)
    name: str = "mapping"
    source_parameters: dict = field(default_factory=dict)  # action -> its parameter names (parameterized actions)
    target_parameters: dict = field(default_factory=dict)
    chi_p: dict = field(default_factory=dict)  # (target action, target parameter) -> source parameter

    def __post_init__(self):
        chi_x = {t: self.chi_x.get(t) for t in self.target_variables}
        chi_a = {t: self.chi_a.get(t) for t in self.target_actions}
        for key in self.chi_x:
            if key not in self.target_variables:
                raise ValueError(f"mapping {self.name!r}: chi_X names target state variable {key!r}, which the target task does not have (it has {', '.join(self.target_variables)})")
        for key in self.chi_a:
            if key not in self.target_actions:
                raise ValueError(f"mapping {self.name!r}: chi_A names target action {key!r}, which the target task does not have (it has {', '.join(self.target_actions)})")
        for key, val in chi_x.items():
            if val is not None and val not in self.source_variables:
                raise ValueError(f"mapping {self.name!r}: chi_X maps {key!r} to {val!r}, which the source task does not have (it has {', '.join(self.source_variables)})")
        for key, val in chi_a.items():
            if val is not None and val not in self.source_actions:
                raise ValueError(f"mapping {self.name!r}: chi_A maps {key!r} to {val!r}, which the source task does not have (it has {', '.join(self.source_actions)})")
        object.__setattr__(self, "chi_x", chi_x)
        object.__setattr__(self, "chi_a", chi_a)
        object.__setattr__(self, "chi_p", self._parameter_map(chi_a))

    def _parameter_map(self, chi_a: dict) -> dict:
        for (a, par) in self.chi_p:
            if par not in self.target_parameters.get(a, ()):
                raise ValueError(f"mapping {self.name!r}: chi_P names parameter {par!r} of target action {a!r}, which it does not have (it has: {', '.join(self.target_parameters.get(a, ())) or 'none'})")
        out = {}
        for a, src in chi_a.items():
            for par in self.target_parameters.get(a, ()):
                have = self.source_parameters.get(src, ()) if src is not None else ()
                s = self.chi_p.get((a, par), par if par in have else None)
                if s is not None and s not in have:
                    raise ValueError(f"mapping {self.name!r}: chi_P maps {a}.{par} to {s!r}, which source action {src!r} does not have (it has: {', '.join(have) or 'none'})")
                out[(a, par)] = None if src is None else s
        return out

    @classmethod
    def between(cls, source, target, chi_x: dict, chi_a: dict, name: str = "mapping", chi_p: dict | None = None) -> "InterTaskMapping":
        """A mapping between two task-like objects (``variable_names``, ``action_names`` or an ``action_set``)."""
        from intertask.envs.spaces import action_set_of

        def params(task):
            try:
                acts = action_set_of(task)
            except TypeError:
                return {}
            return {a: acts.parameter_names(a) for a in acts.names if acts.parameters[a]}

        return cls(
            _names(source, "variable_names"),
            _names(target, "variable_names"),
            _names(source, "action_names"),
            _names(target, "action_names"),
            dict(chi_x),
            dict(chi_a),
            name,
            params(source),
            params(target),
            dict(chi_p or {}),
        )

    # index views, for transfer functionals
    def variable_index_map(self) -> list[int | None]:
        """For each target variable index, the source variable index (or None)."""
        return [None if s is None else self.source_variables.index(s) for s in (self.chi_x[t] for t in self.target_variables)]

    def action_index_map(self) -> list[int | None]:
        return [None if s is None else self.source_actions.index(s) for s in (self.chi_a[t] for t in self.target_actions)]

    @property
    def is_complete(self) -> bool:
        return all(v is not None for v in self.chi_x.values()) and all(a is not None for a in self.chi_a.values())

    def check_tasks(self, source, target) -> None:
        """Refuse to apply the mapping between tasks whose names differ from its own."""
        for what, mine, theirs in (
            ("source state variables", self.source_variables, _names(source, "variable_names")),
            ("target state variables", self.target_variables, _names(target, "variable_names")),
            ("source actions", self.source_actions, _names(source, "action_names")),
            ("target actions", self.target_actions, _names(target, "action_names")),
        ):
            if tuple(mine) != tuple(theirs):
                raise ValueError(f"mapping {self.name!r} was built for other {what}: {mine} vs {theirs}")

    def table(self) -> str:
        """The mapping as Markdown rows (target -> source)."""
        lines = ["| target | source |", "| --- | --- |"]
        for t in self.target_variables:
            lines.append(f"| {t} | {self.chi_x[t] or '(none)'} |")
        for t in self.target_actions:
            lines.append(f"| {t} | {self.chi_a[t] or '(none)'} |")
        return "\n".join(lines)

    def to_dict(self) -> dict:
        d = {"name": self.name, "chi_x": dict(self.chi_x), "chi_a": dict(self.chi_a)}
        if self.chi_p:
            d["chi_p"] = {f"{a}.{p}": s for (a, p), s in self.chi_p.items()}
        return d


_OBJECT = re.compile(r"\b([KT])(\d+)\b")


def keepaway_object_map(source_keepers: int, source_takers: int, target_keepers: int, target_takers: int, incomplete: bool = False) -> dict[str, str | None]:
    """Target player -> source player: the same player where it exists, else the last source
    keeper / taker (``incomplete``: None)."""
    if target_keepers < source_keepers or target_takers < source_takers:
        raise ValueError(
            f"keepaway mappings go from fewer to more players: {source_keepers}v{source_takers} -> "
            f"{target_keepers}v{target_takers} has fewer players in the target"
        )
    m: dict[str, str | None] = {}
    for i in range(1, target_keepers + 1):
        m[f"K{i}"] = f"K{i}" if i <= source_keepers else (None if incomplete else f"K{source_keepers}")
    for j in range(1, target_takers + 1):
        m[f"T{j}"] = f"T{j}" if j <= source_takers else (None if incomplete else f"T{source_takers}")
    return m


def _rename(name: str, objects: dict[str, str | None]) -> str | None:
    missing = False

    def sub(match):
        nonlocal missing
        new = objects.get(match.group(0))
        if new is None:
            missing = True
            return match.group(0)
        return new

    out = _OBJECT.sub(sub, name)
    return None if missing else out


def keepaway_mapping(source, target, incomplete: bool = False) -> InterTaskMapping:
    """The papers' hand-coded mapping from Keepaway ``source`` to ``target`` (task objects).

    Variables and actions are renamed object by object with
    :func:`keepaway_object_map`: ``dist(K1,K4)`` -> ``dist(K1,K3)``,
    ``min_ang(K4,K1,T)`` -> ``min_ang(K3,K1,T)``, ``dist(T3,C)`` ->
    ``dist(T2,C)``, ``pass(K4)`` -> ``pass(K3)``.
    """
    objects = keepaway_object_map(source.keepers, source.takers, target.keepers, target.takers, incomplete)
    src_vars = set(_names(source, "variable_names"))
    src_acts = set(_names(source, "action_names"))
    chi_x = {}
    for t in _names(target, "variable_names"):
        s = _rename(t, objects)
        chi_x[t] = s if s in src_vars else None
    chi_a = {}
    for t in _names(target, "action_names"):
        s = _rename(t, objects)
        chi_a[t] = s if s in src_acts else None
    kind = "incomplete" if incomplete else "full"
    return InterTaskMapping.between(
        source, target, chi_x, chi_a,
        name=f"keepaway {source.keepers}v{source.takers} -> {target.keepers}v{target.takers} ({kind})",
    )


MAPPING_FILE_FORMAT = "intertask-mapping"  # what `intertask mapping learn --out` writes


def mapping_from_dict(d: dict, source, target, name: str | None = None) -> InterTaskMapping:
    """An :class:`InterTaskMapping` between two tasks from its dict (``to_dict``'s shape); names are checked against both tasks."""
    if not isinstance(d, dict) or not isinstance(d.get("chi_x"), dict) or not isinstance(d.get("chi_a"), dict):
        raise ValueError("a mapping is a table with chi_x and chi_a (target name -> source name or null)")
    for part in ("chi_x", "chi_a", "chi_p"):
        for k, v in d.get(part, {}).items():
            if not isinstance(k, str) or not (v is None or isinstance(v, str)):
                raise ValueError(f"mapping {part} entries must map a name to a name or null, got {k!r}: {v!r}")
    chi_p = {}
    for k, v in d.get("chi_p", {}).items():  # written by to_dict as "action.parameter"
        action, dot, par = k.rpartition(".")
        if not dot:
            raise ValueError(f"mapping chi_p keys are 'action.parameter', got {k!r}")
        chi_p[(action, par)] = v
    return InterTaskMapping.between(source, target, d["chi_x"], d["chi_a"], name=name or str(d.get("name", "mapping")), chi_p=chi_p)


def load_mapping(path, source, target) -> InterTaskMapping:
    """The mapping in a file written by ``intertask mapping learn --out`` (or by hand in its shape), for two tasks.

    ValueError, naming the file, for a file that is not such a mapping or
    that names a variable or action one of the tasks lacks.
    """
    import json
    from pathlib import Path

    path = Path(path)
    if not path.is_file():
        raise FileNotFoundError(f"mapping file {path} does not exist")
    try:
        d = json.loads(path.read_text())
    except (ValueError, UnicodeDecodeError) as exc:
        raise ValueError(f"mapping file {path} is not JSON ({exc})") from None
    if not isinstance(d, dict) or d.get("format") != MAPPING_FILE_FORMAT or "mapping" not in d:
        raise ValueError(f"mapping file {path} is not an intertask mapping (no format {MAPPING_FILE_FORMAT!r} with a mapping)")
    m = d["mapping"]
    try:
        mapping = mapping_from_dict(m, source, target, name=f"{m.get('name', 'mapping') if isinstance(m, dict) else 'mapping'} ({path.name})")
    except ValueError as exc:
        raise ValueError(f"mapping file {path}: {exc}") from None
    unknown = sorted(set(m) - {"name", "chi_x", "chi_a", "chi_p"})
    if unknown:
        raise ValueError(f"mapping file {path}: unknown key {unknown[0]!r} in its mapping (it has name, chi_x, chi_a and optionally chi_p)")
    # A file names every target variable and action (null: unmapped), as `intertask mapping learn` writes it, so
    # that a file made for other tasks (3v2 -> 3v2 in a 3v2 -> 4v3 spec) is refused instead of half unmapped.
    for part, names, what in (("chi_x", mapping.target_variables, "state variable"), ("chi_a", mapping.target_actions, "action")):
        missing = [n for n in names if n not in m[part]]
        if missing:
            raise ValueError(f"mapping file {path}: {part} leaves out target {what} {missing[0]!r} (write it as null to leave it unmapped); "
                             "was the file made for other tasks?")
    return mapping
