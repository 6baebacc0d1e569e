"""Seed 004's curriculum: one P-DDPG striker trained through phases, its learner carried from phase to phase.

::

    spec = load_curriculum("experiments/seed004_table3.toml", quick=True)
    result = run_curriculum(spec, agent=0, out_dir="runs/seed004")

What carries over (seed 004 §3.1: "the action-value function approximation
... along with the replay memory, was preserved"): the **same learner
object** continues -- actor, critic, both targets, the Adam state, the replay
memory and the exploration counter (so epsilon anneals once, over the first
10,000 actions of the agent's life, "at initialization").  Only the task
changes: start region, goalie, the goalie's capacity, reward.  A ``[[phase]]``
may set ``goalie`` (none, stationary, agent2d), ``capacity`` (the agent2d
goalie's share of cycles, seed 004 §3.2), ``reward`` (sparse, shaped),
``observation`` (full, partial) and ``threshold`` (its own goal rate to
advance); each is checked when the file is loaded.

``phase_start = "restart"`` is the other reading, the first author's 2020
re-run on dqn-hfo (research notes ``seed_004_hfo_pddpg.md`` §3.1 and §5 items
3 and 5): the weights and the replay memory carry over, but each phase
after the first re-clones the targets from the online networks, starts
Adam afresh and restarts the exploration counter, so epsilon anneals
again from 1.0 (his best-evaluation snapshot is not taken: the learner
carried is the phase's last).

A phase ends (:class:`PhaseTrainer`):

* ``advance = "goal_rate"`` (agents 1, 2, 5, 6): at the first greedy
  evaluation (``eval_episodes`` episodes, epsilon 0, every ``eval_every``
  iterations) whose goal rate reaches ``threshold`` (0.96; ``final_threshold``,
  1.00, for the last phase: "until they reached flawless performance");
* ``advance = "iterations"`` (agents 3, 4, 7, 8): after ``phase_iterations``
  (500,000) iterations;
* either way at ``max_phase_iterations`` at the latest.

"Iteration" is one agent action (seed 004 §3.3) by default; with
``iteration_unit = "update"`` it is one minibatch update (the authors' code).
Both counts are logged at every evaluation.  The learner is saved after every
phase (``phase<k>.npz``, replay included) and ``progress.json`` records the
phases done; a phase in progress is saved every ``checkpoint_every``
iterations (100,000; at the first evaluation after, as ``phase<k>.partial.npz``,
which also holds the trainer's counters, evaluations and world generators;
a copy of those goes under ``"current"`` in ``progress.json`` for reports),
so a killed run resumes from its last checkpoint.  The resumed phase draws the same numbers as an unbroken one
would, a wrapped replay memory included (it goes back into its slots; files
saved before the slot layout was recorded reload oldest first, so their
sampled indices name other transitions).

This runs the phases itself rather than through the experiment harness's
trial, which knows one source and one target: a curriculum of two to ten
phases with one learner object is a loop here, not a harness change.
"""

from __future__ import annotations

import json
import shutil
import time
import tomllib
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from intertask.envs.hfo import core
from intertask.envs.hfo.env import HalfFieldOffense, summarize
from intertask.envs.hfo.phases import PHASES
from intertask.experiments.store import lock_directory
from intertask.provenance import code_version

_TOP_KEYS = {"curriculum", "learner", "phase", "agent", "quick"}
_CURRICULUM_KEYS = {
    "name", "label", "experiment", "iteration_unit", "threshold", "final_threshold", "eval_every", "eval_episodes",
    "phase_iterations", "max_phase_iterations", "server", "y_reading", "max_cycles", "untouched_time", "base_seed",
    "checkpoint_every", "phase_start",
}
PHASE_STARTS = ("continue", "restart")
_PHASE_KEYS = {"phase", "goalie", "reward", "observation", "capacity", "threshold"}
_AGENT_KEYS = {"name", "advance", "seed"}


@dataclass(frozen=True)
class PhaseSpec:
    phase: int
    goalie: str = "none"
    reward: str = "sparse"
    observation: str = "full"
    capacity: float | None = None  # the agent2d goalie's share of cycles (seed 004 §3.2); None: full
    threshold: float | None = None  # this phase's goal rate to advance; None: the curriculum's (final_threshold if last)


