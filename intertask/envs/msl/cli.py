"""``intertask msl ...``: train a skill by NFQ, evaluate a controller (seed 003).

    intertask msl train --skill rotate --rule {qbatch,qlearning} --iterations K [--inner-loops N] [--seed S] --out DIR [--json]
    intertask msl eval  --skill rotate --controller {hand,FILE} [--trials 10] [--seed S] [--json]

``train`` writes ``DIR/iterations.csv`` (iteration, tuples, interaction
minutes, mean cost per cycle, successes, failures) and the network after
each iteration (``DIR/net_K.npz``), each row as soon as its iteration ends.
``eval`` plays ``--trials`` episodes with the hand-coded stand-in or a saved
network and reports the mean cost per cycle and the mean cycles to the
target (the first cycle from which |e| stays below delta = 0.1 rad).
The lead hooks :func:`add_msl_parser` into :mod:`intertask.cli`.
"""

from __future__ import annotations

import argparse
import csv
import json
from pathlib import Path

import numpy as np

from intertask.envs.msl.task import SKILLS


def _positive_int(name):
    def parse(text):
        try:
            v = int(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"{name} must be a whole number, got {text!r}") from None
        if v < 1:
            raise argparse.ArgumentTypeError(f"{name} must be >= 1, got {v}")
        return v

    return parse


def add_msl_parser(subparsers) -> argparse.ArgumentParser:
    msl = subparsers.add_parser("msl", help="Middle Size League robot skills (seed 003)")
    sub = msl.add_subparsers(dest="msl_command", required=True)
    tr = sub.add_parser("train", help="learn a skill by NFQ")
    tr.add_argument("--skill", choices=SKILLS, required=True)
    tr.add_argument("--rule", choices=("qbatch", "qlearning"), default="qbatch")
    tr.add_argument("--iterations", type=_positive_int("--iterations"), required=True)
    tr.add_argument("--inner-loops", type=_positive_int("--inner-loops"), default=10, help="NFQ inner loops per iteration (default 10, §4.5.3)")
    tr.add_argument("--seed", type=int, default=0)
    tr.add_argument("--out", required=True)
    tr.add_argument("--json", action="store_true")
    tr.set_defaults(func=cmd_train)
    ev = sub.add_parser("eval", help="evaluate the hand-coded stand-in or a saved network")
    ev.add_argument("--skill", choices=SKILLS, required=True)
    ev.add_argument("--controller", required=True, help="'hand' (the stand-in) or a network file")
    ev.add_argument("--trials", type=_positive_int("--trials"), default=10)
    ev.add_argument("--seed", type=int, default=0)
    ev.add_argument("--json", action="store_true")
    ev.set_defaults(func=cmd_eval)
    return msl


def cmd_train(a) -> int:
    from intertask.envs.msl.rotate import RotateTask
    from intertask.envs.msl.training import Trainer
    from intertask.learners.nfq import NFQ

    out = Path(a.out)
    out.mkdir(parents=True, exist_ok=True)
    task = RotateTask(seed=a.seed)
    learner = NFQ.build(task, seed=a.seed, rule=a.rule, inner_loops=a.inner_loops)
    tr = Trainer(task, learner, a.seed)
    rows = []
    with open(out / "iterations.csv", "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["iteration", "tuples", "interaction_min", "mean_cost_per_cycle", "successes", "failures"])
        for k in range(1, a.iterations + 1):
            tr.run(time=1)
            row = [k, tr.log.tuples[-1], round(tr.log.interaction_min[-1], 4), round(tr.log.scores[-1], 6), "", ""]  # rotate has no success or failure set
            w.writerow(row)
            f.flush()
            learner.save(out / f"net_{k}.npz")
            rows.append(row)
            if not a.json:
                print(f"iteration {k}: {row[1]} tuples, {row[2]:.2f} min, mean cost per cycle {row[3]:.5f}", flush=True)
    if a.json:
        print(json.dumps({"skill": a.skill, "rule": a.rule, "iterations": rows, "out": str(out)}))
    return 0


def cmd_eval(a) -> int:
    from intertask.envs.msl.rotate import COST_DELTA, RotateTask, run_pid
    from intertask.learners.nfq import NFQ

    task = RotateTask(seed=a.seed)
    if a.controller == "hand":
        eps, name = run_pid(task, a.trials), "CAMBADA PID (stand-in)"
    else:
        try:
            learner = NFQ.from_file(a.controller, skill=a.skill)
        except (ValueError, FileNotFoundError) as exc:
            raise SystemExit(f"intertask msl eval: {exc}") from None
        learner.epsilon = 0.0
        eps, name = task.gather(learner.act, a.trials), a.controller
    reached = [c for c in (cycles_to_target(ep.errors, COST_DELTA) for ep in eps) if c is not None]
    result = {"skill": a.skill, "controller": name, "trials": a.trials,
              "mean_cost_per_cycle": round(float(np.mean(np.concatenate([e.costs for e in eps]))), 6),
              "reached": len(reached), "mean_cycles_to_target": round(float(np.mean(reached)), 2) if reached else None}
    if a.json:
        print(json.dumps(result))
    else:
        print(f"{name}: mean cost per cycle {result['mean_cost_per_cycle']:.5f}; within {COST_DELTA} rad to the end in "
              f"{len(reached)}/{a.trials} episodes, after {result['mean_cycles_to_target']} cycles on average")
    return 0


def cycles_to_target(errors, delta) -> int | None:
    """The first cycle from which |e| stays below ``delta`` to the episode's end; None if it ends outside."""
    outside = np.flatnonzero(np.abs(errors) >= delta)  # errors[t]: after t cycles
    if outside.size == 0:
        return 0
    return None if outside[-1] == errors.size - 1 else int(outside[-1]) + 1


def main(argv=None) -> int:
    """``python -m intertask.envs.msl.cli msl train ...``: the same as ``intertask msl train ...`` (one entry point, one error handling)."""
    from intertask.cli import main as intertask_main

    return intertask_main(argv)


if __name__ == "__main__":
    raise SystemExit(main())
