"""Experiment specs (TOML): what a transfer experiment runs, validated before any work.

A spec names a source and a target task, the learner, the transfer, and the
protocol of the papers -- amounts of source training, thresholds, averaging
window, maximum target time, trials, base seed.  What a task's sections and
options hold comes from the task registry (:mod:`intertask.envs.registry`),
what the learner and its transfer accept from the learner registry
(:mod:`intertask.learners.registry`); this module names neither.  A Keepaway
spec (seed 000)::

    name = "seed000-table2-cmac"
    paper = "Taylor, Stone & Liu (seed 000), Table 2"

    [source]                      # the source task
    task = "keepaway"             # a registered task (default keepaway); the target names the same one
    keepers = 3
    takers = 2
    field = 25.0

    [target]                      # the target task
    keepers = 4
    takers = 3
    field = 25.0

    [learner]
    family = "cmac"               # a registered learner (cmac | rbf | nn); ``fa`` is the older key for it
                                  # other keys are the learner's options

    [transfer]
    mapping = "full"              # the task's mappings (Keepaway: full | incomplete, seed 002's chi_H / chi_I)
    source_agent = 0              # the learner's transfer options (here: the source keeper every target keeper copies)

    [protocol]
    source_episodes = [0, 10, 50, 250, 500, 1000, 3000]   # one row each; 0 = learning from scratch
    thresholds = [9.0]            # seconds of hold time
    window = 1000                 # episodes in the moving average
    max_target_hours = 60.0       # trials that never reach a threshold get this and are counted
    trials = 30
    base_seed = 0
    chunk_hours = 0.25            # target training between threshold checks
    cap = "target"                # what max_target_hours caps: "target" time, or "total" (source + target) time
    server = 9                    # the task's options (Keepaway): 9 | 19
    observation = "noisy"         # noisy | full
    turnover = 5                  # cycles a taker must have the ball: 5 on the papers' 9.4.5 server, 4 since 10.0.4
    synch_mode = false            # the see timing of a synchronous server run

    [quick]                       # what --quick changes (fewer trials; say so everywhere)
    trials = 3

    [[variant]]                   # extra transfer rows with their own mapping / transfer options (seed 002's rho_I, half-links)
    name = "rho_I"                # the row's label (unique)
    mapping = "incomplete"        # default: [transfer].mapping
    links = "half"                # any of the learner's transfer options; the rest come from [transfer]
    source_episodes = [5]         # default: every non-zero protocol.source_episodes

    [[control]]                   # extra rows without transfer (seed 000's controls)
    name = "weights 1.0"
    init = "constant"             # the learner's controls (Sarsa: constant | random)
    value = 1.0                   # the control's values (constant: value; random: low, high)

Times (``max_target_hours``, ``chunk_hours``, the results) are in the task's
time unit: simulated hours for Keepaway.

Every field is checked: an unknown or missing field, or a value of the wrong
type or outside the allowed set, is reported with its name and the allowed
values, before any trial starts.
"""

from __future__ import annotations

import copy
import hashlib
import json
import math
import tomllib
import zlib
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from intertask._lazy import resolve
from intertask.envs.registry import get_task, task_names
from intertask.learners.registry import get_learner, learner_names
from intertask.schema import Field


class SpecError(ValueError):
    """An invalid experiment spec (the message names the field)."""


_TOP = {"name", "paper", "description", "source", "target", "learner", "transfer", "protocol", "quick", "control", "variant"}
DEFAULT_TASK = "keepaway"  # specs written before the task registry name no task
_PROTOCOL = {
    "source_episodes": Field(list, required=True),
    "thresholds": Field(list, required=True),
    "window": Field(int, default=1000),
    "max_target_hours": Field((int, float), required=True),
    "trials": Field(int, required=True),
    "base_seed": Field(int, default=0),
    "chunk_hours": Field((int, float), default=0.25),
    # what max_target_hours caps: "target" (the target training of each trial, seed 000) or "total" (source + target:
    # seed 001 Table 2's arithmetic, where a failed trial counts the cap as its total); see trial.py
    "cap": Field(str, default="target", choices=("target", "total")),
}
_QUICK = ("trials", "max_target_hours", "source_episodes", "thresholds", "window")


