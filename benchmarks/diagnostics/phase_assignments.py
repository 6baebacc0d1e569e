"""Diagnostic: how much one synchronous run's see-phase assignment moves the benchmark numbers.

In a synchronous-mode run every player keeps the visual phase it connected
with for the whole run (``perception.py``, ``SEE_FRESH``), so a measurement
such as the rcssserver 19 reference -- one server session per policy -- is
one draw of the five players' phases, not an average over them.  The model
draws each world's phases at random; this script plays ``--assignments``
worlds (each its own draw) for ``--episodes`` episodes each and prints the
spread of the per-world means beside the reference:

    python benchmarks/diagnostics/phase_assignments.py [--policy hand] [--assignments 80] [--episodes 300] [--workers 2]

Each per-world mean carries its own sampling noise (about SD / sqrt(episodes)),
which widens the spread a little; the script prints that noise too.
"""

from __future__ import annotations

import argparse
import json
import sys
import time

import numpy as np

from intertask.envs.keepaway.core import ENDED_LIMIT, ENDED_OUT
from intertask.envs.keepaway.env import Keepaway

REFERENCE_19 = {"hold": (2.93, 0.50), "random": (5.28, 0.25), "hand": (10.16, 0.57)}  # mean s, out share (fidelity.py)


def play(policy: str, server: int, seed: int, world: int, episodes: int) -> dict:
    task = Keepaway(3, 2, 20.0, server, 4, policy, n_worlds=1, seed=seed, first_world=world, observation="noisy", synch_mode=True)
    phases = "".join(str(int(x)) for x in task.state.see_phase[0])
    d, e = task.run_episodes(episodes)
    finished = e[0] != ENDED_LIMIT
    s = d[0][finished] / 10.0
    return {"world": world, "phases": phases, "mean_s": float(s.mean()), "sem_s": float(s.std(ddof=1) / np.sqrt(len(s))), "out": float((e[0][finished] == ENDED_OUT).mean())}


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--policy", choices=tuple(REFERENCE_19), default="hand")
    ap.add_argument("--assignments", type=int, default=80)
    ap.add_argument("--episodes", type=int, default=300)
    ap.add_argument("--server", type=int, choices=(9, 19), default=19)
    ap.add_argument("--workers", type=int, default=1)
    ap.add_argument("--seed", type=int, default=0)
    args = ap.parse_args()
    if args.assignments < 2 or args.episodes < 2:
        ap.error("--assignments and --episodes must be at least 2")
    t0 = time.perf_counter()
    worlds = range(args.assignments)
    if args.workers == 1:
        rows = [play(args.policy, args.server, args.seed, w, args.episodes) for w in worlds]
    else:
        from joblib import Parallel, delayed

        rows = Parallel(n_jobs=args.workers)(delayed(play)(args.policy, args.server, args.seed, w, args.episodes) for w in worlds)
    means = np.array([r["mean_s"] for r in rows])
    noise = float(np.mean([r["sem_s"] for r in rows]))
    pct = np.percentile(means, [5, 25, 50, 75, 95])
    print(f"DIAGNOSTIC: 3v2 20x20, server {args.server}, noisy observation, synchronous see schedule, {args.policy}; {args.assignments} phase assignments x {args.episodes} episodes")
    print(f"per-assignment mean hold: average {means.mean():.2f} s, SD {means.std(ddof=1):.2f} s (sampling noise of one about {noise:.2f} s); 5/25/50/75/95 %: " + " / ".join(f"{x:.2f}" for x in pct))
    line = {"pct": [round(float(x), 2) for x in pct]}
    if args.server == 19:
        ref = REFERENCE_19[args.policy][0]
        below = float((means <= ref).mean())
        print(f"rcssserver 19 (one run, phases unknown): {ref:.2f} s; {100 * below:.0f} % of the assignments hold it or less")
        line["share_at_or_below_reference"] = below
    order = sorted(rows, key=lambda r: r["mean_s"])
    print("lowest: " + ", ".join(f"{r['phases']} {r['mean_s']:.2f}" for r in order[:3]) + "; highest: " + ", ".join(f"{r['phases']} {r['mean_s']:.2f}" for r in order[-3:]) + "  (phases of keepers 1-3, takers 1-2)")
    print(json.dumps({"benchmark": "diagnostic_phase_assignments", "diagnostic": True, "policy": args.policy, "server": args.server, "episodes": args.episodes, "wall_s": round(time.perf_counter() - t0, 1), **line, "rows": rows}))
    return 0


if __name__ == "__main__":
    sys.exit(main())
