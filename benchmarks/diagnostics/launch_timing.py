"""Diagnostic: how the launch timing of one synchronous run moves the benchmark numbers.

A synchronous server reads messages only at its thinks (80, 180 and 280 ms
of the 300-ms see pattern), so the think at which it reads a player's
``(init)`` fixes that player's see phase for the whole run: 2, 4 or 3 for
the think of cycle A, B or C (``perception.INIT_THINK_PHASE``).
keepaway.sh launches the keepers together and the takers 2 s later; the
model takes the nominal count, 40 pre-game thinks of 50 ms, which reads the
takers' inits one think of the pattern after the keepers'.  A real run's
gap is 2 s plus the script's own overhead, and a pre-game think lasts 50 ms
plus the wait for the clients' ``(done)``, so a real run may also read them
39 or 41 thinks later: the same think of the pattern, or two later.

This script plays every launch of 3v2 -- the keepers read at the think of
A, B or C, the takers 0, 1 or 2 thinks of the pattern later -- on the same
worlds, and prints each launch and each offset's pooled figures beside the
real server's:

    python benchmarks/diagnostics/launch_timing.py [--episodes 2000] [--workers 2] [--server 19] [--seed 0]

``--episodes`` is per launch.  Labelled DIAGNOSTIC: only offset 1 is the
model's default.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from common import POLICIES, episode_jobs, play_jobs, reference_19  # noqa: E402

from intertask.players.perception import INIT_THINK_PHASE, TAKER_LAUNCH_THINKS  # noqa: E402

THINK_NAMES = "ABC"


def launch_schedule(keepers_think: int, offset: int) -> str:
    """The five-digit see_phase.py schedule of a 3v2 launch: keepers read at ``keepers_think``, takers ``offset`` thinks of the pattern later."""
    return str(INIT_THINK_PHASE[keepers_think]) * 3 + str(INIT_THINK_PHASE[(keepers_think + offset) % 3]) * 2


def pooled(rows: list[dict]) -> dict:
    """Finished-episode mean and out-share over launches played with the same episode count."""
    n = sum(r["finished"] for r in rows)
    return {"mean_hold_finished_s": sum(r["mean_hold_finished_s"] * r["finished"] for r in rows) / n, "ended_out_of_finished": sum(r["ended_out_of_finished"] * r["finished"] for r in rows) / n}


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--episodes", type=int, default=2000, help="episodes per launch")
    ap.add_argument("--server", type=int, choices=(9, 19), default=19)
    ap.add_argument("--workers", type=int, default=1)
    ap.add_argument("--seed", type=int, default=0)
    args = ap.parse_args()
    if args.episodes < 2:
        ap.error(f"--episodes must be at least 2, got {args.episodes}")
    if args.workers < 1:
        ap.error(f"--workers must be at least 1, got {args.workers}")
    default_offset = TAKER_LAUNCH_THINKS % 3
    jobs = episode_jobs(args.episodes, args.workers)
    print(f"DIAGNOSTIC: 3v2 20x20, server {args.server}, noisy observation, synchronous; {args.episodes} episodes per launch; the model's launch is offset {default_offset}", flush=True)
    t0 = time.perf_counter()
    rows = []
    for offset in (default_offset, *(o for o in range(3) if o != default_offset)):
        group = {p: [] for p in POLICIES}
        for k in range(3):
            schedule = launch_schedule(k, offset)
            line = f"takers +{offset}, keepers at {THINK_NAMES[k]} ({schedule})"
            for policy in POLICIES:
                s = play_jobs(schedule, policy, args.server, args.seed, jobs, args.workers)
                rows.append({"offset": offset, "keepers_think": THINK_NAMES[k], "schedule": schedule, "policy": policy, "server": args.server, **s})
                group[policy].append(s)
                line += f" | {policy} {s['mean_hold_finished_s']:5.2f} s {100 * s['ended_out_of_finished']:4.1f}%"
            print(line + f" (hand std {s['std_s']:.2f}, median {s['median_s']:.1f})", flush=True)
        line = f"takers +{offset}, all three launches   "
        for policy in POLICIES:
            s = pooled(group[policy])
            line += f" | {policy} {s['mean_hold_finished_s']:5.2f} s {100 * s['ended_out_of_finished']:4.1f}%"
        print(line + ("   <- the model" if offset == default_offset else ""), flush=True)
    if args.server == 19:
        ref = reference_19()
        print("rcssserver 19 (one run per policy)       " + "".join(f" | {p} {ref[p]['mean']:5.2f} s {100 * ref[p]['out']:4.1f}%" for p in POLICIES) + f" (hand std {ref['hand']['std']:.2f}, median {ref['hand']['median']:.1f})")
    print(json.dumps({"benchmark": "diagnostic_launch_timing", "diagnostic": True, "episodes_per_launch": args.episodes, "seed": args.seed, "wall_s": round(time.perf_counter() - t0, 1), "rows": rows}))
    return 0


if __name__ == "__main__":
    sys.exit(main())
