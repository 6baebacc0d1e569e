"""SJS decisions per second in the batched, compiled evaluation (one process).

    python benchmarks/sjs_speed.py [--episodes 20000] [--repeats 3] [--json]

A decision is one timestep of one episode (200 per episode).  Rows: the
three baselines on 2 and 4 job types (``evaluate``); a NEAT-sized
population of 50 direct-link sigmoid networks, 5 episodes each, as one
generation's fitness evaluation (``evaluate_networks``); and the batched
Python-side step API (``SJSBatch.step`` with FIFO actions chosen in numpy)
for comparison.  Each row is the best of ``--repeats`` runs after a warm-up
(compilation is not timed).
"""

from __future__ import annotations

import argparse
import json
import time

import numpy as np

from intertask.envs.sjs.env import ServerJobScheduling
from intertask.envs.sjs.evaluate import evaluate, evaluate_networks
from intertask.networks import FeedForwardNetworks


def _best(repeats, fn, *args):
    fn(*args)  # warm-up: compile / load the cache
    best = float("inf")
    for _ in range(repeats):
        t0 = time.perf_counter()
        fn(*args)
        best = min(best, time.perf_counter() - t0)
    return best


def _generations(task, nets, generations):
    for g in range(generations):
        evaluate_networks(task, nets, 5, seed=0, first_episode=5 * g)


def _step_api_fifo(task, n):
    batch = task.batch(n, seed=0)
    big = np.iinfo(np.int64).max
    while not batch.done[0]:
        batch.step(np.where(batch.counts > 0, batch.oldest, big).argmin(axis=1))


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--episodes", type=int, default=20_000)
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--json", action="store_true")
    args = ap.parse_args(argv)
    rows = []
    for job_types in (2, 4):
        for policy in ("random", "fifo", "greedy"):
            s = _best(args.repeats, evaluate, job_types, policy, args.episodes, 0)
            rows.append({"what": f"evaluate {policy}", "job_types": job_types, "decisions": args.episodes * 200, "wall_s": s})
        task = ServerJobScheduling(job_types)
        n = task.n_inputs
        nets = FeedForwardNetworks.from_linear(np.random.default_rng(0).normal(size=(50, n, n)), activation="sigmoid")
        gens = max(1, args.episodes // 250)
        s = _best(args.repeats, _generations, task, nets, gens)
        rows.append({"what": "evaluate_networks 50 x 5 episodes (one generation)", "job_types": job_types, "decisions": gens * 250 * 200, "wall_s": s})
        n_batch = 1024
        s = _best(args.repeats, _step_api_fifo, task, n_batch)
        rows.append({"what": f"SJSBatch.step, {n_batch} episodes, FIFO in numpy", "job_types": job_types, "decisions": n_batch * 200, "wall_s": s})
    for r in rows:
        r["decisions_per_s"] = r["decisions"] / r["wall_s"]
    if args.json:
        print(json.dumps(rows))
        return
    print(f"{'':52s} {'job types':>9s} {'decisions/s':>13s}")
    for r in rows:
        print(f"{r['what']:52s} {r['job_types']:9d} {r['decisions_per_s']:13,.0f}")


if __name__ == "__main__":
    main()