@dataclass(frozen=True)
class AgentSpec:
    name: str
    advance: str  # "goal_rate" or "iterations"
    seed: int


@dataclass(frozen=True)
class CurriculumSpec:
    name: str
    phases: tuple[PhaseSpec, ...]
    agents: tuple[AgentSpec, ...]
    learner: dict = field(default_factory=dict)
    label: str = ""
    iteration_unit: str = "step"
    threshold: float = 0.96
    final_threshold: float = 1.0
    eval_every: int = 10_000
    eval_episodes: int = 100
    phase_iterations: int = 500_000
    max_phase_iterations: int = 3_000_000
    server: int = 15
    y_reading: str = "table"
    max_cycles: int = 500
    untouched_time: int = 0
    base_seed: int = 0
    checkpoint_every: int = 100_000  # save the phase in progress every this many iterations (0: only at phase ends)
    phase_start: str = "continue"  # "continue" (seed 004 §3.1, the default) or "restart" (the 2020 dqn-hfo re-run)

    def task_options(self) -> dict:
        return {"server": self.server, "y_reading": self.y_reading, "max_cycles": self.max_cycles, "untouched_time": self.untouched_time}


def _check_keys(d: dict, allowed: set, where: str, path) -> None:
    unknown = set(d) - allowed
    if unknown:
        raise ValueError(f"{path}: unknown key {sorted(unknown)[0]!r} in {where} (allowed: {', '.join(sorted(allowed))})")


def phase_task(spec: CurriculumSpec, ph: PhaseSpec, seed: int) -> HalfFieldOffense:
    """The one-world task of a phase: its start region, goalie, capacity, reward and observation, the spec's options."""
    return HalfFieldOffense(phase=ph.phase, goalie=ph.goalie, reward=ph.reward, observation=ph.observation, capacity=ph.capacity,
                            n_worlds=1, seed=seed, **spec.task_options())


def _quick_subset(q: dict, key: str, entries: list, name_of, table: str, path) -> list:
    """The entries a ``[quick]`` list ``key`` keeps (all when it has none); a name the file lacks is an error."""
    if key not in q:
        return entries
    keep = list(q.pop(key))
    missing = [k for k in keep if k not in {name_of(e) for e in entries}]
    if missing:
        raise ValueError(f"{path}: [quick] {key} names {missing[0]!r}, which has no {table} in the file")
    return [e for e in entries if name_of(e) in keep]