@dataclass(frozen=True)
class Condition:
    """One row of the table: an amount of source training and a transfer, or a control."""

    key: str  # stable name, used in the results store and for seeding
    label: str
    source_episodes: int
    init: str  # "scratch", "transfer", or a control of the learner family ("constant", "random")
    values: tuple = ()  # the control's values, as (name, value) pairs
    transfer: tuple = ()  # a [[variant]] row's mapping and transfer options, as (name, value) pairs (override [transfer])

    def seed(self, base_seed: int, trial: int) -> int:
        """The trial's seed: a hash of (base seed, condition, trial index)."""
        ss = np.random.SeedSequence([int(base_seed), zlib.crc32(self.key.encode()), int(trial)])
        return int(ss.generate_state(1, dtype=np.uint32)[0] & 0x7FFFFFFF)

    @property
    def control_values(self) -> dict:
        return dict(self.values)


def control_key(name: str) -> str:
    return "control-" + name.lower().replace(" ", "-")


def variant_key(name: str) -> str:
    return name.lower().replace(" ", "-")


@dataclass(frozen=True)
class ExperimentSpec:
    raw: dict
    quick: bool = False

    # ------------------------------------------------------------------ access
    @property
    def name(self) -> str:
        return self.raw["name"] + ("-quick" if self.quick else "")

    @property
    def paper(self) -> str:
        return self.raw.get("paper", "")

    @property
    def task(self) -> str:
        return self.raw["source"].get("task", DEFAULT_TASK)

    @property
    def task_family(self):
        return get_task(self.task)

    @property
    def source(self) -> dict:
        return {k: v for k, v in self.raw["source"].items() if k != "task"}

    @property
    def target(self) -> dict:
        return {k: v for k, v in self.raw["target"].items() if k != "task"}

    @property
    def learner(self) -> dict:
        return self.raw["learner"]

    @property
    def learner_family(self) -> str:
        lr = self.raw["learner"]
        return lr["family"] if "family" in lr else lr["fa"]

    @property
    def learner_options(self) -> dict:
        return {k: v for k, v in self.raw["learner"].items() if k not in ("fa", "family")}

    @property
    def transfer(self) -> dict:
        return self.raw.get("transfer", {})

    @property
    def mapping(self) -> str:
        return self.transfer.get("mapping", self.task_family.mappings[0] if self.task_family.mappings else "")

    @property
    def transfer_options(self) -> dict:
        """What goes to the learner's rho (``nn_mode`` is the older spec key of the network's ``mode``)."""
        opts = {k: v for k, v in self.transfer.items() if k not in ("mapping", "mapping_file")}
        if "nn_mode" in opts:
            opts["mode"] = opts.pop("nn_mode")
        return opts

    @property
    def protocol(self) -> dict:
        p = dict(self.raw["protocol"])
        if self.quick:
            p.update(self.raw.get("quick", {}))
        return p

    @property
    def task_options(self) -> dict:
        """The task's options from [protocol], defaults filled in (Keepaway: server, observation, turnover, synch_mode)."""
        fam = self.task_family
        return fam.options_with_defaults({k: v for k, v in self.protocol.items() if k in fam.options})

    @property
    def thresholds(self) -> list[float]:
        return [float(t) for t in self.protocol["thresholds"]]

    @property
    def window(self) -> int:
        return int(self.protocol.get("window", 1000))

    @property
    def trials(self) -> int:
        return int(self.protocol["trials"])

    @property
    def max_target_hours(self) -> float:
        return float(self.protocol["max_target_hours"])

    @property
    def base_seed(self) -> int:
        return int(self.protocol.get("base_seed", 0))

    @property
    def chunk_hours(self) -> float:
        return float(self.protocol.get("chunk_hours", 0.25))

    @property
    def cap(self) -> str:
        """What ``max_target_hours`` caps: ``"target"`` time (the default) or ``"total"`` (source + target) time."""
        return str(self.protocol.get("cap", "target"))

    @property
    def conditions(self) -> list[Condition]:
        rows = []
        for e in self.protocol["source_episodes"]:
            e = int(e)
            if e == 0:
                rows.append(Condition("scratch", "0 (scratch)", 0, "scratch"))
            else:
                rows.append(Condition(f"transfer-{e}", str(e), e, "transfer"))
        family = get_learner(self.learner_family)
        for c in self.raw.get("control", []):
            ctl = family.controls[c["init"]]
            values = tuple((k, float(c.get(k, f.default))) for k, f in ctl.values.items())
            rows.append(Condition(control_key(c["name"]), c["name"], 0, c["init"], values))
        for v in self.raw.get("variant", []):
            amounts = v.get("source_episodes", [e for e in self.protocol["source_episodes"] if int(e) > 0])
            overrides = tuple(sorted((k, val) for k, val in v.items() if k not in ("name", "source_episodes")))
            for e in amounts:
                rows.append(Condition(f"transfer-{int(e)}-{variant_key(v['name'])}", f"{int(e)} {v['name']}", int(e), "transfer", transfer=overrides))
        return rows

    def hash(self) -> str:
        """Hash of everything that changes results (the canonical JSON of the effective spec)."""
        eff = copy.deepcopy(self.raw)
        eff.pop("description", None)
        eff.pop("paper", None)
        eff["protocol"] = self.protocol
        eff.pop("quick", None)
        eff["_quick"] = self.quick
        files = [s["mapping_file"] for s in [self.transfer, *self.raw.get("variant", [])] if "mapping_file" in s]
        if files:  # only specs that use mapping files hash them, so every other spec keeps its hash
            eff["_mapping_files"] = {f: mapping_file_digest(f) for f in files}
        return hashlib.sha256(json.dumps(eff, sort_keys=True).encode()).hexdigest()[:16]

    def to_json(self) -> str:
        return json.dumps({"spec": self.raw, "quick": self.quick}, sort_keys=True)


