"""``intertask mapping learn``: seed 002 §5.3's learned inter-task mapping between two Keepaway sizes.

::

    intertask mapping learn --source 3v2 --target 4v3 [--field 25] [--source-tuples 1000] [--target-tuples 100]
                            [--classifier {ripper,tree}] [--seed S] [--out FILE] [--json]

records ``--source-tuples`` tuples (s, a, r, s') of the source task and
``--target-tuples`` of the target task, both played by a uniform-random
team (:mod:`intertask.envs.keepaway.objects`), trains the classifiers
C_Keeper, C_Taker and C_Action (:mod:`intertask.transfer.learned`) and
prints the correspondences in the shape of seed 002 Table 4 and the keeper
votes in the shape of Table 3.  ``--json`` prints one object with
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


def task_size(flag: str):
    """``NvM`` (``3v2``) as (keepers, takers)."""

    def parse(text):
        m = _SIZE.match(text)
        if not m:
            raise argparse.ArgumentTypeError(f"{flag} takes a Keepaway size KEEPERSvTAKERS such as 3v2, got {text!r}")
        n, k = int(m.group(1)), int(m.group(2))
        if n < 2 or k < 1:
            raise argparse.ArgumentTypeError(f"{flag} needs at least 2 keepers and 1 taker, got {text!r}")
        return n, k

    return parse


def add_mapping_parser(subparsers) -> None:
    """The ``mapping`` command and its ``learn`` subcommand."""
    mp = subparsers.add_parser("mapping", help="inter-task mappings")
    sub = mp.add_subparsers(dest="mapping_command", required=True)
    ln = sub.add_parser("learn", help="learn a Keepaway mapping from recorded tuples (seed 002 §5.3: RIPPER, winner-take-all)")
    ln.add_argument("--source", type=task_size("--source"), required=True, help="source task size, e.g. 3v2")
    ln.add_argument("--target", type=task_size("--target"), required=True, help="target task size, e.g. 4v3")
    ln.add_argument("--field", type=_field, default=25.0, help="region side in metres, or LENGTHxWIDTH (default 25, the papers')")
    ln.add_argument("--server", type=int, choices=(9, 19), default=9, help="server parameter set (default 9)")
    ln.add_argument("--observation", choices=("noisy", "full"), default="noisy", help="observation (default noisy)")
    ln.add_argument("--source-tuples", type=int_at_least("--source-tuples", 1), default=1000, help="source tuples (default 1000, seed 002)")
    ln.add_argument("--target-tuples", type=int_at_least("--target-tuples", 1), default=100, help="target tuples (default 100, seed 002)")
    ln.add_argument("--classifier", choices=("ripper", "tree"), default="ripper", help="RIPPER (wittgenstein; default) or a decision tree (scikit-learn)")
    ln.add_argument("--seed", type=int_at_least("--seed", 0), default=0, help="seed of the recorded play and the classifiers (default 0)")
    ln.add_argument("--out", default=None, help="write the mapping file (JSON) here")
    ln.add_argument("--json", action="store_true", help="print one JSON object (objects, actions, confusion)")
    ln.set_defaults(func=_cmd_mapping_learn)


def _task(size, args):
    from intertask.envs.keepaway.env import Keepaway

    return Keepaway(size[0], size[1], field=args.field, server=args.server, policy="external", seed=args.seed, observation=args.observation)


def learn(args):
    """The learned mapping for parsed arguments (ValueError, one line, for a request that cannot be answered)."""
    from intertask.envs.keepaway.objects import learn_keepaway_mapping

    (n, m), (n2, m2) = args.source, args.target
    if n2 < n or m2 < m:
        raise ValueError(f"--target {n2}v{m2} must have at least as many keepers and takers as --source {n}v{m}")
    if args.out is not None:
        out = Path(args.out)
        if out.is_dir() or not out.parent.is_dir():
            raise ValueError(f"--out {args.out}: {'is a directory' if out.is_dir() else 'its directory does not exist'}")
    source, target = _task(args.source, args), _task(args.target, args)
    return source, target, learn_keepaway_mapping(source, target, args.source_tuples, args.target_tuples, args.classifier, args.seed)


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


def _cmd_mapping_learn(args) -> int:
    source, target, learned = learn(args)
    payload = learned.to_dict()
    if args.out is not None:
        Path(args.out).write_text(json.dumps({"format": "intertask-mapping", "version": 1, **payload}, indent=2) + "\n")
    if args.json:
        print(json.dumps({"objects": payload["objects"], "actions": payload["actions"], "confusion": payload["confusion"],
                          "action_votes": payload["action_votes"], "classifier": payload["classifier"],
                          "source_tuples": payload["source_tuples"], "target_tuples": payload["target_tuples"],
                          **({"out": str(args.out)} if args.out else {})}))
    else:
        print(tables(learned, source, target))
        if args.out is not None:
            print(f"\nmapping written to {args.out}")
    return 0
