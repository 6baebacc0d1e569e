"""Wall time of one learning trial: 4v3 CMAC keepers on 25x25 to a 9.0 s average.

Trains fresh keepers (seed 000's scratch condition) until the 1,000-episode
moving average of the hold time reaches the threshold or ``--max-hours``
simulated hours pass, on one core, and prints JSON and a human line: wall
seconds, simulated hours and cycles per second (learner decisions per second in isolation: learner_speed.py).
Compilation is done (and cached) before timing.

    python benchmarks/trial_speed.py [--keepers 4 --takers 3 --field 25 --fa cmac --threshold 9.0 --max-hours 40]
"""

import argparse
import json
import os
import time

os.environ.setdefault("NUMBA_NUM_THREADS", "1")

from intertask.envs.keepaway.env import Keepaway  # noqa: E402
from intertask.envs.keepaway.training import CYCLES_PER_HOUR, Trainer, make_learner  # noqa: E402
from intertask.experiments.trial import time_to_threshold  # noqa: E402


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--keepers", type=int, default=4)
    ap.add_argument("--takers", type=int, default=3)
    ap.add_argument("--field", type=float, default=25.0)
    ap.add_argument("--fa", default="cmac")
    ap.add_argument("--threshold", type=float, default=9.0)
    ap.add_argument("--max-hours", type=float, default=40.0)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--observation", default="noisy")
    args = ap.parse_args()
    warm = Keepaway(args.keepers, args.takers, field=args.field, policy="external", observation=args.observation)
    Trainer(warm, make_learner(args.fa, warm), 0).run(cycles=200)  # compile
    task = Keepaway(args.keepers, args.takers, field=args.field, policy="external", seed=args.seed, observation=args.observation)
    learner = make_learner(args.fa, task, seed=args.seed)
    tr = Trainer(task, learner, args.seed)
    t0 = time.perf_counter()
    reached = None
    while tr.cycles < args.max_hours * CYCLES_PER_HOUR:
        tr.run(cycles=CYCLES_PER_HOUR // 4)
        reached = time_to_threshold(tr.log, args.threshold, 1000)
        if reached is not None:
            break
    wall = time.perf_counter() - t0
    res = {
        "benchmark": "trial_speed",
        "task": f"keepaway {args.keepers}v{args.takers} {args.field:g}x{args.field:g}",
        "fa": args.fa,
        "observation": args.observation,
        "threshold_s": args.threshold,
        "reached": reached is not None,
        "hours_to_threshold": reached,
        "sim_hours": round(tr.sim_hours, 3),
        "episodes": tr.n_episodes,
        "wall_s": round(wall, 2),
        "cycles_per_s": round(tr.cycles / wall),
        "wall_s_per_sim_hour": round(wall / tr.sim_hours, 3),
    }
    print(json.dumps(res))
    status = f"reached {args.threshold:g} s after {reached:.2f} simulated h" if reached is not None else f"did not reach {args.threshold:g} s in {args.max_hours:g} h"
    print(f"{res['task']} {args.fa}: {status}; {res['sim_hours']} sim h in {wall:.1f} s wall ({res['cycles_per_s']:,} cycles/s, {res['wall_s_per_sim_hour']} s per simulated hour)")


if __name__ == "__main__":
    main()
