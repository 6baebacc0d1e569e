"""Fingerprint of the world's behaviour, for changes that must not change it.

Plays a fixed set of short Keepaway runs -- 3v2, 4v3 and 5v4, both server
parameter sets, noisy (asynchronous and synchronous see schedule) and full
observation, the three benchmark keeper policies, plus 3,000 steps of the
SMDP interface with an external keeper -- and stores every episode
duration, ending and final player position.  Save one before a refactor or
a speed-up, compare after it: any difference in any array is reported.

    python benchmarks/fingerprint.py --save runs/before.npz
    python benchmarks/fingerprint.py --compare runs/before.npz

It is a tool, not a test: an intended change of behaviour changes the
fingerprint too.
"""

import argparse
import json
import time

import numpy as np

from intertask.envs.keepaway.env import Keepaway


def configurations():
    for server in (9, 19):
        for policy in ("hand", "random", "hold"):
            for observation, synch in (("noisy", False), ("noisy", True), ("full", False)):
                yield 3, 2, 20.0, server, policy, observation, synch, 60 if observation == "noisy" else 25
    yield 4, 3, 25.0, 9, "hand", "noisy", False, 40
    yield 5, 4, 25.0, 19, "random", "noisy", False, 30
    yield 4, 3, 25.0, 9, "hand", "full", False, 20


def fingerprint() -> dict:
    out = {}
    for keepers, takers, field, server, policy, observation, synch, episodes in configurations():
        task = Keepaway(keepers, takers, field=field, server=server, policy=policy, n_worlds=2, seed=3, observation=observation, synch_mode=synch, max_episode_s=60.0)
        durations, endings = task.run_episodes(episodes)
        key = f"{keepers}v{takers}_server{server}_{policy}_{observation}_{'synch' if synch else 'async'}"
        out[key + "_durations"] = durations
        out[key + "_endings"] = endings
        out[key + "_positions"] = task.state.pos.copy()
    task = Keepaway(3, 2, server=19, policy="external", seed=5)
    rng = np.random.default_rng(0)
    trace = []
    event = task.next_event(0)
    for _ in range(3000):
        if hasattr(event, "state"):  # a Decision
            trace.append(event.state.sum() + event.reward + event.keeper)
            event = task.next_event(0, int(rng.integers(task.n_actions)))
        else:  # an EpisodeEnd
            trace.append(event.duration)
            event = task.next_event(0)
    out["external_keeper_trace"] = np.array(trace)
    return out


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    group = ap.add_mutually_exclusive_group(required=True)
    group.add_argument("--save", metavar="NPZ", help="write the fingerprint to this file")
    group.add_argument("--compare", metavar="NPZ", help="compare with a saved fingerprint")
    args = ap.parse_args()
    t0 = time.perf_counter()
    fp = fingerprint()
    wall = time.perf_counter() - t0
    if args.save:
        np.savez(args.save, **fp)
        print(f"saved {len(fp)} arrays to {args.save} ({wall:.1f} s)")
        print(json.dumps({"benchmark": "fingerprint", "saved": args.save, "arrays": len(fp)}))
        return 0
    ref = np.load(args.compare)
    missing = sorted(set(ref.files) ^ set(fp))
    differ = sorted(k for k in set(ref.files) & set(fp) if not np.array_equal(ref[k], fp[k]))
    same = not missing and not differ
    print(f"{len(fp)} arrays: {'identical' if same else 'DIFFERENT'} to {args.compare} ({wall:.1f} s)")
    for k in differ:
        print(f"  differs: {k}")
    for k in missing:
        print(f"  only in one of the two: {k}")
    print(json.dumps({"benchmark": "fingerprint", "compared_with": args.compare, "identical": same, "differ": differ, "missing": missing}))
    return 0 if same else 1


if __name__ == "__main__":
    raise SystemExit(main())
