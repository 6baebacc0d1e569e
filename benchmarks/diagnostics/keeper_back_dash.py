"""Diagnostic: which of the keepers' skills would need a working backward dash to match the real server?

Not a model of anything: rcssserver 19 clamps every dash power to
``min_dash_power`` = 0, and the package does the same.  This script builds a
*scratch copy* of the installed ``intertask`` package in a temporary
directory in which the keepers' negative-power dashes from the chosen skill
paths push backwards as on a v9 server (power clipped to -100, twice the
stamina), while every other dash -- the takers', the other paths' -- is
clamped as usual.  It then runs ``benchmarks/fidelity.py`` (server 19, noisy
observation, asynchronous see schedule) on that copy and prints its table.

Which skill a dash came from is marked in the otherwise unused third field of
the dash command, so the patch touches only the returns of these paths:

* ``intercept``: GoToBall's planned approach (``predictCommandToInterceptBall``
  -> ``moveToPos`` with a 2.5 m back-dash distance);
* ``close``: ``interceptClose``'s one-dash interception and its stop dash;
* ``collide``: ``collideWithBall``'s dash (called by ``interceptClose``);
* ``getopen``: the brake dash of ``moveToPos`` (GetOpen; no back-dash distance).

    python benchmarks/diagnostics/keeper_back_dash.py --paths close [--episodes 2000] [--workers 2]
    python benchmarks/diagnostics/keeper_back_dash.py --paths intercept,close,collide,getopen

The scratch copy has its own numba cache (keyed on its source), so the first
run of each path set compiles for a minute or two; the package itself is not
touched.  A patch that no longer finds the code it expects stops with an
error naming it.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from scratch_copy import replace, run_fidelity  # noqa: E402

TAGS = {"intercept": 1.0, "close": 2.0, "getopen": 3.0, "collide": 4.0}


def _replace(text: str, old: str, new: str, where: str, count: int = 1) -> str:
    return replace(text, old, new, where, "keeper_back_dash", count)


def patch(pkg: Path, tags: tuple[float, ...]) -> None:
    skills = pkg / "envs" / "keepaway" / "skills.py"
    s = skills.read_text()
    w = "skills.py"
    # intercept: the planned approach's dash; interceptClose's result passes its mark through
    s = _replace(s, "        kind, val = command_to_move_to_pos(p, tbx, tby, n, 2.5, px, py, vx, vy, body)\n",
                 "        kind, val = command_to_move_to_pos(p, tbx, tby, n, 2.5, px, py, vx, vy, body)\n"
                 "        if kind == CMD_DASH:\n            return kind, val, 1.0\n", w)
    s = _replace(s, "        close_kind, close_v1, _ = intercept_close(p, V, vb, me, side, opp_lo, opp_hi)\n",
                 "        close_kind, close_v1, close_mark = intercept_close(p, V, vb, me, side, opp_lo, opp_hi)\n", w)
    s = _replace(s, "            return close_kind, close_v1, 0.0\n", "            return close_kind, close_v1, close_mark\n", w)
    # interceptClose: one-dash interception (3 returns) and the stop dash
    s = _replace(s, "return CMD_DASH, dash1_pw, 0.0", "return CMD_DASH, dash1_pw, 2.0", w, count=3)
    s = _replace(s, "return CMD_DASH, bpw, 0.0", "return CMD_DASH, bpw, 2.0", w)
    # collideWithBall, as interceptClose returns it (2 returns)
    s = _replace(s, "return c_kind, c_val, 0.0", "return c_kind, c_val, (4.0 if c_kind == CMD_DASH else 0.0)", w, count=2)
    # moveToPos (GetOpen): the dash towards the target and the brake dash
    s = _replace(s, "        return dash_to_point(p, V, vb, me, tx, ty, 1)\n",
                 "        k_, v_, _ = dash_to_point(p, V, vb, me, tx, ty, 1)\n        return k_, v_, 3.0\n", w)
    s = _replace(s, "    return dash_to_point(p, V, vb, me, px, py, 1)  # too fast to turn: brake first\n",
                 "    k_, v_, _ = dash_to_point(p, V, vb, me, px, py, 1)\n    return k_, v_, 3.0\n", w)
    skills.write_text(s)

    core = pkg / "envs" / "keepaway" / "core.py"
    c = core.read_text()
    w = "core.py"
    c = _replace(c, "            dash(p, W, b, i, float(int(S.cmd_v1[b, i])), 0.0)\n",
                 f"            if i < N and S.cmd_v1[b, i] < 0.0 and S.cmd_v2[b, i] in {tags!r}:\n"
                 "                dash(p, W, b, i, float(int(S.cmd_v1[b, i])), 0.0, True)\n"
                 "            else:\n"
                 "                dash(p, W, b, i, float(int(S.cmd_v1[b, i])), 0.0)\n", w)
    core.write_text(c)

    # the package's own v9 dash rule (power clipped to minpower -100, twice the stamina backwards)
    physics = pkg / "sim" / "physics.py"
    t = physics.read_text()
    w = "physics.py"
    t = _replace(t, "def dash(p, w, b, i, power, direction):\n", "def dash(p, w, b, i, power, direction, v9_rule=False):\n", w)
    t = _replace(t, "    if p.omni_dash:\n        power = _clip(power, p.min_dash_power, p.max_dash_power)\n",
                 "    if p.omni_dash and not v9_rule:\n        power = _clip(power, p.min_dash_power, p.max_dash_power)\n", w)
    physics.write_text(t)


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--paths", required=True, help=f"comma-separated skill paths: {', '.join(TAGS)}")
    ap.add_argument("--episodes", type=int, default=2000)
    ap.add_argument("--workers", type=int, default=1)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--keep", default=None, help="build the scratch copy in this directory and keep it")
    args = ap.parse_args()
    paths = [x.strip() for x in args.paths.split(",") if x.strip()]
    unknown = [x for x in paths if x not in TAGS]
    if unknown or not paths:
        ap.error(f"--paths: unknown path(s) {unknown}; choose from {', '.join(TAGS)}")
    tags = tuple(sorted(TAGS[x] for x in paths))
    return run_fidelity("back-dash", lambda pkg: patch(pkg, tags), f"keepers' negative dashes from {', '.join(paths)} push backwards", episodes=args.episodes, workers=args.workers, seed=args.seed, keep=args.keep)


if __name__ == "__main__":
    sys.exit(main())
