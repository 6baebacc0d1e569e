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
  not);
* the condition is the same (its key, which seeds it, its source training,
  initialisation, control values and transfer overrides);
* the other run's thresholds include all of this spec's.

Its times at this spec's thresholds are then copied unchanged, and the row
says where it came from (``reused_from``; a row reused twice keeps its first
origin).  A trial that reached all of this spec's thresholds would have
stopped there, earlier than it ran: its ``curve`` is cut at the last of them,
and ``target_episodes``, ``target_sim_hours`` and ``final_moving_average_s``,
which this spec's run would have had different, are None, the values as it
ran kept in ``reused_from["as_run"]``.  A trial that did not reach them all
trained to the same budget in both runs, and its row is kept whole.

As with resuming a run, the code that computed the other run's trials is
taken to be today's; each row names the code that computed it (``code``,
:func:`intertask.provenance.code_version`), kept as it was in a reused row,
so a table mixed across commits shows it.  Files the
spec names are checked through the other run's spec hash, which includes
their digests.
"""

from __future__ import annotations

import copy
import dataclasses
import json
from pathlib import Path

from intertask.experiments.spec import ExperimentSpec
from intertask.experiments.store import ResultsStore, StoreError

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
    from intertask.experiments.report import load

    other_dir = Path(other_dir)
    if not (other_dir / "results.sqlite").exists():
        raise ReuseError(f"--reuse {other_dir}: no results there (expected {other_dir / 'results.sqlite'})")
    try:
        other, rows = load(other_dir)  # the recorded spec, validated; the store opened read-only
        with ResultsStore(other_dir, readonly=True) as store:
            recorded_hash = store.spec_hash()
    except (StoreError, FileNotFoundError) as exc:
        raise ReuseError(f"--reuse {other_dir}: {exc}") from None
    if recorded_hash != other.hash():  # the hash holds the digests of mapping files as they were then
        raise ReuseError(f"--reuse {other_dir}: its recorded spec hash {recorded_hash} is not its spec's today ({other.hash()}): "
                         f"a mapping file its spec names has changed since those trials ran")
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
    our_hash = spec.hash()
    out = []
    for row in rows:
        key = row["condition"]
        if key not in shared or (key, row["trial"]) not in wanted:
            continue
        new = dict(row)
        new["label"] = ours[key].label
        new["spec_hash"] = our_hash
        for field in ("target_hours", "reached", "total_hours"):
            new[field] = {str(t): row[field][str(t)] for t in spec.thresholds}
        origin = row.get("reused_from") or {"run": str(other_dir), "spec_hash": row["spec_hash"], "experiment": other.name}
        if all(new["reached"].values()):  # this spec's run would have stopped at its last threshold
            last = max(new["target_hours"].values())
            if "as_run" not in origin:  # a row reused twice keeps the first run's values
                origin = {**origin, "as_run": {k: row[k] for k in ("target_episodes", "target_sim_hours", "final_moving_average_s")}}
            new["curve"] = [p for p in row["curve"] if p[0] <= last + 1e-9]
            new.update(target_episodes=None, target_sim_hours=None, final_moving_average_s=None)
        new["reused_from"] = origin
        out.append(new)
    return out
