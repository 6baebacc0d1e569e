"""Diagnostic: which of the keepers' skills would need a working backward dash to match the real server?

Not a model of anything: rcssserver 19 clamps every dash power to
``min_dash_power`` = 0, and the package does the same.  This script plays
the fidelity table's worlds (server 19, noisy observation, asynchronous see
schedule) twice -- as the model, and with the keepers' negative-power dashes
from the chosen skill paths pushing backwards as on a v9 server (power
clipped to -100, twice the stamina), while every other dash -- the takers',
the other paths' -- is clamped as usual -- and prints both rows beside the
real server's figures.

Each dash command carries the skill path that made it
(``intertask.players.skills.DASH_PATHS``), and
``Keepaway.set_diagnostic(back_dash=...)`` switches the rule on for those:

* ``intercept``: GoToBall's planned approach (``predictCommandToInterceptBall``
  -> ``moveToPos`` with a 2.5 m back-dash distance);
* ``close``: ``interceptClose``'s one-dash interception and its stop dash;
* ``collide``: ``collideWithBall``'s dash (called by ``interceptClose``);
* ``getopen``: the dashes of ``moveToPos`` (GetOpen's, with no back-dash
  distance, and its brake dash).

    python benchmarks/diagnostics/keeper_back_dash.py --paths close [--episodes 2000] [--workers 2]
    python benchmarks/diagnostics/keeper_back_dash.py --paths intercept,close,collide,getopen
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from common import compare_rows  # noqa: E402

from intertask.players.skills import DASH_PATHS  # noqa: E402


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--paths", required=True, help=f"comma-separated skill paths: {', '.join(DASH_PATHS)}")
    ap.add_argument("--episodes", type=int, default=2000)
    ap.add_argument("--workers", type=int, default=1)
    ap.add_argument("--seed", type=int, default=0)
    args = ap.parse_args()
    paths = [x.strip() for x in args.paths.split(",") if x.strip()]
    unknown = [x for x in paths if x not in DASH_PATHS]
    if unknown or not paths:
        ap.error(f"--paths: unknown path(s) {unknown}; choose from {', '.join(DASH_PATHS)}")
    if args.episodes < 2:
        ap.error(f"--episodes must be at least 2, got {args.episodes}")
    if args.workers < 1:
        ap.error(f"--workers must be at least 1, got {args.workers}")
    rows = [("model (asynchronous)", "async", None), (f"back dash: {','.join(paths)}", "async", {"back_dash": tuple(paths)})]
    return compare_rows("diagnostic_keeper_back_dash", f"keepers' negative dashes from {', '.join(paths)} push backwards", rows, episodes=args.episodes, workers=args.workers, seed=args.seed)


if __name__ == "__main__":
    sys.exit(main())
