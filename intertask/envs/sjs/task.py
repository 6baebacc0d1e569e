"""Server Job Scheduling's entry in the task registry.

What the experiment harness needs of SJS (:mod:`intertask.envs.registry`):
the spec section (``job_types``: 2 for seed 002's source task, 4 for its
target), the task options read from a spec's ``[protocol]`` (``utilities``:
the curve set, ``age_ranges``), the factory, the mapping objects (the job
types ``job1 .. jobJ``) and the metric: the episode's utility, the sum of the
served jobs' utilities, negative, higher is better.  Training time is counted
in NEAT generations; the trainer of ``population`` learners (NEAT) is
:mod:`.training`.  The mappings (seed 002 §6.1), between J and J' >= J job
types, object by object and age range by age range:

* ``full`` (chi_H): target job type t -> source type ((t - 1) mod J) + 1, so
  2 -> 4 maps types 1 and 3 to 1, types 2 and 4 to 2 -- state counts and
  actions, the same age range;
* ``incomplete`` (chi_I): types 1..J to themselves, the novel types unmapped;
* ``learned`` (chi_L, seed 002 §6.2): classifiers trained on 10,000 source and
  10,000 target tuples recorded with the task's seed (:mod:`.learned`).
"""

from __future__ import annotations

import math

from intertask.envs.registry import Field, Metric, TaskFamily, register_task

SECTION = {
    "job_types": Field(int, required=True, choices=(2, 4), help="job types: 2 (seed 002's source task) or 4 (its target task)"),
}
OPTIONS = {
    "utilities": Field(str, default="provisional-v1", help="utility curve set: a built-in name (provisional-v1) or a .toml / .json file"),
    "age_ranges": Field(int, default=4, help="equal age ranges the ages 0-200 are split into (a divisor of 200; seed 002: 4)"),
}


def make(section: dict, options: dict, seed: int):
    """An SJS task (its curves loaded and checked)."""
    from intertask.envs.sjs.env import ServerJobScheduling

    return ServerJobScheduling(section["job_types"], options["utilities"], options["age_ranges"], seed=seed)


def check_pair(source: dict, target: dict) -> str | None:
    """Why a transfer from ``source`` to ``target`` cannot be mapped, or None."""
    if target["job_types"] < source["job_types"]:
        return f"must have at least as many job types as the source ({source['job_types']}), got {target['job_types']}"
    return None


def source_job_type(target_type: int, source_types: int, incomplete: bool = False) -> int | None:
    """chi on job types (1-based): the source type of a target type, or None (incomplete, novel type)."""
    if target_type <= source_types:
        return target_type
    return None if incomplete else (target_type - 1) % source_types + 1


def job_type_mapping(source_task, target_task, object_map: dict[int, int | None], name: str):
    """The InterTaskMapping that renames job types by ``object_map`` (target type -> source type), same age range."""
    from intertask.transfer.mapping import InterTaskMapping

    ranges = source_task.age_ranges
    if target_task.age_ranges != ranges:
        raise ValueError(f"SJS mappings need the same age ranges in both tasks, got {ranges} and {target_task.age_ranges}")
    src_vars, src_acts = source_task.variable_names, source_task.action_names
    chi_x, chi_a = {}, {}
    for t in range(1, target_task.job_types + 1):
        s = object_map.get(t)
        for r in range(ranges):
            tv = target_task.variable_names[(t - 1) * ranges + r]
            ta = target_task.action_names[(t - 1) * ranges + r]
            chi_x[tv] = None if s is None else src_vars[(s - 1) * ranges + r]
            chi_a[ta] = None if s is None else src_acts[(s - 1) * ranges + r]
    return InterTaskMapping.between(source_task, target_task, chi_x, chi_a, name=name)


def mapping(source_task, target_task, kind: str):
    """Seed 002 §6.1's hand-coded mapping (``full``: chi_H), the incomplete one (``incomplete``: chi_I), or
    §6.2's learned one (``learned``: chi_L from 10,000 source and 10,000 target tuples, RIPPER, the task's seed)."""
    J, Jt = source_task.job_types, target_task.job_types
    if Jt < J:
        raise ValueError(f"SJS mappings go from fewer to more job types: {J} -> {Jt}")
    if kind == "learned":
        from intertask.envs.sjs.learned import learn_sjs_mapping

        return learn_sjs_mapping(source_task, target_task, seed=source_task.seed).mapping
    incomplete = kind == "incomplete"
    objects = {t: source_job_type(t, J, incomplete) for t in range(1, Jt + 1)}
    return job_type_mapping(source_task, target_task, objects, f"sjs {J} -> {Jt} job types ({kind})")


def objects(task) -> dict[str, tuple[str, ...]]:
    return dict(task.objects)


SJS = register_task(
    TaskFamily(
        name="sjs",
        title="Server Job Scheduling with 2 or 4 job types (seed 002 §6, after Whiteson & Stone 2006)",
        section=SECTION,
        options=OPTIONS,
        make="intertask.envs.sjs.task:make",
        metric=Metric("utility", "utility", higher_is_better=True, bounds=(-math.inf, 0.0)),
        time_unit="generations",
        trainers={"population": "intertask.envs.sjs.training:Trainer"},
        mappings=("full", "incomplete", "learned"),
        mapping="intertask.envs.sjs.task:mapping",
        objects="intertask.envs.sjs.task:objects",
        check_pair="intertask.envs.sjs.task:check_pair",
    )
)
