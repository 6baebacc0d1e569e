"""SJS's objects for learned mappings (seed 002 §6.2), and the tuples they are learned from.

Seed 002 groups the SJS state by job type: job type t owns its four
age-range counts ``job{t}_age0-49 .. job{t}_age150-199``, and its four
actions ``serve_job{t}_age...`` act on it.  Nothing is known in advance: all
four target job types and all sixteen target actions are learned
(:func:`intertask.transfer.learned.learn_mapping`, RIPPER by default, a
decision tree as the option).

A tuple ``(s, a, r, s')`` is one scheduling decision: ``s`` the queue's bin
counts, ``a`` the served bin, ``r`` the served job's utility, and ``s'``
seed 002's "state of the world immediately after a job has been removed but
before a new job is added" -- :attr:`SJSBatch.after_removal`: the queue at
the next timestep's ages, the served job gone, that timestep's arrival not
yet in.  :func:`record_transitions` records them with the **uniform-random
policy over the non-empty bins** (each decision uniform over the bins the
mask allows, drawn from the seed), for the source tuples as for the target
tuples; seed 002 does not say which policy gathered its tuples, and the
random one gives every action class examples.  An episode has 200
decisions, so 10,000 tuples are 50 episodes -- seed 002's "50 episodes in
the target tasks" -- and every tuple of those episodes is used, in
episode-major order (a count that is not a multiple of 200 takes the
first decisions of the last episode).
"""

from __future__ import annotations

import numpy as np

from intertask.transfer.learned import ObjectLayout, Transitions

OBJECT_TYPE = "job type"  # the one object type (the task's ``objects`` key)
RECORD_POLICY = "uniform random over non-empty bins"
DEFAULT_TUPLES = 10_000  # seed 002 §6.2: 10,000 source and 10,000 target tuples
TARGET_EPISODE_OFFSET = 1 << 30  # target tuples come from other episodes of the seed than the source tuples
POLICY_STREAM_TAG = 0x736A737475706C65  # "sjstuple": the recording policy's own stream of the seed


def object_layout(task) -> ObjectLayout:
    """SJS's job types, each with its age-range counts in age order (the same order in every task size)."""
    ranges = task.age_ranges
    jobs = tuple(f"job{t + 1}" for t in range(task.job_types))
    variables = {job: tuple(range(t * ranges, (t + 1) * ranges)) for t, job in enumerate(jobs)}
    return ObjectLayout(types={OBJECT_TYPE: jobs}, variables=variables)


