"""Speed of NEAT's compiled fitness loop on Keepaway against the hand-coded keepers, side by side (issue 17).

A 3v2 generation of seed 002 §5 is 6,000 episodes, 60 for each of 100
genomes, on 25 m x 25 m, server 9, the noisy observation, turnover 5 (as the specs).  This plays that
generation with a fresh NEAT population (:mod:`intertask.envs.keepaway.population`,
one world per genome, each network evaluated in compiled code at every
decision) and the same 100 worlds x 60 episodes with the benchmark's
hand-coded keepers (the policy compiled into the Keepaway core), alternating,
``--repeats`` times, after one warm-up call of each (the compile).  Episodes
last differently under the two policies, so the cost is compared per
simulated cycle (the goal: at most 1.25x) and also shown per episode.

    python benchmarks/neat_keepaway_speed.py [--repeats 3] [--episodes 6000] [--json]
"""

from __future__ import annotations

import argparse
import json
import time

import numpy as np

from intertask.envs.keepaway.env import Keepaway
from intertask.envs.keepaway.population import play, play_hand_coded
from intertask.learners.neat import NEATPopulation


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--episodes", type=int, default=6000, help="episodes of the generation (default 6,000: seed 002's 3v2)")
    ap.add_argument("--keepers", type=int, default=3)
    ap.add_argument("--takers", type=int, default=2)
    ap.add_argument("--json", action="store_true")
    args = ap.parse_args(argv)
    task = Keepaway(args.keepers, args.takers, field=25.0, server=9, turnover=5, policy="external", seed=0, observation="noisy")  # as the specs
    pop = NEATPopulation.build(task, seed=1)
    nets = pop.networks()
    P = nets.size
    per = args.episodes // P
    t0 = time.perf_counter()
    play(task, nets, np.arange(2), [1, 1], seed=0, first_world=0)
    play_hand_coded(task, [1, 1], seed=0, first_world=0)
    compile_s = time.perf_counter() - t0
    rows = []
    for r in range(args.repeats):
        n = play(task, nets, np.arange(P), np.full(P, per), seed=r, first_world=0)
        h = play_hand_coded(task, np.full(P, per), seed=r, first_world=0)
        rows.append({
            "network_s": n.wall_s, "network_cycles": n.cycles, "hand_s": h.wall_s, "hand_cycles": h.cycles,
            "per_cycle_ratio": (n.wall_s / n.cycles) / (h.wall_s / h.cycles), "per_episode_ratio": n.wall_s / h.wall_s,
            "network_mean_hold_s": n.cycles / (P * per) / 10.0, "hand_mean_hold_s": h.cycles / (P * per) / 10.0,
        })
    med = {k: float(np.median([row[k] for row in rows])) for k in rows[0]}
    out = {"task": f"{args.keepers}v{args.takers} 25x25 m, server 9, noisy, turnover 5", "genomes": P, "episodes": P * per, "repeats": args.repeats,
           "compile_or_load_s": round(compile_s, 2), "median": {k: round(v, 4) for k, v in med.items()}, "runs": rows}
    if args.json:
        print(json.dumps(out))
        return 0
    print(f"{out['task']}: a generation of {P * per} episodes ({P} genomes x {per}), {args.repeats} repeats (medians)")
    print(f"  NEAT networks : {med['network_s']:.2f} s, {med['network_cycles'] / med['network_s']:,.0f} cycles/s, mean hold {med['network_mean_hold_s']:.2f} s")
    print(f"  hand-coded    : {med['hand_s']:.2f} s, {med['hand_cycles'] / med['hand_s']:,.0f} cycles/s, mean hold {med['hand_mean_hold_s']:.2f} s")
    print(f"  cost per cycle: {med['per_cycle_ratio']:.3f}x the hand-coded keepers' (goal: at most 1.25x); per episode {med['per_episode_ratio']:.3f}x")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
