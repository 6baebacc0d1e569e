"""The NEAT learner's settings: one TOML file of defaults, validated, rendered for neat-python.

:func:`load_settings` reads ``defaults.toml`` (every value the papers leave
open, each with its reason) and, optionally, a user file that overrides any
subset of its keys.  Every key is checked against :data:`SCHEMA`: an unknown
section or key, a value of the wrong type or out of its range is refused
with one line naming it (``neat config: genome.conn_add_prob must be in [0,
1], got 1.5``).  :func:`neat_config` turns validated settings into a
``neat.Config`` for a task of ``n_inputs`` inputs and ``n_outputs`` outputs
(neat-python parses only INI files, so the settings are written to a
temporary INI and parsed by neat-python's own reader, which checks them a
second time).
"""

from __future__ import annotations

import copy
import math
import os
import re
import tempfile
import tomllib
from pathlib import Path

DEFAULTS_PATH = Path(__file__).with_name("defaults.toml")

_RATE = (float, 0.0, 1.0)
_NONNEG = (float, 0.0, math.inf)
_ANY = (float, -math.inf, math.inf)
_ACTIVATIONS = ("sigmoid", "tanh", "relu", "identity")  # the ones intertask.networks can evaluate
_INIT_TYPES = ("gaussian", "uniform")

SCHEMA: dict[str, dict[str, tuple]] = {
    "population": {"size": (int, 2, 100_000)},  # other keys: a task family name -> size (checked the same way)
    "genome": {
        "feed_forward": (bool,),
        "initial_connection": (str, ("full_direct", "full_nodirect", "unconnected")),
        "num_hidden": (int, 0, 1000),
        "conn_add_prob": _RATE,
        "node_add_prob": _RATE,
        "conn_delete_prob": _RATE,
        "node_delete_prob": _RATE,
        "single_structural_mutation": (bool,),
        "compatibility_disjoint_coefficient": _NONNEG,
        "compatibility_weight_coefficient": _NONNEG,
        "activation_default": (str, _ACTIVATIONS),
        "activation_options": (list, _ACTIVATIONS),
        "activation_mutate_rate": _RATE,
        "aggregation_default": (str, ("sum",)),
        "aggregation_options": (list, ("sum",)),
        "aggregation_mutate_rate": _RATE,
        "enabled_default": (str, ("true", "false")),
        "enabled_mutate_rate": _RATE,
        **{f"{a}_{k}": spec for a in ("weight", "bias", "response") for k, spec in (
            ("init_mean", _ANY), ("init_stdev", _NONNEG), ("init_type", (str, _INIT_TYPES)), ("mutate_rate", _RATE),
            ("replace_rate", _RATE), ("mutate_power", _NONNEG), ("max_value", _ANY), ("min_value", _ANY))},
    },
    "species": {"compatibility_threshold": (float, 0.0, math.inf)},
    "stagnation": {
        "species_fitness_func": (str, ("max", "min", "mean", "median")),
        "max_stagnation": (int, 1, 100_000),
        "species_elitism": (int, 0, 1000),
    },
    "reproduction": {
        "elitism": (int, 0, 1000),
        "survival_threshold": (float, 0.0, 1.0),
        "min_species_size": (int, 1, 1000),
    },
}
_NEAT_SECTION = {"genome": "DefaultGenome", "species": "DefaultSpeciesSet", "stagnation": "DefaultStagnation", "reproduction": "DefaultReproduction"}


class NEATConfigError(ValueError):
    """A NEAT settings file or value that cannot be used (one line naming the key)."""


def _fail(msg: str):
    raise NEATConfigError(f"neat config: {msg}")


def _check_value(path: str, value, spec: tuple):
    kind = spec[0]
    if kind is bool:
        if not isinstance(value, bool):
            _fail(f"{path} must be true or false, got {value!r}")
        return
    if kind is int:
        if isinstance(value, bool) or not isinstance(value, int):
            _fail(f"{path} must be a whole number, got {value!r}")
    elif kind is float:
        if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
            _fail(f"{path} must be a finite number, got {value!r}")
    elif kind is str:
        if not isinstance(value, str) or value not in spec[1]:
            _fail(f"{path} must be one of {', '.join(spec[1])}, got {value!r}")
        return
    elif kind is list:
        if not isinstance(value, list) or not value or any(v not in spec[1] for v in value):
            _fail(f"{path} must be a non-empty list of {', '.join(spec[1])}, got {value!r}")
        return
    lo, hi = spec[1], spec[2]
    if not lo <= value <= hi:
        _fail(f"{path} must be in [{lo:g}, {hi:g}], got {value!r}")


