"""The experiment harness: spec validation, metrics, statistics, the store, resume after a kill."""

import csv
import json
import os
import signal
import sqlite3
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
from scipy import stats

from intertask.experiments.report import make_report
from intertask.experiments.runner import run_experiment
from intertask.experiments.spec import SpecError, load_spec, validate
from intertask.experiments.stats import condition_table, welch_t
from intertask.experiments.store import ResultsStore, SpecMismatch
from intertask.envs.keepaway.training import EpisodeLog
from intertask.experiments.trial import run_trial, time_to_threshold

TINY = """
name = "tiny"
[source]
keepers = 3
takers = 2
field = 20.0
[target]
keepers = 4
takers = 3
field = 20.0
[learner]
fa = "cmac"
memory = "dense"
[protocol]
source_episodes = [0, 5]
thresholds = [3.5]
window = 20
max_target_hours = 0.04
trials = 2
chunk_hours = 0.01
[quick]
trials = 1
"""


def tiny(tmp_path, text=TINY):
    p = tmp_path / "tiny.toml"
    p.write_text(text)
    return p


def base():
    import tomllib

    return tomllib.loads(TINY)


@pytest.mark.parametrize(
    "edit,match",
    [
        (lambda d: d.pop("protocol"), "'protocol': missing"),
        (lambda d: d["protocol"].pop("thresholds"), "'protocol.thresholds': missing"),
        (lambda d: d["protocol"].update(tresholds=[9.0]), "'protocol.tresholds': unknown field; allowed fields are"),
        (lambda d: d["learner"].update(fa="svm"), "'learner.fa': unknown learner 'svm'; allowed values: cmac, rbf, nn"),
        (lambda d: d["protocol"].update(trials=0), "'protocol.trials': must be a whole number >= 1"),
        (lambda d: d["protocol"].update(thresholds=[-1.0]), "'protocol.thresholds': threshold -1.0: hold time lies in"),
        (lambda d: d["protocol"].update(source_episodes=[0, -5]), "'protocol.source_episodes'"),
        (lambda d: d["protocol"].update(server=12), "'protocol.server': allowed values: 9, 19"),
        (lambda d: d["target"].update(keepers=2), "'target': must have at least as many keepers"),
        (lambda d: d["source"].update(keepers=1), "'source': Keepaway needs at least 2 keepers"),
        (lambda d: d["learner"].update(alfa=0.1), "'learner.alfa': not an option of the cmac learner"),
        (lambda d: d.update(control=[{"name": "x", "init": "zeros"}]), r"'control\[0\].init': unknown initialisation 'zeros'"),
        (lambda d: d["protocol"].update(max_target_hours="ten"), "'protocol.max_target_hours': must be int or float"),
    ],
)
def test_spec_validation_names_the_field(edit, match):
    d = base()
    edit(d)
    with pytest.raises(SpecError, match=match):
        validate(d)


def test_spec_files_in_the_repository_are_valid():
    root = Path(__file__).resolve().parents[1] / "experiments"
    files = sorted(root.glob("*.toml"))
    assert files, "experiments/ must hold the papers' specs"
    for f in files:
        if "[curriculum]" in f.read_text():  # a curriculum of phases (seed 004), run by `intertask hfo curriculum`
            from intertask.envs.hfo.curriculum import load_curriculum

            assert load_curriculum(f).phases and load_curriculum(f, quick=True).phases
            with pytest.raises(SpecError, match="is a curriculum of phases"):
                load_spec(f)
            continue
        spec = load_spec(f)
        assert spec.trials >= 1 and spec.conditions
        assert load_spec(f, quick=True).name.endswith("-quick")


def test_missing_spec_file_and_bad_toml(tmp_path):
    with pytest.raises(FileNotFoundError, match="does not exist"):
        load_spec(tmp_path / "nope.toml")
    bad = tmp_path / "bad.toml"
    bad.write_text("name = [")
    with pytest.raises(SpecError, match="not valid TOML"):
        load_spec(bad)


def test_time_to_threshold_on_a_known_log():
    # 10 episodes of 2 s, then 10 of 6 s; window 4: the first window reaching 5 s is episodes 12..15 (mean 5.0)
    d = np.array([20] * 10 + [60] * 10)
    log = EpisodeLog(np.zeros(20, np.int64), d, np.zeros(20, np.int64))
    h = time_to_threshold(log, 5.0, window=4)
    assert h == pytest.approx((10 * 20 + 3 * 60) / 36000)  # end of episode 13 (0-based 12): windows 10..13 = 2,6,6,6 -> 5.0
    assert time_to_threshold(log, 7.0, window=4) is None
    assert time_to_threshold(log, 1.0, window=40) is None  # fewer episodes than the window