def _err(path: str, msg: str):
    raise SpecError(f"spec field '{path}': {msg}")


def _check_keys(section: dict, allowed, path: str, required=()):
    for k in section:
        if k not in allowed:
            _err(f"{path}.{k}" if path else k, f"unknown field; allowed fields are: {', '.join(sorted(allowed))}")
    for k in required:
        if k not in section:
            _err(f"{path}.{k}" if path else k, "missing (required)")


def _check_type(value, types, path):
    if isinstance(value, bool) or not isinstance(value, types):
        names = types.__name__ if isinstance(types, type) else " or ".join(t.__name__ for t in types)
        _err(path, f"must be {names}, got {value!r}")


def _check_fields(sec: dict, fields: dict, path: str, extra=()):
    """Unknown, missing and ill-typed fields of ``sec`` against a registry schema."""
    _check_keys(sec, set(fields) | set(extra), path, required=[k for k, f in fields.items() if f.required])
    for k, f in fields.items():
        if k in sec:
            why = f.check(sec[k], f"{path}.{k}")
            if why:
                _err(f"{path}.{k}" if path else k, why)


def _check_task(sec, path, family, options):
    if not isinstance(sec, dict):
        _err(path, f"must be a table with {', '.join(family.section)}")
    _check_fields(sec, family.section, path, extra=("task",))
    try:
        return family.build({k: v for k, v in sec.items() if k != "task"}, options, 0)
    except ValueError as exc:
        _err(path, str(exc))


