"""Keepaway's entry in the task registry, and its command-line flags.

What the experiment harness needs of Keepaway (:mod:`intertask.envs.registry`):
the spec section (``keepers``, ``takers``, ``field``), the task options read
from a spec's ``[protocol]`` (``server``, ``observation``, ``turnover``,
``synch_mode``), the factory, the trainers of online SMDP learners (the
compiled loop of :mod:`.training`) and of population learners (NEAT:
:mod:`.generations`), the papers' hand-coded mappings between two sizes and
seed 002's learned one (:mod:`.objects`), the mapping objects (keepers K1..KN, takers T1..TM) and the metric
(hold time in seconds, higher is better).

:func:`add_task_args` and :func:`task_kwargs` are the one set of task flags of
every command that plays Keepaway (``keepaway eval``, ``train keepaway``,
``replay``): each flag is honoured or refused, none is ignored.
"""

from __future__ import annotations

import argparse

from intertask.envs.registry import Field, Metric, TaskFamily, register_task

MAX_EPISODE_S = 600.0  # the episode guard of env.MAX_EPISODE_S: no average can exceed it

SECTION = {
    "keepers": Field(int, required=True, help="number of keepers N (>= 2)"),
    "takers": Field(int, required=True, help="number of takers M (>= 1)"),
    "field": Field((int, float, list), default=20.0, help="region side in metres, or [length, width]"),
}
OPTIONS = {
    "server": Field(int, default=9, choices=(9, 19), help="server parameter set: 9 = the papers' 9.4.5-era server, 19 = rcssserver 19"),
    "observation": Field(str, default="noisy", choices=("noisy", "full"), help="noisy: emulated UvA world models; full: the true state"),
    "turnover": Field(int, default=4, choices=(4, 5), help="cycles a taker must have the ball: 4 since rcssserver 10.0.4, 5 before"),
    "synch_mode": Field(bool, default=False, help="the see timing of a synchronous-mode server run started by keepaway.sh"),
    # the generational protocol of population learners (NEAT, seeds 001 / 002; read by .generations' trainer only)
    "generation_episodes": Field(int, default=0, help="NEAT: episodes per generation; 0 = the papers' (6,000 in 3v2, 10,000 in 4v3)"),
    "champion_episodes": Field(int, default=1000, help="NEAT: episodes of each generation champion's re-evaluation (seed 001: 1,000)"),
}


def make(section: dict, options: dict, seed: int):
    """An N v M Keepaway whose keepers are all driven from outside (by a learner)."""
    from intertask.envs.keepaway.env import Keepaway
    from intertask.envs.keepaway.generations import check_protocol

    task = Keepaway(
        section["keepers"], section["takers"], field=section.get("field", 20.0), server=options["server"],
        turnover=options["turnover"], policy="external", seed=seed, observation=options["observation"],
        synch_mode=options["synch_mode"],
    )
    # what the population trainer reads (the Sarsa trainer has no generations)
    task.population_protocol = check_protocol(options.get("generation_episodes", 0), options.get("champion_episodes", 1000))
    return task


def check_pair(source: dict, target: dict) -> str | None:
    """Why a transfer from ``source`` to ``target`` cannot be mapped, or None."""
    if target["keepers"] < source["keepers"] or target["takers"] < source["takers"]:
        return (
            f"must have at least as many keepers and takers as the source ({source['keepers']}v{source['takers']}), "
            f"got {target['keepers']}v{target['takers']}"
        )
    return None


def mapping(source_task, target_task, kind: str):
    """The papers' hand-coded mapping (``full``: chi_H), the incomplete one (``incomplete``: chi_I), or
    seed 002's learned one (``learned``: chi_L from 1,000 source and 100 target tuples, RIPPER, the task's seed)."""
    from intertask.transfer.mapping import keepaway_mapping

    if kind == "learned":
        from intertask.envs.keepaway.objects import learn_keepaway_mapping

        return learn_keepaway_mapping(source_task, target_task, seed=source_task.seed).mapping

    return keepaway_mapping(source_task, target_task, incomplete=kind == "incomplete")


