"""The task and learner seams: registries, a task the harness has never heard of, parameterized actions, task flags."""

from __future__ import annotations

import json
from dataclasses import dataclass

import numpy as np
import pytest

from intertask.envs.registry import TASKS, Field, Metric, TaskFamily, get_task, register_task
from intertask.envs.spaces import ActionSet, Parameter
from intertask.experiments import metrics
from intertask.experiments.spec import SpecError, validate
from intertask.experiments.trial import run_trial
from intertask.learners.registry import LEARNERS, LearnerFamily, get_learner, register_learner
from intertask.transfer.mapping import InterTaskMapping


# ---------------------------------------------------------------- registries
def test_keepaway_and_the_sarsa_learners_are_registered_under_one_vocabulary():
    ka = get_task("keepaway")
    assert set(ka.section) == {"keepers", "takers", "field"}
    assert {"server", "observation", "turnover", "synch_mode"} <= set(ka.options)  # and the NEAT trainer's
    assert ka.metric.higher_is_better and ka.time_unit == "simulated hours"
    assert ka.mappings[:2] == ("full", "incomplete")  # then the learned one
    for name in ("cmac", "rbf", "nn"):
        fam = get_learner(name)
        assert fam.kind == "online-smdp" and fam.name == name
    task = ka.build({"keepers": 3, "takers": 2}, {}, seed=0)
    assert ka.object_names(task) == {"keeper": ("K1", "K2", "K3"), "taker": ("T1", "T2")}
    learner = get_learner("cmac").new(task)
    assert learner.kind == "cmac" and learner.metadata()["task_options"]["keepers"] == 3


def test_unknown_names_are_refused_with_the_known_ones():
    with pytest.raises(ValueError, match="unknown task 'hockey'; known tasks: .*keepaway"):
        get_task("hockey")
    with pytest.raises(ValueError, match="unknown learner 'svm'; known learners: cmac, rbf, nn"):
        get_learner("svm")
    with pytest.raises(ValueError, match="already registered"):
        register_task(TaskFamily("keepaway", "another", {}, make=lambda *a: None, metric=Metric("m", "u")))


def test_a_legacy_learner_file_kind_is_read_in_the_one_vocabulary(tmp_path):
    from intertask.learners.base import Learner

    task = get_task("keepaway").build({"keepers": 3, "takers": 2}, {}, seed=0)
    path = get_learner("rbf").new(task).save(tmp_path / "l.npz")
    # rewrite the metadata as a file of the older vocabulary would have it
    with np.load(path, allow_pickle=False) as f:
        arrays = {k: f[k] for k in f.files}
    meta = json.loads(str(arrays["__metadata__"][()]))
    assert meta["kind"] == "rbf"
    meta["kind"] = "rbf-sarsa"
    arrays["__metadata__"] = np.array(json.dumps(meta))
    np.savez(path, **arrays)
    assert Learner.read_file(path)[0]["kind"] == "rbf"
    assert get_learner("rbf").from_file(path).kind == "rbf"


# ---------------------------------------------------- a task the harness never saw
@dataclass
class _WalkLog:
    scores: np.ndarray
    times: np.ndarray

    def __len__(self):
        return int(self.scores.size)


class _CountdownTrainer:
    """A task whose metric (steps to the goal) falls as its learner's single weight rises."""

    def __init__(self, task, learner, seed):
        self.learner, self.rng = learner, np.random.default_rng(seed)
        self.scores, self.times, self.time, self.n_episodes = [], [], 0.0, 0

    def run(self, time=None, episodes=None):
        stop_t = self.time + (time if time is not None else np.inf)
        stop_e = self.n_episodes + (episodes if episodes is not None else 10**9)
        while self.time < stop_t and self.n_episodes < stop_e:
            steps = max(1.0, 20.0 - self.learner.w + self.rng.normal(0, 0.1))
            self.learner.w += self.learner.rate
            self.time += steps / 100.0
            self.n_episodes += 1
            self.scores.append(steps)
            self.times.append(self.time)

    @property
    def log(self):
        return _WalkLog(np.array(self.scores), np.array(self.times))


class _OneWeight:
    kind = "one-weight"

    def __init__(self, task, seed=0, rate=1.0):
        if rate <= 0:
            raise ValueError("rate must be > 0")
        self.w, self.rate, self.n_agents = 0.0, float(rate), task.n_agents


def _copy_weight(source, target, mapping, **options):
    target.w = source.w
    return {"copied": 1}


def _set_weight(learner, seed=0, value=0.0):
    learner.w = float(value)


@dataclass
class _Walk:
    length: int
    n_agents: int = 1
    variable_names: tuple = ("x",)
    action_names: tuple = ("left", "right")