def test_welch_t_matches_scipy_and_the_table_wiring():
    a = [10.0, 12.0, 11.5, 13.0, 9.0]
    b = [6.0, 7.5, 5.0, 8.0, 7.0, 6.5]
    t, p = welch_t(a, b)
    ref = stats.ttest_ind(a, b, equal_var=False)
    assert t == pytest.approx(ref.statistic) and p == pytest.approx(ref.pvalue)
    # by hand: Welch's t = (ma - mb) / sqrt(va/na + vb/nb)
    ma, mb = np.mean(a), np.mean(b)
    va, vb = np.var(a, ddof=1), np.var(b, ddof=1)
    assert t == pytest.approx((ma - mb) / np.sqrt(va / 5 + vb / 6))

    class C:
        def __init__(self, key, label, e):
            self.key, self.label, self.source_episodes = key, label, e

    def row(cond, target, source, reached=True):
        return {"condition": cond, "source_hours": source, "target_hours": {"9.0": target}, "total_hours": {"9.0": target + source}, "reached": {"9.0": reached}}

    rows = [row("scratch", x, 0.0) for x in a] + [row("transfer-10", x, 1.0) for x in b]
    rows.append(row("transfer-10", 40.0, 1.0, reached=False))
    tab = condition_table(rows, [C("scratch", "0", 0), C("transfer-10", "10", 10)], 9.0, 40.0)
    assert tab[0]["target"].mean == pytest.approx(ma) and np.isnan(tab[0]["p_target"])
    assert tab[1]["unreached"] == 1 and tab[1]["trials"] == 7
    assert tab[1]["p_target"] == pytest.approx(stats.ttest_ind(b + [40.0], a, equal_var=False).pvalue)
    assert tab[1]["total"].mean == pytest.approx(np.mean(b + [40.0]) + 1.0)


def test_same_seed_gives_identical_trial_rows(tmp_path):
    spec = load_spec(tiny(tmp_path))
    c = spec.conditions[1]
    r1 = run_trial(spec, c, 0)
    r2 = run_trial(spec, c, 0)
    for r in (r1, r2):
        r.pop("wall_s")
    assert r1 == r2
    assert r1["source_episodes"] == 5 and r1["source_hours"] > 0
    # the mapping as the trial used it: chi_H sends K4's pass to K3's, and a scratch trial has none
    assert r1["mapping"]["chi_a"]["pass(K4)"] == "pass(K3)" and r1["mapping"]["chi_x"]
    assert run_trial(spec, spec.conditions[0], 0)["mapping"] is None
    r3 = run_trial(spec, c, 1)
    assert r3["seed"] != r1["seed"]


def test_store_refuses_another_spec(tmp_path):
    with ResultsStore(tmp_path) as st:
        st.bind("aaaa", "{}")
        st.bind("aaaa", "{}")
        with pytest.raises(SpecMismatch, match="another spec"):
            st.bind("bbbb", "{}")


def test_run_report_and_changed_spec_refused(tmp_path):
    spec = load_spec(tiny(tmp_path), quick=True)
    out = tmp_path / "run"
    info = run_experiment(spec, out, workers=1, progress=False)
    assert info["ran"] == 2 and info["total"] == 2
    again = run_experiment(spec, out, workers=1, progress=False)
    assert again["ran"] == 0
    text = make_report(out)
    assert "QUICK" in text and "| 0 (scratch) |" in text and "| 5 |" in text
    for f in ("report.md", "results.csv", "times.png", "curves.png"):
        assert (out / f).exists()
    changed = load_spec(tiny(tmp_path, TINY.replace("thresholds = [3.5]", "thresholds = [4.0]")), quick=True)
    with pytest.raises(SpecMismatch):
        run_experiment(changed, out, workers=1, progress=False)


def test_trials_run_trial_major_so_a_stopped_run_has_every_row(tmp_path):
    spec = load_spec(tiny(tmp_path))
    out = tmp_path / "run"
    run_experiment(spec, out, workers=1, progress=False)
    con = sqlite3.connect(out / "results.sqlite")
    try:
        order = [(c, t) for c, t in con.execute("SELECT condition, trial FROM trials ORDER BY rowid")]
    finally:
        con.close()
    keys = [c.key for c in spec.conditions]
    assert order == [(k, t) for t in range(spec.trials) for k in keys]