def validate_settings(settings: dict) -> dict:
    """Check every section and key of ``settings`` (a full or partial settings table); returns it."""
    if not isinstance(settings, dict):
        _fail("settings must be a table of sections")
    for section, table in settings.items():
        if section not in SCHEMA:
            _fail(f"unknown section [{section}]; sections are: {', '.join(SCHEMA)}")
        if not isinstance(table, dict):
            _fail(f"[{section}] must be a table")
        for key, value in table.items():
            if section == "population":
                if not re.fullmatch(r"[a-z][a-z_]*", key):
                    _fail(f"population.{key} is not a task family name (lower-case letters)")
                _check_value(f"population.{key}", value, SCHEMA["population"]["size"])
                continue
            if key not in SCHEMA[section]:
                _fail(f"unknown key {section}.{key}; [{section}] keys are: {', '.join(SCHEMA[section])}")
            _check_value(f"{section}.{key}", value, SCHEMA[section][key])
    g = settings.get("genome", {})
    for a in ("weight", "bias", "response"):
        lo, hi = g.get(f"{a}_min_value"), g.get(f"{a}_max_value")
        if lo is not None and hi is not None and lo > hi:
            _fail(f"genome.{a}_min_value ({lo:g}) exceeds genome.{a}_max_value ({hi:g})")
    if "activation_default" in g and "activation_options" in g and g["activation_default"] not in g["activation_options"]:
        _fail(f"genome.activation_default {g['activation_default']!r} is not among genome.activation_options")
    for k in ("weight_mutate_rate", "bias_mutate_rate"):
        r = k.replace("mutate", "replace")
        if k in g and r in g and g[k] + g[r] > 1.0 + 1e-12:
            _fail(f"genome.{k} + genome.{r} must be at most 1 (both are per-gene probabilities of one draw), got {g[k] + g[r]:g}")
    return settings


def _read_toml(path) -> dict:
    path = Path(path)
    if not path.is_file():
        _fail(f"{path} does not exist")
    try:
        return tomllib.loads(path.read_text())
    except tomllib.TOMLDecodeError as exc:
        _fail(f"{path} is not valid TOML: {exc}")
    except UnicodeDecodeError:
        _fail(f"{path} is not a text file")


def load_settings(path=None, overrides: dict | None = None) -> dict:
    """The defaults, then the keys of the TOML file ``path``, then ``overrides`` ({section: {key: value}}); validated."""
    settings = validate_settings(_read_toml(DEFAULTS_PATH))
    for layer in (_read_toml(path) if path is not None else None, overrides):
        if not layer:
            continue
        validate_settings(layer)
        for section, table in layer.items():
            settings.setdefault(section, {}).update(copy.deepcopy(table))
    return validate_settings(settings)


def population_size(settings: dict, task_name: str) -> int:
    """The population size for a task: its family's entry in [population] (the name without its size), else ``size``."""
    family = re.match(r"[a-z]+", str(task_name).lower())
    table = settings["population"]
    if family and family.group() in table and family.group() != "size":
        return int(table[family.group()])
    return int(table["size"])


def _ini_value(value) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, list):
        return " ".join(value)
    return str(value)


def neat_config(settings: dict, n_inputs: int, n_outputs: int, pop_size: int, genome_type=None):
    """A ``neat.Config`` for networks of ``n_inputs`` inputs and ``n_outputs`` outputs (neat-python parses it).

    ``genome_type``: the genome class, by default :class:`intertask.learners.neat.genome.Genome`
    (neat-python's ``DefaultGenome`` with faster loops and the same draws); ``neat.DefaultGenome`` also works.
    """
    import neat

    if genome_type is None:
        from intertask.learners.neat.genome import Genome as genome_type

    lines = [
        "[NEAT]",
        "fitness_criterion = max",
        "fitness_threshold = 1e300",  # never used: the trainer decides when to stop
        "no_fitness_termination = true",
        "reset_on_extinction = false",  # an extinction would silently discard a transferred population; species_elitism prevents it
        f"pop_size = {int(pop_size)}",
        "",
        f"[{genome_type.__name__}]",  # neat-python reads a genome class's keys from the section of its name
        f"num_inputs = {int(n_inputs)}",
        f"num_outputs = {int(n_outputs)}",
    ]
    for section, neat_section in _NEAT_SECTION.items():
        if section != "genome":
            lines += ["", f"[{neat_section}]"]
        lines += [f"{k} = {_ini_value(v)}" for k, v in settings[section].items()]
        if section == "genome":
            lines += ["structural_mutation_surer = default"]
    fd, path = tempfile.mkstemp(suffix=".ini", prefix="intertask-neat-")
    try:
        with os.fdopen(fd, "w") as f:
            f.write("\n".join(lines) + "\n")
        try:
            return neat.Config(genome_type, neat.DefaultReproduction, neat.DefaultSpeciesSet, neat.DefaultStagnation, path)
        except (RuntimeError, NameError, ValueError) as exc:  # neat-python's own checks
            _fail(str(exc).splitlines()[0])
    finally:
        os.unlink(path)