def load_curriculum(path, quick: bool = False) -> CurriculumSpec:
    """A curriculum spec from TOML; ``quick`` applies its ``[quick]`` table (labelled QUICK)."""
    path = Path(path)
    if not path.is_file():
        raise FileNotFoundError(f"curriculum file {path} does not exist")
    try:
        raw = tomllib.loads(path.read_text())
    except tomllib.TOMLDecodeError as exc:
        raise ValueError(f"{path}: not valid TOML ({exc})") from None
    _check_keys(raw, _TOP_KEYS, "the file", path)
    cur = dict(raw.get("curriculum", {}))
    _check_keys(cur, _CURRICULUM_KEYS, "[curriculum]", path)
    learner = dict(raw.get("learner", {}))
    # Every [[phase]] and [[agent]] is checked, also those a [quick] run leaves out.
    ps = []
    for p in raw.get("phase", []):
        _check_keys(p, _PHASE_KEYS, "[[phase]]", path)
        if p.get("phase") not in PHASES:
            raise ValueError(f"{path}: unknown phase {p.get('phase')!r}; seed 004 Table 2 has phases 1..10")
        thr = p.get("threshold")
        if thr is not None and (isinstance(thr, bool) or not isinstance(thr, (int, float)) or not 0.0 < thr <= 1.0):
            raise ValueError(f"{path}: phase {p['phase']}: threshold must be a goal rate in (0, 1], got {thr!r}")
        if any(q.phase == p["phase"] for q in ps):  # its learner is saved as phase<k>.npz: a second would overwrite the first
            raise ValueError(f"{path}: phase {p['phase']} has two [[phase]] entries")
        ps.append(PhaseSpec(**p))
    ag = []
    for i, a in enumerate(raw.get("agent", [])):
        _check_keys(a, _AGENT_KEYS, "[[agent]]", path)
        if not isinstance(a.get("name"), str):
            raise ValueError(f"{path}: [[agent]] number {i + 1} needs a name")
        if a.get("advance") not in ("goal_rate", "iterations"):
            raise ValueError(f"{path}: agent {a.get('name')!r}: advance must be 'goal_rate' or 'iterations', got {a.get('advance')!r}")
        if any(b.name == a["name"] for b in ag):  # each agent trains into its own folder, named after it
            raise ValueError(f"{path}: two [[agent]] entries are named {a['name']!r}")
        ag.append(AgentSpec(a["name"], a["advance"], int(a.get("seed", i))))  # default seed: its place in the file
    every_phase = tuple(ps)
    if quick:
        q = dict(raw.get("quick", {}))
        if not q:
            raise ValueError(f"{path} has no [quick] table")
        _check_keys(q, _CURRICULUM_KEYS | {"phases", "agents", "learner"}, "[quick]", path)
        ps = _quick_subset(q, "phases", ps, lambda ph: ph.phase, "[[phase]]", path)
        ag = _quick_subset(q, "agents", ag, lambda x: x.name, "[[agent]]", path)
        learner.update(q.pop("learner", {}))
        cur.update(q)
        cur["label"] = "QUICK " + cur.get("label", "")
    if not ps:
        raise ValueError(f"{path}: a curriculum needs at least one [[phase]]")
    if not ag:
        raise ValueError(f"{path}: a curriculum needs at least one [[agent]]")
    if cur.get("iteration_unit", "step") not in ("step", "update"):
        raise ValueError(f"{path}: iteration_unit must be 'step' or 'update', got {cur.get('iteration_unit')!r}")
    if cur.get("phase_start", "continue") not in PHASE_STARTS:
        raise ValueError(f"{path}: phase_start must be 'continue' or 'restart', got {cur.get('phase_start')!r}")
    from intertask.learners.pddpg import PDDPGConfig

    PDDPGConfig.from_dict(learner)  # unknown learner keys fail here, before any work
    spec = CurriculumSpec(name=cur.pop("name", path.stem), phases=tuple(ps), agents=tuple(ag), learner=learner, **cur)
    for ph in every_phase:  # a bad goalie, reward, observation or capacity fails here, not when its phase comes
        try:
            phase_task(spec, ph, seed=0)
        except ValueError as exc:
            raise ValueError(f"{path}: phase {ph.phase}: {exc}") from None
    return spec


def greedy_evaluation(learner, task: HalfFieldOffense) -> dict:
    """One greedy episode in each of ``task``'s worlds at once (epsilon 0, the actor batched)."""
    obs = task.reset()
    status = task.state.status.copy()
    kinds = np.zeros(task.n_worlds, np.int64)
    params = np.zeros((task.n_worlds, core.N_PARAMS))
    while (status == core.IN_GAME).any():
        live = status == core.IN_GAME
        k, p, _ = learner.act(obs[live], explore=False)
        kinds[live] = k
        params[live] = p
        obs, _, status = task.step(kinds, params)
    return summarize(task.state.status, task.state.ep_cycle)


