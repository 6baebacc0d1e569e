"""Stable-Baselines3 DQN (or PPO) on Keepaway through Gymnasium, against the SMDP Sarsa(lambda)/CMAC keepers.

Both learners get the same budget of *simulated* time -- the papers' clock:
hours of play, the sum of episode durations -- and their learning curves
(the mean hold time of the last ``--window`` episodes) are drawn on the same
simulated-hours axis, with the random and hand-coded benchmark keepers as
reference lines.

* SB3: one network shared by every keeper, through
  ``gymnasium.make("intertask/Keepaway-v0")``.  A step's reward is the
  cycles since the previous decision of any keeper, so an episode's return
  is its duration and SB3's ``Monitor`` logs hold times directly.  The
  reward is scaled to seconds (x 0.1) and the observation by the state
  variables' ranges for the network.  DQN discounts per *decision*
  (``gamma`` = 0.99), not per cycle.
* Sarsa: ``intertask.envs.keepaway.training.train_keepaway`` -- one CMAC
  Sarsa(lambda) learner per keeper in the compiled training loop, the
  benchmark's setting.

Needs the ``deep`` extra (torch, stable-baselines3)::

    python examples/sb3_dqn_keepaway.py [--hours 3] [--keepers 3 --takers 2] [--algo dqn|ppo] [--out runs/sb3_keepaway]

The curves are training-time hold times, exploration included (as the
papers plot them); after training both learners also play
``--eval-episodes`` greedy episodes.  Exploration costs more here than in
most tasks: a keeper with the ball decides every cycle, so DQN's epsilon of
0.01 still makes a random pass about every 10 s.  Writes
``learning_curves.png`` and ``summary.json`` to ``--out`` and prints one
line per learner.
"""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

import numpy as np

CYCLES_PER_HOUR = 36_000


def make_env(keepers, takers, field, seed):
    import gymnasium as gym
    from gymnasium.wrappers import TransformObservation, TransformReward
    from stable_baselines3.common.monitor import Monitor

    import intertask.envs  # noqa: F401  (registers the ids)

    base = gym.make("intertask/Keepaway-v0", keepers=keepers, takers=takers, field=field)
    monitored = Monitor(base)  # records the raw returns: episode durations in cycles
    scale = np.asarray(base.unwrapped.task.max_values, dtype=np.float64)
    space = gym.spaces.Box(0.0, base.observation_space.high / scale, dtype=np.float64)
    env = TransformObservation(monitored, lambda o: o / scale, space)
    env = TransformReward(env, lambda r: 0.1 * r)  # seconds
    env.reset(seed=seed)
    return env, monitored


def train_sb3(algo, keepers, takers, field, hours, seed, progress=True):
    """Train until the monitored episodes add up to ``hours`` simulated hours; returns (hours, hold_s) per episode."""
    import torch
    from stable_baselines3 import DQN, PPO
    from stable_baselines3.common.callbacks import BaseCallback

    torch.set_num_threads(1)
    env, monitored = make_env(keepers, takers, field, seed)
    budget = hours * CYCLES_PER_HOUR

    class StopAtSimulatedHours(BaseCallback):
        def __init__(self):
            super().__init__()
            self.next_report = 0.25

        def _on_step(self) -> bool:
            done = float(np.sum(monitored.get_episode_rewards()))
            if progress and done / CYCLES_PER_HOUR >= self.next_report:
                eps = monitored.get_episode_rewards()[-100:]
                print(f"  {algo}: {done / CYCLES_PER_HOUR:5.2f} h simulated, {len(monitored.get_episode_rewards())} episodes, last 100 hold {np.mean(eps) / 10:.2f} s", flush=True)
                self.next_report += 0.25
            return done < budget

    # SB3's schedules (DQN's epsilon) run over total_timesteps, so give it a bound on the budget's decisions
    # (one per cycle; there are about two cycles per decision) and let the callback stop at the hours
    total = max(10_000, int(budget))  # at most one decision per cycle

    if algo == "dqn":
        model = DQN("MlpPolicy", env, learning_rate=5e-4, buffer_size=100_000, learning_starts=2_000, batch_size=64, gamma=0.99,
                    train_freq=4, target_update_interval=1_000, exploration_fraction=0.1, exploration_final_eps=0.01,
                    policy_kwargs=dict(net_arch=[64, 64]), seed=seed, verbose=0)
    elif algo == "ppo":
        model = PPO("MlpPolicy", env, learning_rate=3e-4, n_steps=2048, batch_size=256, gamma=0.99, ent_coef=0.01, seed=seed, verbose=0)
    else:
        raise ValueError(f"unknown algorithm {algo!r}; choose dqn or ppo")
    t0 = time.perf_counter()
    model.learn(total_timesteps=total, callback=StopAtSimulatedHours())
    wall = time.perf_counter() - t0
    durations = np.asarray(monitored.get_episode_rewards(), dtype=float)
    return np.cumsum(durations) / CYCLES_PER_HOUR, durations / 10.0, wall, int(np.sum(monitored.get_episode_lengths())), model


def evaluate_sb3(model, keepers, takers, field, episodes, seed):
    """Mean hold time (s) of the trained network acting greedily (deterministic=True)."""
    env, _ = make_env(keepers, takers, field, seed)
    obs, _ = env.reset(seed=seed)
    holds, ret = [], 0.0
    while len(holds) < episodes:
        action, _ = model.predict(obs, deterministic=True)
        obs, r, term, trunc, _ = env.step(int(action))
        ret += r  # seconds
        if term or trunc:
            holds.append(ret)
            ret = 0.0
            obs, _ = env.reset()
    return float(np.mean(holds))


