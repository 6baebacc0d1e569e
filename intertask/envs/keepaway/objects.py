"""Keepaway's objects for learned mappings (seed 002 §5.3, Table 2), and the tuples they are learned from.

Seed 002 splits the Keepaway state into objects: each keeper Kn (n >= 2)
owns four variables -- ``dist(K1,Kn)``, ``dist(Kn,C)``, ``min_dist(Kn,T)``,
``min_ang(Kn,K1,T)`` -- each taker Tm two -- ``dist(K1,Tm)``, ``dist(Tm,C)``
-- and K1, the keeper with the ball, ``dist(K1,C)``; K1 and Hold are known
(footnote 3).  Objects are slots of the distance ordering (K2 is "the
closest teammate", whoever that is), as the state variables are.

A tuple ``(s, a, r, s')`` is a decision of the keeper with the ball: its
state, its action, the cycles until the next decision of the episode (the
next time a keeper "can select a macro-action"), and that decision's state.
A decision whose episode ends before another one has no ``s'`` and is
dropped.  :func:`record_transitions` records them with a **uniform-random
team** (every decision uniform over hold and the passes) -- for the source
tuples as for the target tuples.  Seed 002 took its 1,000 source tuples
"during source training" without saying from which networks; a random team
is what an early NEAT population plays, and it gives every action class
examples, which the classifiers need.
"""

from __future__ import annotations

import numpy as np

from intertask.transfer.learned import ObjectLayout, Transitions

RECORD_WORLDS = 8  # worlds the recording is spread over (any number gives tuples of the same kind)
DECISIONS_PER_EPISODE = 64  # room recorded per episode (random keepers make about 10-30); a full record drops only the tail


def object_layout(task) -> ObjectLayout:
    """Keepaway's keepers and takers, each with its variables in seed 002 Table 2's order."""
    keepers = tuple(f"K{i + 1}" for i in range(task.keepers))
    takers = tuple(f"T{j + 1}" for j in range(task.takers))
    index = {name: i for i, name in enumerate(task.variable_names)}
    variables = {"K1": (index["dist(K1,C)"],)}
    for k in keepers[1:]:
        variables[k] = (index[f"dist(K1,{k})"], index[f"dist({k},C)"], index[f"min_dist({k},T)"], index[f"min_ang({k},K1,T)"])
    for t in takers:
        variables[t] = (index[f"dist(K1,{t})"], index[f"dist({t},C)"])
    assert sorted(i for v in variables.values() for i in v) == list(range(len(task.variable_names)))
    return ObjectLayout(types={"keeper": keepers, "taker": takers}, variables=variables, known=("K1",), known_actions=("hold",))


def transitions_from_decisions(decisions: dict) -> Transitions:
    """Pair each recorded decision with the next one of the same world and episode: (s, a, r, s')."""
    w, e, c, a, obs = (decisions[k] for k in ("world", "episode", "cycle", "action", "obs"))
    nxt = np.nonzero((w[1:] == w[:-1]) & (e[1:] == e[:-1]))[0]
    return Transitions(obs[nxt], a[nxt], (c[nxt + 1] - c[nxt]).astype(np.float64), obs[nxt + 1], policy="uniform random")


def record_transitions(task, n: int, seed: int, first_world: int = 0) -> Transitions:
    """``n`` tuples of ``task`` played by a uniform-random team: a seeded sample of all its paired decisions."""
    from intertask.envs.keepaway import population

    if isinstance(n, bool) or not isinstance(n, (int, np.integer)) or n < 1:
        raise ValueError(f"the number of tuples must be a positive whole number, got {n!r}")
    rng = np.random.default_rng([int(seed), 0x7475706C65])  # "tuple": the sample's own stream of the seed
    episodes = 8
    while True:
        played = population.play(task, None, np.zeros(RECORD_WORLDS, np.int64), np.full(RECORD_WORLDS, episodes), seed, first_world,
                                 record=RECORD_WORLDS * episodes * DECISIONS_PER_EPISODE)
        tuples = transitions_from_decisions(played.decisions)
        if len(tuples) >= 2 * n or episodes >= 1 << 16:
            break
        episodes *= 4
    if len(tuples) < n:  # pragma: no cover - random keepers decide many times per episode
        raise ValueError(f"recorded only {len(tuples)} tuples in {task.name}; asked for {n}")
    pick = np.sort(rng.choice(len(tuples), size=n, replace=False))
    return tuples.take(pick)


def learn_keepaway_mapping(source_task, target_task, source_tuples: int = 1000, target_tuples: int = 100, classifier: str = "ripper", seed: int = 0):
    """Seed 002 §5.3's chi_L between two Keepaway tasks: tuples recorded with the seed, classifiers, votes."""
    from intertask.transfer.learned import learn_mapping

    src = record_transitions(source_task, source_tuples, seed, first_world=0)
    tgt = record_transitions(target_task, target_tuples, seed, first_world=1 << 30)
    return learn_mapping(
        source_task, target_task, object_layout(source_task), object_layout(target_task), src, tgt, classifier=classifier, seed=seed,
        name=f"keepaway {source_task.keepers}v{source_task.takers} -> {target_task.keepers}v{target_task.takers} (learned, {classifier})",
    )