class PhaseTrainer:
    """Trains a P-DDPG learner on one HFO task (the ``off-policy-deep`` trainer of the task family).

    ``time`` is in iterations (agent actions, or updates with ``iteration_unit="update"``); ``log.scores`` are
    the goal rates of the periodic greedy evaluations and ``log.times`` the iterations at which they ran.
    """

    def __init__(self, task: HalfFieldOffense, learner, seed: int, eval_every: int = 10_000, eval_episodes: int = 100, iteration_unit: str = "step"):
        self.task = task
        self.learner = learner
        self.eval_task = HalfFieldOffense(n_worlds=eval_episodes, seed=seed + 7919, **task.options)
        self.eval_every = int(eval_every)
        self.iteration_unit = iteration_unit
        self.steps = 0
        self.updates = 0
        self.n_episodes = 0
        self.scores: list[float] = []
        self.times: list[float] = []
        self.rows: list[dict] = []
        self._next_eval = self.eval_every
        self.log = self  # .scores and .times, the registry's Trainer protocol

    def __len__(self):
        return len(self.scores)

    def state(self) -> dict:
        """Everything but the learner that a phase in progress needs to go on after a restart (JSON)."""
        return {"steps": self.steps, "updates": self.updates, "n_episodes": self.n_episodes, "scores": self.scores,
                "times": self.times, "rows": self.rows, "next_eval": self._next_eval,
                "task_rng": self.task.state.rng.tolist(), "eval_rng": self.eval_task.state.rng.tolist()}

    def restore(self, d: dict) -> None:
        self.steps, self.updates, self.n_episodes = d["steps"], d["updates"], d["n_episodes"]
        self.scores, self.times, self.rows = list(d["scores"]), list(d["times"]), list(d["rows"])
        self._next_eval = d["next_eval"]
        self.task.state.rng[:] = np.asarray(d["task_rng"], dtype=self.task.state.rng.dtype)
        self.eval_task.state.rng[:] = np.asarray(d["eval_rng"], dtype=self.eval_task.state.rng.dtype)

    @property
    def time(self) -> float:
        return float(self.steps if self.iteration_unit == "step" else self.updates)

    def evaluate(self) -> dict:
        res = greedy_evaluation(self.learner, self.eval_task)
        # the evaluation's own episode count is eval_episodes; "episodes" stays the training episodes so far
        res = {("eval_episodes" if k == "episodes" else k): v for k, v in res.items()}
        row = {"steps": self.steps, "updates": self.updates, "episodes": self.n_episodes, **res}
        self.rows.append(row)
        self.scores.append(res["goal_rate"])
        self.times.append(self.time)
        return row

    def run_episode(self) -> None:
        """One exploring episode; its transitions go to the replay memory and earn their updates."""
        task, L = self.task, self.learner
        obs = task.reset()
        S, A, R, S2, D = [], [], [], [], []
        status = core.IN_GAME
        while status == core.IN_GAME:
            k, p, out = L.act(obs, explore=True)
            obs2, r, st = task.step(k, p)
            status = int(st[0])
            S.append(obs[0]), A.append(out[0]), R.append(float(r[0])), S2.append(obs2[0]), D.append(status != core.IN_GAME)
            obs = obs2
        self.steps += len(R)
        self.updates += L.end_episode(np.array(S), np.array(A), np.array(R, np.float32), np.array(S2), np.array(D))
        self.n_episodes += 1

    def run(self, time: float | None = None, episodes: int | None = None, stop=None) -> None:
        """Train on for ``time`` more iterations or ``episodes`` more episodes, evaluating every ``eval_every``;
        ``stop(row)`` after an evaluation may end the run early."""
        t_end = None if time is None else self.time + time
        e_end = None if episodes is None else self.n_episodes + episodes
        while (t_end is None or self.time < t_end) and (e_end is None or self.n_episodes < e_end):
            self.run_episode()
            if self.time >= self._next_eval:
                self._next_eval += self.eval_every
                row = self.evaluate()
                if stop is not None and stop(row):
                    return


def _write_progress(out: Path, progress: dict) -> None:
    """progress.json, replaced whole: a run killed mid-write, or a report reading it, never sees half a file."""
    tmp = out / "progress.json.tmp"
    tmp.write_text(json.dumps(progress, indent=1))
    tmp.replace(out / "progress.json")


def run_curriculum(spec: CurriculumSpec, agent: int = 0, out_dir=None, log=print, reuse_dir=None) -> dict:
    """Train agent ``agent`` of ``spec`` through its phases; returns (and writes) the per-phase record.

    ``reuse_dir``: another run's ``out_dir``; an agent not yet begun here starts from the phases its folder there
    finished as this curriculum would train them (see :func:`_reuse_phases`)."""
    a = spec.agents[agent]
    seed = spec.base_seed * 1000 + a.seed
    out = Path(out_dir) / a.name if out_dir is not None else None
    if out is not None:  # a bad --out fails now, not at the first checkpoint after hours of training
        if Path(out_dir).exists() and not Path(out_dir).is_dir():
            raise ValueError(f"--out {out_dir} exists and is not a directory")
        try:
            out.mkdir(parents=True, exist_ok=True)
        except OSError as exc:
            raise ValueError(f"--out {out_dir}: cannot create {out} ({exc.strerror})") from None
    # one run per agent folder: a second run (another shell, or --workers) would overwrite its checkpoints
    lock = lock_directory(out, "curriculum.lock", "the agent folder", "hfo curriculum run") if out is not None else None
    try:
        if reuse_dir is not None and out is not None:
            if (out / "progress.json").is_file():
                log(f"{a.name}: {out} has begun, so it resumes (--reuse applies to agent folders not yet begun)")
            else:
                _reuse_phases(spec, a, seed, out, Path(reuse_dir) / a.name, log)
        return _train_agent(spec, a, seed, out, log)
    finally:
        if lock is not None:
            lock.close()


