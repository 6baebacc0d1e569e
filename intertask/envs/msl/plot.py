"""Figure 4.8 of seed 003 from an experiment directory: mean cost per cycle against NFQ iteration, per update rule.

    python -m intertask.envs.msl.plot runs/seed003-rotate-nfq docs/seed003_fig48.png [--pid-episodes 100] [--title T]

Also checks the thesis's claim ("after the first 5 learning iterations, the
average results for Q-Learning were never better than the average Q-Batch
results") on the per-iteration averages over trials, and prints the
hand-coded stand-in's (CAMBADA PID's) mean cost per cycle for reference.
"""

from __future__ import annotations

import argparse
import json

import numpy as np

from intertask.experiments.store import ResultsStore

LABELS = {"scratch": "Q-Batch", "control-q-learning": "Q-learning"}


def curves(directory) -> dict[str, np.ndarray]:
    """Per condition, ``(trials, iterations)`` mean cost per cycle (each trial's curve, one point per iteration)."""
    with ResultsStore(directory, readonly=True) as store:
        rows = store.rows()
    out: dict[str, list] = {}
    for r in rows:
        pts = {int(round(t)): v for t, v in r["curve"]}  # the curve repeats each iteration's point per quarter unit
        out.setdefault(r["condition"], []).append([pts[k] for k in sorted(pts)])
    return {k: np.array(v) for k, v in out.items()}


def pid_reference(episodes: int, seed: int = 12345) -> float:
    from intertask.envs.msl.rotate import RotateTask, run_pid

    eps = run_pid(RotateTask(seed=seed), episodes)
    return float(np.mean(np.concatenate([e.costs for e in eps])))


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("dir")
    ap.add_argument("png")
    ap.add_argument("--pid-episodes", type=int, default=100)
    ap.add_argument("--title", default="rotate: NFQ, 1 inner loop")
    a = ap.parse_args(argv)
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    c = curves(a.dir)
    pid = pid_reference(a.pid_episodes)
    fig, ax = plt.subplots(figsize=(7, 4))
    summary = {"pid_stand_in_mean_cost": round(pid, 5)}
    for key, arr in sorted(c.items()):
        n = min(len(x) for x in arr)
        arr = np.array([x[:n] for x in arr])
        mean = arr.mean(axis=0)
        it = np.arange(1, n + 1)
        ax.plot(it, mean, label=f"{LABELS.get(key, key)} (mean of {len(arr)})")
        ax.fill_between(it, arr.min(axis=0), arr.max(axis=0), alpha=0.15)
        summary[LABELS.get(key, key)] = {"trials": len(arr), "iterations": n, "mean_by_iteration": [round(float(v), 5) for v in mean],
                                         "mean_last_5": round(float(mean[-5:].mean()), 5)}
    ax.axhline(pid, color="k", ls="--", lw=1, label="CAMBADA PID (stand-in)")
    ax.set_xlabel("NFQ iteration")
    ax.set_ylabel("mean cost per cycle")
    ax.set_title(a.title)
    ax.legend()
    fig.tight_layout()
    fig.savefig(a.png, dpi=110)
    if "Q-Batch" in summary and "Q-learning" in summary:
        qb, ql = np.array(summary["Q-Batch"]["mean_by_iteration"]), np.array(summary["Q-learning"]["mean_by_iteration"])
        n = min(len(qb), len(ql))
        better = [i + 1 for i in range(5, n) if ql[i] < qb[i]]
        summary["claim_after_5_qlearning_never_better"] = not better
        summary["iterations_after_5_where_qlearning_better"] = better
    print(json.dumps(summary, indent=1))


if __name__ == "__main__":
    main()
