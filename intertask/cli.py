"""The ``intertask`` command line.

::

    intertask keepaway eval --keepers 3 --takers 2 --policy hand --episodes 1000
    intertask train keepaway --fa cmac --hours 30 --out runs/cmac
    intertask run experiments/seed000_table2_cmac.toml [--quick]
    intertask report runs/seed000-table2-cmac
    intertask replay --policy hand --episodes 2 --out runs/replay --html --rcg --gif
"""

from __future__ import annotations

import argparse
import json
import signal
import sys
import tempfile
import threading
from pathlib import Path

from intertask._argtypes import int_at_least
from intertask._argtypes import positive_float as _positive_float


class CliError(Exception):
    """A user error: printed as one line, exit status 2."""


class Terminated(KeyboardInterrupt):
    """SIGTERM, raised like Ctrl-C so that the same clean-up runs (pools stopped, the store closed)."""


def _raise_terminated(signum, frame):
    raise Terminated()


# what train keepaway writes into --out (training.write_training_outputs)
TRAINING_OUTPUTS = ("episodes.csv", "learner.npz", "learning_curve.png", "summary.json")


def _output_dir(text: str, flag: str, files=()) -> Path:
    """``flag``'s directory, created and probed for writing -- before any work, so that no result is lost."""
    if not text.strip():
        raise CliError(f"{flag} must name a directory, got {text!r}")
    out = Path(text)
    if out.exists() and not out.is_dir():
        raise CliError(f"{flag} {out} is a file, not a directory")
    try:
        out.mkdir(parents=True, exist_ok=True)
        with tempfile.TemporaryFile(dir=out):
            pass
    except OSError as exc:
        raise CliError(f"cannot write into {flag} {out}: {exc.strerror or exc}") from None
    for name in files:
        if (out / name).is_dir():
            raise CliError(f"cannot write {out / name}: it is a directory")
    return out


def _positive_int(name):
    return int_at_least(name, 1)


def _non_negative_int(name):
    return int_at_least(name, 0)


def _add_task_args(p):
    """Keepaway's task flags (shared with ``replay``) and the trial seed."""
    from intertask.envs.keepaway.task import add_task_args

    add_task_args(p)
    p.add_argument("--seed", type=_non_negative_int("--seed"), default=0, help="trial seed (default 0)")


def _cmd_keepaway_eval(args):
    from intertask.envs.keepaway.evaluate import evaluate
    from intertask.envs.keepaway.task import task_kwargs

    res = evaluate(
        **task_kwargs(args),
        policy=args.policy,
        episodes=args.episodes,
        seed=args.seed,
        workers=args.workers,
        progress=not args.json and sys.stderr.isatty() or args.progress,
    )
    if args.json:
        print(json.dumps(res.to_dict()))
    else:
        print(res.summary())
    return 0


def _cmd_train_keepaway(args):
    from intertask.envs.keepaway.task import task_kwargs
    from intertask.envs.keepaway.training import train_keepaway, write_training_outputs

    kwargs = task_kwargs(args)
    _output_dir(args.out, "--out", TRAINING_OUTPUTS)  # checked before training: a trained learner is never lost
    res = train_keepaway(
        **kwargs,
        fa=args.fa,
        hours=args.hours,
        seed=args.seed,
        progress=not args.json and sys.stderr.isatty() or args.progress,
    )
    if len(res.log) == 0:
        raise CliError(f"--hours {args.hours:g} is too short: no episode finished (an episode lasts a few simulated seconds)")
    summary = write_training_outputs(res, args.out)
    if args.json:
        print(json.dumps(summary))
    else:
        print(
            f"trained {summary['task']} {args.fa.upper()} keepers for {summary['sim_hours']:.2f} simulated hours "
            f"({summary['episodes']} episodes) in {summary['wall_s']:.1f} s of wall time\n"
            f"  hold time, first 1000 episodes   {summary['first_window_mean_s']:.2f} s\n"
            f"  hold time, last 1000 episodes    {summary['last_window_mean_s']:.2f} s\n"
            f"  best 1000-episode average        {summary['best_moving_average_s']:.2f} s\n"
            f"  wrote {summary['out']}/episodes.csv, learner.npz, learning_curve.png, summary.json"
        )
    return 0


def _cmd_run(args):
    from intertask.experiments.report import make_report, table_rows
    from intertask.experiments.runner import run_experiment
    from intertask.experiments.spec import load_spec

    spec = load_spec(args.spec, quick=args.quick)  # validated before any work
    if args.out is not None and not args.out.strip():
        raise CliError("--out must name a directory, got ''")
    out = Path(args.out) if args.out else Path("runs") / spec.name
    if args.quick:
        print(f"[QUICK run: {spec.trials} trials per row, not the paper's protocol] -> {out}", file=sys.stderr)
    if args.reuse is not None and Path(args.reuse).resolve() == out.resolve():
        raise CliError(f"--reuse {args.reuse} is the experiment directory itself")
    info = run_experiment(spec, out, workers=args.workers or None, backend=args.backend, address=args.address,
                          progress=not args.json, reuse=args.reuse)
    text = make_report(out)
    if args.json:
        print(json.dumps({"experiment": spec.name, "quick": spec.quick, "out": str(out), "ran_trials": info["ran"], "reused_trials": info["reused"], "wall_s": round(info["wall_s"], 1), "table": table_rows(out)}))
    else:
        print(text)
        reused = f" (and reused {info['reused']} from {args.reuse})" if info["reused"] else ""
        print(f"ran {info['ran']} of {info['total']} trials in {info['wall_s']:.0f} s{reused}; wrote {out}/report.md, results.csv, times.png, curves.png")
    return 0


