"""P-DDPG's costs on CPU: one minibatch update (batch 32) and one greedy action, full seed 004 networks.

    python benchmarks/pddpg_update.py [--updates 200] [--json]

The learner is seed 004's (actor and critic of 1024-512-256-128, one torch
thread, as ``intertask.learners.pddpg`` sets it), its replay memory filled
with 5,000 random transitions of HFO's 59 features.  Reported: the median
and the 90th percentile of ``update()`` in milliseconds, after 20 warm-up
updates, and of one ``act`` on a single observation (the per-step cost of a
training episode).  With 0.1 updates per step, a training step costs about
``act + 0.1 x update`` plus the world's few microseconds.

``--reference`` also times, interleaved with the learner's own update so that
both see the same machine load, a twin learner on torch's per-tensor Adam (the
step the learner used before its fused one): the speed-up of the fused step.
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


def _filled(L):
    """``L`` with 5,000 random transitions of HFO's 59 features in its replay memory (seeded: the same each time)."""
    rng = np.random.default_rng(0)
    n = 5000
    L.replay.add_episode(rng.uniform(-1, 1, (n, 59)).astype(np.float32), rng.uniform(-1, 1, (n, 10)).astype(np.float32),
                         np.zeros(n, np.float32), rng.uniform(-1, 1, (n, 59)).astype(np.float32), np.zeros(n, bool), L.config.gamma)
    return L


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--updates", type=int, default=200)
    ap.add_argument("--json", action="store_true")
    ap.add_argument("--reference", action="store_true", help="also time torch's per-tensor Adam, interleaved")
    args = ap.parse_args(argv)
    L = _filled(PDDPG(59, seed=0))
    if args.reference:
        import torch

        R = _filled(PDDPG(59, seed=0))
        cfg = R.config
        kw = {"betas": (cfg.adam_beta1, cfg.adam_beta2), "eps": cfg.adam_eps, "foreach": False, "fused": False}
        R.actor_opt = torch.optim.Adam(R.actor.parameters(), lr=cfg.actor_lr, **kw)
        R.critic_opt = torch.optim.Adam(R.critic.parameters(), lr=cfg.critic_lr, **kw)
        _times(R.update, 20)
    _times(L.update, 20)
    if args.reference:
        pairs = [(_times(L.update, 1)[0], _times(R.update, 1)[0]) for _ in range(args.updates)]
        up, ref = np.array([p[0] for p in pairs]), np.array([p[1] for p in pairs])
    else:
        up = _times(L.update, args.updates)
    obs = np.random.default_rng(1).uniform(-1, 1, (1, 59)).astype(np.float32)
    _times(lambda: L.act(obs, explore=False), 50)
    act = _times(lambda: L.act(obs, explore=False), 500)
    res = {"batch": L.config.batch_size, "hidden": list(L.config.hidden), "update_ms_median": round(float(np.median(up)), 2),
           "update_ms_p90": round(float(np.percentile(up, 90)), 2), "act_ms_median": round(float(np.median(act)), 3),
           "act_ms_p90": round(float(np.percentile(act, 90)), 3)}
    res["step_ms_estimate"] = round(res["act_ms_median"] + L.config.update_ratio * res["update_ms_median"], 3)
    if args.reference:
        res["reference_update_ms_median"] = round(float(np.median(ref)), 2)
        res["speedup"] = round(float(np.median(ref) / np.median(up)), 2)
    if args.json:
        print(json.dumps(res))
    else:
        print(f"P-DDPG {res['hidden']}, batch {res['batch']}: update {res['update_ms_median']} ms (p90 {res['update_ms_p90']}), "
              f"greedy act {res['act_ms_median']} ms (p90 {res['act_ms_p90']}); a training step about {res['step_ms_estimate']} ms")
        if args.reference:
            print(f"  torch's per-tensor Adam, interleaved: update {res['reference_update_ms_median']} ms; the fused step is {res['speedup']}x")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
