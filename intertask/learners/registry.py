"""The learner seam: one registry, one vocabulary.

Every learner family is registered once, under the one name that specs, the
CLI and learner files use (``cmac``, ``rbf``, ``nn``; later ``neat``, ``nfq``,
``pddpg``).  The harness reads from the :class:`LearnerFamily` entry how to
build, load, transfer and initialise a learner of the family; it imports no
learner by name.

What a family's learners offer depends on their **kind**, which decides the
trainer a task uses for them (:data:`KINDS`):

* ``online-smdp``: asked for an action at each decision, updated online
  (SMDP Sarsa(lambda) with CMAC, RBF, a neural network).  A task trains them
  in its own compiled loop through :mod:`intertask.learners.dispatch`.
* ``population``: a population of policies searched by evaluation (NEAT).
* ``batch``: learns from a recorded batch of transitions (NFQ).
* ``off-policy-deep``: a replay memory and gradient steps (P-DDPG).

A family needs only what its experiments use: ``build`` (a fresh learner
for a task, from the spec's options), ``load`` (a saved learner, never
pickle), and optionally ``transfer`` (its functional rho) and ``controls``
(initialisations without a source, such as seed 000's constant weights).

Like tasks, entries name functions as ``"module:attribute"`` strings resolved
on first use (a deep learner's entry does not import torch).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Callable

from intertask._lazy import resolve
from intertask.schema import Field

KINDS = ("online-smdp", "population", "batch", "off-policy-deep")


@dataclass(frozen=True)
class LearnerFamily:
    """What the harness knows of a learner family (see the module docstring)."""

    name: str
    title: str
    kind: str
    build: str | Callable  # build(task, seed=..., **options) -> learner
    load: str | Callable  # load(path) -> learner
    transfer: str | Callable | None = None  # rho(source, target, mapping, **transfer_options) -> info dict
    transfer_options: dict[str, Field] = field(default_factory=dict)  # what a spec's [transfer] may pass to rho
    controls: dict[str, "Control"] = field(default_factory=dict)  # initialisations without a source, by name

    def __post_init__(self):
        if self.kind not in KINDS:
            raise ValueError(f"learner family {self.name!r}: kind must be one of {', '.join(KINDS)}, got {self.kind!r}")

    def new(self, task, seed: int = 0, **options):
        """A fresh learner for ``task`` (ValueError or TypeError for a bad option)."""
        return resolve(self.build)(task, seed=seed, **options)

    def from_file(self, path):
        return resolve(self.load)(path)

    def rho(self, source, target, mapping, **options) -> dict:
        """Transfer: initialise ``target`` from ``source`` through ``mapping``; returns what was copied."""
        if self.transfer is None:
            raise ValueError(f"learner family {self.name!r} has no transfer functional")
        unknown = set(options) - set(self.transfer_options)
        if unknown:
            raise ValueError(f"transfer options {sorted(unknown)} are not accepted by {self.name!r} (it accepts: {', '.join(self.transfer_options) or 'none'})")
        return resolve(self.transfer)(source, target, mapping, **options)

    def control(self, name: str, learner, seed: int = 0, **values) -> None:
        if name not in self.controls:
            raise ValueError(f"learner family {self.name!r} has no control initialisation {name!r} (it has: {', '.join(self.controls) or 'none'})")
        resolve(self.controls[name].apply)(learner, seed=seed, **values)


@dataclass(frozen=True)
class Control:
    """An initialisation without a source (a row of seed 000's controls): ``apply(learner, seed=..., **values)``."""

    apply: str | Callable
    values: dict[str, Field] = field(default_factory=dict)
    check: str | Callable | None = None  # check(values) -> why they are unusable, or None


LEARNERS: dict[str, LearnerFamily] = {}


def register_learner(family: LearnerFamily) -> LearnerFamily:
    """Add a learner family (a second registration under the same name is refused)."""
    if family.name in LEARNERS and LEARNERS[family.name] is not family:
        raise ValueError(f"a learner family named {family.name!r} is already registered")
    LEARNERS[family.name] = family
    return family


def get_learner(name: str) -> LearnerFamily:
    """The registered learner family ``name``; ValueError naming the known ones otherwise."""
    if name not in LEARNERS:
        raise ValueError(f"unknown learner {name!r}; known learners: {', '.join(LEARNERS)}")
    return LEARNERS[name]


def learner_names() -> tuple[str, ...]:
    return tuple(LEARNERS)


# ---- the built-in families --------------------------------------------------
# The value-function learners of seed 000 (Taylor, Stone & Liu, "Transfer
# Learning via Inter-Task Mappings for Temporal Difference Learning").
_SARSA_CONTROLS = {
    "constant": Control("intertask.transfer.functionals:init_constant_control", {"value": Field((int, float), default=1.0)}),
    "random": Control(
        "intertask.transfer.functionals:init_random_control",
        {"low": Field((int, float), default=0.0), "high": Field((int, float), default=0.5)},
        check="intertask.transfer.functionals:check_random_control",
    ),
}
_SOURCE_AGENT = Field(int, default=0, help="the source agent whose knowledge every target agent gets")
_NN_MODE = Field(str, default="paper", choices=("paper", "mapping"), help="paper: rho_NN as seed 000 reads; mapping: copy through chi_X / chi_A")

for _name, _title, _cls, _rho, _opts in (
    ("cmac", "SMDP Sarsa(lambda) with CMAC tile coding", "CMACSarsa", "rho_linear", {"source_agent": _SOURCE_AGENT}),
    ("rbf", "SMDP Sarsa(lambda) with radial basis functions", "RBFSarsa", "rho_linear", {"source_agent": _SOURCE_AGENT}),
    ("nn", "SMDP Sarsa(lambda) with a neural network", "NeuralSarsa", "rho_neural", {"source_agent": _SOURCE_AGENT, "mode": _NN_MODE}),
):
    register_learner(
        LearnerFamily(
            name=_name,
            title=_title,
            kind="online-smdp",
            build=f"intertask.learners:{_cls}.build",
            load=f"intertask.learners:{_cls}.from_file",
            transfer=f"intertask.transfer.functionals:{_rho}",
            transfer_options=_opts,
            controls=_SARSA_CONTROLS,
        )
    )


# NEAT policy search (seeds 001 and 002): a population learner, transferred by Algorithm 1.
register_learner(
    LearnerFamily(
        name="neat",
        title="NEAT policy search (neat-python)",
        kind="population",
        build="intertask.learners.neat:build",
        load="intertask.learners.neat:load",
        transfer="intertask.transfer.neat:rho_population",
        transfer_options={
            "links": Field(str, default="full", choices=("full", "half"), help="full: Algorithm 1; half: seed 002 §6.1's half-links (known inputs to known outputs, novel to novel)"),
            "fill": Field(str, default="unmapped", choices=("unmapped", "all"), help="rho_I's random fill: pairs with an unmapped input or output (seed 002 fn 2), or every unconnected pair (the literal reading)"),
        },
    )
)


# Neural Fitted Q iteration with the Q-Batch rule (seed 003): a batch learner.  Its control
# rows set the update rule, so that one spec compares Q-Batch (the [learner]
# default) with Q-learning (Figure 4.8) without a source task.
register_learner(
    LearnerFamily(
        name="nfq",
        title="Neural Fitted Q iteration, Q-Batch or Q-learning rule (seed 003)",
        kind="batch",
        build="intertask.learners.nfq:build",
        load="intertask.learners.nfq:load",
        controls={"qlearning": Control("intertask.learners.nfq:use_qlearning"), "qbatch": Control("intertask.learners.nfq:use_qbatch")},
    )
)


# P-DDPG (seed 004): the HFO striker; its rho carries the learner (weights, targets, Adam, replay) to the next phase.
register_learner(
    LearnerFamily(
        name="pddpg",
        title="parameterized-action DDPG with inverting gradients (Hausknecht & Stone; PyTorch)",
        kind="off-policy-deep",
        build="intertask.learners.pddpg:build",
        load="intertask.learners.pddpg:load",
        transfer="intertask.learners.pddpg:rho_carry",
        transfer_options={"replay": Field(bool, default=True, help="carry the replay memory too (seed 004 §3.1)")},
    )
)
