"""How much planning a Keepaway cycle does: interception searches and their simulated steps.

Plays one noisy world with the hand-coded keepers in numba's pure-Python
mode (``NUMBA_DISABLE_JIT=1``, set here before anything is imported) and
counts, per cycle:

* the interception searches (``players.skills.intercept``) and the
  simulated moveToPos steps inside them, split by how each simulated run
  ended: within reach after its t steps (the search uses its end distance),
  out of reach after its t steps, or stopped early by the bounds that prove
  a run hopeless;
* the predictions of *another* player's run (``predict.cycles_to_point``
  for another player, from the fastest-to-the-ball tables).

This is what bounds a speed-up that must keep every episode bit for bit
(docs/speed.md): only the failing runs can be pruned without changing a
result.  Pure-Python mode is slow: 300 cycles take a minute or two.

    python benchmarks/interception_counts.py [--keepers 4 --takers 3 --field 25] [--cycles 300] [--json]
"""

from __future__ import annotations

import os

os.environ["NUMBA_DISABLE_JIT"] = "1"

import argparse  # noqa: E402
import collections  # noqa: E402
import json  # noqa: E402
import math  # noqa: E402
import warnings  # noqa: E402

# numpy warns of the seed generator's wrapping uint64 arithmetic, which is intended (compiled, it is silent)
warnings.filterwarnings("ignore", "overflow encountered", RuntimeWarning)


def count(keepers, takers, field, cycles, seed=1):
    import intertask.envs.keepaway.benchmark_players as players
    import intertask.players.interception as interception
    import intertask.players.skills as skills
    from intertask.envs.keepaway import cycle
    from intertask.envs.keepaway.env import Keepaway
    from intertask.players.predict import kick_dist

    totals = collections.Counter()
    runs = []  # the simulated runs of the search in progress: [steps, t, end distance, last n_cycles]
    move_step, search, cycles_to_point = skills.move_step, skills.intercept, interception.cycles_to_point

    def counted_step(p, tx, ty, n, dist_back, px, py, vx, vy, body, c, s):
        out = move_step(p, tx, ty, n, dist_back, px, py, vx, vy, body, c, s)
        if not runs or runs[-1][3] != n + 1:  # a run counts n_cycles down from t to 1
            runs.append([0, n, 0.0, n])
        runs[-1][0] += 1
        runs[-1][2] = math.hypot(out[0] - tx, out[1] - ty)
        runs[-1][3] = n
        return out

    def counted_search(p, *args):
        runs.clear()
        out = search(p, *args)
        totals["searches"] += 1
        for steps, t, end, _ in runs:
            kind = "stopped early" if steps < t else ("within reach" if end < kick_dist(p) else "out of reach")
            totals[kind] += steps
        return out

    def counted_prediction(p, px, py, vx, vy, body, tx, ty, is_self, n0):
        totals["other-player predictions"] += not is_self
        return cycles_to_point(p, px, py, vx, vy, body, tx, ty, is_self, n0)

    skills.move_step, skills.intercept, players.intercept = counted_step, counted_search, counted_search
    interception.cycles_to_point = counted_prediction
    task = Keepaway(keepers, takers, field=field, policy="hand", n_worlds=1, seed=seed, observation="noisy")
    cycle.run_cycles(task.params, task.config, task.state, cycles)
    steps = totals["within reach"] + totals["out of reach"] + totals["stopped early"]
    return {
        "world": f"{keepers}v{takers} {field:g}x{field:g} server 9 noisy",
        "cycles": cycles,
        "searches_per_cycle": round(totals["searches"] / cycles, 2),
        "steps_per_cycle": round(steps / cycles, 1),
        "share_within_reach": round(totals["within reach"] / steps, 3),
        "share_out_of_reach": round(totals["out of reach"] / steps, 3),
        "share_stopped_early": round(totals["stopped early"] / steps, 3),
        "other_player_predictions_per_cycle": round(totals["other-player predictions"] / cycles, 1),
    }


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--keepers", type=int, default=3)
    ap.add_argument("--takers", type=int, default=2)
    ap.add_argument("--field", type=float, default=20.0)
    ap.add_argument("--cycles", type=int, default=300)
    ap.add_argument("--json", action="store_true")
    a = ap.parse_args(argv)
    r = count(a.keepers, a.takers, a.field, a.cycles)
    if a.json:
        print(json.dumps(r))
    else:
        print(f"{r['world']}, {r['cycles']} cycles: {r['searches_per_cycle']} interception searches and "
              f"{r['steps_per_cycle']} simulated moveToPos steps per cycle; of the steps "
              f"{100 * r['share_within_reach']:.0f} % in runs that end within reach, "
              f"{100 * r['share_out_of_reach']:.0f} % out of reach, {100 * r['share_stopped_early']:.0f} % stopped early; "
              f"{r['other_player_predictions_per_cycle']} predictions of another player's run per cycle")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