@pytest.fixture
def countdown():
    from intertask.learners.registry import Control

    fam = register_task(
        TaskFamily(
            name="test-countdown", title="a test task", section={"length": Field(int, required=True)},
            options={"noise": Field(float, default=0.1)},
            make=lambda section, options, seed: _Walk(section["length"]),
            metric=Metric("steps to goal", "steps", higher_is_better=False, bounds=(0.0, 1e6)),
            time_unit="test hours", trainers={"batch": _CountdownTrainer}, mappings=("identity",),
            mapping=lambda s, t, kind: InterTaskMapping.between(s, t, {"x": "x"}, {"left": "left", "right": "right"}),
        )
    )
    learner = register_learner(
        LearnerFamily("test-one-weight", "one weight", "batch", build=_OneWeight, load=lambda p: None,
                      transfer=_copy_weight, controls={"preset": Control(_set_weight, {"value": Field((int, float), default=0.0)})})
    )
    yield fam, learner
    TASKS.pop("test-countdown")
    LEARNERS.pop("test-one-weight")


def _countdown_spec(**protocol):
    return {
        "name": "countdown",
        "source": {"task": "test-countdown", "length": 5},
        "target": {"task": "test-countdown", "length": 9},
        "learner": {"family": "test-one-weight", "rate": 0.5},
        "transfer": {"mapping": "identity"},
        "protocol": {"source_episodes": [0, 20], "thresholds": [12.0, 5.0], "window": 3, "max_target_hours": 50.0,
                     "trials": 1, "chunk_hours": 0.5, **protocol},
        "control": [{"name": "preset 8", "init": "preset", "value": 8.0}],
    }


def test_the_harness_runs_a_task_and_learner_it_does_not_name(countdown):
    spec = validate(_countdown_spec())
    rows = {c.key: run_trial(spec, c, 0) for c in spec.conditions}
    assert set(rows) == {"scratch", "transfer-20", "control-preset-8"}
    s, t, c = rows["scratch"], rows["transfer-20"], rows["control-preset-8"]
    # lower is better: the thresholds are reached when the average falls to them
    assert all(s["reached"].values()) and all(t["reached"].values())
    assert s["target_hours"]["5.0"] > s["target_hours"]["12.0"]
    # 20 source episodes raise the weight to 10: the target starts near 10 steps and needs less time
    assert t["source_episodes"] == 20 and t["transfer"] == {"copied": 1}
    assert t["target_hours"]["12.0"] < s["target_hours"]["12.0"]
    assert t["total_hours"]["12.0"] == pytest.approx(t["source_hours"] + t["target_hours"]["12.0"], abs=1e-5)
    assert c["target_hours"]["12.0"] < s["target_hours"]["12.0"]


@pytest.mark.parametrize(
    "edit,match",
    [
        (lambda d: d["protocol"].update(noise="high"), "'protocol.noise': must be float"),
        (lambda d: d["protocol"].update(server=9), "'protocol.server': unknown field"),
        (lambda d: d["source"].update(keepers=3), "'source.keepers': unknown field"),
        (lambda d: d["target"].update(task="keepaway"), "'target.task': must name the source's task"),
        (lambda d: d["protocol"].update(thresholds=[-1.0]), "steps to goal lies in"),
        (lambda d: d["transfer"].update(mapping="full"), "'transfer.mapping': unknown mapping 'full'; allowed values: identity"),
        (lambda d: d["transfer"].update(source_agent=0), "'transfer.source_agent': unknown field"),
        (lambda d: d["learner"].update(rate=-1.0), "'learner': rate must be > 0"),
        (lambda d: d["control"][0].update(init="constant"), r"'control\[0\].init': unknown initialisation 'constant'; allowed values: preset"),
    ],
)
def test_a_registered_task_and_learner_bring_their_own_spec_schema(countdown, edit, match):
    d = _countdown_spec()
    edit(d)
    with pytest.raises(SpecError, match=match):
        validate(d)


def test_a_learner_kind_the_task_cannot_train_is_refused(countdown):
    d = _countdown_spec()
    d["learner"] = {"family": "cmac"}
    with pytest.raises(SpecError, match="cannot train 'cmac' learners"):
        validate(d)


def test_time_to_threshold_in_both_directions():
    scores = np.array([10.0, 8, 6, 4, 2])
    times = np.arange(1.0, 6.0)
    assert metrics.time_to_threshold(scores, times, 5.0, window=2, higher_is_better=False) == 4.0  # mean(6, 4)
    assert metrics.time_to_threshold(scores, times, 9.0, window=2, higher_is_better=True) == 2.0  # mean(10, 8)
    assert metrics.time_to_threshold(scores, times, 1.0, window=2, higher_is_better=False) is None