def describe(section: dict, options: dict) -> str:
    f = section.get("field", 20.0)
    side = f"{f[0]:g}x{f[1]:g}" if isinstance(f, list) else f"{f:g}"
    synch = ", synchronous see timing" if options.get("synch_mode") else ""
    return (
        f"Keepaway {section['keepers']}v{section['takers']} {side} m, server {options['server']}, "
        f"{options['observation']} observation, turnover {options['turnover']}{synch}"
    )


def objects(task) -> dict[str, tuple[str, ...]]:
    return {"keeper": tuple(f"K{i + 1}" for i in range(task.keepers)), "taker": tuple(f"T{j + 1}" for j in range(task.takers))}


KEEPAWAY = register_task(
    TaskFamily(
        name="keepaway",
        title="Keepaway N keepers vs M takers (Stone, Sutton & Kuhlmann's benchmark on rcssserver physics)",
        section=SECTION,
        options=OPTIONS,
        make="intertask.envs.keepaway.task:make",
        metric=Metric("hold time", "s", higher_is_better=True, bounds=(0.0, MAX_EPISODE_S)),
        time_unit="simulated hours",
        time_symbol="h",
        trainers={"online-smdp": "intertask.envs.keepaway.training:Trainer", "population": "intertask.envs.keepaway.generations:Trainer"},
        mappings=("full", "incomplete", "learned"),
        mapping="intertask.envs.keepaway.task:mapping",
        objects="intertask.envs.keepaway.task:objects",
        check_pair="intertask.envs.keepaway.task:check_pair",
        describe="intertask.envs.keepaway.task:describe",
    )
)


# ---- the command line ------------------------------------------------------
def add_task_args(p: argparse.ArgumentParser, from_learner: bool = False) -> None:
    """The Keepaway task flags.  With ``from_learner`` the size, field and options default to a saved learner's."""
    from intertask._argtypes import field as _field
    from intertask._argtypes import int_at_least

    d = (lambda v: None) if from_learner else (lambda v: v)
    who = " (default: the learner's, else {})" if from_learner else " (default {})"
    p.add_argument("--keepers", type=int_at_least("--keepers", 2), default=d(3), help="number of keepers N" + who.format(3))
    p.add_argument("--takers", type=int_at_least("--takers", 1), default=d(2), help="number of takers M" + who.format(2))
    p.add_argument("--field", type=_field, default=d(20.0), help="region side in metres, or LENGTHxWIDTH" + who.format(20))
    p.add_argument("--server", type=int, choices=(9, 19), default=d(9), help="server parameter set: 9 = the papers' 9.4.5-era server, 19 = rcssserver 19" + who.format(9))
    p.add_argument("--turnover", type=int, choices=(4, 5), default=d(4), help="cycles a taker must hold the ball to end an episode (5 = pre-10.0.4 servers)" + who.format(4))
    p.add_argument(
        "--observation", choices=("noisy", "full"), default=d("noisy"),
        help="noisy: players decide on emulated UvA world models built from the server's quantized see messages, as the "
        "benchmark players do with 360-degree vision; full: on the true state every cycle" + who.format("noisy"),
    )
    p.add_argument(
        "--synch-mode", action="store_true", default=None if from_learner else False,
        help="noisy observation with the see timing of a synchronous-mode server run started by keepaway.sh (one visual "
        "phase for the keepers, another for the takers read 2 s later)",
    )


def task_kwargs(args, learner_meta: dict | None = None) -> dict:
    """Keyword arguments of :class:`~intertask.envs.keepaway.env.Keepaway` from the task flags.

    Flags left unset take the saved learner's values (``learner_meta["task_options"]``) where there is one,
    else the defaults.  ``--synch-mode`` with ``--observation full`` is refused: the see timing exists only in
    the noisy observation.
    """
    saved = dict((learner_meta or {}).get("task_options") or {})
    defaults = {"keepers": 3, "takers": 2, "field": 20.0, "server": 9, "turnover": 4, "observation": "noisy", "synch_mode": False}
    out = {}
    for key, default in defaults.items():
        value = getattr(args, key, None)
        if value is None:
            value = saved.get(key, default)
        out[key] = tuple(value) if isinstance(value, list) else value
    if out["synch_mode"] and out["observation"] != "noisy":
        raise ValueError("--synch-mode applies to the noisy observation only (the full observation has no see timing)")
    return out
