"""Half Field Offense's entry in the task registry.

A spec section names a phase of seed 004 Table 2 and the goalie; the task
options (``[protocol]``) are the server, the y reading of Table 2 and the
episode limits.  The metric is the goal rate of the periodic greedy
evaluations (higher is better); training time is counted in iterations
(agent actions, seed 004 §3.3).  The off-policy-deep trainer is
:class:`intertask.envs.hfo.curriculum.PhaseTrainer`; a curriculum of many
phases runs through :func:`intertask.envs.hfo.curriculum.run_curriculum`.
"""

from __future__ import annotations

from intertask.envs.registry import Field, Metric, TaskFamily, register_task

SECTION = {
    "phase": Field(int, required=True, help="start positions of seed 004 Table 2's phase 1..10"),
    "goalie": Field(str, default="none", choices=("none", "stationary", "agent2d"), help="none (empty goal), stationary at the goal's centre, or agent2d-like"),
    "reward": Field(str, default="sparse", choices=("sparse", "shaped"), help="sparse: 5 per goal; shaped: + 3 x the ball's approach to the goal"),
}
OPTIONS = {
    "server": Field(int, default=15, choices=(15, 19), help="server parameter set: 15 = HFO's fork (15.2.2), 19 = rcssserver 19"),
    "y_reading": Field(str, default="table", choices=("table", "hfo_flags"), help="Table 2's y metres, or the author's HFO flags (half)"),
    "max_cycles": Field(int, default=500, help="cycles before an episode is out of time (seed 004: 500)"),
    "untouched_time": Field(int, default=0, help="HFO's untouched-ball end after this many cycles; 0 = off (the paper's four ends)"),
}


def make(section: dict, options: dict, seed: int):
    from intertask.envs.hfo.env import HalfFieldOffense

    return HalfFieldOffense(phase=section["phase"], goalie=section.get("goalie", "none"), reward=section.get("reward", "sparse"), seed=seed, **options)


def describe(section: dict, options: dict) -> str:
    return f"HFO phase {section['phase']}, goalie {section.get('goalie', 'none')}, server {options['server']}, y {options['y_reading']}"


def objects(task) -> dict[str, tuple[str, ...]]:
    return {"offense": ("striker",), "defense": ("goalie",) if task.goalie != "none" else ()}


HFO = register_task(
    TaskFamily(
        name="hfo",
        title="Half Field Offense, one striker (HFO's low-level features and parameterized actions on rcssserver physics)",
        section=SECTION,
        options=OPTIONS,
        make="intertask.envs.hfo.task:make",
        metric=Metric("goal rate", "", higher_is_better=True, bounds=(0.0, 1.0 + 1e-9)),
        time_unit="iterations",
        trainers={"off-policy-deep": "intertask.envs.hfo.curriculum:trainer"},
        objects="intertask.envs.hfo.task:objects",
        describe="intertask.envs.hfo.task:describe",
    )
)
