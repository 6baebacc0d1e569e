"""``intertask mapping learn``: seed 002's learned inter-task mapping chi_L, for Keepaway (§5.3) or SJS (§6.2).

::

    intertask mapping learn --source 3v2 --target 4v3 [--field 25] [--source-tuples 1000] [--target-tuples 100]
                            [--classifier {ripper,tree}] [--seed S] [--out FILE] [--json]
    intertask mapping learn --source sjs2 --target sjs4 [--utilities NAME|FILE] [--source-tuples 10000]
                            [--target-tuples 10000] [--classifier {ripper,tree}] [--seed S] [--out FILE] [--json]

records ``--source-tuples`` tuples (s, a, r, s') of the source task and
``--target-tuples`` of the target task, both played by a uniform-random
policy (:mod:`intertask.envs.keepaway.objects`, :mod:`intertask.envs.sjs.learned`),
trains the classifiers (Keepaway: C_Keeper, C_Taker and C_Action; SJS: C_Job
and C_Action; :mod:`intertask.transfer.learned`) and prints the
correspondences: for Keepaway in the shape of seed 002 Table 4 with the
keeper votes of Table 3, for SJS beside chi_H with the job-type votes.  The
tuple counts default to the paper's: 1,000 source and 100 target tuples for
Keepaway, 10,000 and 10,000 for SJS.  ``--json`` prints one object with
``objects`` (``{"K4": "K3", ...}``), ``actions`` (``{"pass(K4)":
"pass(K3)", ...}``) and ``confusion``; ``--out`` writes the mapping file
(JSON: the same object plus chi_X / chi_A by variable name).
"""

from __future__ import annotations

import argparse
import json
import re
from pathlib import Path

from intertask._argtypes import field as _field
from intertask._argtypes import int_at_least

_SIZE = re.compile(r"^\s*(\d+)\s*v\s*(\d+)\s*$", re.IGNORECASE)
_SJS = re.compile(r"^\s*sjs\s*(\d+)\s*$", re.IGNORECASE)
# the tuple counts of the paper, per task: seed 002 §5.3 (Keepaway) and §6.2 (SJS)
DEFAULT_TUPLES = {"keepaway": (1000, 100), "sjs": (10_000, 10_000)}


def task_size(flag: str):
    """``NvM`` (``3v2``) as ("keepaway", (keepers, takers)); ``sjsN`` (``sjs4``) as ("sjs", N job types)."""

    def parse(text):
        m = _SJS.match(text)
        if m:
            from intertask.envs.sjs.env import SUPPORTED_JOB_TYPES

            n = int(m.group(1))
            if n not in SUPPORTED_JOB_TYPES:
                raise argparse.ArgumentTypeError(f"{flag} {text!r}: SJS has {' or '.join(map(str, SUPPORTED_JOB_TYPES))} job types")
            return "sjs", n
        m = _SIZE.match(text)
        if not m:
            raise argparse.ArgumentTypeError(f"{flag} takes a Keepaway size KEEPERSvTAKERS such as 3v2 or an SJS task sjs2 / sjs4, got {text!r}")
        n, k = int(m.group(1)), int(m.group(2))
        if n < 2 or k < 1:
            raise argparse.ArgumentTypeError(f"{flag} needs at least 2 keepers and 1 taker, got {text!r}")
        return "keepaway", (n, k)

    return parse


