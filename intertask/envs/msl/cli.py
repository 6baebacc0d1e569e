"""``intertask msl ...``: train a skill by NFQ, evaluate a controller (seed 003).

    intertask msl train --skill {rotate,dribble,receive} --rule {qbatch,qlearning} --iterations K [--inner-loops N]
                        [--epochs E] [--seed S] --out DIR [--json]
    intertask msl eval  --skill {rotate,dribble,receive} --controller {hand,FILE} [--trials 10] [--seed S] [--json]
    intertask msl replay --skill {rotate,dribble,receive} [--controller {hand,FILE}] [--episodes 1] [--seed S] --out DIR
                         [--png] [--gif] [--html]

(``intertask train msl ...`` is the same as ``intertask msl train ...``.)

``train`` writes ``DIR/iterations.csv`` (iteration, tuples, interaction
minutes, mean cost per cycle, successes, failures of the iteration's batch)
and the network after each iteration (``DIR/net_K.npz``), each row as soon
as its iteration ends.  ``eval`` plays ``--trials`` episodes with the
hand-coded stand-in or a saved network, each from a fresh start of the
skill's start distribution (dribble's trials are not chained), and reports
successes and failures (rotate: none; dribble: ball kept 100 cycles / ball
lost; receive: ball received / ball passed or time out), the mean cycles to
the target (rotate, dribble: the first cycle from which |e| stays below
delta = 0.1 rad; receive: cycles to S+ of the successes) and the mean cost
per cycle.  ``replay`` draws the same test episodes (:mod:`intertask.viz.msl`).
:func:`add_msl_parser` hooks these into :mod:`intertask.cli`.
"""

from __future__ import annotations

import argparse
import csv
import json
from pathlib import Path

import numpy as np

from intertask.envs.msl.task import SKILLS


def _positive_int(name):
    def parse(text):
        try:
            v = int(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"{name} must be a whole number, got {text!r}") from None
        if v < 1:
            raise argparse.ArgumentTypeError(f"{name} must be >= 1, got {v}")
        return v

    return parse


def add_msl_train_args(tr) -> None:
    """The arguments of ``intertask msl train``, also ``intertask train msl`` (the issue's spelling)."""
    tr.add_argument("--skill", choices=SKILLS, required=True)
    tr.add_argument("--rule", choices=("qbatch", "qlearning"), default="qbatch")
    tr.add_argument("--iterations", type=_positive_int("--iterations"), required=True)
    tr.add_argument("--inner-loops", type=_positive_int("--inner-loops"), default=10, help="NFQ inner loops per iteration (default 10, §4.5.3)")
    tr.add_argument("--epochs", type=_positive_int("--epochs"), default=300, help="Rprop epochs per fit (default 300, §4.5.3)")
    tr.add_argument("--seed", type=int, default=0)
    tr.add_argument("--out", required=True)
    tr.add_argument("--json", action="store_true")
    tr.set_defaults(func=cmd_train)


def add_msl_parser(subparsers) -> argparse.ArgumentParser:
    msl = subparsers.add_parser("msl", help="Middle Size League robot skills (seed 003)")
    sub = msl.add_subparsers(dest="msl_command", required=True)
    add_msl_train_args(sub.add_parser("train", help="learn a skill by NFQ"))
    ev = sub.add_parser("eval", help="evaluate the hand-coded stand-in or a saved network")
    ev.add_argument("--skill", choices=SKILLS, required=True)
    ev.add_argument("--controller", required=True, help="'hand' (the stand-in) or a network file")
    ev.add_argument("--trials", type=_positive_int("--trials"), default=10)
    ev.add_argument("--seed", type=int, default=0)
    ev.add_argument("--json", action="store_true")
    ev.set_defaults(func=cmd_eval)
    rp = sub.add_parser("replay", help="draw skill episodes as a PNG, a GIF and an HTML player")
    rp.add_argument("--skill", choices=SKILLS, required=True)
    rp.add_argument("--controller", default="hand", help="'hand' (the stand-in, default) or a network file")
    rp.add_argument("--episodes", type=_positive_int("--episodes"), default=1)
    rp.add_argument("--seed", type=int, default=0)
    rp.add_argument("--out", required=True, help="directory for SKILL.png, SKILL.gif, SKILL.html")
    rp.add_argument("--png", action="store_true", help="the last frame with its episode's paths")
    rp.add_argument("--gif", action="store_true", help="an animated GIF in real time")
    rp.add_argument("--html", action="store_true", help="a self-contained HTML player")
    rp.set_defaults(func=cmd_replay)
    return msl


