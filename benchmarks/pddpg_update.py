"""P-DDPG's costs on CPU: one minibatch update (batch 32) and one greedy action, full seed 004 networks.

    python benchmarks/pddpg_update.py [--updates 200] [--json]

The learner is seed 004's (actor and critic of 1024-512-256-128, one torch
thread, as ``intertask.learners.pddpg`` sets it), its replay memory filled
with 5,000 random transitions of HFO's 59 features.  Reported: the median
and the 90th percentile of ``update()`` in milliseconds, after 20 warm-up
updates, and of one ``act`` on a single observation (the per-step cost of a
training episode).  With 0.1 updates per step, a training step costs about
``act + 0.1 x update`` plus the world's few microseconds.
"""

from __future__ import annotations

import argparse
import json
import time

import numpy as np

from intertask.learners.pddpg import PDDPG


def _times(fn, n):
    out = []
    for _ in range(n):
        t0 = time.perf_counter()
        fn()
        out.append(1000.0 * (time.perf_counter() - t0))
    return np.array(out)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--updates", type=int, default=200)
    ap.add_argument("--json", action="store_true")
    args = ap.parse_args(argv)
    L = PDDPG(59, seed=0)
    rng = np.random.default_rng(0)
    n = 5000
    L.replay.add_episode(rng.uniform(-1, 1, (n, 59)).astype(np.float32), rng.uniform(-1, 1, (n, 10)).astype(np.float32),
                         np.zeros(n, np.float32), rng.uniform(-1, 1, (n, 59)).astype(np.float32), np.zeros(n, bool), L.config.gamma)
    _times(L.update, 20)
    up = _times(L.update, args.updates)
    obs = rng.uniform(-1, 1, (1, 59)).astype(np.float32)
    _times(lambda: L.act(obs, explore=False), 50)
    act = _times(lambda: L.act(obs, explore=False), 500)
    res = {"batch": L.config.batch_size, "hidden": list(L.config.hidden), "update_ms_median": round(float(np.median(up)), 2),
           "update_ms_p90": round(float(np.percentile(up, 90)), 2), "act_ms_median": round(float(np.median(act)), 3),
           "act_ms_p90": round(float(np.percentile(act, 90)), 3)}
    res["step_ms_estimate"] = round(res["act_ms_median"] + L.config.update_ratio * res["update_ms_median"], 3)
    if args.json:
        print(json.dumps(res))
    else:
        print(f"P-DDPG {res['hidden']}, batch {res['batch']}: update {res['update_ms_median']} ms (p90 {res['update_ms_p90']}), "
              f"greedy act {res['act_ms_median']} ms (p90 {res['act_ms_p90']}); a training step about {res['step_ms_estimate']} ms")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