def add_mapping_parser(subparsers) -> None:
    """The ``mapping`` command and its ``learn`` subcommand."""
    mp = subparsers.add_parser("mapping", help="inter-task mappings")
    sub = mp.add_subparsers(dest="mapping_command", required=True)
    ln = sub.add_parser("learn", help="learn a Keepaway or SJS mapping from recorded tuples (seed 002 §5.3, §6.2: RIPPER, winner-take-all)")
    ln.add_argument("--source", type=task_size("--source"), required=True, help="source task: a Keepaway size such as 3v2, or sjs2")
    ln.add_argument("--target", type=task_size("--target"), required=True, help="target task: a Keepaway size such as 4v3, or sjs4")
    ln.add_argument("--field", type=_field, default=None, help="Keepaway: region side in metres, or LENGTHxWIDTH (default 25, the papers')")
    ln.add_argument("--server", type=int, choices=(9, 19), default=None, help="Keepaway: server parameter set (default 9)")
    ln.add_argument("--observation", choices=("noisy", "full"), default=None, help="Keepaway: observation (default noisy)")
    ln.add_argument("--utilities", default=None, help="SJS: utility curve set, a name or a TOML file (default provisional-v1)")
    ln.add_argument("--source-tuples", type=int_at_least("--source-tuples", 1), default=None,
                    help="source tuples (default: Keepaway 1000, SJS 10000, seed 002)")
    ln.add_argument("--target-tuples", type=int_at_least("--target-tuples", 1), default=None,
                    help="target tuples (default: Keepaway 100, SJS 10000, seed 002)")
    ln.add_argument("--classifier", choices=("ripper", "tree"), default="ripper", help="RIPPER (wittgenstein; default) or a decision tree (scikit-learn)")
    ln.add_argument("--seed", type=int_at_least("--seed", 0), default=0, help="seed of the recorded play and the classifiers (default 0)")
    ln.add_argument("--out", default=None, help="write the mapping file (JSON) here")
    ln.add_argument("--json", action="store_true", help="print one JSON object (objects, actions, confusion)")
    ln.set_defaults(func=_cmd_mapping_learn)


def _keepaway(size, args):
    from intertask.envs.keepaway.env import Keepaway

    return Keepaway(size[0], size[1], field=25.0 if args.field is None else args.field, server=args.server or 9, policy="external",
                    seed=args.seed, observation=args.observation or "noisy")


def learn(args):
    """The learned mapping for parsed arguments (ValueError, one line, for a request that cannot be answered)."""
    (kind, size), (kind2, size2) = args.source, args.target
    if kind != kind2:
        raise ValueError(f"--source and --target must be the same task; got a {kind} source and a {kind2} target")
    flags = {"keepaway": ("utilities",), "sjs": ("field", "server", "observation")}[kind]
    given = [f"--{f}" for f in flags if getattr(args, f, None) is not None]
    if given:
        raise ValueError(f"{', '.join(given)} {'does' if len(given) == 1 else 'do'} not apply to {kind} mappings")
    if args.out is not None:
        out = Path(args.out)
        if out.is_dir() or not out.parent.is_dir():
            raise ValueError(f"--out {args.out}: {'is a directory' if out.is_dir() else 'its directory does not exist'}")
    n_source, n_target = DEFAULT_TUPLES[kind]
    n_source = n_source if args.source_tuples is None else args.source_tuples
    n_target = n_target if args.target_tuples is None else args.target_tuples
    if kind == "sjs":
        from intertask.envs.sjs.env import ServerJobScheduling
        from intertask.envs.sjs.learned import learn_sjs_mapping

        if size2 < size:
            raise ValueError(f"--target sjs{size2} must have at least as many job types as --source sjs{size}")
        source = ServerJobScheduling(size, args.utilities, seed=args.seed)
        target = ServerJobScheduling(size2, args.utilities, seed=args.seed)
        return source, target, learn_sjs_mapping(source, target, n_source, n_target, args.classifier, args.seed)
    from intertask.envs.keepaway.objects import learn_keepaway_mapping

    (n, m), (n2, m2) = size, size2
    if n2 < n or m2 < m:
        raise ValueError(f"--target {n2}v{m2} must have at least as many keepers and takers as --source {n}v{m}")
    source, target = _keepaway(size, args), _keepaway(size2, args)
    return source, target, learn_keepaway_mapping(source, target, n_source, n_target, args.classifier, args.seed)


def _label(name: str | None) -> str:
    """Seed 002's way of writing an action: hold -> Hold, pass(K3) -> Pass K3."""
    if name is None:
        return "none"
    if name == "hold":
        return "Hold"
    m = re.fullmatch(r"pass\((K\d+)\)", name)
    return f"Pass {m.group(1)}" if m else name


