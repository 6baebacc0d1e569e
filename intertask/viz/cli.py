"""The ``intertask replay`` command: record Keepaway episodes and write HTML / RCG / GIF / PNG files.

::

    intertask replay --keepers 3 --takers 2 --policy hand --episodes 2 --out runs/replay --html --rcg --gif
    intertask replay --learner runs/cmac/learner.npz --out runs/replay        # task size from the learner

``add_replay_parser(subparsers)`` adds the sub-command to an argparse
parser; its handler raises ``FileNotFoundError`` / ``ValueError`` with a
one-line message for bad input, which ``intertask``'s ``main`` prints as
``intertask: error: ...``.  ``python -m intertask.viz.cli replay ...`` runs
it on its own.
"""

from __future__ import annotations

import argparse
import json
import sys
import tempfile
from pathlib import Path

from intertask._argtypes import int_at_least as _int_at_least
from intertask._argtypes import positive_float as _positive_float
from intertask.envs.keepaway.task import add_task_args

FORMATS = ("html", "rcg", "gif", "png", "npz")
DEFAULT_FORMATS = ("html", "rcg")


def add_replay_parser(subparsers) -> argparse.ArgumentParser:
    """Add ``replay`` to ``subparsers`` (from ``parser.add_subparsers()``); returns the sub-parser."""
    p = subparsers.add_parser(
        "replay",
        help="record Keepaway episodes and write an HTML player, a RoboCup game log (.rcg), a GIF or a PNG",
        description="Record Keepaway episodes of a benchmark policy or a saved learner and write them as a self-contained HTML player, "
        "an rcssmonitor/soccerwindow2 game log (.rcg, text format version 4), an animated GIF or a PNG. "
        f"Without a format flag it writes {' and '.join(DEFAULT_FORMATS)}.",
    )
    who = p.add_mutually_exclusive_group()
    who.add_argument("--policy", choices=("hold", "random", "hand"), default=None, help="benchmark keeper policy (default hand)")
    who.add_argument("--learner", metavar="FILE", default=None, help="a saved learner (.npz from 'intertask train keepaway'); it plays greedily")
    # the one set of Keepaway task flags; unset ones take the learner's saved task (or the defaults)
    add_task_args(p, from_learner=True)
    p.add_argument("--episodes", type=_int_at_least("--episodes", 1), default=1, help="episodes to record (default 1)")
    p.add_argument("--seed", type=_int_at_least("--seed", 0), default=0, help="world seed (default 0)")
    p.add_argument("--out", required=True, metavar="DIR", help="output directory (created if needed)")
    p.add_argument("--name", default="replay", help="file name stem (default replay: DIR/replay.html ...)")
    for fmt, what in (("html", "the self-contained HTML player"), ("rcg", "a RoboCup game log for rcssmonitor / soccerwindow2"), ("gif", "an animated GIF (matplotlib)"), ("png", "a picture of the first episode's middle frame"), ("npz", "the recorded arrays (intertask.viz.Replay.load)")):
        p.add_argument(f"--{fmt}", action="store_true", help=f"write {what}")
    p.add_argument("--fps", type=_positive_float("--fps"), default=10.0, help="GIF frames per second (default 10 = real time)")
    p.add_argument("--every", type=_int_at_least("--every", 1), default=1, help="GIF: keep every k-th cycle (default 1)")
    p.add_argument("--json", action="store_true", help="print one JSON object")
    p.set_defaults(func=run_replay)
    return p


def _output_paths(args, formats) -> list[Path]:
    """The files the replay will write, checked before anything is recorded (so no recording is lost)."""
    name = args.name
    if not name or name in (".", "..") or any(sep in name for sep in ("/", "\\", "\0")):
        raise ValueError(f"--name must be a file name stem without directories (e.g. replay), got {name!r}")
    if not args.out.strip():
        raise ValueError("--out must name a directory, got ''")
    out = Path(args.out)
    if out.exists() and not out.is_dir():
        raise ValueError(f"--out {out} is a file, not a directory")
    try:
        out.mkdir(parents=True, exist_ok=True)
        with tempfile.TemporaryFile(dir=out):  # can files be written there?
            pass
    except OSError as exc:
        raise ValueError(f"cannot write into --out {out}: {exc.strerror or exc}") from None
    paths = [out / f"{name}.{fmt}" for fmt in formats]
    for path in paths:
        if path.is_dir():
            raise ValueError(f"cannot write {path}: it is a directory")
    return paths


def _same_field(a, b) -> bool:
    sides = lambda f: (float(f), float(f)) if isinstance(f, (int, float)) else tuple(float(x) for x in f)  # noqa: E731
    return sides(a) == sides(b)


