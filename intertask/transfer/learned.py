"""Inter-task mappings learned by classifiers from recorded transitions (seed 002 §3, §5.3), for any task pair.

Seed 002 learns chi_X and chi_A when no one writes them down.  The only
knowledge given is how the state variables group into *objects* of known
*types* (Keepaway: keepers with 4 variables each, takers with 2; SJS: job
types), plus the objects and actions whose correspondence is trivial
(Keepaway's K1 and Hold, seed 002 footnote 3).  Then, from tuples
``(s, a, r, s')`` recorded in both tasks:

1. **Objects.**  For each object type t a classifier ``C_t`` is trained on
   source tuples: each tuple gives, for every source object i of type t
   that is not known, the example ``(s_i, r, s'_i) -> i`` (the object's
   variables before, the reward, its variables after).  Each target tuple
   gives one example per target object j of type t; ``C_t``'s answer is a
   vote "j corresponds to i".  chi_X maps each target object to the source
   object with the most votes (winner-take-all); the votes are the
   confusion matrix (seed 002 Table 3).
2. **Actions.**  ``C_Action`` is trained on whole source states: ``(s, r,
   s') -> a`` for every source tuple whose action is not known.  Each
   target tuple is recast as source-shaped states through the learned
   object mapping -- every way of picking, for each source object, one of
   the target objects mapped onto it (seed 002 footnote 4: four 3v2 states
   per 4v3 tuple) -- and each recast state's answer is a vote for chi_A of
   the tuple's target action; winner-take-all again.
3. chi_X on variables follows from the objects: a target object's k-th
   variable maps to the k-th variable of its source object.

The classifier is **RIPPER** (Cohen 1995), through ``wittgenstein``
(0.3.x), the Python RIPPER; seed 002 used Weka's JRip.  wittgenstein learns
one positive class, so more than two classes are learned the way JRip
orders them: classes from the least to the most frequent, one rule set per
class against the classes after it; an example takes the first class whose
rules fire, else the most frequent.  With two classes that is one RIPPER
rule set for the minority class, as JRip.  RIPPER's settings are JRip's
usual ones (``k = 2`` optimisation passes, a third of the data for
pruning).  A scikit-learn decision tree (``classifier="tree"``) is the
option, since seed 002 found other Weka classifiers "comparable".

The task supplies its objects as an :class:`ObjectLayout`; the transitions
as :class:`Transitions`.  Nothing here names a task.
"""

from __future__ import annotations

import itertools
import warnings
from dataclasses import dataclass, field

import numpy as np

from intertask.transfer.mapping import InterTaskMapping

CLASSIFIERS = ("ripper", "tree")
RIPPER_K = 2  # JRip -O 2: optimisation passes
RIPPER_PRUNE_SIZE = 1.0 / 3.0  # JRip -F 3: one fold of three for pruning


class LearnedMappingError(ValueError):
    """A learned-mapping request that cannot be answered (one line naming the problem)."""


@dataclass(frozen=True)
class ObjectLayout:
    """How one task's state variables group into objects, and which objects and actions are known.

    ``types``: object type -> the task's objects of that type, in slot
    order (``{"keeper": ("K1", "K2", "K3"), "taker": ("T1", "T2")}``).
    ``variables``: object -> the indices of its state variables, in an order
    that means the same in every task of the family.  ``known``: objects
    whose correspondence is given (they map to the object of the same name).
    ``known_actions``: likewise for actions (``("hold",)``).
    """

    types: dict
    variables: dict
    known: tuple = ()
    known_actions: tuple = ()

    def object_type(self, obj: str) -> str:
        for t, objs in self.types.items():
            if obj in objs:
                return t
        raise KeyError(obj)

    def learned_objects(self, t: str) -> tuple:
        return tuple(o for o in self.types[t] if o not in self.known)


@dataclass(frozen=True)
class Transitions:
    """Recorded tuples (s, a, r, s'): states (n, k), actions (n,), rewards (n,), next states (n, k)."""

    s: np.ndarray
    a: np.ndarray
    r: np.ndarray
    s2: np.ndarray
    policy: str = ""  # what recorded them (reported)

    def __len__(self) -> int:
        return int(self.a.shape[0])

    def take(self, idx) -> Transitions:
        idx = np.asarray(idx, np.int64)
        return Transitions(self.s[idx], self.a[idx], self.r[idx], self.s2[idx], self.policy)


