"""Diagnostic: what if the keeper with the ball decided twice in a cycle where the model has it decide once?

Not a model of anything measured.  The UvA client runs ``keeper()`` on every
new message (``KeepawayPlayer::mainLoop`` waits in
``WorldModel::waitForNewInformation``, which a sense_body, a see and, in
synchronous mode, a think wake), and ``keeperWithBall`` follows a pass
through only when the keeper's *last* decision was a pass made in the
previous cycle.  A second decision in a cycle is therefore a fresh one, and
it is what the next cycle follows through.  How many decisions a cycle gets
depends on when the messages reach the client and on thread scheduling:

* in a synchronous run the server sends the sense_body, the sees and the
  think of a cycle back to back (``SyncTimer::run`` does not wait between
  them), so the think may arrive while the decision on the sense_body is
  being made -- that decision is then sent with ``(done)`` and the client
  decides once more, unsent -- or after it, and the decision after the
  think is the one sent (``ActHandler::sendCommands`` sends once a cycle);
* in an asynchronous run (every player in phase 4) the see of cycle A comes
  right after its sense_body, so the client may decide on the see and then
  once more on the same picture.

The package has one ball decision per cycle in these cases (plus the
modelled ones: before the see of cycle B in an asynchronous run, after the
think on a phase-1 player's late see, which only a forced phase gives since
the launch phases).  This script builds a *scratch copy*
of the installed ``intertask`` in which the keeper with the ball decides
twice in the chosen case, and runs ``benchmarks/fidelity.py`` (server 19,
noisy observation) on it:

* ``think-after`` (synchronous): the cycle's decision is sent, then the
  keeper decides again on the same picture, unsent;
* ``think-before`` (synchronous): an unsent decision first, then the sent
  one -- every sent ball command is a fresh decision, no pass is followed
  through;
* ``see-race`` (synchronous): ``think-after`` in a cycle with a see of its
  own, ``think-before`` in one without;
* ``async-a`` (asynchronous): ``think-after`` in cycle A only.

    python benchmarks/diagnostics/decisions_per_cycle.py --variant think-after [--episodes 2000] [--workers 2]

It plays the built-in keeper policies only: an added unsent decision's
return value (an external learner's pending decision) is not handled.

The scratch copy has its own numba cache, so each run compiles for a few
minutes first; the package itself is not touched.  A patch that no longer
finds the code it expects stops with an error naming it.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from scratch_copy import replace, run_fidelity  # noqa: E402

BALL_DECISION = """    if hypot(V.pos[vb, k, 0] - V.ball_pos[vb, 0], V.pos[vb, k, 1] - V.ball_pos[vb, 1]) < kick_dist(p):
        return _keeper_with_ball(p, cfg, S, b, k, True)
"""

# each variant: (see schedule fidelity.py runs, replacement of BALL_DECISION)
VARIANTS = {
    "think-after": ("synch", """    if hypot(V.pos[vb, k, 0] - V.ball_pos[vb, 0], V.pos[vb, k, 1] - V.ball_pos[vb, 1]) < kick_dist(p):
        ext = _keeper_with_ball(p, cfg, S, b, k, True)
        if cfg.noisy and cfg.synch_mode and not ext:
            _keeper_with_ball(p, cfg, S, b, k, False)  # DIAGNOSTIC: decided again after the think, unsent
        return ext
"""),
    "think-before": ("synch", """    if hypot(V.pos[vb, k, 0] - V.ball_pos[vb, 0], V.pos[vb, k, 1] - V.ball_pos[vb, 1]) < kick_dist(p):
        if cfg.noisy and cfg.synch_mode:
            _keeper_with_ball(p, cfg, S, b, k, False)  # DIAGNOSTIC: decided on the sense_body, unsent
        return _keeper_with_ball(p, cfg, S, b, k, True)
"""),
    "see-race": ("synch", """    if hypot(V.pos[vb, k, 0] - V.ball_pos[vb, 0], V.pos[vb, k, 1] - V.ball_pos[vb, 1]) < kick_dist(p):
        if cfg.noisy and cfg.synch_mode:
            if fresh_see(senses_of(S), b, k):
                ext = _keeper_with_ball(p, cfg, S, b, k, True)  # DIAGNOSTIC: sent on the see ...
                if not ext:
                    _keeper_with_ball(p, cfg, S, b, k, False)  # ... decided again after the think, unsent
                return ext
            _keeper_with_ball(p, cfg, S, b, k, False)  # DIAGNOSTIC: no see: decided on the sense_body, unsent
        return _keeper_with_ball(p, cfg, S, b, k, True)
"""),
    "async-a": ("async", """    if hypot(V.pos[vb, k, 0] - V.ball_pos[vb, 0], V.pos[vb, k, 1] - V.ball_pos[vb, 1]) < kick_dist(p):
        ext = _keeper_with_ball(p, cfg, S, b, k, True)
        if cfg.noisy and not cfg.synch_mode and cycle_letter(senses_of(S), b) == 0 and not ext:
            _keeper_with_ball(p, cfg, S, b, k, False)  # DIAGNOSTIC: decided again on cycle A's see, unsent
        return ext
"""),
}


def patch(pkg: Path, variant: str) -> None:
    core = pkg / "envs" / "keepaway" / "core.py"
    text = replace(core.read_text(), BALL_DECISION, VARIANTS[variant][1], "core.py (_keeper_think)", "decisions_per_cycle")
    core.write_text(text)


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--variant", required=True, choices=sorted(VARIANTS))
    ap.add_argument("--episodes", type=int, default=2000)
    ap.add_argument("--workers", type=int, default=1)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--keep", default=None, help="build the scratch copy in this directory and keep it")
    args = ap.parse_args()
    schedule = VARIANTS[args.variant][0]
    return run_fidelity("decisions", lambda pkg: patch(pkg, args.variant), f"the keeper with the ball decides twice a cycle ({args.variant})", episodes=args.episodes, workers=args.workers, seed=args.seed, synch_modes=schedule, keep=args.keep)


if __name__ == "__main__":
    sys.exit(main())
