"""Diagnostic: what a rule of the UvA client that the model leaves out would change.

Not part of the model.  This builds a *scratch copy* of the installed
``intertask`` package in a temporary directory, adds the chosen rule to it,
and runs ``benchmarks/fidelity.py`` (3v2 20x20, noisy observation) on the copy.

* ``kick-fault``: the client sends nothing in the cycle after a kick the
  server did not perform (``ActHandler::sendCommands`` stops when
  ``WorldModel::isQueuedActionPerformed`` is false; rcssserver counts a
  kick only when the ball was kickable), and it does not add that kick to its
  own prediction of the ball.  About 1.5 % of the keepers' kicks and 15 % of
  the takers' fail in the noisy model (a kick decided on a predicted ball).

The teammates' pass messages were measured here first; they are now part of
the model (``perception.py``, "Heard passes").

    python benchmarks/diagnostics/client_rules.py --rules kick-fault [--synch-modes async,synch] [--episodes 2000] [--workers 2]

The scratch copy has its own numba cache (keyed on its source), so the first
run compiles for a minute or two; the package itself is not touched.  A
patch that no longer finds the code it expects stops with an error naming it.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from scratch_copy import replace, run_fidelity  # noqa: E402

RULES = ("kick-fault",)


def _replace(text: str, old: str, new: str, where: str, count: int = 1) -> str:
    return replace(text, old, new, where, "client_rules", count)


EXECUTE = """        elif kind == CMD_KICK:
            kick(p, W, b, i, float(int(S.cmd_v1[b, i])), float(int(S.cmd_v2[b, i])))
        S.cmd_kind[b, i] = 0
    move_objects(p, W, b)
    collisions(p, W, b)
"""


def patch(pkg: Path, rules: tuple[str, ...]) -> None:
    core = pkg / "envs" / "keepaway" / "core.py"
    c = core.read_text()
    w = "core.py"
    fields, inits = "", ""
    if "kick-fault" in rules:
        fields += "    kick_failed: np.ndarray  # (B, P) the last command was a kick the server did not perform\n"
        inits += "        kick_failed=np.zeros((B, P), dtype=np.int64),\n"
    c = _replace(c, "    last_v2: np.ndarray\n", "    last_v2: np.ndarray\n" + fields, w)
    c = _replace(c, "        last_v2=np.zeros((B, P)),\n", "        last_v2=np.zeros((B, P)),\n" + inits, w)
    execute = EXECUTE
    if "kick-fault" in rules:
        c = _replace(c, "        kind = S.cmd_kind[b, i]\n        S.last_kind[b, i] = kind\n",
                     "        kind = S.cmd_kind[b, i]\n"
                     "        if cfg.noisy and S.kick_failed[b, i]:  # the client holds its command back\n"
                     "            S.kick_failed[b, i] = 0\n"
                     "            kind = 0\n"
                     "        S.last_kind[b, i] = kind\n", w)
        execute = execute.replace(
            "            kick(p, W, b, i, float(int(S.cmd_v1[b, i])), float(int(S.cmd_v2[b, i])))\n",
            "            if not kick(p, W, b, i, float(int(S.cmd_v1[b, i])), float(int(S.cmd_v2[b, i]))) and cfg.noisy:\n"
            "                S.kick_failed[b, i] = 1\n"
            "                S.last_kind[b, i] = 0  # not performed: not in the client's ball prediction\n")
    c = _replace(c, EXECUTE, execute, w)
    core.write_text(c)


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--rules", required=True, help=f"comma-separated: {', '.join(RULES)}")
    ap.add_argument("--episodes", type=int, default=2000)
    ap.add_argument("--servers", default="19")
    ap.add_argument("--synch-modes", default="async")
    ap.add_argument("--workers", type=int, default=1)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--keep", default=None, help="build the scratch copy in this directory and keep it")
    args = ap.parse_args()
    rules = [x.strip() for x in args.rules.split(",") if x.strip()]
    unknown = [x for x in rules if x not in RULES]
    if unknown or not rules:
        ap.error(f"--rules: unknown rule(s) {unknown}; choose from {', '.join(RULES)}")
    return run_fidelity("client-rules", lambda pkg: patch(pkg, tuple(rules)), f"UvA client rules added: {', '.join(rules)}", episodes=args.episodes, workers=args.workers, seed=args.seed, servers=args.servers, synch_modes=args.synch_modes, keep=args.keep)


if __name__ == "__main__":
    sys.exit(main())
