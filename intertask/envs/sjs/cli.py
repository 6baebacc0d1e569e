"""The ``intertask sjs`` commands.

::

    intertask sjs eval --job-types 4 --policy greedy --episodes 10000 --json
    intertask sjs eval --job-types 2 --policy fifo --episodes 1000 --utilities my_curves.toml
    intertask sjs plot-utilities --out docs/sjs_utilities.png

``add_sjs_parser(subparsers)`` adds the command to an argparse parser; its
handlers raise ``ValueError`` / ``FileNotFoundError`` with a one-line message
for bad input, which ``intertask``'s ``main`` prints as ``intertask: error:
...`` (exit 2).
"""

from __future__ import annotations

import argparse
import json

from intertask._argtypes import int_at_least


def add_sjs_parser(subparsers) -> argparse.ArgumentParser:
    """Add ``sjs`` (with ``eval`` and ``plot-utilities``) to ``subparsers``; returns the ``sjs`` parser."""
    p = subparsers.add_parser("sjs", help="Server Job Scheduling: evaluate the baselines, plot the utility curves")
    sub = p.add_subparsers(dest="sjs_command", required=True, metavar="{eval,plot-utilities}")

    ev = sub.add_parser(
        "eval", help="evaluate a baseline scheduling policy",
        description="Play SJS episodes (100 preloaded jobs, 100 arrivals, 200 timesteps) with a baseline policy in the batched, "
        "compiled evaluation and report the episode utility (the sum of the 200 served jobs' utilities).",
    )
    ev.add_argument("--job-types", type=int, choices=(2, 4), default=2, help="2 (seed 002's source task, default) or 4 (its target)")
    ev.add_argument("--policy", choices=("random", "fifo", "greedy"), default="fifo",
                    help="random: a uniform non-empty bin; fifo: the oldest job; greedy: the job that would lose most utility by waiting a step (default fifo)")
    ev.add_argument("--episodes", type=int_at_least("--episodes", 1), default=1000, help="episodes (default 1000)")
    ev.add_argument("--seed", type=int_at_least("--seed", 0), default=0, help="seed (default 0); episode i of a seed meets the same jobs under any policy")
    ev.add_argument("--utilities", metavar="FILE", default=None, help="utility curve set: a .toml / .json file or a built-in name (default provisional-v1)")
    ev.add_argument("--workers", type=int_at_least("--workers", 0), default=1, help="processes (default 1; 0 = every core); results do not depend on it")
    ev.add_argument("--json", action="store_true", help="print one JSON object")
    ev.set_defaults(func=run_eval)

    pl = sub.add_parser("plot-utilities", help="plot a utility curve set (PNG)")
    pl.add_argument("--utilities", metavar="FILE", default=None, help="curve set file or built-in name (default provisional-v1)")
    pl.add_argument("--out", required=True, metavar="PNG", help="output image")
    pl.set_defaults(func=run_plot)
    return p


def run_eval(args) -> int:
    """The handler of ``intertask sjs eval``."""
    from intertask.envs.sjs.evaluate import evaluate

    res = evaluate(job_types=args.job_types, policy=args.policy, episodes=args.episodes, seed=args.seed, utilities=args.utilities, workers=args.workers)
    if args.json:
        print(json.dumps(res.to_dict(), allow_nan=False))
    else:
        print(res.summary())
    return 0


def run_plot(args) -> int:
    """The handler of ``intertask sjs plot-utilities``."""
    from intertask.envs.sjs.plot import plot_utilities

    path = plot_utilities(args.utilities, args.out)
    print(f"wrote {path}")
    return 0


def main(argv=None) -> int:
    """``python -m intertask.envs.sjs.cli sjs eval ...``: the same as ``intertask sjs eval ...`` (one entry point, one error handling)."""
    from intertask.cli import main as intertask_main

    return intertask_main(argv)


if __name__ == "__main__":
    raise SystemExit(main())
