"""Simulation speed: Keepaway cycles per second on one core.

For 3v2 and 4v3 with the hand-coded keepers, one world and batches of 64 and
1,024 worlds, for both server parameter sets and both observation modes
(noisy, the default, in which every player keeps its own world model, and
full state).  Prints one JSON object and a human line per configuration.
Compilation is done (and cached) before timing.

    python benchmarks/sim_speed.py [--seconds 3] [--observations noisy,full] [--worlds 1,64,1024]

A speed-up is measured side by side with the code it replaces:
``--against DIR`` (a checkout of the other commit, e.g. made with
``git worktree add /tmp/before HEAD~1``) times every configuration in this
tree and in DIR, alternately, ``--repeats`` times each, in fresh processes
(``PYTHONPATH=DIR``), and reports the best rate of each and their ratio.
The development machines are noisy; the ratio of one such run is what counts.
"""

import argparse
import json
import os
import subprocess
import sys
import time

os.environ.setdefault("NUMBA_NUM_THREADS", "1")

REAL_TIME_CYCLES_PER_S = 10.0
TASKS = ((3, 2, 20.0), (4, 3, 25.0))


def measure(keepers, takers, field, worlds, server, seconds, observation):
    from intertask.envs.keepaway import cycle
    from intertask.envs.keepaway.env import Keepaway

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


def measure_in(tree, keepers, takers, field, worlds, server, seconds, observation):
    """The same measurement in a fresh process that imports intertask from ``tree`` (None: this one)."""
    env = dict(os.environ)
    if tree is not None:
        env["PYTHONPATH"] = os.path.abspath(tree) + (os.pathsep + env["PYTHONPATH"] if env.get("PYTHONPATH") else "")
    argv = [sys.executable, os.path.abspath(__file__), "--one", f"{keepers},{takers},{field},{worlds},{server},{seconds},{observation}"]
    out = subprocess.run(argv, env=env, capture_output=True, text=True, check=True).stdout.strip().splitlines()[-1]
    found = json.loads(out)
    if tree is not None and not found["package"].startswith(os.path.abspath(tree)):
        raise SystemExit(f"--against {tree}: the process imported intertask from {found['package']}, not from that tree")
    return found["cycles_per_s"]


def configurations(args):
    for observation in args.observations.split(","):
        for server in (9, 19):
            for keepers, takers, field in TASKS:
                for worlds in (int(w) for w in args.worlds.split(",")):
                    yield keepers, takers, field, worlds, server, observation


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--seconds", type=float, default=3.0)
    ap.add_argument("--observations", default="noisy,full", help="comma-separated observation modes")
    ap.add_argument("--worlds", default="1,64,1024", help="comma-separated batch sizes")
    ap.add_argument("--against", metavar="DIR", help="a checkout of the code to compare with, timed alternately with this tree")
    ap.add_argument("--repeats", type=int, default=3, help="with --against: timings of each tree per configuration (the best counts)")
    ap.add_argument("--one", help=argparse.SUPPRESS)  # internal: one measurement, printed as JSON
    args = ap.parse_args()
    if args.one:
        k, t, f, w, s, sec, obs = args.one.split(",")
        import intertask

        cps = measure(int(k), int(t), float(f), int(w), int(s), float(sec), obs)
        print(json.dumps({"cycles_per_s": cps, "package": os.path.dirname(os.path.abspath(intertask.__file__))}))
        return
    if args.against and not os.path.isdir(os.path.join(args.against, "intertask")):
        raise SystemExit(f"--against {args.against}: no intertask package in that directory")
    rows = []
    for keepers, takers, field, worlds, server, observation in configurations(args):
        name = f"{keepers}v{takers} {field:g}x{field:g} server {server:>2} {observation:<5} {worlds:>5} world(s)"
        row = dict(task=f"{keepers}v{takers}", field=field, server=server, observation=observation, worlds=worlds)
        if args.against:
            here, there = [], []
            for _ in range(args.repeats):
                here.append(measure_in(None, keepers, takers, field, worlds, server, args.seconds, observation))
                there.append(measure_in(args.against, keepers, takers, field, worlds, server, args.seconds, observation))
            row.update(cycles_per_s=round(max(here)), against_cycles_per_s=round(max(there)), ratio=round(max(here) / max(there), 3))
            print(f"{name}: {max(here):>10,.0f} cycles/s, against {max(there):>10,.0f}: {max(here) / max(there):.2f}x", flush=True)
        else:
            cps = measure(keepers, takers, field, worlds, server, args.seconds, observation)
            row.update(cycles_per_s=round(cps), times_real_time=round(cps / REAL_TIME_CYCLES_PER_S))
            print(f"{name}: {cps:>10,.0f} cycles/s ({cps / REAL_TIME_CYCLES_PER_S:,.0f}x real time)", flush=True)
        rows.append(row)
    out = {"benchmark": "sim_speed", "policy": "hand", "cores": 1, "results": rows}
    if args.against:
        out["against"] = os.path.abspath(args.against)
    print(json.dumps(out))


if __name__ == "__main__":
    main()