def record_transitions(task, n: int, seed: int, first_episode: int = 0) -> Transitions:
    """``n`` tuples (s, a, r, s') of ``task``, s' taken after the removal and before the arrival, random policy."""
    if isinstance(n, bool) or not isinstance(n, (int, np.integer)) or n < 1:
        raise ValueError(f"the number of SJS tuples must be a positive whole number, got {n!r}")
    if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or seed < 0:
        raise ValueError(f"seed must be a non-negative integer, got {seed!r}")
    steps = task.config.n_jobs
    episodes = -(-int(n) // steps)
    rng = np.random.default_rng([int(seed), POLICY_STREAM_TAG, int(first_episode)])
    batch = task.batch(episodes, seed=int(seed), first_episode=int(first_episode))
    bins = task.config.n_bins
    s = np.empty((steps, episodes, bins), np.int64)
    a = np.empty((steps, episodes), np.int64)
    r = np.empty((steps, episodes))
    s2 = np.empty((steps, episodes, bins), np.int64)
    for k in range(steps):
        counts, mask = batch.observe()
        # uniform over the allowed bins: the i-th allowed bin for a uniform i
        allowed = mask.sum(axis=1)
        pick = (rng.random(episodes) * allowed).astype(np.int64)
        actions = np.argmax(np.cumsum(mask, axis=1) > pick[:, None], axis=1)
        s[k], a[k] = counts, actions
        r[k] = batch.step(actions)
        s2[k] = batch.after_removal
    order = lambda x: np.swapaxes(x, 0, 1).reshape(episodes * steps, *x.shape[2:])[:n]  # noqa: E731 - episode-major
    return Transitions(order(s).astype(np.float64), order(a), order(r), order(s2).astype(np.float64), policy=RECORD_POLICY)


def learn_sjs_mapping(source_task, target_task, source_tuples: int = DEFAULT_TUPLES, target_tuples: int = DEFAULT_TUPLES,
                      classifier: str = "ripper", seed: int = 0):
    """Seed 002 §6.2's chi_L between two SJS tasks: tuples recorded with the seed, classifiers, votes."""
    from intertask.transfer.learned import learn_mapping

    if target_task.age_ranges != source_task.age_ranges:
        raise ValueError(f"SJS mappings need the same age ranges in both tasks, got {source_task.age_ranges} and {target_task.age_ranges}")
    src = record_transitions(source_task, source_tuples, seed, first_episode=0)
    tgt = record_transitions(target_task, target_tuples, seed, first_episode=TARGET_EPISODE_OFFSET)
    return learn_mapping(
        source_task, target_task, object_layout(source_task), object_layout(target_task), src, tgt, classifier=classifier, seed=seed,
        name=f"sjs {source_task.job_types} -> {target_task.job_types} job types (learned, {classifier})",
    )


def report(learned, source_task, target_task) -> str:
    """The learned correspondence beside chi_H, the job-type confusion matrix and the action votes, as text."""
    from intertask.envs.sjs.task import mapping as hand_mapping

    hand = hand_mapping(source_task, target_task, "full")
    short = lambda a: None if a is None else a.removeprefix("serve_")  # noqa: E731
    objects_equal = all(learned.objects[f"job{t}"] == f"job{(t - 1) % source_task.job_types + 1}" for t in range(1, target_task.job_types + 1))
    actions_equal = sum(learned.actions[a] == hand.chi_a[a] for a in target_task.action_names)
    lines = [
        f"chi_L, sjs{source_task.job_types} -> sjs{target_task.job_types}, curves {target_task.curves.name}: {learned.classifier}, "
        f"{learned.source_tuples} source and {learned.target_tuples} target tuples ({learned.source_policy})",
        f"equals chi_H: job types {'yes' if objects_equal else 'no'}, actions {actions_equal} of {len(target_task.action_names)}",
        "",
        "target job type -> learned source type (chi_H)   votes " + " ".join(source_task.objects[OBJECT_TYPE]),
    ]
    for t, votes in learned.confusion[OBJECT_TYPE].items():
        h = f"job{(int(t[3:]) - 1) % source_task.job_types + 1}"
        lines.append(f"  {t:<6} -> {learned.objects[t]:<6} ({h})   " + " ".join(f"{v:>5}" for v in votes.values()))
    lines += ["", "target action -> learned source action (chi_H)"]
    for a in target_task.action_names:
        mark = "" if learned.actions[a] == hand.chi_a[a] else "   <- differs"
        lines.append(f"  {short(a):<16} -> {short(learned.actions[a])!s:<16} ({short(hand.chi_a[a])}){mark}")
    if learned.training_accuracy:
        lines += ["", "accuracy on the source examples: " + ", ".join(f"{k} {v:.3f}" for k, v in learned.training_accuracy.items())]
    return "\n".join(lines)


def main(argv=None) -> int:
    """``python -m intertask.envs.sjs.learned``: learn chi_L from 2 to 4 job types and print it beside chi_H."""
    import argparse
    import json

    from intertask.envs.sjs.env import ServerJobScheduling

    ap = argparse.ArgumentParser(prog="python -m intertask.envs.sjs.learned", description=main.__doc__)
    ap.add_argument("--tuples", type=int, default=DEFAULT_TUPLES, help="source tuples and target tuples, each (default 10,000: seed 002 §6.2)")
    ap.add_argument("--classifier", choices=("ripper", "tree"), default="ripper")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--utilities", default=None, help="curve set (default provisional-v1)")
    ap.add_argument("--json", action="store_true", help="print the whole result as JSON")
    args = ap.parse_args(argv)
    try:
        source = ServerJobScheduling(2, args.utilities, seed=args.seed)
        target = ServerJobScheduling(4, args.utilities, seed=args.seed)
        learned = learn_sjs_mapping(source, target, args.tuples, args.tuples, args.classifier, args.seed)
    except ValueError as exc:
        ap.exit(2, f"error: {exc}\n")
    print(json.dumps(learned.to_dict(), indent=1) if args.json else report(learned, source, target))
    return 0


if __name__ == "__main__":  # pragma: no cover
    raise SystemExit(main())