def _learner_task(args, learner) -> tuple[dict, list[str]]:
    """The learner's saved task options, and a note for each explicit flag that differs from them.

    Keepers and takers must match (the state and action sizes are the learner's); the field, server,
    turnover and observation may differ -- a learner can be replayed elsewhere -- but never silently.
    """
    saved = dict(learner.spec.task_options or {})
    if "keepers" not in saved or "takers" not in saved:  # a file written before learners recorded their task
        try:
            saved["keepers"], saved["takers"] = (int(x) for x in learner.spec.name.rsplit("-", 1)[1].split("v"))
        except (IndexError, ValueError):
            raise ValueError(f"learner file {args.learner} is for task {learner.spec.name!r}, not a keepaway-NvM task") from None
    n, m = saved["keepers"], saved["takers"]
    if (args.keepers is not None and args.keepers != n) or (args.takers is not None and args.takers != m):
        raise ValueError(
            f"learner file {args.learner} was trained for {n}v{m} Keepaway; --keepers/--takers ask for "
            f"{args.keepers or n}v{args.takers or m}"
        )
    notes = []
    for key, flag in (("field", "--field"), ("server", "--server"), ("turnover", "--turnover"), ("observation", "--observation"), ("synch_mode", "--synch-mode")):
        asked = getattr(args, key, None)
        if asked is None or key not in saved:
            continue
        same = _same_field(asked, saved[key]) if key == "field" else asked == saved[key]
        if not same:
            shown = _flag_text(key, tuple(saved[key]) if isinstance(saved[key], list) else saved[key])
            notes.append(f"the learner was trained with {key} {shown}; replaying with {flag} {_flag_text(key, asked)} as asked")
    return {"task_options": saved}, notes


def _flag_text(key, value) -> str:
    if key == "field":
        return "x".join(f"{float(x):g}" for x in (value if isinstance(value, tuple) else (value, value))) + " m"
    return str(value)


def run_replay(args) -> int:
    """The handler of ``intertask replay`` (raises FileNotFoundError / ValueError on bad input)."""
    from intertask.envs.keepaway.env import ENDINGS
    from intertask.envs.keepaway.task import task_kwargs
    from intertask.viz import draw, html, rcg
    from intertask.viz.replay import load_learner, record

    formats = [f for f in FORMATS if getattr(args, f)] or list(DEFAULT_FORMATS)
    paths = _output_paths(args, formats)
    if args.learner is not None:
        learner = load_learner(args.learner)
        meta, notes = _learner_task(args, learner)
        for note in notes:
            print(f"intertask: note: {note}", file=sys.stderr)
        task = task_kwargs(args, meta)
        policy, label = learner, f"{learner.kind} learner ({Path(args.learner).name})"
    else:
        task = task_kwargs(args)
        policy, label = args.policy or "hand", None
    rep = record(task["keepers"], task["takers"], policy=policy, episodes=args.episodes, seed=args.seed, field=task["field"],
                 server=task["server"], turnover=task["turnover"], observation=task["observation"], synch_mode=task["synch_mode"], label=label)
    written = []
    for fmt, path in zip(formats, paths):
        try:
            if fmt == "html":
                html.write_html(rep, path)
            elif fmt == "rcg":
                rcg.write_rcg(rep, path)
            elif fmt == "gif":
                draw.write_gif(rep, path, fps=args.fps, every=args.every)
            elif fmt == "png":
                draw.write_png(rep, path)
            else:
                path = rep.save(path)
        except OSError as exc:
            raise ValueError(f"cannot write {path}: {exc.strerror or exc}" + (f" (written: {', '.join(written)})" if written else "")) from None
        written.append(str(path))
    summary = {
        "task": f"keepaway {rep.keepers}v{rep.takers}",
        "field": [rep.length, rep.width],
        "server": rep.server,
        "policy": rep.policy,
        "seed": rep.seed,
        "episodes": rep.n_episodes,
        "hold_s": [round(float(h), 1) for h in rep.hold_s],
        "ended": [ENDINGS[int(e)] for e in rep.endings],
        "frames": rep.n_frames,
        "files": written,
    }
    if args.json:
        print(json.dumps(summary))
    else:
        eps = ", ".join(f"{h:.1f} s ({e})" for h, e in zip(summary["hold_s"], summary["ended"]))
        print(f"recorded {summary['task']} {rep.length:g}x{rep.width:g} m, {rep.policy} keepers, seed {rep.seed}: {eps}")
        for w in written:
            print(f"  wrote {w}")
    return 0


def main(argv=None) -> int:
    """``python -m intertask.viz.cli replay ...``: the same as ``intertask replay ...`` (one entry point, one error handling)."""
    from intertask.cli import main as intertask_main

    return intertask_main(argv)


if __name__ == "__main__":
    sys.exit(main())
