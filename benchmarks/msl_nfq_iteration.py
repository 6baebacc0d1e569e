"""NFQ iteration wall times at the size issue 19 names: the 40th iteration of a rotate learning run.

    python benchmarks/msl_nfq_iteration.py [--skill rotate] [--iterations 40] [--inner-loops 1] [--epochs 300] [--seed 0]

Runs one learning run of the skill (Q-Batch, 1 inner loop as in Figure 4.8
unless asked) and prints every iteration's wall time: gathering its batch,
building the pattern set from every batch so far plus the hint patterns,
and fitting the network with 300 Rprop epochs per inner loop.  The last
line is the issue's measure: the 40th iteration, 300 epochs on the
patterns of 40 iterations (rotate: 28,000 tuples + 300 hint patterns).

It times the iterations of a real run, so that the patterns and the
weights are those of learning: 300 epochs on the patterns an untrained
network gathered took about ten times as long in one measurement (44 s
against 4.1 s at 28,300 patterns, with other jobs on the machine).  Not a
timed test: read the numbers beside the machine's load.
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import time
from pathlib import Path

os.environ.setdefault("NUMBA_NUM_THREADS", "1")
sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from intertask.envs.msl.task import SKILLS, skill_task  # noqa: E402
from intertask.learners.nfq import HINT_COPIES, NFQ  # noqa: E402


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--skill", choices=SKILLS, default="rotate")
    ap.add_argument("--iterations", type=int, default=40)
    ap.add_argument("--inner-loops", type=int, default=1)
    ap.add_argument("--epochs", type=int, default=300)
    ap.add_argument("--seed", type=int, default=0)
    a = ap.parse_args(argv)
    # compile the kernels outside the timing
    t = skill_task(a.skill, seed=a.seed + 1)
    NFQ.build(t, seed=a.seed + 1, inner_loops=1, epochs=1).iterate(t.gather)
    task = skill_task(a.skill, seed=a.seed)
    learner = NFQ.build(task, seed=a.seed, inner_loops=a.inner_loops, epochs=a.epochs)
    walls = []
    for k in range(1, a.iterations + 1):
        t0 = time.perf_counter()
        learner.iterate(task.gather)
        walls.append(time.perf_counter() - t0)
        print(f"iteration {k}: {walls[-1]:.2f} s", flush=True)
    tuples = sum(len(ep) for ep in learner.experience)
    patterns = tuples + HINT_COPIES * len(task.hint_states) * task.n_actions
    print(json.dumps({"skill": a.skill, "iteration": a.iterations, "tuples": tuples, "patterns": patterns,
                      "inner_loops": a.inner_loops, "epochs": a.epochs, "last_iteration_s": round(walls[-1], 2),
                      "whole_run_s": round(sum(walls), 1),
                      "us_per_pattern_epoch": round(1e6 * walls[-1] / (patterns * a.epochs * a.inner_loops), 3)}))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
