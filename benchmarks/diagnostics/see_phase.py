"""Diagnostic: which see phase makes the synchronous see schedule cost the keepers so much?

The rcssserver 19 reference was measured with ``synch_mode=1``, yet the
package's model of the synchronous see schedule matches it worse than the
asynchronous one (hand-coded 7.8 s against 9.5 s; the real server: 10.2 s).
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

The model draws each player's phase uniformly.  This script plays the same
worlds with every player put in one phase (after the task is built; nothing
in the package is changed), beside the model's own random phases and the
asynchronous schedule, so that one can see which phase moves the numbers.
A schedule of five digits puts each player in its own phase (keepers first):
``34444`` asks what one keeper out of step with its teammates costs.

    python benchmarks/diagnostics/see_phase.py [--episodes 2000] [--workers 2] [--server 19] [--schedules 4,34444]

It is labelled DIAGNOSTIC in its output: a run in which all five players
connected in the same phase is possible on the real server, but the phases
of the reference run are not known.
"""

from __future__ import annotations

import argparse
import json
import sys
import time

import numpy as np

from intertask.envs.keepaway.core import ENDED_LIMIT, ENDED_OUT
from intertask.envs.keepaway.env import Keepaway
from intertask.envs.keepaway.evaluate import EPISODES_PER_WORLD, _episodes_per_world

POLICIES = ("hold", "random", "hand")
SCHEDULES = ("random", "1", "2", "3", "4", "async")
REFERENCE_19 = {"hold": (2.93, 0.50), "random": (5.28, 0.25), "hand": (10.16, 0.57)}  # mean s, out share (fidelity.py)


def play(schedule: str, policy: str, server: int, seed: int, first_world: int, counts: list[int]):
    """Episode durations (cycles) and endings of worlds first_world.. under one see schedule."""
    durations, endings = [], []
    for i, n in enumerate(counts):
        if n == 0:
            continue
        task = Keepaway(3, 2, 20.0, server, 4, policy, n_worlds=1, seed=seed, first_world=first_world + i, observation="noisy", synch_mode=schedule != "async")
        if schedule not in ("random", "async"):
            # drawn once, at the task's reset; kept for the whole run
            task.state.see_phase[0, :] = [int(c) for c in schedule] if len(schedule) > 1 else int(schedule)
        d, e = task.run_episodes(n)
        durations.append(d[0])
        endings.append(e[0])
    return np.concatenate(durations), np.concatenate(endings)


def _per_player(schedule: str) -> bool:
    """Five digits 1..4: one see phase per player of 3v2, keepers first."""
    return len(schedule) == 5 and all(c in "1234" for c in schedule)


def summarise(durations: np.ndarray, endings: np.ndarray) -> dict:
    finished = endings != ENDED_LIMIT
    d = durations[finished] / 10.0
    return {"episodes": int(len(durations)), "finished": int(finished.sum()), "mean_hold_finished_s": float(d.mean()), "sem_s": float(d.std(ddof=1) / np.sqrt(len(d))), "ended_out_of_finished": float((endings[finished] == ENDED_OUT).mean())}


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--episodes", type=int, default=2000)
    ap.add_argument("--server", type=int, choices=(9, 19), default=19)
    ap.add_argument("--schedules", default=",".join(SCHEDULES), help=f"comma-separated: {', '.join(SCHEDULES)} (random = the model's own phases), or five digits 1-4 giving each player's phase, keepers first (34444: keeper 1 in phase 3, everyone else in phase 4)")
    ap.add_argument("--workers", type=int, default=1)
    ap.add_argument("--seed", type=int, default=0)
    args = ap.parse_args()
    schedules = [s.strip() for s in args.schedules.split(",") if s.strip()]
    bad = [s for s in schedules if s not in SCHEDULES and not _per_player(s)]
    if bad or not schedules:
        ap.error(f"--schedules: unknown schedule(s) {bad}; choose from {', '.join(SCHEDULES)}, or five digits 1-4 (one phase per player, keepers first)")
    if args.episodes < 1:
        ap.error(f"--episodes must be at least 1, got {args.episodes}")
    counts = _episodes_per_world(args.episodes, max(1, -(-args.episodes // EPISODES_PER_WORLD)))
    chunk = max(1, len(counts) // max(1, 4 * args.workers))
    jobs = [(w0, counts[w0 : w0 + chunk]) for w0 in range(0, len(counts), chunk)]
    print(f"DIAGNOSTIC (not the model's default): 3v2 20x20, server {args.server}, noisy observation, {args.episodes} episodes per row; players forced into the named see phases", flush=True)
    rows = []
    t0 = time.perf_counter()
    for schedule in schedules:
        line = f"{'phases ' + schedule if schedule not in ('random', 'async') else schedule + (' phases (the model)' if schedule == 'random' else ' (all phase 4)'):<26}"
        for policy in POLICIES:
            if args.workers == 1:
                parts = [play(schedule, policy, args.server, args.seed, w0, c) for w0, c in jobs]
            else:
                from joblib import Parallel, delayed

                parts = Parallel(n_jobs=args.workers)(delayed(play)(schedule, policy, args.server, args.seed, w0, c) for w0, c in jobs)
            s = summarise(np.concatenate([p[0] for p in parts]), np.concatenate([p[1] for p in parts]))
            rows.append({"schedule": schedule, "policy": policy, "server": args.server, **s})
            line += f" {policy} {s['mean_hold_finished_s']:5.2f} s {100 * s['ended_out_of_finished']:4.1f}% |"
        print(line, flush=True)
    if args.server == 19:
        print(f"{'rcssserver 19 (synch_mode=1)':<26}" + "".join(f" {p} {m:5.2f} s {100 * o:4.1f}% |" for p, (m, o) in REFERENCE_19.items()))
    print(json.dumps({"benchmark": "diagnostic_see_phase", "diagnostic": True, "episodes": args.episodes, "seed": args.seed, "wall_s": round(time.perf_counter() - t0, 1), "rows": rows}))
    return 0


if __name__ == "__main__":
    sys.exit(main())