class _Ordered:
    """JRip's ordered classes over a binary rule learner (see the module docstring), or a decision tree."""

    def __init__(self, kind: str, seed: int):
        if kind not in CLASSIFIERS:
            raise LearnedMappingError(f"unknown classifier {kind!r}; choose one of: {', '.join(CLASSIFIERS)}")
        self.kind = kind
        self.seed = int(seed)

    def fit(self, X: np.ndarray, y: np.ndarray) -> _Ordered:
        classes, counts = np.unique(y, return_counts=True)
        order = [c for _, c in sorted(zip(counts, classes), key=lambda t: (t[0], str(t[1])))]
        self.default = order[-1]
        self.classes = list(classes)
        if self.kind == "tree":
            from sklearn.tree import DecisionTreeClassifier

            self.tree = DecisionTreeClassifier(random_state=self.seed, min_samples_leaf=2).fit(X, y)
            return self
        import pandas as pd
        import wittgenstein as lw

        names = [f"x{i}" for i in range(X.shape[1])]
        self.rules = []
        remaining = np.ones(len(y), bool)
        for c in order[:-1]:
            frame = pd.DataFrame(X[remaining], columns=names)
            target = (y[remaining] == c).astype(int)
            model = lw.RIPPER(k=RIPPER_K, prune_size=RIPPER_PRUNE_SIZE, random_state=self.seed)
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                model.fit(frame, target, pos_class=1, feature_names=names)
            self.rules.append((c, model, names))
            remaining &= y != c
        return self

    def predict(self, X: np.ndarray) -> np.ndarray:
        if self.kind == "tree":
            return self.tree.predict(X)
        import pandas as pd

        out = np.full(X.shape[0], None, dtype=object)
        undecided = np.ones(X.shape[0], bool)
        for c, model, names in self.rules:
            if not undecided.any():
                break
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                fires = np.asarray(model.predict(pd.DataFrame(X[undecided], columns=names)), bool)
            idx = np.nonzero(undecided)[0][fires]
            out[idx] = c
            undecided[idx] = False
        out[undecided] = self.default
        return out


@dataclass
class LearnedMapping:
    """What the classifiers found: the object and action correspondences, their votes, and chi_X / chi_A."""

    objects: dict  # target object -> source object (known ones included)
    actions: dict  # target action -> source action (None: no votes)
    confusion: dict  # object type -> {target object: {source object: votes}}
    action_votes: dict  # target action -> {source action: votes}
    mapping: InterTaskMapping
    classifier: str
    source_tuples: int
    target_tuples: int
    source_policy: str = ""
    target_policy: str = ""
    training_accuracy: dict = field(default_factory=dict)  # classifier -> accuracy on its own source examples

    def to_dict(self) -> dict:
        return {
            "objects": dict(self.objects),
            "actions": dict(self.actions),
            "confusion": self.confusion,
            "action_votes": self.action_votes,
            "classifier": self.classifier,
            "source_tuples": self.source_tuples,
            "target_tuples": self.target_tuples,
            "source_policy": self.source_policy,
            "target_policy": self.target_policy,
            "training_accuracy": self.training_accuracy,
            "mapping": self.mapping.to_dict(),
        }


def _object_features(layout: ObjectLayout, obj: str, t: Transitions) -> np.ndarray:
    """(s_obj, r, s'_obj) for every tuple: the object's variables, the reward, its variables after."""
    idx = list(layout.variables[obj])
    return np.column_stack([t.s[:, idx], t.r, t.s2[:, idx]])


def _check_classes(labels: np.ndarray, classes, what: str, n_tuples: int, flag: str) -> None:
    present = set(labels.tolist())
    missing = [c for c in classes if c not in present]
    if n_tuples < len(classes):
        raise LearnedMappingError(f"learned mapping: {n_tuples} source tuples cannot train {what} on {len(classes)} classes ({', '.join(map(str, classes))}); give at least {len(classes)} ({flag})")
    if missing:
        raise LearnedMappingError(f"learned mapping: the {n_tuples} source tuples hold no example of {', '.join(map(str, missing))} for {what}; record more ({flag})")