def _rows(db):
    con = sqlite3.connect(db)
    try:
        return {(c, t): json.loads(r) for c, t, r in con.execute("SELECT condition, trial, row FROM trials")}
    finally:
        con.close()


@pytest.mark.slow
def test_resume_after_sigkill_runs_only_missing_trials_and_ends_with_the_same_table(tmp_path):
    # Enough trials, each long enough, that the kill lands mid-run however fast the world is.
    spec_path = tiny(tmp_path, TINY.replace("trials = 2", "trials = 6").replace("max_target_hours = 0.04", "max_target_hours = 0.2"))
    n_trials = 12  # 2 conditions x 6 trials
    out = tmp_path / "killed"
    cmd = [sys.executable, "-m", "intertask.cli", "run", str(spec_path), "--out", str(out), "--workers", "1", "--json"]
    proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, start_new_session=True)
    db = out / "results.sqlite"
    deadline = time.time() + 600
    n = 0
    while time.time() < deadline and proc.poll() is None:
        if db.exists():
            try:
                n = len(_rows(db))
            except sqlite3.Error:
                n = 0
            if n >= 1:
                break
        time.sleep(0.02)
    assert proc.poll() is None, "the run finished before it could be killed"
    os.killpg(proc.pid, signal.SIGKILL)
    proc.wait()
    before = _rows(db)
    assert 1 <= len(before) < n_trials
    res = subprocess.run(cmd, capture_output=True, text=True, timeout=600)
    assert res.returncode == 0, res.stderr
    summary = json.loads(res.stdout)
    assert summary["ran_trials"] == n_trials - len(before)
    after = _rows(db)
    assert len(after) == n_trials
    for k, r in before.items():  # committed trials were kept, not rerun
        assert after[k] == r
    # an uninterrupted run gives the same rows
    spec = load_spec(spec_path)
    for (c, t), r in after.items():
        cond = next(x for x in spec.conditions if x.key == c)
        fresh = run_trial(spec, cond, t)
        fresh.pop("wall_s")
        r = dict(r)
        r.pop("wall_s")
        assert fresh == r


@pytest.mark.slow
def test_the_ray_backend_runs_the_same_trials_in_a_local_ray_instance(tmp_path):
    ray = pytest.importorskip("ray")
    spec = load_spec(tiny(tmp_path), quick=True)
    out = tmp_path / "ray"
    try:  # a machine that cannot start Ray at all (no shared memory, ...) is not our defect
        ray.init(num_cpus=2, include_dashboard=False, log_to_driver=False)
    except Exception as e:  # noqa: BLE001
        pytest.skip(f"cannot start a local Ray instance here: {e}")
    try:
        info = run_experiment(spec, out, workers=1, backend="ray", progress=False)
    finally:
        ray.shutdown()
    assert info["ran"] == 2
    local = tmp_path / "local"
    run_experiment(spec, local, workers=1, progress=False)
    assert _rows_without_wall_time(out) == _rows_without_wall_time(local)


def _rows_without_wall_time(out_dir):
    with ResultsStore(out_dir) as store:
        return {(r["condition"], r["trial"]): {k: v for k, v in r.items() if k != "wall_s"} for r in store.rows()}


