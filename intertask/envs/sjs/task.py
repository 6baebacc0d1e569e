"""Server Job Scheduling's entry in the task registry.

What the experiment harness needs of SJS (:mod:`intertask.envs.registry`):
the spec section (``job_types``: 2 for seed 002's source task, 4 for its
target), the task options read from a spec's ``[protocol]`` (``utilities``:
the curve set, ``age_ranges``), the factory, the mapping objects (the job
types ``job1 .. jobJ``) and the metric: the episode's utility, the sum of the
served jobs' utilities, negative, higher is better.  Training time is counted
in NEAT generations.  No trainer and no hand-coded mapping is registered yet:
they come with the NEAT learner (issue 18, parts 2-3).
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
        trainers={},
        mappings=(),
        mapping=None,
        objects="intertask.envs.sjs.task:objects",
        check_pair="intertask.envs.sjs.task:check_pair",
    )
)
