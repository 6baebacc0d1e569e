"""Overhead of the Gymnasium / PettingZoo wrappers per decision, against the native Keepaway interfaces.

The same hand-coded keepers play the same episodes (same seed, so the same
decisions) five ways:

* ``native_compiled``: ``Keepaway(policy="hand").run_episodes`` -- the
  compiled loop, no Python per decision (the floor);
* ``native_python``: ``Keepaway(policy="external").next_event`` from Python,
  the task's own SMDP interface;
* ``gym``: ``gymnasium.make("intertask/Keepaway-v0")`` (with the
  PassiveEnvChecker and OrderEnforcing wrappers that ``make`` adds) and
  ``env.step``;
* ``gym_unwrapped``: the same env without make's wrappers;
* ``pettingzoo``: the AEC env through ``agent_iter`` / ``last`` / ``step``;
* ``vector``: ``gymnasium.make_vec(..., num_envs=B)``, one compiled call per
  batch step (per-decision time = wall / decisions over all worlds).

Each variant runs ``--rounds`` times, interleaved, and its fastest round
counts (the numbers are meant for a shared machine).  The policy's own cost (``hand_coded_action`` called from Python) is the same
in the Python-driven variants and is measured separately.  Prints one JSON
object and one human line::

    python benchmarks/gym_overhead.py [--keepers 3 --takers 2] [--episodes 100] [--num-envs 16] [--rounds 5]
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

import numpy as np

try:
    import intertask  # noqa: F401
except ModuleNotFoundError:  # run from a checkout without `pip install -e .`
    sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

import gymnasium as gym

import intertask.envs  # noqa: F401  (registers the ids)
from intertask.envs.keepaway.env import Decision, Keepaway
from intertask.envs.keepaway.policies import hand_coded_action


def native_compiled(n, m, episodes, seed):
    task = Keepaway(n, m, policy="hand", seed=seed)
    t0 = time.perf_counter()
    d, _ = task.run_episodes(episodes)
    return time.perf_counter() - t0, d[0].tolist()


def native_python(n, m, episodes, seed):
    task = Keepaway(n, m, policy="external", seed=seed)
    durations, decisions = [], 0
    t0 = time.perf_counter()
    ev = task.next_event()
    while len(durations) < episodes:
        if isinstance(ev, Decision):
            decisions += 1
            ev = task.next_event(action=int(hand_coded_action(ev.state, n, m)))
        else:
            durations.append(ev.duration)
            ev = task.next_event()
    return time.perf_counter() - t0, durations, decisions


def gym_run(n, m, episodes, seed, unwrapped=False):
    env = gym.make("intertask/Keepaway-v0", keepers=n, takers=m)
    if unwrapped:
        env = env.unwrapped
    durations, decisions = [], 0
    t0 = time.perf_counter()
    obs, _ = env.reset(seed=seed)
    while len(durations) < episodes:
        decisions += 1
        obs, _, term, trunc, info = env.step(int(hand_coded_action(obs, n, m)))
        if term or trunc:
            durations.append(info["duration"])
            obs, _ = env.reset()
    return time.perf_counter() - t0, durations, decisions


def pettingzoo_run(n, m, episodes, seed):
    from intertask.envs.keepaway.pettingzoo_env import env as aec_env

    e = aec_env(keepers=n, takers=m)
    durations, decisions = [], 0
    t0 = time.perf_counter()
    e.reset(seed=seed)
    while len(durations) < episodes:
        for _ in e.agent_iter():
            obs, _, term, trunc, info = e.last()
            if term or trunc:
                d = info["duration"]
                e.step(None)
            else:
                decisions += 1
                e.step(int(hand_coded_action(obs, n, m)))
        durations.append(d)
        e.reset()
    return time.perf_counter() - t0, durations, decisions


def vector_run(n, m, episodes_per_world, seed, num_envs):
    venv = gym.make_vec("intertask/Keepaway-v0", num_envs=num_envs, keepers=n, takers=m)
    done_eps = np.zeros(num_envs, dtype=np.int64)
    decisions = 0
    t0 = time.perf_counter()
    obs, _ = venv.reset(seed=seed)
    restart = np.zeros(num_envs, dtype=bool)
    while done_eps.min() < episodes_per_world:
        acts = np.array([hand_coded_action(o, n, m) for o in obs], dtype=np.int64)
        decisions += int((~restart).sum())
        obs, _, term, trunc, _ = venv.step(acts)
        restart = term | trunc
        done_eps += restart
    wall = time.perf_counter() - t0
    return wall, decisions, int(done_eps.sum())


def policy_cost(n, m, states):
    t0 = time.perf_counter()
    for s in states:
        hand_coded_action(s, n, m)
    return (time.perf_counter() - t0) / len(states)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--keepers", type=int, default=3)
    ap.add_argument("--takers", type=int, default=2)
    ap.add_argument("--episodes", type=int, default=100)
    ap.add_argument("--num-envs", type=int, default=16)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--rounds", type=int, default=5, help="timing rounds; each variant's fastest is kept (default 5)")
    args = ap.parse_args()
    n, m, E, s = args.keepers, args.takers, args.episodes, args.seed
    # warm up: compile (or load from numba's cache) every kernel before timing
    native_compiled(n, m, 2, s + 1)
    native_python(n, m, 2, s + 1)
    gym_run(n, m, 2, s + 1)
    pettingzoo_run(n, m, 2, s + 1)
    vector_run(n, m, 1, s + 1, 2)
    hand_coded_action(np.zeros(4 * n + 2 * m - 3), n, m)

    # the machine may be shared: interleave the variants over several rounds and keep each one's fastest round
    best = {}
    for _ in range(args.rounds):
        t_c, d_c = native_compiled(n, m, E, s)
        t_p, d_p, dec = native_python(n, m, E, s)
        t_g, d_g, dec_g = gym_run(n, m, E, s)
        t_u, d_u, dec_u = gym_run(n, m, E, s, unwrapped=True)
        t_z, d_z, dec_z = pettingzoo_run(n, m, E, s)
        assert d_c == d_p == d_g == d_u == d_z, "the interfaces must play the same episodes"
        assert dec == dec_g == dec_u == dec_z
        per_ep = max(1, E // args.num_envs)
        t_v, dec_v, eps_v = vector_run(n, m, per_ep, s, args.num_envs)
        for k, v in (("c", t_c), ("p", t_p), ("g", t_g), ("u", t_u), ("z", t_z), ("v", t_v)):
            best[k] = min(best.get(k, float("inf")), v)
    t_c, t_p, t_g, t_u, t_z, t_v = (best[k] for k in "cpguzv")
    cycles = int(sum(d_c))
    rng = np.random.default_rng(0)
    pol = policy_cost(n, m, rng.random((5000, 4 * n + 2 * m - 3)) * 20)
    us = lambda t, k: round(1e6 * t / k, 2)  # noqa: E731
    out = {
        "task": f"keepaway {n}v{m}",
        "episodes": E,
        "decisions": dec,
        "cycles": cycles,
        "cycles_per_decision": round(cycles / dec, 3),
        "us_per_decision": {
            "native_compiled": us(t_c, dec),
            "native_python": us(t_p, dec),
            "gym": us(t_g, dec),
            "gym_unwrapped": us(t_u, dec),
            "pettingzoo": us(t_z, dec),
            f"vector_{args.num_envs}": us(t_v, dec_v),
        },
        "policy_us_per_call": round(1e6 * pol, 2),
        "gym_overhead_us_per_decision": {
            "vs_native_compiled": round(us(t_g - t_c, dec) - 1e6 * pol, 2),
            "vs_native_python": us(t_g - t_p, dec),
            "make_wrappers": us(t_g - t_u, dec),
        },
        "rounds": args.rounds,
        "vector_worlds": args.num_envs,
        "vector_decisions": dec_v,
        "vector_episodes": eps_v,
    }
    print(json.dumps(out))
    u = out["us_per_decision"]
    print(
        f"{n}v{m}, {dec} decisions ({out['cycles_per_decision']} cycles each): compiled {u['native_compiled']} us/decision, "
        f"next_event {u['native_python']}, gym.make {u['gym']} (unwrapped {u['gym_unwrapped']}), PettingZoo {u['pettingzoo']}, "
        f"make_vec x{args.num_envs} {u[f'vector_{args.num_envs}']}; the gym wrapper adds {out['gym_overhead_us_per_decision']['vs_native_compiled']:.1f} us "
        f"per decision over the compiled loop (policy call excluded, {out['policy_us_per_call']} us) and "
        f"{out['gym_overhead_us_per_decision']['vs_native_python']:.1f} us over next_event"
    )


if __name__ == "__main__":
    main()