def training_settings(spec: CurriculumSpec, a: AgentSpec) -> dict:
    """What, besides its seed and its phases, decides how agent ``a`` trains (JSON): a run resumed, or phases
    reused from another run, must agree on every entry.  Saving (``checkpoint_every``) and names change nothing."""
    length = min(spec.phase_iterations, spec.max_phase_iterations) if a.advance == "iterations" else spec.max_phase_iterations
    from intertask.learners.pddpg import PDDPGConfig

    return {"iteration_unit": spec.iteration_unit, "eval_every": spec.eval_every, "eval_episodes": spec.eval_episodes,
            "phase_length": length, "phase_start": spec.phase_start, **spec.task_options(),
            "learner": PDDPGConfig.from_dict(spec.learner).to_dict()}


def _phase_targets(spec: CurriculumSpec) -> list[float]:
    """Each phase's goal rate to advance (or, for agents that advance by iterations, to count as reached)."""
    last = len(spec.phases) - 1
    return [ph.threshold if ph.threshold is not None else (spec.final_threshold if i == last else spec.threshold)
            for i, ph in enumerate(spec.phases)]


def _phase_key(rec: dict) -> tuple:
    return (rec["phase"], rec.get("goalie", "none"), rec.get("capacity"), rec.get("reward", "sparse"), rec.get("observation", "full"),
            rec.get("threshold"))


def _spec_phase_key(ph: PhaseSpec, target: float) -> tuple:
    return (ph.phase, ph.goalie, ph.capacity, ph.reward, ph.observation, target)


_PHASE_KEY_NAMES = "(phase, goalie, capacity, reward, observation, threshold)"


def _first_difference(theirs: dict, ours: dict, prefix: str = "") -> tuple[str, object, object] | None:
    for k in sorted(set(theirs) | set(ours)):
        t, o = theirs.get(k), ours.get(k)
        if isinstance(t, dict) and isinstance(o, dict):
            d = _first_difference(t, o, f"{prefix}{k}.")
            if d is not None:
                return d
        elif t != o:
            return f"{prefix}{k}", t, o
    return None


def _same_agent(progress: dict, spec: CurriculumSpec, a: AgentSpec, seed: int, where: str, advice: str, names: bool = True) -> None:
    """Refuse, in one line, a folder whose agent another curriculum, agent, seed or setting trained."""
    def quick(label):
        return str(label).startswith("QUICK")

    checks = (("curriculum", progress.get("name"), spec.name),) if names else ()
    checks += (("QUICK", quick(progress.get("label", "")), quick(spec.label)), ("advance", progress.get("advance"), a.advance),
               ("seed", progress.get("seed"), seed))
    for what, t, o in checks:
        if t != o:
            raise ValueError(f"{where} was trained with {what} {t!r}, this run has {o!r}: {advice}")
    if "settings" in progress:
        d = _first_difference(json.loads(json.dumps(progress["settings"])), json.loads(json.dumps(training_settings(spec, a))))
        if d is not None:
            raise ValueError(f"{where} was trained with {d[0]} {d[1]!r}, this run has {d[2]!r}: {advice}")


def _check_resumable(progress: dict, spec: CurriculumSpec, a: AgentSpec, seed: int, out: Path) -> None:
    """Refuse, in one line, to go on from an agent folder that another curriculum (or agent) trained."""
    _same_agent(progress, spec, a, seed, str(out), "resume it with the file that trained it, or choose another --out")
    if len(progress["phases"]) > len(spec.phases):
        raise ValueError(f"{out} holds {len(progress['phases'])} phases, the curriculum has {len(spec.phases)}")
    for rec, ph, target in zip(progress["phases"], spec.phases, _phase_targets(spec)):
        done, want = _phase_key(rec), _spec_phase_key(ph, target)
        if done != want:
            raise ValueError(f"{out}: its phase {rec['phase']} was trained as {_PHASE_KEY_NAMES} {done}, the curriculum's is {want}")


