"""Diagnostic: which see phases make the synchronous see schedule move the numbers?

In a synchronous run each player keeps the visual phase it connected with
(``perception.py``, ``SEE_FRESH``): the server's visual ticks fall at 40, 80,
120, 150, 190, 230, 270 and 300 ms of every 300 ms, a player with
``(change_view normal high)`` gets every fourth, and the think message comes
at 80 ms of each cycle.  So a player's phase 1..4 fixes which of the three
cycles A, B, C of the pattern bring it a see before it must act:

* phase 1: A only; its see of B (at 190 ms) comes after B's think and is used
  one cycle late, for C;
* phase 2: A and C;  phase 3: B and C;  phase 4: A and B -- the schedule every
  player ends up with in an asynchronous run after the client's view
  synchronisation.

The model gives the phases of keepaway.sh's launch (``INIT_THINK_PHASE``):
one for the keepers and the next think's for the takers, so phase 1 never
arises there.  This script plays the same worlds with the players put in
chosen phases (after the task is built; nothing in the package is changed),
beside the model's own phases (``model``) and the asynchronous schedule.
A schedule of five digits puts each player in its own phase (keepers first):
``34444`` asks what one keeper out of step with its teammates costs.
``launch_timing.py`` plays every launch the server can produce.

    python benchmarks/diagnostics/see_phase.py [--episodes 2000] [--workers 2] [--server 19] [--schedules 4,34444]

It is labelled DIAGNOSTIC in its output: the forced phases are not the
model's default.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from common import POLICIES, episode_jobs, play, play_jobs, reference_19  # noqa: E402, F401 (play: the worlds of one schedule)

SCHEDULES = ("model", "1", "2", "3", "4", "async")


def _per_player(schedule: str) -> bool:
    """Five digits 1..4: one see phase per player of 3v2, keepers first."""
    return len(schedule) == 5 and all(c in "1234" for c in schedule)


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--episodes", type=int, default=2000)
    ap.add_argument("--server", type=int, choices=(9, 19), default=19)
    ap.add_argument("--schedules", default=",".join(SCHEDULES), help=f"comma-separated: {', '.join(SCHEDULES)} (model = the model's own phases, keepaway.sh's launch), or five digits 1-4 giving each player's phase, keepers first (34444: keeper 1 in phase 3, everyone else in phase 4)")
    ap.add_argument("--workers", type=int, default=1)
    ap.add_argument("--seed", type=int, default=0)
    args = ap.parse_args()
    schedules = [s.strip() for s in args.schedules.split(",") if s.strip()]
    bad = [s for s in schedules if s not in SCHEDULES and not _per_player(s)]
    if bad or not schedules:
        ap.error(f"--schedules: unknown schedule(s) {bad}; choose from {', '.join(SCHEDULES)}, or five digits 1-4 (one phase per player, keepers first)")
    if args.episodes < 1:
        ap.error(f"--episodes must be at least 1, got {args.episodes}")
    jobs = episode_jobs(args.episodes, args.workers)
    print(f"DIAGNOSTIC (not the model's default): 3v2 20x20, server {args.server}, noisy observation, {args.episodes} episodes per row; players forced into the named see phases", flush=True)
    rows = []
    t0 = time.perf_counter()
    for schedule in schedules:
        line = f"{'phases ' + schedule if schedule not in ('model', 'async') else schedule + (' phases (launch)' if schedule == 'model' else ' (all phase 4)'):<26}"
        for policy in POLICIES:
            s = play_jobs(schedule, policy, args.server, args.seed, jobs, args.workers)
            rows.append({"schedule": schedule, "policy": policy, "server": args.server, **s})
            line += f" {policy} {s['mean_hold_finished_s']:5.2f} s {100 * s['ended_out_of_finished']:4.1f}% |"
        print(line, flush=True)
    if args.server == 19:
        ref = reference_19()
        print(f"{'rcssserver 19 (synch_mode=1)':<26}" + "".join(f" {p} {ref[p]['mean']:5.2f} s {100 * ref[p]['out']:4.1f}% |" for p in POLICIES))
    print(json.dumps({"benchmark": "diagnostic_see_phase", "diagnostic": True, "episodes": args.episodes, "seed": args.seed, "wall_s": round(time.perf_counter() - t0, 1), "rows": rows}))
    return 0


if __name__ == "__main__":
    sys.exit(main())