def _check_protocol_section(sec: dict, where: str, family):
    if "source_episodes" in sec:
        se = sec["source_episodes"]
        if not isinstance(se, list) or not se or not all(isinstance(e, int) and not isinstance(e, bool) and e >= 0 for e in se):
            _err(f"{where}.source_episodes", f"must be a non-empty list of whole numbers >= 0, got {se!r}")
        if len(set(se)) != len(se):
            _err(f"{where}.source_episodes", f"has repeated values: {se!r}")
    if "thresholds" in sec:
        th = sec["thresholds"]
        m = family.metric
        if not isinstance(th, list) or not th:
            _err(f"{where}.thresholds", f"must be a non-empty list of {m.name} values in {m.unit}, got {th!r}")
        for t in th:
            why = m.check_threshold(t)
            if why:
                _err(f"{where}.thresholds", f"threshold {t!r}: {why}")
        if len(set(th)) != len(th):
            _err(f"{where}.thresholds", f"has repeated values: {th!r}")
    for k in ("trials", "window"):
        if k in sec and (isinstance(sec[k], bool) or not isinstance(sec[k], int) or sec[k] < 1):
            _err(f"{where}.{k}", f"must be a whole number >= 1, got {sec[k]!r}")
    for k in ("max_target_hours", "chunk_hours"):
        if k in sec:
            v = sec[k]
            if isinstance(v, bool) or not isinstance(v, (int, float)) or not (v > 0 and math.isfinite(v)):
                _err(f"{where}.{k}", f"must be a positive, finite number of {family.time_unit}, got {v!r}")


def _unaccepted_option(learner, task, name: str, exc: TypeError) -> tuple[str, str]:
    """The spec field and one line for a learner option its constructor refused (a TypeError)."""
    import inspect
    import re

    from intertask.learners.registry import resolve

    m = re.search(r"unexpected keyword argument '(\w+)'", str(exc))
    if m is None:
        return "learner", f"an option is not accepted by the {name} learner: {exc}"
    try:
        params = _learner_options(inspect, resolve(learner.build), learner, task)
    except Exception:  # noqa: BLE001 -- the list is a courtesy; the option's name is the message
        params = []
    accepts = f" (it accepts: {', '.join(params)})" if params else ""
    return f"learner.{m.group(1)}", f"not an option of the {name} learner{accepts}"


def _learner_options(inspect, build, learner, task) -> list[str]:
    """The options a spec's [learner] may pass: the factory's own keywords, or, where it forwards
    ``**options`` to a constructor, that constructor's parameters with defaults (less what the
    factory sets itself: the seed and, for NFQ, the skill)."""
    sig = inspect.signature(build)
    if not any(v.kind == v.VAR_KEYWORD for v in sig.parameters.values()):
        return [k for k in sig.parameters if k not in ("task", "seed")]
    owner = getattr(build, "__self__", None)
    cls = owner if isinstance(owner, type) else type(learner.new(task, seed=0))
    return [k for k, v in inspect.signature(cls.__init__).parameters.items()
            if v.default is not v.empty and v.kind not in (v.VAR_POSITIONAL, v.VAR_KEYWORD) and k not in ("seed", "skill")]


def _check_mapping_file(sec: dict, path: str, source_task, target_task) -> None:
    """A mapping file (``intertask mapping learn --out``) must exist and fit both tasks; it replaces ``mapping``."""
    if "mapping_file" not in sec:
        return
    if "mapping" in sec:
        _err(f"{path}.mapping_file", "give a mapping kind or a mapping file, not both")
    _check_type(sec["mapping_file"], str, f"{path}.mapping_file")
    from intertask.transfer.mapping import load_mapping

    try:
        load_mapping(sec["mapping_file"], source_task, target_task)
    except (ValueError, FileNotFoundError) as exc:
        _err(f"{path}.mapping_file", str(exc))


def mapping_file_digest(path: str) -> str:
    """The file's content hash: a changed mapping file is a changed experiment."""
    try:
        return hashlib.sha256(Path(path).read_bytes()).hexdigest()[:16]
    except OSError:
        return "missing"


def _rows(raw: dict, key: str):
    """(path, table) of each row of an array of tables such as [[control]], after checking its shape."""
    rows = raw.get(key, [])
    if not isinstance(rows, list):
        _err(key, f"must be an array of tables ([[{key}]])")
    for i, row in enumerate(rows):
        if not isinstance(row, dict):
            _err(f"{key}[{i}]", "must be a table")
        yield f"{key}[{i}]", row


