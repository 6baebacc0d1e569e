"""Run the missing trials of an experiment, locally or on a Ray cluster.

Locally (``backend="local"``) trials run on a process pool of
``workers`` processes (default all cores, capped to the trials;
:mod:`intertask._pool`, which stops its workers on Ctrl-C and when the parent
dies); with ``backend="ray"`` the same
trial function runs as Ray tasks on the cluster at ``address`` (or on a local
Ray instance), at most ``workers`` at a time when it is given.  Either way
results come back as trials finish, and the main
process commits each to the results store at once.
"""

from __future__ import annotations

import sys
import time
from contextlib import closing

from intertask._pool import cap_workers, check_backend, imap, ray_imap
from intertask.experiments.reuse import reusable_rows
from intertask.experiments.spec import ExperimentSpec
from intertask.experiments.store import ResultsStore
from intertask.experiments.trial import run_trial


def _trial_job(spec_raw, quick, condition, trial):
    from intertask.experiments.spec import ExperimentSpec as _Spec

    return run_trial(_Spec(spec_raw, quick), condition, trial)


class _Progress:
    """trials done / total, elapsed, estimated time left -- on stderr."""

    def __init__(self, total: int, already: int, label: str, enabled: bool):
        self.total = total
        self.done = already
        self.label = label
        self.enabled = enabled
        self.t0 = time.perf_counter()
        self.new = 0
        if enabled:
            self._print()

    def step(self):
        self.done += 1
        self.new += 1
        if self.enabled:
            self._print()

    def _print(self):
        el = time.perf_counter() - self.t0
        left = (self.total - self.done) * el / self.new if self.new else float("nan")
        eta = "?" if left != left else _fmt(left)
        end = "\n" if self.done >= self.total else ""
        print(f"\r{self.label}: trials {self.done}/{self.total}, elapsed {_fmt(el)}, left ~{eta}   ", end=end, file=sys.stderr, flush=True)


def _fmt(s: float) -> str:
    s = int(round(s))
    return f"{s // 3600}:{s % 3600 // 60:02d}:{s % 60:02d}" if s >= 3600 else f"{s // 60}:{s % 60:02d}"


def run_experiment(spec: ExperimentSpec, out_dir, workers: int | None = None, backend: str = "local", address: str | None = None,
                   progress: bool = True, reuse=None) -> dict:
    """Run every (condition, trial) not yet in ``out_dir``'s store; returns counts and wall time.

    ``reuse``: another experiment directory whose finished trials are this
    spec's own (:mod:`intertask.experiments.reuse`); they are copied in
    instead of run again.
    """
    check_backend(backend, address)  # before the store is bound to the spec: a refused run leaves nothing behind
    # another run's trials are checked before this directory is touched: a refused --reuse binds nothing
    offered = reusable_rows(spec, reuse, {(c.key, t) for t in range(spec.trials) for c in spec.conditions}) if reuse is not None else []
    store = ResultsStore(out_dir)
    try:
        store.bind(spec.hash(), spec.to_json())
        done = store.done()
        reused = 0
        for row in offered:
            if (row["condition"], row["trial"]) not in done:
                store.add(row)
                done.add((row["condition"], row["trial"]))
                reused += 1
        # Trial-major: a run stopped early has about as many trials of every condition, so its
        # partial table compares the rows (each trial is seeded by itself: the order changes no result).
        jobs = [(c, t) for t in range(spec.trials) for c in spec.conditions if (c.key, t) not in done]
        total = len(spec.conditions) * spec.trials
        bar = _Progress(total, total - len(jobs), spec.name + (" [QUICK]" if spec.quick else ""), progress)
        t0 = time.perf_counter()
        if jobs and backend == "ray":
            for row in ray_imap(_trial_job, [(spec.raw, spec.quick, c, t) for c, t in jobs], workers, address):
                store.add(row)
                bar.step()
        elif jobs:
            # Workers capped to the trials and the cores; on Ctrl-C or an error they are terminated, not
            # abandoned (joblib's loky pool kept them computing), and every trial that finished is committed.
            args = [(spec.raw, spec.quick, c, t) for c, t in jobs]
            with closing(imap(_trial_job, args, cap_workers(workers, len(jobs)), ordered=False)) as results:
                for row in results:
                    store.add(row)
                    bar.step()
        return {"ran": len(jobs), "reused": reused, "total": total, "wall_s": time.perf_counter() - t0}
    finally:
        store.close()