# ---------------------------------------------------------------- parameterized actions
HFO_LIKE = ActionSet(
    ("Dash", "Turn", "Kick"),
    {"Dash": (Parameter("power", 0, 100), Parameter("direction", -180, 180)), "Turn": (Parameter("direction", -180, 180),),
     "Kick": (Parameter("power", 0, 100), Parameter("direction", -180, 180))},
)


def test_a_parameterized_action_set_gives_gymnasium_a_tuple_space_and_checks_actions():
    from gymnasium import spaces

    sp = HFO_LIKE.gymnasium_space()
    assert isinstance(sp, spaces.Tuple) and sp[0].n == 3 and sp[1].shape == (5,)
    assert isinstance(ActionSet(("hold", "pass K2")).gymnasium_space(), spaces.Discrete)
    i, p = HFO_LIKE.check((1, [50, 0, 45.0, 0, 0]))
    assert i == 1 and p.tolist() == [45.0]
    for bad, match in [
        (1, r"pair \(index, parameters\)"),
        ((3, [0] * 5), r"integer in \[0, 3\)"),
        ((True, [0] * 5), r"integer in \[0, 3\)"),
        ((0, [0, 0]), "vector of 5 values"),
        ((0, [101, 0, 0, 0, 0]), r"Dash: parameter power must lie in \[0, 100\]"),
        ((2, [0, 0, 0, 0, float("nan")]), "Kick: parameter direction"),
    ]:
        with pytest.raises(ValueError, match=match):
            HFO_LIKE.check(bad)
    assert ActionSet(("hold", "pass K2")).check(1) == (1, pytest.approx(np.zeros(0)))


@dataclass
class _Striker:
    action_set: ActionSet
    variable_names: tuple = ("ball_dist",)

    @property
    def action_names(self):
        return self.action_set.names


def test_chi_a_carries_parameters_by_name_and_refuses_unknown_ones():
    src = _Striker(ActionSet(("Dash", "Kick"), {"Dash": HFO_LIKE.parameters["Dash"], "Kick": HFO_LIKE.parameters["Kick"]}))
    tgt = _Striker(HFO_LIKE)
    m = InterTaskMapping.between(src, tgt, {"ball_dist": "ball_dist"}, {"Dash": "Dash", "Turn": "Dash", "Kick": "Kick"})
    assert m.chi_p[("Dash", "power")] == "power" and m.chi_p[("Kick", "direction")] == "direction"
    assert m.chi_p[("Turn", "direction")] == "direction"
    assert m.to_dict()["chi_p"]["Turn.direction"] == "direction"
    from intertask.transfer.mapping import mapping_from_dict

    moved = InterTaskMapping.between(src, tgt, {}, {"Turn": "Dash", "Kick": "Kick"}, chi_p={("Kick", "power"): None})
    assert mapping_from_dict(moved.to_dict(), src, tgt).chi_p == moved.chi_p  # chi_P survives a file
    with pytest.raises(ValueError, match="chi_P maps Turn.direction to 'angle', which source action 'Dash' does not have"):
        InterTaskMapping.between(src, tgt, {}, {"Turn": "Dash"}, chi_p={("Turn", "direction"): "angle"})
    with pytest.raises(ValueError, match="chi_P names parameter 'spin' of target action 'Kick'"):
        InterTaskMapping.between(src, tgt, {}, {"Kick": "Kick"}, chi_p={("Kick", "spin"): "power"})


# ---------------------------------------------------------------- one set of task flags
def _train(tmp_path, name, *flags):
    from intertask.cli import main

    out = tmp_path / name
    assert main(["train", "keepaway", "--hours", "0.03", "--out", str(out), "--json", *flags]) == 0
    summary = json.loads((out / "summary.json").read_text())
    return summary, (out / "episodes.csv").read_text()


def test_train_keepaway_honours_turnover_and_synch_mode(tmp_path, capsys):
    base, base_eps = _train(tmp_path, "base")
    five, five_eps = _train(tmp_path, "five", "--turnover", "5")
    synch, synch_eps = _train(tmp_path, "synch", "--synch-mode")
    assert (base["turnover"], five["turnover"], synch["turnover"]) == (4, 5, 4)
    assert (base["synch_mode"], synch["synch_mode"]) == (False, True)
    assert five_eps != base_eps and synch_eps != base_eps
    from intertask.learners.base import Learner

    meta, _ = Learner.read_file(tmp_path / "five" / "learner.npz")
    assert meta["task_options"]["turnover"] == 5