def cmd_replay(a) -> int:
    """Write the asked formats (all three when none is asked); the recording is checked before anything is written."""
    from intertask.viz.msl import record_skill, write_skill_gif, write_skill_html, write_skill_png

    out = Path(a.out)
    if out.exists() and not out.is_dir():
        raise ValueError(f"--out {a.out} exists and is not a directory")
    formats = [f for f in ("png", "gif", "html") if getattr(a, f)] or ["png", "gif", "html"]
    rep = record_skill(a.skill, a.controller, a.episodes, a.seed)
    out.mkdir(parents=True, exist_ok=True)
    writers = {"png": write_skill_png, "gif": write_skill_gif, "html": write_skill_html}
    for f in formats:
        path = writers[f](rep, out / f"{a.skill}.{f}")
        print(f"wrote {path} ({rep.n_frames} frames: {', '.join(rep.outcomes)})")
    return 0


def outcome_counts(skill: str, episodes) -> tuple[int | str, int | str]:
    """(successes, failures) of a batch: rotate has neither set; dribble fails by a lost ball; receive succeeds in S+."""
    if skill == "rotate":
        return "", ""
    outcomes = [ep.outcome for ep in episodes]
    if skill == "dribble":
        return outcomes.count("time limit"), outcomes.count("ball lost")
    return outcomes.count("success"), len(outcomes) - outcomes.count("success")


