"""The Middle Size League skills' entry in the task registry (seed 003, Serra 2013).

One family, ``msl``, with the skill as a section field (``[source] skill =
"rotate"``), not one family per skill: the skills share the world, the
options, the metric, the time unit and the trainer, and the harness maps
only between two sections of one task, so a later rotate -> dribble transfer
spec needs them in one family.  Skills: ``rotate`` (§4.5,
:mod:`~intertask.envs.msl.rotate`), ``dribble`` (§4.6,
:mod:`~intertask.envs.msl.dribble`), ``receive`` (§4.7,
:mod:`~intertask.envs.msl.receive`).

Metric: the **mean cost per cycle** of an iteration's episodes (Figure 4.8),
lower is better, in [0, 1] (rotate's lies in [0, 0.01]; dribble's and
receive's include their cost-1 cycles: a lost ball, a passed ball).  Training time is
counted in **NFQ iterations**; learners of kind ``batch`` (NFQ) are trained
by :class:`intertask.envs.msl.training.Trainer`.  No inter-task mappings yet.
"""

from __future__ import annotations

from intertask.envs.registry import Field, Metric, TaskFamily, register_task

SKILL_CLASSES = {
    "rotate": "intertask.envs.msl.rotate:RotateTask",
    "dribble": "intertask.envs.msl.dribble:DribbleTask",
    "receive": "intertask.envs.msl.receive:ReceiveTask",
}
SKILLS = tuple(SKILL_CLASSES)  # ("rotate", "dribble", "receive")
SECTION = {"skill": Field(str, required=True, choices=SKILLS, help="the skill: rotate (seed 003 §4.5), dribble (§4.6), receive (§4.7)")}
OPTIONS = {"observation_noise": Field((int, float), default=0.0, help="std of Gaussian observation noise (rad, rad/s); 0: the thesis's noise-free simulator")}


def skill_task(skill: str, seed: int = 0, observation_noise: float = 0.0):
    """A fresh task of ``skill`` (rotate, dribble, receive) in its own world; one-line ValueError for another name."""
    from intertask._lazy import resolve
    from intertask.sim.msl.params import MSLParams

    if skill not in SKILLS:
        raise ValueError(f"unknown skill {skill!r}; known skills: {', '.join(SKILLS)}")
    return resolve(SKILL_CLASSES[skill])(MSLParams(observation_noise=float(observation_noise)), seed=seed)


def make(section: dict, options: dict, seed: int):
    """A skill task in a fresh world."""
    return skill_task(section["skill"], seed, options["observation_noise"])


def describe(section: dict, options: dict) -> str:
    noise = options["observation_noise"]
    return f"MSL {section['skill']}, " + (f"observation noise {noise:g}" if noise else "noise-free")


MSL = register_task(
    TaskFamily(
        name="msl",
        title="Middle Size League robot skills (seed 003: CAMBADA rotate, dribble, receive, learned by NFQ)",
        section=SECTION,
        options=OPTIONS,
        make="intertask.envs.msl.task:make",
        metric=Metric("mean cost per cycle", "cost", higher_is_better=False, bounds=(0.0, 1.0)),
        time_unit="NFQ iterations",
        trainers={"batch": "intertask.envs.msl.training:Trainer"},
        describe="intertask.envs.msl.task:describe",
    )
)
