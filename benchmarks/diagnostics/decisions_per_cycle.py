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
the launch phases).  This script plays the fidelity table's worlds (server
19, noisy observation) as the model and with the keeper with the ball
deciding twice in the chosen case
(``Keepaway.set_diagnostic(extra_ball_decision=...)``,
``intertask.envs.keepaway.decisions.EXTRA_DECISIONS``):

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
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from common import compare_rows  # noqa: E402

from intertask.envs.keepaway.decisions import EXTRA_DECISIONS  # noqa: E402

# the see schedule each variant is played on: synchronous (the model's launch phases) or asynchronous
SCHEDULES = {"think-after": "model", "think-before": "model", "see-race": "model", "async-a": "async"}


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--variant", required=True, choices=sorted(EXTRA_DECISIONS))
    ap.add_argument("--episodes", type=int, default=2000)
    ap.add_argument("--workers", type=int, default=1)
    ap.add_argument("--seed", type=int, default=0)
    args = ap.parse_args()
    if args.episodes < 2:
        ap.error(f"--episodes must be at least 2, got {args.episodes}")
    if args.workers < 1:
        ap.error(f"--workers must be at least 1, got {args.workers}")
    schedule = SCHEDULES[args.variant]
    timing = "synchronous" if schedule == "model" else "asynchronous"
    rows = [(f"model ({timing})", schedule, None), (f"decides twice: {args.variant}", schedule, {"extra_ball_decision": args.variant})]
    return compare_rows("diagnostic_decisions_per_cycle", f"the keeper with the ball decides twice a cycle ({args.variant})", rows, episodes=args.episodes, workers=args.workers, seed=args.seed)


if __name__ == "__main__":
    sys.exit(main())