def evaluate_sarsa(learner, keepers, takers, field, episodes, seed):
    """Mean hold time (s) of the Sarsa keepers acting greedily (no exploration, no learning)."""
    from intertask.envs.keepaway.env import Keepaway
    from intertask.envs.keepaway.training import Trainer

    task = Keepaway(keepers, takers, field=field, policy="external", seed=seed)
    trainer = Trainer(task, learner, seed, learn=False)
    trainer.run(episodes=episodes)
    return float(trainer.log.hold_s.mean())


def moving_average(x, window):
    c = np.cumsum(np.concatenate([[0.0], x]))
    n = np.arange(1, len(x) + 1)
    lo = np.maximum(0, n - window)
    return (c[n] - c[lo]) / (n - lo)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--keepers", type=int, default=3)
    ap.add_argument("--takers", type=int, default=2)
    ap.add_argument("--field", type=float, default=20.0)
    ap.add_argument("--hours", type=float, default=3.0, help="simulated hours of training for each learner (default 3)")
    ap.add_argument("--algo", choices=("dqn", "ppo"), default="dqn")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--window", type=int, default=100, help="episodes in the moving average (default 100)")
    ap.add_argument("--eval-episodes", type=int, default=200, help="greedy evaluation episodes after training (default 200)")
    ap.add_argument("--out", default="runs/sb3_keepaway")
    args = ap.parse_args()
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    n, m = args.keepers, args.takers

    from intertask.envs.keepaway.env import Keepaway
    from intertask.envs.keepaway.training import train_keepaway

    print(f"{args.algo.upper()} on {n}v{m} Keepaway for {args.hours:g} simulated hours ...", flush=True)
    h_sb3, hold_sb3, wall_sb3, steps, model = train_sb3(args.algo, n, m, args.field, args.hours, args.seed)
    model.save(out / f"{args.algo}_keepaway_{n}v{m}")
    print(f"Sarsa(lambda)/CMAC on {n}v{m} Keepaway for {args.hours:g} simulated hours ...", flush=True)
    t0 = time.perf_counter()
    res = train_keepaway(n, m, fa="cmac", hours=args.hours, seed=args.seed, field=args.field)
    wall_sarsa = time.perf_counter() - t0
    log = res.log

    ev_seed = 20_000 + args.seed
    greedy_sb3 = evaluate_sb3(model, n, m, args.field, args.eval_episodes, ev_seed)
    greedy_sarsa = evaluate_sarsa(res.learner, n, m, args.field, args.eval_episodes, ev_seed)
    refs = {}
    for pol in ("random", "hand"):
        d, _ = Keepaway(n, m, field=args.field, policy=pol, seed=10_000 + args.seed).run_episodes(500)
        refs[pol] = float(d.mean() / 10.0)

    w = args.window
    curves = {
        f"SB3 {args.algo.upper()} (shared network)": (h_sb3, moving_average(hold_sb3, w)),
        "Sarsa(lambda) CMAC (one per keeper)": (log.hours, log.moving_average_s(w)),
    }
    summary = {
        "task": f"keepaway {n}v{m}",
        "field": args.field,
        "hours": args.hours,
        "seed": args.seed,
        "window": w,
        "sb3": {"algo": args.algo, "episodes": int(len(hold_sb3)), "decisions": steps, "wall_s": round(wall_sb3, 1),
                "final_hold_s": round(float(moving_average(hold_sb3, w)[-1]), 3), "greedy_hold_s": round(greedy_sb3, 3)},
        "sarsa_cmac": {"episodes": len(log), "wall_s": round(wall_sarsa, 1),
                       "final_hold_s": round(float(log.moving_average_s(w)[-1]), 3), "greedy_hold_s": round(greedy_sarsa, 3)},
        "random_hold_s": round(refs["random"], 3),
        "hand_coded_hold_s": round(refs["hand"], 3),
    }

    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(7, 4.2))
    for label, (x, y) in curves.items():
        ax.plot(x, y, label=label)
    ax.axhline(refs["hand"], color="gray", linestyle="--", linewidth=1, label=f"hand-coded ({refs['hand']:.1f} s)")
    ax.axhline(refs["random"], color="gray", linestyle=":", linewidth=1, label=f"random ({refs['random']:.1f} s)")
    ax.set_xlabel("simulated hours")
    ax.set_ylabel(f"hold time, last {w} episodes (s)")
    ax.set_title(f"Keepaway {n}v{m}, {args.field:g} m: SB3 {args.algo.upper()} vs Sarsa(lambda)/CMAC, seed {args.seed}")
    ax.legend(fontsize=8, loc="upper left", framealpha=0.9)
    ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(out / "learning_curves.png", dpi=120)
    (out / "summary.json").write_text(json.dumps(summary, indent=2) + "\n")
    s, c = summary["sb3"], summary["sarsa_cmac"]
    print(f"SB3 {args.algo.upper()}: {s['episodes']} episodes, {s['decisions']} decisions in {s['wall_s']} s wall; last {w} episodes hold {s['final_hold_s']:.2f} s, greedy {s['greedy_hold_s']:.2f} s")
    print(f"Sarsa CMAC: {c['episodes']} episodes in {c['wall_s']} s wall; last {w} episodes hold {c['final_hold_s']:.2f} s, greedy {c['greedy_hold_s']:.2f} s")
    print(f"random {refs['random']:.2f} s, hand-coded {refs['hand']:.2f} s; wrote {out / 'learning_curves.png'} and {out / 'summary.json'}")


if __name__ == "__main__":
    main()