def cmd_train(a) -> int:
    from intertask.envs.msl.task import skill_task
    from intertask.envs.msl.training import Trainer
    from intertask.learners.nfq import NFQ

    out = Path(a.out)
    if out.exists() and not out.is_dir():
        raise ValueError(f"--out {a.out} exists and is not a directory")
    if (out / "iterations.csv").exists():  # its networks would be overwritten one by one
        raise ValueError(f"--out {a.out} already holds a training run (iterations.csv); choose another directory or remove it")
    out.mkdir(parents=True, exist_ok=True)
    task = skill_task(a.skill, seed=a.seed)
    learner = NFQ.build(task, seed=a.seed, rule=a.rule, inner_loops=a.inner_loops, epochs=a.epochs)
    tr = Trainer(task, learner, a.seed)
    rows = []
    with open(out / "iterations.csv", "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["iteration", "tuples", "interaction_min", "mean_cost_per_cycle", "successes", "failures"])
        for k in range(1, a.iterations + 1):
            tr.run(time=1)
            row = [k, tr.log.tuples[-1], round(tr.log.interaction_min[-1], 4), round(tr.log.scores[-1], 6), *outcome_counts(a.skill, tr.last_batch)]
            w.writerow(row)
            f.flush()
            learner.save(out / f"net_{k}.npz")
            rows.append(row)
            if not a.json:
                extra = f", {row[4]} successes, {row[5]} failures" if a.skill != "rotate" else ""
                print(f"iteration {k}: {row[1]} tuples, {row[2]:.2f} min, mean cost per cycle {row[3]:.5f}{extra}", flush=True)
    if a.json:
        print(json.dumps({"skill": a.skill, "rule": a.rule, "iterations": rows, "out": str(out)}))
    return 0


HAND_NAMES = {"rotate": "CAMBADA PID (stand-in)", "dribble": "turn-and-go dribble (stand-in)", "receive": "line-and-back-off receive (stand-in)"}


def play(skill: str, controller: str, trials: int, seed: int, task=None, after_each=None):
    """``trials`` test episodes of ``skill`` under the stand-in (``"hand"``) or a network file: (episodes, its name).

    Each trial starts fresh (dribble's are not chained).  ``task`` plays them in a task already built (one
    from ``skill_task(skill, seed)`` by default); ``after_each(episode)`` is called after every episode
    (the replay reads the world's trace there).
    """
    from intertask.envs.msl.task import skill_task

    task = skill_task(skill, seed=seed) if task is None else task
    if controller == "hand":
        from intertask.envs.msl import dribble, receive, rotate

        if skill == "rotate":
            one = lambda: task.episode(rotate.RotatePID())  # noqa: E731 - its derivative memory reset at each new target
        else:
            hand = dribble.DribbleHand() if skill == "dribble" else receive.ReceiveHand()
            one = lambda: task.episode(hand)  # noqa: E731
        name = HAND_NAMES[skill]
    else:
        from intertask.learners.nfq import NFQ

        learner = NFQ.from_file(controller, skill=skill)
        learner.epsilon = 0.0
        one = lambda: task.gather(learner.act, 1)[0]  # noqa: E731
        name = controller
    eps = []
    for _ in range(trials):
        if skill == "dribble":
            task.needs_reset = True  # a test trial starts fresh, not chained
        eps.append(one())
        if after_each is not None:
            after_each(eps[-1])
    return eps, name


def summarise(skill: str, episodes, name: str) -> dict:
    from intertask.envs.msl.rotate import COST_DELTA

    result = {"skill": skill, "controller": name, "trials": len(episodes),
              "mean_cost_per_cycle": round(float(np.mean(np.concatenate([e.costs for e in episodes]))), 6),
              "mean_cycles": round(float(np.mean([len(e) for e in episodes])), 2)}
    if skill == "receive":
        done = [len(e) for e in episodes if e.outcome == "success"]
        result |= {"successes": len(done), "failures": len(episodes) - len(done),
                   "ball_passed": sum(e.outcome == "ball passed" for e in episodes),
                   "time_limit": sum(e.outcome == "time limit" for e in episodes),
                   "mean_cycles_to_success": round(float(np.mean(done)), 2) if done else None}
        return result
    reached = [c for c in (cycles_to_target(ep.errors, COST_DELTA) for ep in episodes) if c is not None]
    result |= {"reached": len(reached), "mean_cycles_to_target": round(float(np.mean(reached)), 2) if reached else None}
    if skill == "dribble":
        lost = sum(e.outcome == "ball lost" for e in episodes)
        result |= {"successes": len(episodes) - lost, "failures": lost, "ball_lost": lost}
    return result


def cmd_eval(a) -> int:
    from intertask.envs.msl.rotate import COST_DELTA

    eps, name = play(a.skill, a.controller, a.trials, a.seed)  # bad input: main() prints one line, exit 2
    result = summarise(a.skill, eps, name)
    if a.json:
        print(json.dumps(result))
        return 0
    line = f"{name}: mean cost per cycle {result['mean_cost_per_cycle']:.5f}, {result['mean_cycles']} cycles per episode"
    if a.skill == "receive":
        line += (f"; received {result['successes']}/{a.trials} (after {result['mean_cycles_to_success']} cycles on average), "
                 f"failed {result['failures']} (ball passed {result['ball_passed']}, time limit {result['time_limit']})")
    else:
        if a.skill == "dribble":
            line += f"; kept the ball {result['successes']}/{a.trials}, lost it {result['ball_lost']}"
        line += (f"; within {COST_DELTA} rad to the end in {result['reached']}/{a.trials} episodes, "
                 f"after {result['mean_cycles_to_target']} cycles on average")
    print(line)
    return 0


def cycles_to_target(errors, delta) -> int | None:
    """The first cycle from which |e| stays below ``delta`` to the episode's end; None if it ends outside."""
    outside = np.flatnonzero(np.abs(errors) >= delta)  # errors[t]: after t cycles
    if outside.size == 0:
        return 0
    return None if outside[-1] == errors.size - 1 else int(outside[-1]) + 1


def main(argv=None) -> int:
    """``python -m intertask.envs.msl.cli msl train ...``: the same as ``intertask msl train ...`` (one entry point, one error handling)."""
    from intertask.cli import main as intertask_main

    return intertask_main(argv)


if __name__ == "__main__":
    raise SystemExit(main())