def learn_mapping(source, target, source_layout: ObjectLayout, target_layout: ObjectLayout, source_tuples: Transitions,
                  target_tuples: Transitions, classifier: str = "ripper", seed: int = 0, name: str | None = None) -> LearnedMapping:
    """Learn chi_X and chi_A from ``source_tuples`` and ``target_tuples`` (see the module docstring).

    ``source`` and ``target`` are task-like objects (``variable_names``,
    ``action_names``); the layouts say how their variables group into
    objects.
    """
    if classifier not in CLASSIFIERS:
        raise LearnedMappingError(f"unknown classifier {classifier!r}; choose one of: {', '.join(CLASSIFIERS)}")
    if len(target_tuples) < 1:
        raise LearnedMappingError("learned mapping: no target tuples to vote with (give at least 1)")
    if set(source_layout.types) != set(target_layout.types):
        raise LearnedMappingError(f"learned mapping: the tasks have different object types ({sorted(source_layout.types)} vs {sorted(target_layout.types)})")
    src_actions = tuple(source.action_names)
    tgt_actions = tuple(target.action_names)
    accuracy = {}
    # 1. objects, type by type
    objects = {o: o for o in target_layout.known}
    confusion = {}
    for t in source_layout.types:
        src_objs = source_layout.learned_objects(t)
        tgt_objs = target_layout.learned_objects(t)
        if not tgt_objs:
            continue
        if not src_objs:
            raise LearnedMappingError(f"learned mapping: the source has no {t} to map the target's {', '.join(tgt_objs)} onto")
        sizes = {len(source_layout.variables[o]) for o in src_objs} | {len(target_layout.variables[o]) for o in tgt_objs}
        if len(sizes) != 1:
            raise LearnedMappingError(f"learned mapping: objects of type {t} have different numbers of variables in the two tasks")
        X = np.vstack([_object_features(source_layout, o, source_tuples) for o in src_objs])
        y = np.concatenate([np.full(len(source_tuples), o, dtype=object) for o in src_objs])
        _check_classes(y, src_objs, f"the {t} classifier", len(source_tuples), "--source-tuples")
        if len(src_objs) == 1:
            model = None
        else:
            model = _Ordered(classifier, seed).fit(X, y)
            accuracy[t] = round(float(np.mean(model.predict(X) == y)), 4)
        table = {}
        for o in tgt_objs:
            votes = {s: 0 for s in src_objs}
            pred = [src_objs[0]] * len(target_tuples) if model is None else model.predict(_object_features(target_layout, o, target_tuples))
            for s in pred:
                votes[s] += 1
            table[o] = votes
            objects[o] = max(src_objs, key=lambda s: (votes[s], -src_objs.index(s)))  # ties: the earlier slot
        confusion[t] = table
    # 2. actions: C_Action on whole source states, target tuples recast through the object mapping
    actions = {a: a for a in target_layout.known_actions if a in src_actions}
    learned_src = [a for a in src_actions if a not in source_layout.known_actions]
    action_votes = {}
    free_tgt = [a for a in tgt_actions if a not in actions]
    if free_tgt:
        keep = np.array([src_actions[int(a)] in learned_src for a in source_tuples.a])
        Xa = np.column_stack([source_tuples.s, source_tuples.r, source_tuples.s2])[keep]
        ya = np.array([src_actions[int(a)] for a in source_tuples.a[keep]], dtype=object)
        _check_classes(ya, learned_src, "the action classifier", int(keep.sum()), "--source-tuples")
        model = _Ordered(classifier, seed).fit(Xa, ya) if len(learned_src) > 1 else None
        if model is not None:
            accuracy["action"] = round(float(np.mean(model.predict(Xa) == ya)), 4)
        for recast_s, recast_s2, rows in _recast(source, target, source_layout, target_layout, objects, target_tuples):
            X = np.column_stack([recast_s, target_tuples.r[rows], recast_s2])
            pred = [learned_src[0]] * len(rows) if model is None else model.predict(X)
            for row, s in zip(rows, pred):
                a = tgt_actions[int(target_tuples.a[row])]
                if a in actions:
                    continue
                action_votes.setdefault(a, {x: 0 for x in learned_src})[s] += 1
        for a in free_tgt:
            votes = action_votes.get(a)
            actions[a] = None if not votes or not any(votes.values()) else max(learned_src, key=lambda s: (votes[s], -learned_src.index(s)))
    # 3. chi_X on variables from the objects
    chi_x = {}
    tv = tuple(target.variable_names)
    sv = tuple(source.variable_names)
    for o, idx in target_layout.variables.items():
        s_obj = objects.get(o)
        for k, j in enumerate(idx):
            chi_x[tv[j]] = None if s_obj is None else sv[source_layout.variables[s_obj][k]]
    chi_a = {a: actions.get(a) for a in tgt_actions}
    mapping = InterTaskMapping.between(source, target, chi_x, chi_a, name=name or f"learned ({classifier})")
    return LearnedMapping(objects, chi_a, confusion, action_votes, mapping, classifier, len(source_tuples), len(target_tuples),
                          source_tuples.policy, target_tuples.policy, accuracy)


def _recast(source, target, source_layout: ObjectLayout, target_layout: ObjectLayout, objects: dict, tuples: Transitions):
    """Source-shaped (s, s') of every target tuple, once per way of choosing a target object for each source object.

    A source object onto which no target object maps takes the target
    object of the same name (the known objects; otherwise it is left out of
    the vote: no recast state).
    """
    choices = []
    src_objs = [o for objs in source_layout.types.values() for o in objs]
    for so in src_objs:
        cands = [to for to, s in objects.items() if s == so]
        if not cands and so in target_layout.variables:
            cands = [so]
        if not cands:
            return
        choices.append(cands)
    rows = np.arange(len(tuples))
    n_src = len(source.variable_names)
    for pick in itertools.product(*choices):
        s = np.zeros((len(tuples), n_src))
        s2 = np.zeros((len(tuples), n_src))
        for so, to in zip(src_objs, pick):
            s[:, list(source_layout.variables[so])] = tuples.s[:, list(target_layout.variables[to])]
            s2[:, list(source_layout.variables[so])] = tuples.s2[:, list(target_layout.variables[to])]
        yield s, s2, rows