def _cmd_report(args):
    from intertask.experiments.report import make_report, table_rows

    text = make_report(args.dir)
    if args.json:
        print(json.dumps({"out": args.dir, "table": table_rows(args.dir)}))
    else:
        print(text)
    return 0


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="intertask", description="Transfer reinforcement learning in robot soccer.")
    sub = parser.add_subparsers(dest="command", required=True)

    ka = sub.add_parser("keepaway", help="the Keepaway task")
    ka_sub = ka.add_subparsers(dest="keepaway_command", required=True)
    ev = ka_sub.add_parser("eval", help="play a benchmark keeper policy and report hold times")
    _add_task_args(ev)
    ev.add_argument("--policy", choices=("hold", "random", "hand"), default="hand", help="keeper policy (default hand)")
    ev.add_argument("--episodes", type=_positive_int("--episodes"), default=1000, help="episodes to play (default 1000)")
    ev.add_argument("--workers", type=_non_negative_int("--workers"), default=1, help="processes (default 1; 0 = all cores)")
    ev.add_argument("--json", action="store_true", help="print one JSON object")
    ev.add_argument("--progress", action="store_true", help="show a progress bar on stderr even when it is not a terminal")
    ev.set_defaults(func=_cmd_keepaway_eval)

    tr = sub.add_parser("train", help="train learners on a task")
    tr_sub = tr.add_subparsers(dest="train_command", required=True)
    tk = tr_sub.add_parser("keepaway", help="train SMDP Sarsa keepers (one learner per keeper)")
    _add_task_args(tk)
    from intertask.learners.registry import LEARNERS

    sarsa = tuple(name for name, f in LEARNERS.items() if f.kind == "online-smdp")
    tk.add_argument("--fa", choices=sarsa, default="cmac", help=f"learner: Sarsa's function approximator, one of {', '.join(sarsa)} (default cmac)")
    tk.add_argument("--hours", type=_positive_float("--hours"), default=30.0, help="simulated hours of training (default 30)")
    tk.add_argument("--out", required=True, help="output directory")
    tk.add_argument("--json", action="store_true", help="print one JSON object")
    tk.add_argument("--progress", action="store_true", help="show a progress bar on stderr even when it is not a terminal")
    tk.set_defaults(func=_cmd_train_keepaway)
    from intertask.envs.msl.cli import add_msl_train_args

    add_msl_train_args(tr_sub.add_parser("msl", help="learn a Middle Size League skill by NFQ (the same as 'intertask msl train')"))

    rn = sub.add_parser("run", help="run a transfer experiment from a spec file, then report")
    rn.add_argument("spec", help="experiment spec (TOML), e.g. experiments/seed000_table2_cmac.toml")
    rn.add_argument("--quick", action="store_true", help="the spec's reduced [quick] settings (fewer trials), labelled QUICK everywhere")
    rn.add_argument("--out", default=None, help="experiment directory (default runs/NAME, runs/NAME-quick with --quick)")
    rn.add_argument("--workers", type=_non_negative_int("--workers"), default=0, help="processes (default 0 = all cores)")
    rn.add_argument("--backend", choices=("local", "ray"), default="local", help="local process pool (default) or a Ray cluster")
    rn.add_argument("--address", default=None, help="Ray cluster address (with --backend ray; default: start a local Ray)")
    rn.add_argument("--reuse", default=None, metavar="DIR",
                    help="copy in the finished trials of another experiment directory that ran the same trials "
                         "(same protocol, seeds and conditions; its thresholds include this spec's), e.g. seed 002's "
                         "scratch and rho_H rows from runs/seed001-table2-neat")
    rn.add_argument("--json", action="store_true", help="print one JSON object")
    rn.set_defaults(func=_cmd_run)

    rp = sub.add_parser("report", help="write report.md, results.csv and plots of an experiment directory")
    rp.add_argument("dir", help="experiment directory")
    rp.add_argument("--json", action="store_true", help="print one JSON object")
    rp.set_defaults(func=_cmd_report)

    # each system's own commands, from the module that owns them
    from intertask.envs.hfo.cli import add_hfo_parser
    from intertask.envs.msl.cli import add_msl_parser
    from intertask.envs.sjs.cli import add_sjs_parser
    from intertask.transfer.cli import add_mapping_parser
    from intertask.viz.cli import add_replay_parser

    add_replay_parser(sub)
    add_mapping_parser(sub)
    add_sjs_parser(sub)
    add_msl_parser(sub)
    add_hfo_parser(sub)
    return parser


def main(argv=None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    in_main_thread = threading.current_thread() is threading.main_thread()
    previous = signal.signal(signal.SIGTERM, _raise_terminated) if in_main_thread else None
    try:
        return args.func(args)
    except (CliError, ValueError, FileNotFoundError) as exc:
        print(f"intertask: error: {exc}", file=sys.stderr)
        return 2
    except Terminated:
        print("intertask: terminated", file=sys.stderr)
        return 143
    except KeyboardInterrupt:
        print("intertask: interrupted", file=sys.stderr)
        return 130
    finally:
        if in_main_thread:
            signal.signal(signal.SIGTERM, previous if previous is not None else signal.SIG_DFL)


if __name__ == "__main__":
    sys.exit(main())
