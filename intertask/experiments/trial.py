"""One trial of a transfer experiment, as the papers run it, for any task and learner.

::

    seed  = hash(base seed, condition, trial index)
    if the condition trains in the source task:
        train a fresh source learner for E episodes            -> source time
    a fresh target learner;  initialise it:
        transfer:  rho(source learner) through the task's mapping  (seed 000)
        a control: the learner family's control initialisation     (seed 000's constant / random weights)
        scratch:   the learner's own initial weights
    train the target learner until the window average of the task's metric
    first reaches every threshold, or the maximum target time passes
                                                                -> target time per threshold
    total time = source time + target time

The cap, ``max_target_hours``, applies to the target time (``cap = "target"``,
seed 000) or to the total (``cap = "total"``, seed 001 Table 2's arithmetic):
then the target trains for at most the cap minus the source time, and a
threshold not reached within it counts the cap as both its target and its
total time.  A time to threshold past the budget (a NEAT generation that
ends beyond it) counts as not reached.

The task (its factory, trainer, mapping and metric) comes from the task
registry and the learner (its factory, rho and controls) from the learner
registry: nothing here names a task or a learner.  The trial returns a plain
dict (JSON-ready) for the results store.
"""

from __future__ import annotations

import time

from intertask.envs.registry import get_task
from intertask.experiments import metrics
from intertask.experiments.spec import Condition, ExperimentSpec
from intertask.learners.registry import get_learner
from intertask.provenance import code_version
from intertask.transfer.mapping import load_mapping


def time_to_threshold(log, threshold: float, window: int = 1000, higher_is_better: bool = True) -> float | None:
    """Time at the end of the first point whose ``window``-point average of ``log.scores`` reaches the threshold."""
    return metrics.time_to_threshold(log.scores, log.times, threshold, window, higher_is_better)


def compact_curve(log, window: int) -> list[list[float]]:
    """[time, moving average] every quarter time unit (what the report plots)."""
    return metrics.compact_curve(log.scores, log.times, window)


def run_trial(spec: ExperimentSpec, condition: Condition, trial: int) -> dict:
    """Run one trial; returns its results row."""
    t0 = time.perf_counter()
    seed = condition.seed(spec.base_seed, trial)
    task_family = get_task(spec.task)
    family = get_learner(spec.learner_family)
    opts = spec.learner_options
    source_time = 0.0
    source_episodes = 0
    transfer_info = {}
    mapping_used = None  # chi_X and chi_A as the trial used them (a learned mapping differs from trial to trial)
    target_task = task_family.build(spec.target, spec.task_options, seed)
    target = family.new(target_task, seed=seed, **opts)
    if condition.init == "transfer":
        source_task = task_family.build(spec.source, spec.task_options, seed)
        source = family.new(source_task, seed=seed, **opts)
        st = task_family.trainer(source_task, source, seed, family.kind)
        st.run(episodes=condition.source_episodes)
        source_episodes = st.n_episodes
        source_time = st.time
        variant = dict(condition.transfer)  # a [[variant]] row overrides the spec's mapping and transfer options
        mapping_file = variant.pop("mapping_file", None) or (None if "mapping" in variant else spec.transfer.get("mapping_file"))
        if mapping_file is not None:  # a mapping written down, e.g. by `intertask mapping learn --out`
            variant.pop("mapping", None)
            mapping = load_mapping(mapping_file, source_task, target_task)
        else:
            mapping = task_family.build_mapping(source_task, target_task, variant.pop("mapping", spec.mapping))
        transfer_info = family.rho(source, target, mapping, **{**spec.transfer_options, **variant})
        mapping_used = mapping.to_dict()
    elif condition.init != "scratch":
        family.control(condition.init, target, seed=seed, **condition.control_values)
    # target training, in chunks, until every threshold is reached or the time runs out
    tr = task_family.trainer(target_task, target, seed + 1, family.kind)
    better = task_family.metric.higher_is_better
    thresholds = spec.thresholds
    reached: dict[float, float | None] = {t: None for t in thresholds}
    cap = spec.max_target_hours
    budget = cap - source_time if spec.cap == "total" else cap  # target time this trial may train
    while tr.time < budget:
        tr.run(time=min(spec.chunk_hours, budget - tr.time))
        log = tr.log
        for t in thresholds:
            if reached[t] is None:
                reached[t] = time_to_threshold(log, t, spec.window, better)
        if all(v is not None for v in reached.values()):
            break
    log = tr.log
    reached = {t: (v if v is not None and v <= budget else None) for t, v in reached.items()}
    target_time = {str(t): (reached[t] if reached[t] is not None else cap) for t in thresholds}
    failed_total = cap if spec.cap == "total" else source_time + cap
    final = metrics.moving_average(log.scores, spec.window)
    return {
        "condition": condition.key,
        "label": condition.label,
        "trial": int(trial),
        "seed": int(seed),
        "spec_hash": spec.hash(),
        "source_episodes": int(source_episodes),
        "source_hours": round(source_time, 6),
        "target_hours": target_time,
        "reached": {str(t): reached[t] is not None for t in thresholds},
        "total_hours": {str(t): round(source_time + reached[t] if reached[t] is not None else failed_total, 6) for t in thresholds},
        "target_episodes": len(log),
        "target_sim_hours": round(tr.time, 6),
        "final_moving_average_s": round(float(final[-1]), 4) if len(log) else None,
        "curve": compact_curve(log, spec.window),
        "transfer": transfer_info,
        "mapping": mapping_used,
        "code": code_version(),
        "wall_s": round(time.perf_counter() - t0, 3),
    }