def test_synch_mode_with_the_full_observation_is_refused(capsys):
    from intertask.cli import main

    assert main(["keepaway", "eval", "--observation", "full", "--synch-mode", "--episodes", "1"]) == 2
    assert "--synch-mode applies to the noisy observation only" in capsys.readouterr().err


# ---------------------------------------------------------------- mapping files
def _keepaway_spec(tmp_path, transfer):
    return {
        "name": "mapping-file",
        "source": {"keepers": 3, "takers": 2, "field": 25.0},
        "target": {"keepers": 4, "takers": 3, "field": 25.0},
        "learner": {"family": "cmac"},
        "transfer": transfer,
        "protocol": {"source_episodes": [0, 20], "thresholds": [4.0], "max_target_hours": 0.2, "trials": 1, "turnover": 5},
    }


def _write_mapping(path, mapping):
    path.write_text(json.dumps({"format": "intertask-mapping", "version": 1, "mapping": mapping.to_dict()}))
    return str(path)


def test_a_mapping_file_is_accepted_by_specs_and_by_the_sarsa_rho(tmp_path):
    from intertask.transfer import keepaway_mapping, rho_linear
    from intertask.transfer.mapping import load_mapping

    ka = get_task("keepaway")
    s = ka.build({"keepers": 3, "takers": 2, "field": 25.0}, {}, seed=0)
    t = ka.build({"keepers": 4, "takers": 3, "field": 25.0}, {}, seed=0)
    built = keepaway_mapping(s, t)
    path = _write_mapping(tmp_path / "m.json", built)
    loaded = load_mapping(path, s, t)
    assert loaded.chi_x == built.chi_x and loaded.chi_a == built.chi_a
    # the Sarsa rho gives the same weights through the file as through the task's own mapping
    src = get_learner("cmac").new(s)
    src.weights[0][:] = np.random.default_rng(0).normal(0, 1, src.weights[0].size)
    a, b = get_learner("cmac").new(t), get_learner("cmac").new(t)
    rho_linear(src, a, built)
    rho_linear(src, b, loaded)
    assert np.array_equal(a.weights, b.weights)
    # a spec names the file; its rows run the file's mapping, and its content is part of the spec's hash
    spec = validate(_keepaway_spec(tmp_path, {"mapping_file": path}))
    row = run_trial(spec, spec.conditions[1], 0)
    assert row["transfer"] and row["source_episodes"] == 20
    h = spec.hash()
    inc = keepaway_mapping(s, t, incomplete=True)
    _write_mapping(tmp_path / "m.json", inc)
    assert validate(_keepaway_spec(tmp_path, {"mapping_file": path})).hash() != h


@pytest.mark.parametrize(
    "content,match",
    [
        (None, "does not exist"),
        ("not json", "is not JSON"),
        (json.dumps({"chi_x": {}}), "is not an intertask mapping"),
        (json.dumps({"format": "intertask-mapping", "mapping": {"chi_x": {"dist(K9,C)": "dist(K1,C)"}, "chi_a": {}}}), "'dist\\(K9,C\\)', which the target task does not have"),
        (json.dumps({"format": "intertask-mapping", "mapping": {"chi_x": {}, "chi_a": {"pass(K4)": "pass(K7)"}}}), "'pass\\(K7\\)', which the source task does not have"),
        (json.dumps({"format": "intertask-mapping", "mapping": {"chi_x": {"dist(K1,C)": "dist(K1,C)"}, "chi_a": {}}}), "chi_x leaves out target state variable 'dist\\(K1,K2\\)'"),
        (json.dumps({"format": "intertask-mapping", "mapping": {"chi_x": {}, "chi_a": {}, "chi_y": {}}}), "unknown key 'chi_y'"),
    ],
)
def test_a_bad_mapping_file_is_one_line_naming_the_field(tmp_path, content, match):
    path = tmp_path / "m.json"
    if content is not None:
        path.write_text(content)
    with pytest.raises(SpecError, match=r"'transfer.mapping_file': .*" + match):
        validate(_keepaway_spec(tmp_path, {"mapping_file": str(path)}))
    with pytest.raises(SpecError, match="not both"):
        validate(_keepaway_spec(tmp_path, {"mapping_file": str(path), "mapping": "full"}))


def test_a_learner_option_the_learner_lacks_is_named_with_the_ones_it_has(tmp_path):
    raw = _keepaway_spec(tmp_path, {})
    raw["learner"] = {"family": "cmac", "tilings": 0}
    with pytest.raises(SpecError, match=r"^spec field 'learner.tilings': not an option of the cmac learner \(it accepts: .*num_tilings") as err:
        validate(raw)
    assert "\n" not in str(err.value)