def test_reuse_copies_exactly_the_rows_a_run_of_the_spec_computes(tmp_path):
    from intertask.experiments.reuse import ReuseError

    # A trains on to its cap (9.0 s is out of reach); B stops at 3.0 s and adds a condition A lacks.
    a = load_spec(tiny(tmp_path, TINY.replace("thresholds = [3.5]", "thresholds = [3.0, 9.0]")), quick=True)  # QUICK: one trial per row
    run_experiment(a, tmp_path / "a", workers=1, progress=False)
    b_text = TINY.replace('name = "tiny"', 'name = "tiny-b"').replace("thresholds = [3.5]", "thresholds = [3.0]")
    b_text = b_text.replace("source_episodes = [0, 5]", "source_episodes = [0, 5, 8]")
    b = load_spec(tiny(tmp_path, b_text), quick=True)
    info = run_experiment(b, tmp_path / "b", workers=1, progress=False, reuse=tmp_path / "a")
    assert info["reused"] == 2 and info["ran"] == 1  # scratch and 5 from A; 8 run here
    run_experiment(b, tmp_path / "fresh", workers=1, progress=False)
    reused, fresh = _rows(tmp_path / "b" / "results.sqlite"), _rows(tmp_path / "fresh" / "results.sqlite")
    assert reused.keys() == fresh.keys()
    stopped_earlier = 0
    for key, row in fresh.items():
        for f in ("seed", "source_hours", "target_hours", "reached", "total_hours", "spec_hash", "label"):
            assert reused[key][f] == row[f], (key, f)
        if key[0] != "transfer-8":
            origin = reused[key]["reused_from"]
            assert origin["experiment"] == "tiny-quick"
            if all(row["reached"].values()):  # A trained on past B's stop: its curve is cut there, its run's own totals set aside
                stopped_earlier += origin["as_run"]["target_sim_hours"] > row["target_sim_hours"]
                assert reused[key]["target_sim_hours"] is None and reused[key]["curve"] == [p for p in row["curve"] if p[0] <= row["target_hours"]["3.0"]]
            else:
                assert reused[key]["curve"] == row["curve"] and reused[key]["target_sim_hours"] == row["target_sim_hours"]
        else:
            assert "reused_from" not in reused[key]
    assert any(row["reached"]["3.0"] for row in fresh.values())
    assert stopped_earlier >= 1  # some trial of A trained past B's threshold, and B still got B's own numbers
    assert "| 0 (scratch) |" in make_report(tmp_path / "b")
    with open(tmp_path / "b" / "results.csv", newline="") as f:
        origins = {(r["condition"], r["reused_from"]) for r in csv.DictReader(f)}
    assert origins == {("scratch", "tiny-quick"), ("transfer-5", "tiny-quick"), ("transfer-8", "")}
    from intertask.provenance import code_version

    assert all(r["code"] == code_version() for r in (*fresh.values(), *reused.values()))  # each row names the code that computed it
    with open(tmp_path / "b" / "results.csv", newline="") as f:
        assert {r["commit"] for r in csv.DictReader(f)} == {code_version()["commit"] or ""}

    # trials of another protocol, or without this spec's thresholds, are refused by name
    other_window = load_spec(tiny(tmp_path, b_text.replace("window = 20", "window = 10")), quick=True)
    with pytest.raises(ReuseError, match=r"differ in protocol\.window \(10 here, 20 there\)"):
        run_experiment(other_window, tmp_path / "c", workers=1, progress=False, reuse=tmp_path / "a")
    other_threshold = load_spec(tiny(tmp_path, b_text.replace("thresholds = [3.0]", "thresholds = [3.5]")), quick=True)
    with pytest.raises(ReuseError, match=r"lack 3\.5 of this spec"):
        run_experiment(other_threshold, tmp_path / "d", workers=1, progress=False, reuse=tmp_path / "a")
    with pytest.raises(ReuseError, match="no results there"):
        run_experiment(b, tmp_path / "e", workers=1, progress=False, reuse=tmp_path / "nowhere")
    (tmp_path / "damaged").mkdir()
    (tmp_path / "damaged" / "results.sqlite").write_bytes(b"not a database at all" * 10)
    with pytest.raises(ReuseError, match="--reuse .*damaged: .*results.sqlite"):
        run_experiment(b, tmp_path / "f", workers=1, progress=False, reuse=tmp_path / "damaged")
    assert not (tmp_path / "f" / "results.sqlite").exists()

    # a run reused twice keeps its first origin
    info = run_experiment(b, tmp_path / "g", workers=1, progress=False, reuse=tmp_path / "b")
    assert info["reused"] == 3 and info["ran"] == 0
    again = _rows(tmp_path / "g" / "results.sqlite")
    assert again[("scratch", 0)]["reused_from"] == reused[("scratch", 0)]["reused_from"]
    assert again[("transfer-8", 0)]["reused_from"]["experiment"] == "tiny-b-quick"


def test_code_version_names_the_package_and_its_commit_or_none_outside_git(monkeypatch):
    import re

    import intertask
    from intertask import provenance

    v = provenance.code_version()
    assert v["intertask"] == intertask.__version__
    assert v["commit"] is None or re.fullmatch("[0-9a-f]{40}", v["commit"])
    assert (v["commit"] is None) == (v["dirty"] is None)

    def no_git(*args):
        raise OSError("git: not found")

    monkeypatch.setattr(provenance, "_git", no_git)
    assert provenance.code_version.__wrapped__() == {"intertask": intertask.__version__, "commit": None, "dirty": None}
