"""Take finished trials from another experiment that ran the very same trials.

Two specs can share rows of their tables: seed 002's Figure 2 has seed 001
Table 2's scratch, rho5 and rho10 rows (Taylor, Whiteson & Stone, the same
protocol and seeds), at thresholds 7.0-8.5 s where seed 001 goes on to 9.0 s.
A trial's result is a function of its seed and of every spec field that
:func:`~intertask.experiments.trial.run_trial` reads; the thresholds only
decide when the target training stops, never what it computes before.  So a
trial of the other run answers this spec's trial exactly when

* the two specs agree in every field a trial reads (tasks, learner, transfer,
  protocol less ``thresholds``, ``trials`` and ``source_episodes``, QUICK or
  not, the digests of mapping files);
* the condition is the same (its key, which seeds it, its source training,
  initialisation, control values and transfer overrides);
* the other run's thresholds include all of this spec's.

Its times at this spec's thresholds are then copied unchanged.  The rest of
the row (``target_episodes``, ``target_sim_hours``, ``final_moving_average_s``,
``curve``, ``wall_s``) describes the trial as it ran, which may be longer than
this spec would have trained; the row says so in ``reused_from``.
"""

from __future__ import annotations

import copy
import dataclasses
import json
from pathlib import Path

from intertask.experiments.spec import ExperimentSpec, mapping_file_digest
from intertask.experiments.store import ResultsStore

# what a trial does not read: names, prose, and the table's shape
_NOT_READ = ("name", "paper", "description", "quick", "control", "variant")
_PROTOCOL_NOT_READ = ("thresholds", "trials", "source_episodes")


class ReuseError(ValueError):
    """The other run's trials are not this spec's (the message names the difference)."""


def trial_inputs(spec: ExperimentSpec) -> dict:
    """Every spec field that a trial's computation reads, beyond its condition."""
    eff = copy.deepcopy(spec.raw)
    for k in _NOT_READ:
        eff.pop(k, None)
    eff["protocol"] = {k: v for k, v in spec.protocol.items() if k not in _PROTOCOL_NOT_READ}
    eff["quick"] = spec.quick
    files = [s["mapping_file"] for s in [spec.transfer, *spec.raw.get("variant", [])] if "mapping_file" in s]
    eff["mapping_file_digests"] = {f: mapping_file_digest(f) for f in files}
    return eff


def _first_difference(a, b, path: str = "") -> str | None:
    if isinstance(a, dict) and isinstance(b, dict):
        for k in sorted(set(a) | set(b)):
            where = f"{path}.{k}" if path else k
            if k not in a or k not in b:
                return f"{where} ({'absent' if k not in a else json.dumps(a[k])} here, {'absent' if k not in b else json.dumps(b[k])} there)"
            d = _first_difference(a[k], b[k], where)
            if d:
                return d
        return None
    return None if a == b else f"{path} ({json.dumps(a)} here, {json.dumps(b)} there)"


def _same_condition(a, b) -> bool:
    return dataclasses.replace(a, label="") == dataclasses.replace(b, label="")


def reusable_rows(spec: ExperimentSpec, other_dir, wanted: set[tuple[str, int]]) -> list[dict]:
    """The other run's rows for the (condition key, trial) pairs in ``wanted``, cut to this spec's thresholds.

    Raises :class:`ReuseError` (one line) when the other run's trials are not
    this spec's; pairs the other run has not finished are simply left out.
    """
    other_dir = Path(other_dir)
    try:
        store = ResultsStore(other_dir, readonly=True)
    except FileNotFoundError:
        raise ReuseError(f"--reuse {other_dir}: no results there (expected {other_dir / 'results.sqlite'})") from None
    try:
        text = store.spec_json()
        if text is None:
            raise ReuseError(f"--reuse {other_dir}: its store records no spec")
        doc = json.loads(text)
        other = ExperimentSpec(doc["spec"], bool(doc["quick"]))
        rows = store.rows()
    finally:
        store.close()
    diff = _first_difference(trial_inputs(spec), trial_inputs(other))
    if diff:
        raise ReuseError(f"--reuse {other_dir}: its trials are not this spec's: they differ in {diff}")
    missing = [t for t in spec.thresholds if t not in other.thresholds]
    if missing:
        raise ReuseError(f"--reuse {other_dir}: its thresholds ({', '.join(map(str, other.thresholds))}) "
                         f"lack {', '.join(map(str, missing))} of this spec")
    ours = {c.key: c for c in spec.conditions}
    theirs = {c.key: c for c in other.conditions}
    shared = {k for k in ours if k in theirs and _same_condition(ours[k], theirs[k])}
    out = []
    for row in rows:
        key = row["condition"]
        if key not in shared or (key, row["trial"]) not in wanted:
            continue
        new = dict(row)
        new["label"] = ours[key].label
        new["spec_hash"] = spec.hash()
        for field in ("target_hours", "reached", "total_hours"):
            new[field] = {str(t): row[field][str(t)] for t in spec.thresholds}
        new["reused_from"] = {"run": str(other_dir), "spec_hash": row["spec_hash"], "experiment": other.name}
        out.append(new)
    return out
