"""The Middle Size League skills' entry in the task registry (seed 003, Serra 2013).

One family, ``msl``, with the skill as a section field (``[source] skill =
"rotate"``), not one family per skill: the skills share the world, the
options, the metric, the time unit and the trainer, and the harness maps
only between two sections of one task, so a later rotate -> dribble transfer
spec needs them in one family.  Skills built so far: ``rotate`` (§4.5).

Metric: the **mean cost per cycle** of an iteration's episodes (Figure 4.8),
lower is better, in [0, 1] (rotate's lies in [0, 0.01]).  Training time is
counted in **NFQ iterations**; learners of kind ``batch`` (NFQ) are trained
by :class:`intertask.envs.msl.training.Trainer`.  No inter-task mappings yet.
"""

from __future__ import annotations

from intertask.envs.registry import Field, Metric, TaskFamily, register_task

SKILLS = ("rotate",)
SECTION = {"skill": Field(str, required=True, choices=SKILLS, help="the skill: rotate (seed 003 §4.5)")}
OPTIONS = {"observation_noise": Field((int, float), default=0.0, help="std of Gaussian observation noise (rad, rad/s); 0: the thesis's noise-free simulator")}


def make(section: dict, options: dict, seed: int):
    """A skill task in a fresh world."""
    from intertask.envs.msl.rotate import RotateTask
    from intertask.sim.msl.params import MSLParams

    if section["skill"] not in SKILLS:
        raise ValueError(f"unknown skill {section['skill']!r}; known skills: {', '.join(SKILLS)}")
    return RotateTask(MSLParams(observation_noise=float(options["observation_noise"])), seed=seed)


def describe(section: dict, options: dict) -> str:
    noise = options["observation_noise"]
    return f"MSL {section['skill']}, " + (f"observation noise {noise:g}" if noise else "noise-free")


MSL = register_task(
    TaskFamily(
        name="msl",
        title="Middle Size League robot skills (seed 003: CAMBADA rotate, learned by NFQ)",
        section=SECTION,
        options=OPTIONS,
        make="intertask.envs.msl.task:make",
        metric=Metric("mean cost per cycle", "cost", higher_is_better=False, bounds=(0.0, 1.0)),
        time_unit="NFQ iterations",
        trainers={"batch": "intertask.envs.msl.training:Trainer"},
        describe="intertask.envs.msl.task:describe",
    )
)
