"""The ``intertask hfo`` commands.

::

    intertask hfo eval --striker hand --goalie none --phase 5 --episodes 1000 --json
    intertask hfo eval --striker hand --goalie agent2d --capacity 0.25 --phase 5 --episodes 1000
    intertask hfo eval --striker hand --phase 6 --observation partial --episodes 1000
    intertask hfo eval --striker runs/seed004/Agent1/phase2.npz --phase 2 --episodes 100
    intertask hfo curriculum experiments/seed004_table3.toml --quick --agent Agent1 --out runs/seed004
    intertask hfo report runs/seed004 --png runs/seed004/figure2.png
    intertask hfo replay --striker hand --phase 6 --observation partial --goalie agent2d --episodes 2 --out runs/hfo-replay

``add_hfo_parser(subparsers)`` adds the command; handlers raise ``ValueError`` /
``FileNotFoundError`` with one line for bad input (``intertask: error: ...``).
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

from intertask._argtypes import int_at_least


def add_hfo_parser(subparsers) -> argparse.ArgumentParser:
    """Add ``hfo`` (with ``eval`` and ``curriculum``) to ``subparsers``; returns the ``hfo`` parser."""
    p = subparsers.add_parser("hfo", help="Half Field Offense: evaluate strikers, run seed 004's curriculum")
    sub = p.add_subparsers(dest="hfo_command", required=True, metavar="{eval,curriculum,replay,report}")
    ev = sub.add_parser("eval", help="play a striker (hand-coded, random or a saved P-DDPG learner) and report how episodes end")
    ev.add_argument("--striker", default="hand", help="hand, random, or a P-DDPG learner file (.npz) played greedily (default hand)")
    ev.add_argument("--goalie", choices=("none", "stationary", "agent2d"), default="none",
                    help="none (empty goal), stationary at the goal's centre, or the agent2d-like goalie (default none)")
    ev.add_argument("--capacity", type=float, default=None,
                    help="the agent2d goalie acts in a fraction P of the cycles, 0 < P <= 1, drawn per cycle from the seed (default 1)")
    ev.add_argument("--phase", type=int, default=5, help="start positions of seed 004 Table 2's phase 1..10 (default 5)")
    ev.add_argument("--episodes", type=int_at_least("--episodes", 1), default=100, help="episodes (default 100)")
    ev.add_argument("--seed", type=int_at_least("--seed", 0), default=0, help="seed (default 0)")
    ev.add_argument("--server", type=int, choices=(15, 19), default=15, help="server parameter set (default 15, HFO's fork)")
    ev.add_argument("--observation", choices=("full", "partial"), default="full",
                    help="full state (HFO --fullstate, default) or the striker's world model with a view cone and noise (seed 004 Phase 6)")
    ev.add_argument("--y-reading", choices=("table", "hfo_flags"), default="table", help="Table 2's y metres (default) or the author's HFO flags (half)")
    ev.add_argument("--json", action="store_true", help="print one JSON object (goal_rate, captured, out, timeout, mean_cycles)")
    ev.set_defaults(func=run_eval)
    cu = sub.add_parser("curriculum", help="train P-DDPG strikers through a curriculum of phases (seed 004)")
    cu.add_argument("spec", help="curriculum TOML file (experiments/seed004_table3.toml)")
    cu.add_argument("--quick", action="store_true", help="the file's [quick] settings, labelled QUICK")
    cu.add_argument("--agent", default=None, metavar="NAME[,NAME...]",
                    help="run only these agents, e.g. Agent3,Agent4 (default: every agent)")
    cu.add_argument("--workers", type=int_at_least("--workers", 0), default=1,
                    help="agents trained at once, one process and one torch thread each (default 1: one after another; "
                         "0: all cores, or with --backend ray every agent at once)")
    cu.add_argument("--out", required=True, help="directory for learner files and progress (a rerun resumes)")
    cu.add_argument("--reuse", default=None, metavar="DIR",
                    help="another curriculum run's --out: an agent not yet begun here starts from the leading phases it finished "
                         "there, where that run trained them as this file would (same seed, settings and phases)")
    cu.add_argument("--backend", choices=("local", "ray"), default="local",
                    help="local processes (default) or Ray tasks, one CPU each: on a cluster, --out must be a shared directory")
    cu.add_argument("--address", default=None, help="Ray cluster address (with --backend ray; default: start a local Ray)")
    cu.set_defaults(func=run_curriculum_cmd)
    rp = sub.add_parser("replay", help="record striker episodes as a game log (.rcg), a PNG, a GIF and an HTML player")
    rp.add_argument("--striker", default="hand", help="hand, random, or a P-DDPG learner file (.npz) played greedily (default hand)")
    rp.add_argument("--goalie", choices=("none", "stationary", "agent2d"), default="none", help="the goalie (default none)")
    rp.add_argument("--capacity", type=float, default=None, help="the agent2d goalie's share of cycles, 0 < P <= 1 (default 1)")
    rp.add_argument("--phase", type=int, default=5, help="start positions of seed 004 Table 2's phase 1..10 (default 5)")
    rp.add_argument("--observation", choices=("full", "partial"), default="full", help="full state (default) or the partial observation")
    rp.add_argument("--episodes", type=int_at_least("--episodes", 1), default=1, help="episodes (default 1)")
    rp.add_argument("--seed", type=int_at_least("--seed", 0), default=0, help="seed (default 0)")
    rp.add_argument("--out", required=True, help="directory for striker.rcg, .png, .gif, .html and the replay's .npz")
    for fmt in ("rcg", "png", "gif", "html"):
        rp.add_argument(f"--{fmt}", action="store_true", help=f"write the {fmt.upper()} (default: every format)")
    rp.set_defaults(func=run_replay)
    rr = sub.add_parser("report", help="a curriculum run beside seed 004's Tables 3-4, and its Figure 2 (goal rate against iterations)")
    rr.add_argument("run", help="the curriculum's --out directory (one folder per agent)")
    rr.add_argument("--png", default=None, help="write the figure here")
    rr.add_argument("--unit", choices=("steps", "updates"), default="steps", help="the figure's iterations: agent actions (the paper's, default) or updates")
    rr.add_argument("--json", action="store_true", help="print one JSON object")
    rr.set_defaults(func=run_report)
    return p


def run_eval(args) -> int:
    from intertask.envs.hfo.env import HalfFieldOffense, evaluate_builtin

    opts = {"server": args.server, "y_reading": args.y_reading, "capacity": args.capacity, "observation": args.observation}
    if args.striker in ("hand", "random"):
        res = evaluate_builtin(args.striker, phase=args.phase, goalie=args.goalie, episodes=args.episodes, seed=args.seed, n_worlds=min(args.episodes, 64), **opts)
    else:
        from intertask.envs.hfo.curriculum import greedy_evaluation
        from intertask.learners.pddpg import PDDPG

        task = HalfFieldOffense(phase=args.phase, goalie=args.goalie, n_worlds=args.episodes, seed=args.seed, **opts)
        learner = PDDPG.from_file(args.striker, n_features=task.n_features)
        res = greedy_evaluation(learner, task)
    res = {"striker": args.striker, "goalie": args.goalie, "capacity": args.capacity, "phase": args.phase, "observation": args.observation, **res}
    if args.json:
        print(json.dumps(res, allow_nan=False))
    else:
        print(f"{args.striker} striker, phase {args.phase}, {args.observation} observation, goalie {args.goalie}{'' if args.capacity is None else f' at capacity {args.capacity:g}'}, {res['episodes']} episodes: goal rate {res['goal_rate']:.3f}, "
              f"captured {res['captured']:.3f}, out {res['out']:.3f}, timeout {res['timeout']:.3f}, mean {res['mean_cycles']:.1f} cycles")
    return 0


def run_curriculum_cmd(args) -> int:
    from contextlib import closing

    from intertask._pool import check_backend, imap, ray_imap
    from intertask.envs.hfo.curriculum import load_curriculum

    check_backend(args.backend, args.address)

    spec = load_curriculum(args.spec, quick=args.quick)
    names = [a.name for a in spec.agents]
    wanted = None if args.agent is None else [a.strip() for a in args.agent.split(",")]
    for a in wanted or ():
        if not a:
            raise ValueError(f"--agent {args.agent!r} has an empty name; name agents separated by commas, e.g. Agent3,Agent4")
        if a not in names:
            raise ValueError(f"unknown agent {a!r}; the spec has: {', '.join(names)}")
    out = Path(args.out)
    if out.exists() and not out.is_dir():  # once, before any agent starts
        raise ValueError(f"--out {args.out} exists and is not a directory")
    if args.reuse is not None:
        if not Path(args.reuse).is_dir():
            raise ValueError(f"--reuse {args.reuse} is not a directory")
        if Path(args.reuse).resolve() == out.resolve():
            raise ValueError(f"--reuse {args.reuse} is the --out directory itself")
    # the spec as loaded now goes to every agent: editing the file during a long run changes nothing
    reuse = None if args.reuse is None else str(Path(args.reuse).resolve())  # a worker may start elsewhere
    jobs = [(spec, i, args.out, reuse) for i, name in enumerate(names) if wanted is None or name in wanted]
    if args.backend == "ray":  # --workers 0: every agent at once, the cluster's CPUs decide
        results = ray_imap(_curriculum_job, jobs, args.workers, args.address, log_to_driver=True)
    else:
        results = imap(_curriculum_job, jobs, args.workers, ordered=False)
    with closing(results):
        failed = [f"{name}: {error}" for name, error in results if error is not None]
    if failed:  # every other agent ran to its end; each failed one resumes from its last checkpoint
        raise ValueError("; ".join(failed))
    return 0


def _curriculum_job(spec, agent: int, out, reuse=None) -> tuple[str, str | None]:
    """One agent's whole curriculum (in a worker process with --workers); bad input comes back as its line."""
    from intertask.envs.hfo.curriculum import run_curriculum

    try:
        run_curriculum(spec, agent, out, log=lambda m: print(m, flush=True), reuse_dir=reuse)
    except (ValueError, FileNotFoundError) as exc:
        return spec.agents[agent].name, str(exc)
    return spec.agents[agent].name, None


