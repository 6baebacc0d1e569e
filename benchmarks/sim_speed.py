"""Simulation speed: Keepaway cycles per second on one core.

For 3v2 and 4v3 with the hand-coded keepers, one world and batches of 64 and
1,024 worlds, for both server parameter sets and both observation modes
(noisy, the default, in which every player keeps its own world model, and
full state).  Prints one JSON object and a human line per configuration.
Compilation is done (and cached) before timing.

    python benchmarks/sim_speed.py [--seconds 3] [--observations noisy,full]
"""

import argparse
import json
import os
import time

os.environ.setdefault("NUMBA_NUM_THREADS", "1")

from intertask.envs.keepaway import cycle  # noqa: E402
from intertask.envs.keepaway.env import Keepaway  # noqa: E402

REAL_TIME_CYCLES_PER_S = 10.0


def measure(keepers, takers, field, worlds, server, seconds, observation):
    task = Keepaway(keepers, takers, field=field, server=server, policy="hand", n_worlds=worlds, seed=1, observation=observation)
    cycle.run_cycles(task.params, task.config, task.state, 5)  # compile / warm up
    per_call = max(1, int(20_000 / worlds))
    cycles = 0
    t0 = time.perf_counter()
    while time.perf_counter() - t0 < seconds:
        cycle.run_cycles(task.params, task.config, task.state, per_call)
        cycles += per_call * worlds
    wall = time.perf_counter() - t0
    return cycles / wall


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--seconds", type=float, default=3.0)
    ap.add_argument("--observations", default="noisy,full", help="comma-separated observation modes")
    args = ap.parse_args()
    rows = []
    for observation in args.observations.split(","):
        for server in (9, 19):
            for keepers, takers, field in ((3, 2, 20.0), (4, 3, 25.0)):
                for worlds in (1, 64, 1024):
                    cps = measure(keepers, takers, field, worlds, server, args.seconds, observation)
                    row = dict(task=f"{keepers}v{takers}", field=field, server=server, observation=observation, worlds=worlds, cycles_per_s=round(cps), times_real_time=round(cps / REAL_TIME_CYCLES_PER_S))
                    rows.append(row)
                    print(f"{keepers}v{takers} {field:g}x{field:g} server {server:>2} {observation:<5} {worlds:>5} world(s): {cps:>10,.0f} cycles/s ({cps / REAL_TIME_CYCLES_PER_S:,.0f}x real time)", flush=True)
    print(json.dumps({"benchmark": "sim_speed", "policy": "hand", "cores": 1, "results": rows}))


if __name__ == "__main__":
    main()