def tables(learned, source, target) -> str:
    """Seed 002 Table 4 (the correspondences, beside chi_H) and Table 3 (the keeper votes), as text."""
    from intertask.transfer.mapping import keepaway_object_map

    hand = keepaway_object_map(source.keepers, source.takers, target.keepers, target.takers)
    lines = [
        f"Learned mapping {source.keepers}v{source.takers} -> {target.keepers}v{target.takers} "
        f"({learned.classifier}; {learned.source_tuples} source and {learned.target_tuples} target tuples, {learned.source_policy} play)",
        "",
        f"{'target':<10} {'chi_H':<10} {'chi_L':<10}",
    ]
    for o in list(learned.objects):
        lines.append(f"{o:<10} {hand[o]:<10} {learned.objects[o]:<10}")
    for a in target.action_names:
        h = a if a in source.action_names else f"pass(K{source.keepers})"
        lines.append(f"{_label(a):<10} {_label(h):<10} {_label(learned.actions[a]):<10}")
    for t, table in learned.confusion.items():
        cols = list(next(iter(table.values())))
        lines += ["", f"{t} votes (rows: target {t}s, columns: source {t}s)", " " * 12 + "".join(f"{'Source ' + c:>12}" for c in cols)]
        for o, votes in table.items():
            lines.append(f"{'Target ' + o:<12}" + "".join(f"{votes[c]:>12}" for c in cols))
    if learned.action_votes:
        cols = list(next(iter(learned.action_votes.values())))
        lines += ["", "action votes (rows: target actions, columns: source actions)", " " * 12 + "".join(f"{_label(c):>12}" for c in cols)]
        for a, votes in learned.action_votes.items():
            lines.append(f"{_label(a):<12}" + "".join(f"{votes[c]:>12}" for c in cols))
    if learned.training_accuracy:
        lines += ["", "accuracy on the source examples: " + ", ".join(f"{k} {v:.3f}" for k, v in learned.training_accuracy.items())]
    return "\n".join(lines)


def _task_name(parsed) -> str:
    kind, size = parsed
    return f"sjs{size}" if kind == "sjs" else f"{size[0]}v{size[1]}"


def provenance(args, target, learned) -> dict:
    """What a mapping file was learned from, and the command that learns it again."""
    kind = args.source[0]
    words = ["intertask", "mapping", "learn", "--source", _task_name(args.source), "--target", _task_name(args.target)]
    for flag, value in (("--field", args.field), ("--server", args.server), ("--observation", args.observation),
                        ("--utilities", args.utilities), ("--source-tuples", args.source_tuples),
                        ("--target-tuples", args.target_tuples)):
        if value is not None:
            words += [flag, str(value)]
    words += ["--classifier", args.classifier, "--seed", str(args.seed)]
    out = {"task": kind, "source": _task_name(args.source), "target": _task_name(args.target), "seed": args.seed,
           "source_tuples": learned.source_tuples, "target_tuples": learned.target_tuples,
           "command": " ".join(words + ["--out", str(args.out)])}
    if kind == "sjs":
        out["utilities"] = target.curves.name
    return out


def _cmd_mapping_learn(args) -> int:
    source, target, learned = learn(args)
    payload = learned.to_dict()
    if args.out is not None:
        Path(args.out).write_text(json.dumps({"format": "intertask-mapping", "version": 1, "provenance": provenance(args, target, learned), **payload},
                                             indent=2) + "\n")
    if args.json:
        print(json.dumps({"objects": payload["objects"], "actions": payload["actions"], "confusion": payload["confusion"],
                          "action_votes": payload["action_votes"], "classifier": payload["classifier"],
                          "source_tuples": payload["source_tuples"], "target_tuples": payload["target_tuples"],
                          **({"out": str(args.out)} if args.out else {})}))
    elif args.source[0] == "sjs":
        from intertask.envs.sjs.learned import report

        print(report(learned, source, target))
    else:
        print(tables(learned, source, target))
        if args.out is not None:
            print(f"\nmapping written to {args.out}")
    return 0