def _reuse_phases(spec: CurriculumSpec, a: AgentSpec, seed: int, out: Path, source: Path, log) -> None:
    """Begin ``out`` with the leading phases that ``source`` (this agent's folder in another run) finished as this
    curriculum would have trained them: the same seed, advance, settings and phases, so the phases that follow are
    those a run from scratch would train.  The Table 4 files share Phases 1-5, for instance."""
    if not source.parent.is_dir():  # on a Ray worker: RUN is not on the shared directory
        raise ValueError(f"--reuse {source.parent} is not a directory here")
    if not (source / "progress.json").is_file():
        log(f"{a.name}: nothing to reuse in {source} (no progress.json); training from the start")
        return
    theirs = json.loads((source / "progress.json").read_text())
    if "settings" not in theirs or theirs.get("settings_unchecked_phases", 0):
        raise ValueError(f"--reuse {source}: its first phases were trained before runs recorded their settings, "
                         "so they cannot be checked against this curriculum")
    _same_agent(theirs, spec, a, seed, f"--reuse {source}", "its phases are not this curriculum's", names=False)
    k = 0
    for rec, ph, target in zip(theirs["phases"], spec.phases, _phase_targets(spec)):
        if _phase_key(rec) != _spec_phase_key(ph, target):
            break
        k += 1
    if k == 0:
        log(f"{a.name}: {source} finished no phase as this curriculum trains it; training from the start")
        return
    last = theirs["phases"][k - 1]["phase"]
    if not (source / f"phase{last}.npz").is_file():
        raise ValueError(f"--reuse {source}: phase {last} is recorded as finished but phase{last}.npz, its learner, is missing")
    out.mkdir(parents=True, exist_ok=True)
    tmp = out / f"phase{last}.npz.tmp"
    shutil.copyfile(source / f"phase{last}.npz", tmp)  # the learner as it ended that phase, replay included
    tmp.replace(out / f"phase{last}.npz")
    phases = [{**rec, "reused_from": rec.get("reused_from", str(source))} for rec in theirs["phases"][:k]]  # the run that trained it
    _write_progress(out, {"name": spec.name, "label": spec.label, "agent": a.name, "advance": a.advance, "seed": seed,
                          "settings": training_settings(spec, a), "phases": phases})
    log(f"{a.name}: reused phases {', '.join(str(r['phase']) for r in phases)} from {source}")


