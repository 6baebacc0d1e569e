"""Fidelity: the three benchmark keeper policies on 3v2 20x20, beside the real server.

For each parameter set (9 = the papers' 9.4.5-era server, 19 = rcssserver 19)
and observation mode, plays 2,000 episodes (``--episodes``) of always-hold,
random and hand-coded keepers and prints the mean hold time, its standard
deviation and SEM, the median, the share of episodes ended by the ball going
out, and the episode-length histogram in 2 s bins.

The comparison with the real server uses the episodes that ended by the
server's rules (ball out or taken).  The reference figures come from
keepaway logs, which list finished episodes only, of runs of a fixed length
(inferred: the three episode counts each make about 300-360 s at the
measured cycle rates), so an episode that never ends (a frozen position;
ours stop at the 600 s guard) cannot appear in them.  Guard-stopped episodes
are counted and shown beside the all-episode mean, never dropped silently.

Reference numbers:

* rcssserver 19.0.0 + keepaway 0.6 players (Tom Palmer's fork), measured on a
  2-core machine like ours (``shared/research/rcssserver_measured.md``):
  hand-coded 10.16 s (57 % out), random 5.28 s (25 % out), always hold
  2.93 s (50 % out).  Compare the server-19 rows with these.
* For the 9.4.5 server the papers give no benchmark-policy table that could be
  checked ([MEM] figures in ``shared/research/keepaway.md`` 4.2 are not used
  as targets); the learner's untrained start in the benchmark's example trial
  (6.4 s over the first 500 episodes, ``tools/example.kwy``) is printed for
  orientation.

    python benchmarks/fidelity.py [--episodes 2000] [--observations noisy,full] [--workers 2] [--plot fidelity.png]
"""

import argparse
import json

import numpy as np

from intertask.envs.keepaway.evaluate import evaluate

REFERENCE_19 = {  # rcssserver 19 measured: mean s, SEM, std, median, out share, episodes
    "hand": dict(mean=10.16, sem=0.17, std=6.47, median=8.7, out=0.57, episodes=1452),
    "random": dict(mean=5.28, sem=0.04, std=1.86, median=5.1, out=0.25, episodes=2193),
    "hold": dict(mean=2.93, sem=0.016, std=1.05, median=2.6, out=0.50, episodes=4369),
}
POLICIES = ("hold", "random", "hand")


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--episodes", type=int, default=2000)
    ap.add_argument("--observations", default="noisy,full", help="comma-separated observation modes")
    ap.add_argument("--servers", default="19,9")
    ap.add_argument("--workers", type=int, default=1)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--plot", default=None, help="write the histograms to this PNG")
    ap.add_argument("--synch-modes", default="async,synch", help="see schedules: async (keepaway.sh default) and/or synch (the rcssserver 19 measurement's)")
    ap.add_argument("--possession-radius", type=float, default=None, help="the referee's possession distance in m (default: the kickable area, 1.085 m)")
    args = ap.parse_args()
    rows = []
    results = {}
    combos = []
    for server in [int(x) for x in args.servers.split(",")]:
        for obs_mode in args.observations.split(","):
            for sm in args.synch_modes.split(","):
                if obs_mode == "full" and sm == "synch":
                    continue  # the see schedule only exists in the noisy mode
                combos.append((server, obs_mode, sm))
    for server, obs_mode, sm in combos:
        obs = obs_mode if obs_mode == "full" else f"{obs_mode}/{sm}"
        for pol in POLICIES:
            r = evaluate(3, 2, pol, args.episodes, field=20.0, server=server, seed=args.seed, workers=args.workers, observation=obs_mode, synch_mode=sm == "synch", possession_radius=args.possession_radius)
            results[(server, obs, pol)] = r
            edges, counts = r.histogram(2.0)
            row = r.to_dict()
            row["histogram_2s"] = {"edges_s": edges.tolist(), "counts": counts.tolist()}
            row["schedule"] = obs
            line = f"server {server:>2} {obs:<11} {pol:<6} {r.mean_hold_s:6.2f} s (std {r.std_hold_s:5.2f}, SEM {r.sem_hold_s:.3f}, median {np.median(r.hold_s):4.1f}) out {100 * r.ended_out:5.1f}%"
            if r.n_limit:
                line += f" [{r.n_limit} at the guard; finished: {r.mean_finished_hold_s:.2f} s, out {100 * r.ended_out_of_finished:.1f}%]"
            if server == 19:
                # The reference is a .kwy log of a fixed-length run: it lists only episodes that
                # ended by the rules, so compare with ours that did (the guard's are counted above).
                ref = REFERENCE_19[pol]
                dm = 100 * (r.mean_finished_hold_s / ref["mean"] - 1)
                do = 100 * (r.ended_out_of_finished - ref["out"])
                row["reference"] = ref
                row["compared_on"] = "finished episodes (ended out or taken)"
                row["mean_diff_pct"] = round(dm, 1)
                row["out_diff_points"] = round(do, 1)
                ok = abs(dm) <= 10 and abs(do) <= 10
                line += f" | rcssserver 19: {ref['mean']:.2f} s, out {100 * ref['out']:.0f}% -> {dm:+.1f}% mean, {do:+.1f} pts out {'OK' if ok else 'OFF'}"
            print(line, flush=True)
            print("    2 s bins:", " ".join(str(c) for c in counts[:15]), "..." if len(counts) > 15 else "", flush=True)
            rows.append(row)
    print(json.dumps({"benchmark": "fidelity", "task": "keepaway 3v2 20x20", "episodes": args.episodes, "results": rows}))
    if args.plot:
        _plot(results, args.plot)


def _plot(results, path):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    keys = sorted({(s, o) for s, o, _ in results})
    fig, axes = plt.subplots(len(keys), 3, figsize=(12, 3 * len(keys)), squeeze=False)
    for row, (server, obs) in enumerate(keys):
        for col, pol in enumerate(POLICIES):
            ax = axes[row][col]
            r = results[(server, obs, pol)]
            edges, counts = r.histogram(2.0)
            ax.bar(edges[:-1], counts / counts.sum(), width=2.0, align="edge", alpha=0.7, label="intertask")
            ax.set_xlim(0, 40)
            guard = f", {r.n_limit} at guard; finished {r.mean_finished_hold_s:.2f} s" if r.n_limit else ""
            ax.set_title(f"{pol}: server {server}, {obs} (mean {r.mean_hold_s:.2f} s{guard})", fontsize=9)
            if server == 19:
                ax.axvline(REFERENCE_19[pol]["mean"], color="k", ls="--", label="rcssserver 19 mean")
            ax.set_xlabel("episode length (s)")
            ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(path, dpi=90)


if __name__ == "__main__":
    main()
