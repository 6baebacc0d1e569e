"""HFO world cycles per second on one core: the compiled episode loop with a built-in striker.

    python benchmarks/hfo_speed.py [--episodes 2000] [--repeats 3] [--json]

Rows: the hand-coded and the random striker, against no goalie and the
agent2d-like goalie at full capacity, on the full state and on the partial
observation (the striker's world model, seed 004 Phase 6), all from HFO's
default placement (Phase 5).  A cycle is one striker action of one world;
the loop is ``core.run_episodes`` over 64 worlds, so the Python side costs
nothing.  Each row is the best of ``--repeats`` runs after a warm-up
(compilation is not timed).  Seed 004's issue asks for 20,000 cycles per
second with the agent2d-like goalie; the real HFO, one striker and the
agent2d goalie in synchronous mode, runs 1,300-4,000 on this kind of machine
(research notes).
"""

from __future__ import annotations

import argparse
import json
import time

import numpy as np

from intertask.envs.hfo import core
from intertask.envs.hfo.env import HalfFieldOffense

N_WORLDS = 64


def _run(striker, goalie, observation, episodes, seed=0):
    task = HalfFieldOffense(phase=5, goalie=goalie, n_worlds=N_WORLDS, seed=seed, observation=observation)
    per_world = -(-episodes // N_WORLDS)
    status = np.zeros(per_world * N_WORLDS, dtype=np.int64)
    cycles = np.zeros(per_world * N_WORLDS, dtype=np.int64)
    code = core.STRIKER_HAND if striker == "hand" else core.STRIKER_RANDOM
    t0 = time.perf_counter()
    core.run_episodes(task.params, task.cfg, task.state, task.view, code, per_world, task._par, status, cycles)
    return time.perf_counter() - t0, int(cycles.sum())


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--episodes", type=int, default=2000)
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--json", action="store_true")
    args = ap.parse_args(argv)
    rows = []
    for observation in ("full", "partial"):
        for goalie in ("none", "agent2d"):
            for striker in ("hand", "random"):
                _run(striker, goalie, observation, N_WORLDS)  # warm-up
                best = min((_run(striker, goalie, observation, args.episodes) for _ in range(args.repeats)), key=lambda r: r[0])
                wall, n = best
                rows.append({"striker": striker, "goalie": goalie, "observation": observation, "cycles": n,
                             "wall_s": round(wall, 3), "cycles_per_s": round(n / wall)})
                if not args.json:
                    print(f"{striker:6s} striker, goalie {goalie:7s}, {observation:7s}: {n:8d} cycles in {wall:6.2f} s = {n / wall:10,.0f} cycles/s", flush=True)
    if args.json:
        print(json.dumps(rows))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