def _train_agent(spec: CurriculumSpec, a: AgentSpec, seed: int, out: Path | None, log) -> dict:
    from intertask.learners.pddpg import PDDPG, PDDPGConfig, saved_extra

    progress = {"name": spec.name, "label": spec.label, "agent": a.name, "advance": a.advance, "seed": seed,
                "settings": training_settings(spec, a), "phases": []}
    learner = None
    if out is not None and (out / "progress.json").is_file():
        progress = json.loads((out / "progress.json").read_text())
        _check_resumable(progress, spec, a, seed, out)
        if "settings" not in progress:  # a folder from before they were recorded: checked from now on, not before
            progress["settings"] = training_settings(spec, a)
            progress["settings_unchecked_phases"] = len(progress["phases"]) + ("current" in progress or any(out.glob("phase*.partial.npz")))
            _write_progress(out, progress)
        if progress["phases"]:
            learner = PDDPG.from_file(out / f"phase{progress['phases'][-1]['phase']}.npz")
            log(f"{a.name}: resuming after phase {progress['phases'][-1]['phase']}")
    current = progress.pop("current", None)  # a phase in progress, checkpointed (see checkpoint_every)
    cum_steps = sum(p["steps"] for p in progress["phases"])
    cum_updates = sum(p["updates"] for p in progress["phases"])
    done = len(progress["phases"])
    for i, ph in enumerate(spec.phases):
        if i < done:
            continue
        task = phase_task(spec, ph, seed * 100 + ph.phase)
        partial = out / f"phase{ph.phase}.partial.npz" if out is not None else None
        resume = None  # the checkpoint to go on from: the trainer's state saved in the partial file itself
        if partial is not None and partial.is_file():
            extra = saved_extra(partial) or (current if current is not None and "trainer" in current else None)  # older files
            if extra is not None and extra.get("phase_index") == i:
                learner, resume = PDDPG.from_file(partial, n_features=task.n_features), extra
        if resume is None and learner is None:
            learner = PDDPG(task.n_features, seed=seed, config=PDDPGConfig.from_dict(spec.learner), task_options=task.options)
        elif resume is None and learner.n_features != task.n_features:
            raise ValueError(f"phase {ph.phase} has {task.n_features} features, the carried learner {learner.n_features}")
        elif resume is None and spec.phase_start == "restart":
            learner.restart_phase()  # a phase begun afresh (not resumed from its checkpoint): targets, Adam, epsilon anew
        tr = PhaseTrainer(task, learner, seed * 100 + ph.phase, spec.eval_every, spec.eval_episodes, spec.iteration_unit)
        wall0 = 0.0
        if resume:
            tr.restore(resume["trainer"])
            wall0 = resume["wall_s"]
            log(f"{a.name}: resuming phase {ph.phase} at {tr.steps:,} steps")
        current = None
        target = _phase_targets(spec)[i]
        t0 = time.perf_counter() - wall0
        next_checkpoint = [tr.time + spec.checkpoint_every]

        def progress_line(row, ph=ph, i=i, t0=t0, target=target, tr=tr, partial=partial, next_checkpoint=next_checkpoint):
            """After each greedy evaluation: a line, a checkpoint when one is due, and whether to stop (the target reached)."""
            log(f"{a.name} phase {ph.phase}: {row['steps']:,} steps, {row['updates']:,} updates, {row['episodes']:,} episodes, "
                f"greedy goal rate {row['goal_rate']:.2f} ({time.perf_counter() - t0:.0f} s)")
            reached = a.advance == "goal_rate" and row["goal_rate"] >= target
            if partial is not None and spec.checkpoint_every > 0 and tr.time >= next_checkpoint[0] and not reached:
                next_checkpoint[0] = tr.time + spec.checkpoint_every
                state = {"phase_index": i, "phase": ph.phase, "wall_s": round(time.perf_counter() - t0, 1), "trainer": tr.state()}
                tr.learner.save(partial, extra=state)  # one file: a kill can never pair this learner with another trainer state
                _write_progress(out, {**progress, "current": state})  # for the report
            return reached

        if a.advance == "goal_rate":
            tr.run(time=spec.max_phase_iterations - tr.time, stop=progress_line)
        else:
            tr.run(time=min(spec.phase_iterations, spec.max_phase_iterations) - tr.time, stop=progress_line)
        reached = bool(tr.scores) and max(tr.scores) >= target
        first = next((t for s_, t in zip(tr.scores, tr.times) if s_ >= target), None)
        rec = {
            "phase": ph.phase, "goalie": ph.goalie, "capacity": ph.capacity, "reward": ph.reward, "observation": ph.observation, "steps": tr.steps, "updates": tr.updates, "episodes": tr.n_episodes,
            "threshold": target, "reached": reached, "iterations_to_threshold": first, "final_goal_rate": tr.scores[-1] if tr.scores else None,
            "cumulative_steps": cum_steps + tr.steps, "cumulative_updates": cum_updates + tr.updates, "replay_size": learner.replay.size,
            "wall_s": round(time.perf_counter() - t0, 1), "code": code_version(),
            "evaluations": [{**r, "cumulative_steps": cum_steps + r["steps"], "cumulative_updates": cum_updates + r["updates"]} for r in tr.rows],
        }
        cum_steps += tr.steps
        cum_updates += tr.updates
        progress["phases"].append(rec)
        log(f"{a.name} phase {ph.phase}: {tr.steps} steps, {tr.updates} updates, goal rates {[round(s_, 2) for s_ in tr.scores]}, reached {reached}")
        if out is not None:
            out.mkdir(parents=True, exist_ok=True)
            learner.save(out / f"phase{ph.phase}.npz")
            _write_progress(out, progress)
            if partial.is_file():
                partial.unlink()
    return progress


def trainer(task, learner, seed: int) -> PhaseTrainer:
    """The task family's ``off-policy-deep`` trainer (the paper's evaluation protocol, iterations = agent actions)."""
    return PhaseTrainer(task, learner, seed)
