"""Learning curves of the Sarsa keepers over many trials: mean and spread at fixed hours.

For each configuration (task, field, function approximator) trains ``--trials``
independent trials for ``--hours`` simulated hours and reports the
1,000-episode moving average of the hold time at the checkpoints (mean, std,
min, max over trials), the first 1,000 episodes' mean, and the simulated hours
at which each trial's moving average first reached each threshold.  Writes a
PNG of the mean curves with a band of one standard deviation.

    python benchmarks/learning_curves.py --config 3v2:20:cmac --trials 10 --hours 15 --thresholds 9,10,11
    python benchmarks/learning_curves.py --config 4v3:25:cmac --trials 10 --hours 30 --thresholds 7,8,9 --plot curves43.png
"""

import argparse
import json
import os

import numpy as np

from intertask.experiments.trial import time_to_threshold


def one_trial(n, m, field, fa, hours, seed, server, observation, turnover, possession_radius=None):
    from intertask.envs.keepaway.env import Keepaway
    from intertask.envs.keepaway.training import CYCLES_PER_HOUR, Trainer, make_learner

    task = Keepaway(n, m, field=field, server=server, turnover=turnover, policy="external", seed=seed, observation=observation, possession_radius=possession_radius)
    tr = Trainer(task, make_learner(fa, task, seed=seed), seed)
    tr.run(cycles=int(hours * CYCLES_PER_HOUR))
    log = tr.log
    return log.start, log.duration, log.ended, tr.wall_s


def moving_average_at(log, hours, window=1000):
    """The ``window``-episode moving average as it stood at each of ``hours`` (the first episode's before it ends)."""
    idx = np.searchsorted(log.hours, np.asarray(hours, dtype=float)) - 1
    return log.moving_average_s(window)[np.maximum(idx, 0)]


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--config", action="append", required=True, help="NvM:FIELD:FA, e.g. 3v2:20:cmac (repeatable)")
    ap.add_argument("--trials", type=int, default=10)
    ap.add_argument("--hours", type=float, default=15.0)
    ap.add_argument("--checkpoints", default="1,2,5,10,15,20,30,40")
    ap.add_argument("--thresholds", default="")
    ap.add_argument("--server", type=int, default=9)
    ap.add_argument("--observation", default="noisy")
    ap.add_argument("--turnover", type=int, default=4)
    ap.add_argument("--possession-radius", type=float, default=None, help="the referee's possession distance in m (default: the kickable area, 1.085 m)")
    ap.add_argument("--workers", type=int, default=os.cpu_count() or 1)
    ap.add_argument("--base-seed", type=int, default=100)
    ap.add_argument("--plot", default=None)
    args = ap.parse_args()
    from joblib import Parallel, delayed

    from intertask.envs.keepaway.training import EpisodeLog

    checkpoints = [float(h) for h in args.checkpoints.split(",") if float(h) <= args.hours + 1e-9]
    thresholds = [float(t) for t in args.thresholds.split(",") if t]
    out = []
    curves = {}
    for cfg in args.config:
        nm, field, fa = cfg.split(":")
        n, m = (int(x) for x in nm.split("v"))
        field = float(field)
        jobs = [delayed(one_trial)(n, m, field, fa, args.hours, args.base_seed + t, args.server, args.observation, args.turnover, args.possession_radius) for t in range(args.trials)]
        results = Parallel(n_jobs=args.workers)(jobs)
        logs = [EpisodeLog(s, d, e) for s, d, e, _ in results]
        walls = [w for *_, w in results]
        grid = np.arange(0.25, args.hours + 1e-9, 0.25)
        mat = np.array([moving_average_at(log, grid) for log in logs])  # trials x grid, for the plot
        at_checkpoints = np.array([moving_average_at(log, checkpoints) for log in logs])
        at = {h: [float(v) for v in at_checkpoints[:, j]] for j, h in enumerate(checkpoints)}
        first = [float(log.hold_s[:1000].mean()) for log in logs]
        reach = {t: [time_to_threshold(log, t, 1000) for log in logs] for t in thresholds}
        row = {
            "config": cfg,
            "server": args.server,
            "observation": args.observation,
            "turnover": args.turnover,
            "possession_radius_m": args.possession_radius,
            "trials": args.trials,
            "hours": args.hours,
            "first_1000_mean_s": [round(float(np.mean(first)), 3), round(float(np.std(first)), 3)],
            "moving_average_at_hours": {f"{h:g}": {"mean": round(float(np.mean(v)), 3), "std": round(float(np.std(v)), 3), "min": round(min(v), 3), "max": round(max(v), 3)} for h, v in at.items()},
            "hours_to_threshold": {f"{t:g}": {"reached": sum(x is not None for x in r), "mean_of_reached": (round(float(np.mean([x for x in r if x is not None])), 2) if any(x is not None for x in r) else None), "per_trial_h": [None if x is None else round(x, 2) for x in r]} for t, r in reach.items()},
            "wall_s_per_trial": round(float(np.mean(walls)), 1),
        }
        out.append(row)
        ma = " ".join(f"{h:g}h {row['moving_average_at_hours'][f'{h:g}']['mean']:.2f}±{row['moving_average_at_hours'][f'{h:g}']['std']:.2f}" for h in checkpoints)
        rt = " ".join(f"{t}s: {v['reached']}/{args.trials}" + (f" @ {v['mean_of_reached']} h" if v["mean_of_reached"] is not None else "") for t, v in row["hours_to_threshold"].items())
        print(f"{cfg} ({args.trials} trials, server {args.server}, {args.observation}, turnover {args.turnover}{'' if args.possession_radius is None else f', possession radius {args.possession_radius:g} m'}): first 1000 eps {row['first_1000_mean_s'][0]:.2f} s; MA {ma}; reached {rt}; {row['wall_s_per_trial']} s wall/trial", flush=True)
        curves[cfg] = (grid, mat)
    print(json.dumps({"benchmark": "learning_curves", "results": out}))
    if args.plot:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt

        fig, ax = plt.subplots(figsize=(7, 4.2))
        for cfg, (grid, mat) in curves.items():
            mu, sd = mat.mean(axis=0), mat.std(axis=0)
            ax.plot(grid, mu, label=f"{cfg} ({mat.shape[0]} trials)")
            ax.fill_between(grid, mu - sd, mu + sd, alpha=0.2)
        ax.set_xlabel("training time (simulated hours)")
        ax.set_ylabel("hold time (s), 1000-episode moving average")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8)
        fig.tight_layout()
        fig.savefig(args.plot, dpi=110)


if __name__ == "__main__":
    main()