def run_replay(args) -> int:
    """Record first (a bad striker file or option fails before anything is written), then write the asked formats."""
    from intertask.viz.hfo import record_hfo, write_hfo_gif, write_hfo_html, write_hfo_png, write_hfo_rcg

    out = Path(args.out)
    if out.exists() and not out.is_dir():
        raise ValueError(f"--out {args.out} exists and is not a directory")
    formats = [f for f in ("rcg", "png", "gif", "html") if getattr(args, f)] or ["rcg", "png", "gif", "html"]
    rep = record_hfo(args.striker, phase=args.phase, goalie=args.goalie, episodes=args.episodes, seed=args.seed,
                     observation=args.observation, capacity=args.capacity)
    out.mkdir(parents=True, exist_ok=True)
    writers = {"rcg": write_hfo_rcg, "png": write_hfo_png, "gif": write_hfo_gif, "html": write_hfo_html}
    saved = rep.save(out / "striker.npz")
    for f in formats:
        path = writers[f](rep, out / f"striker.{f}")
        print(f"wrote {path} ({rep.n_frames} frames: {', '.join(rep.ended)})")
    print(f"wrote {saved}")
    return 0


def run_report(args) -> int:
    from intertask.envs.hfo.report import load_run, report_json, report_text, write_figure

    runs = load_run(args.run)
    if args.json:
        print(json.dumps(report_json(runs), allow_nan=False))
    else:
        print(report_text(runs))
    if args.png:
        path = write_figure(runs, args.png, unit=args.unit)
        if not args.json:
            print(f"wrote {path}")
    return 0