def _check_row_name(row: dict, path: str, seen: dict, key_of, what: str) -> None:
    """A row's name: a non-empty string, unique once case and spaces are ignored (it keys the results store)."""
    _check_type(row["name"], str, f"{path}.name")
    if not row["name"].strip():
        _err(f"{path}.name", "must be a non-empty name")
    k = key_of(row["name"])
    if k in seen:
        _err(f"{path}.name", f"repeats the {what} name {seen[k]!r} (names are compared ignoring case and spaces)")
    seen[k] = row["name"]


def validate(raw: dict, quick: bool = False) -> ExperimentSpec:
    """Check every field of a parsed spec; raise :class:`SpecError` naming the first bad one."""
    if not isinstance(raw, dict):
        raise SpecError("an experiment spec must be a TOML table")
    if "curriculum" in raw and "protocol" not in raw:
        raise SpecError("this file is a curriculum of phases (seed 004), not a transfer experiment: run it with 'intertask hfo curriculum FILE'")
    _check_keys(raw, _TOP, "", required=("name", "source", "target", "learner", "protocol"))
    _check_type(raw["name"], str, "name")
    # the name is the default experiment directory (runs/NAME): '..' or '.' would be runs/ itself or above it
    if not raw["name"].strip() or raw["name"].strip(".") == "" or any(c in raw["name"] for c in "/\\\0"):
        _err("name", f"must be a non-empty name without slashes, other than '.' or '..', got {raw['name']!r}")
    # the task
    for path in ("source", "target"):
        if not isinstance(raw[path], dict):
            _err(path, "must be a table")
    task_name = raw["source"].get("task", DEFAULT_TASK)
    if not isinstance(task_name, str) or task_name not in task_names():
        _err("source.task", f"unknown task {task_name!r}; allowed values: {', '.join(task_names())}")
    if raw["target"].get("task", DEFAULT_TASK) != task_name:
        _err("target.task", f"must name the source's task {task_name!r} (the harness maps between two sizes of one task), got {raw['target'].get('task', DEFAULT_TASK)!r}")
    family = get_task(task_name)
    # the protocol, with the task's options
    pr = raw["protocol"]
    if not isinstance(pr, dict):
        _err("protocol", "must be a table")
    _check_fields(pr, {**_PROTOCOL, **family.options}, "protocol")
    _check_protocol_section(pr, "protocol", family)
    q = raw.get("quick", {})
    if not isinstance(q, dict):
        _err("quick", "must be a table")
    _check_keys(q, set(_QUICK) | set(family.options), "quick")  # [quick] may also change the task's options (NEAT's episodes)
    _check_fields({k: v for k, v in q.items() if k in family.options}, {k: f for k, f in family.options.items() if k in q}, "quick")
    _check_protocol_section(q, "quick", family)
    options = {k: v for k, v in {**pr, **(q if quick else {})}.items() if k in family.options}
    source_task = _check_task(raw["source"], "source", family, options)
    target_task = _check_task(raw["target"], "target", family, options)
    if family.check_pair is not None:
        why = resolve(family.check_pair)(raw["source"], raw["target"])
        if why:
            _err("target", why)
    # the learner
    lr = raw["learner"]
    if not isinstance(lr, dict):
        _err("learner", "must be a table")
    key = "family" if "family" in lr else "fa"
    if "family" in lr and "fa" in lr:
        _err("learner.fa", "give the learner once, as family (fa is its older name)")
    if key not in lr:
        _err("learner.family", f"missing (required); allowed values: {', '.join(learner_names())}")
    if lr[key] not in learner_names():
        _err(f"learner.{key}", f"unknown learner {lr[key]!r}; allowed values: {', '.join(learner_names())}")
    learner = get_learner(lr[key])
    if learner.kind not in family.trainers:
        _err(f"learner.{key}", f"the {task_name} task cannot train {lr[key]!r} learners ({learner.kind}); it trains: {', '.join(sorted(family.trainers))}")
    # the transfer
    tr = raw.get("transfer", {})
    if not isinstance(tr, dict):
        _err("transfer", "must be a table")
    allowed = {"mapping", "mapping_file", *learner.transfer_options} | ({"nn_mode"} if "mode" in learner.transfer_options else set())
    _check_keys(tr, allowed, "transfer")
    _check_mapping_file(tr, "transfer", source_task, target_task)
    if "mapping" in tr and (not isinstance(tr["mapping"], str) or tr["mapping"] not in family.mappings):
        _err("transfer.mapping", f"unknown mapping {tr['mapping']!r}; allowed values: {', '.join(family.mappings)}")
    for k, v in tr.items():
        f = learner.transfer_options.get("mode" if k == "nn_mode" else k)
        if f is not None:
            why = f.check(v, f"transfer.{k}")
            if why:
                _err(f"transfer.{k}", why)
    if "source_agent" in tr and not 0 <= tr["source_agent"] < source_task.n_agents:
        _err("transfer.source_agent", f"must be a source agent index 0..{source_task.n_agents - 1}, got {tr['source_agent']}")
    # the controls
    names: dict[str, str] = {}
    for path, c in _rows(raw, "control"):
        for k in ("name", "init"):
            if k not in c:
                _err(f"{path}.{k}", "missing (required)")
        _check_row_name(c, path, names, control_key, "control")
        if c["init"] not in learner.controls:
            _err(f"{path}.init", f"unknown initialisation {c['init']!r}; allowed values: {', '.join(learner.controls)}")
        ctl = learner.controls[c["init"]]
        _check_fields(c, ctl.values, path, extra=("name", "init"))
        if ctl.check is not None:
            why = resolve(ctl.check)({k: c[k] for k in ctl.values if k in c})
            if why:
                _err(path, why)
    # the transfer variants: extra rows with their own mapping and transfer options
    names = {}
    for path, v in _rows(raw, "variant"):
        _check_keys(v, {"name", "source_episodes", "mapping", "mapping_file", *learner.transfer_options}, path, required=("name",))
        _check_mapping_file(v, path, source_task, target_task)
        _check_row_name(v, path, names, variant_key, "variant")
        if "mapping" in v and (not isinstance(v["mapping"], str) or v["mapping"] not in family.mappings):
            _err(f"{path}.mapping", f"unknown mapping {v['mapping']!r}; allowed values: {', '.join(family.mappings)}")
        for k, f in learner.transfer_options.items():
            if k in v:
                why = f.check(v[k], f"{path}.{k}")
                if why:
                    _err(f"{path}.{k}", why)
        if "source_episodes" in v:
            se = v["source_episodes"]
            if not isinstance(se, list) or not se or not all(isinstance(e, int) and not isinstance(e, bool) and e >= 1 for e in se) or len(set(se)) != len(se):
                _err(f"{path}.source_episodes", f"must be a non-empty list of distinct whole numbers >= 1, got {se!r}")
    # the learner's own options are checked by building one
    opts = {k: v for k, v in lr.items() if k not in ("fa", "family")}
    try:
        learner.new(source_task, seed=0, **opts)
    except TypeError as exc:
        _err(*_unaccepted_option(learner, source_task, lr[key], exc))
    except (ValueError, MemoryError) as exc:
        _err("learner", str(exc) or type(exc).__name__)
    return ExperimentSpec(raw, quick)


def load_spec(path, quick: bool = False) -> ExperimentSpec:
    path = Path(path)
    if not path.exists():
        raise FileNotFoundError(f"experiment spec {path} does not exist")
    if not path.is_file():
        raise SpecError(f"experiment spec {path} is a {'directory' if path.is_dir() else 'special file'}, not a TOML file")
    try:
        text = path.read_bytes().decode("utf-8")  # TOML is UTF-8; a binary or UTF-16 file is named here
    except UnicodeDecodeError as exc:
        raise SpecError(f"{path} is not a UTF-8 text file, so not a TOML spec (byte {exc.start}: {exc.reason})") from None
    except OSError as exc:
        raise SpecError(f"cannot read experiment spec {path}: {exc.strerror or exc}") from None
    try:
        raw = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise SpecError(f"{path} is not valid TOML: {exc}") from None
    return validate(raw, quick)
