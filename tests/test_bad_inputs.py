"""Bad and hostile inputs: each is one line naming the problem, never a traceback, and nothing computed is lost.

The cases of issue 22 ("No traceback and nothing lost") and their siblings.  The
command-line cases drive ``intertask.cli.main`` in-process; only the signal
cases start a subprocess (bounded in time, and every process they start is
reaped).
"""

from __future__ import annotations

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

from intertask.cli import main
from intertask.envs.keepaway.env import Keepaway
from intertask.experiments.store import DB_NAME, LOCK_NAME, ResultsStore, StoreError, StoreLocked
from intertask.learners import CMACSarsa, NeuralSarsa, TaskSpec

ERROR_LINE = r"intertask( [a-z]+)*: error: "  # argparse names the sub-command: 'intertask keepaway eval: error: ...'

TINY_SPEC = """
name = "tiny"
[source]
keepers = 3
takers = 2
[target]
keepers = 4
takers = 3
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


def run_cli(argv, capsys):
    """(exit code, stdout, stderr) of ``intertask ARGV`` run in this process."""
    try:
        code = main([str(a) for a in argv])
    except SystemExit as exc:  # argparse's own errors
        code = exc.code
    out, err = capsys.readouterr()
    return code, out, err


def assert_one_error_line(code, err, expected):
    import re

    assert code not in (0, None), f"accepted: {err!r}"
    assert "Traceback" not in err, err
    last = err.strip().splitlines()[-1]
    assert re.match(ERROR_LINE, last), err
    assert re.search(expected, last), f"{expected!r} not in {last!r}"
    return last


# ---------------------------------------------------------------------- stores
def _good_store(d: Path) -> Path:
    with ResultsStore(d) as s:
        s.bind("h", "{}")
        s.add({"condition": "scratch", "trial": 0, "seed": 1, "spec_hash": "h", "source_hours": 0.0, "wall_s": 1.0})
    return d / DB_NAME


def _truncated(d):
    p = _good_store(d)
    p.write_bytes(p.read_bytes()[: p.stat().st_size // 2])


def _random_bytes(d):
    d.mkdir()
    (d / DB_NAME).write_bytes(np.random.default_rng(0).bytes(8192))


def _overwritten_page(d):
    p = _good_store(d)
    b = bytearray(p.read_bytes())
    b[100:4096] = np.random.default_rng(1).bytes(3996)  # the schema page, after the header
    p.write_bytes(bytes(b))


def _directory(d):
    (d / DB_NAME).mkdir(parents=True)


def _zero_bytes(d):
    d.mkdir()
    (d / DB_NAME).write_bytes(b"")


def _another_database(d):
    d.mkdir()
    db = sqlite3.connect(d / DB_NAME)
    db.execute("CREATE TABLE photos (name TEXT)")
    db.commit()
    db.close()


def _broken_json_row(d):
    p = _good_store(d)
    db = sqlite3.connect(p)
    db.execute("UPDATE trials SET row = '{\"condition\": \"scratch\", '")
    db.commit()
    db.close()


def _no_store(d):
    d.mkdir()


STORES = [
    ("truncated", _truncated, "malformed|damaged"),
    ("random bytes", _random_bytes, "not an SQLite database"),
    ("overwritten page", _overwritten_page, "malformed|damaged"),
    ("a directory", _directory, "is a directory, not an intertask results store"),
    ("0 bytes", _zero_bytes, r"empty \(0 bytes\)"),
    ("another SQLite database", _another_database, "not an intertask results store"),
    ("a row of broken JSON", _broken_json_row, "trial 0 of 'scratch' is not valid JSON"),
    ("no store", _no_store, "no results in"),
]


@pytest.mark.parametrize("setup,expected", [s[1:] for s in STORES], ids=[s[0] for s in STORES])
def test_report_on_a_bad_store_is_one_line_and_writes_nothing(tmp_path, capsys, setup, expected):
    d = tmp_path / "exp"
    setup(d)
    before = {p.name: (p.stat().st_size, p.stat().st_mtime_ns) for p in d.iterdir()}
    code, out, err = run_cli(["report", d], capsys)
    assert_one_error_line(code, err, expected)
    after = {p.name: (p.stat().st_size, p.stat().st_mtime_ns) for p in d.iterdir()}
    assert after == before, "report wrote into a store it refused"


@pytest.mark.parametrize("setup,expected", [s[1:] for s in STORES[:6]], ids=[s[0] for s in STORES[:6]])
def test_run_on_a_bad_store_is_one_line(tmp_path, capsys, setup, expected):
    spec = tmp_path / "tiny.toml"
    spec.write_text(TINY_SPEC)
    d = tmp_path / "exp"
    setup(d)
    code, out, err = run_cli(["run", spec, "--quick", "--out", d, "--workers", "1"], capsys)
    assert_one_error_line(code, err, expected)


def test_report_on_a_file_is_one_line(tmp_path, capsys):
    f = tmp_path / "notes.txt"
    f.write_text("hello")
    code, out, err = run_cli(["report", f], capsys)
    assert_one_error_line(code, err, "is a file, not an experiment directory")


def test_a_store_is_locked_while_open_and_names_its_holder(tmp_path):
    with ResultsStore(tmp_path / "exp"):
        with pytest.raises(StoreLocked, match=rf"in use by another intertask run \(pid {os.getpid()} on "):
            ResultsStore(tmp_path / "exp")
        ResultsStore(tmp_path / "exp", readonly=True).close()  # a report may read while a run writes
    ResultsStore(tmp_path / "exp").close()  # released on close
    assert (tmp_path / "exp" / LOCK_NAME).is_file()


def test_a_second_run_on_a_directory_in_use_is_refused(tmp_path, capsys):
    spec = tmp_path / "tiny.toml"
    spec.write_text(TINY_SPEC)
    d = tmp_path / "exp"
    # another process holds the directory (flock is per open file, so a child shows it as a second run would)
    holder = subprocess.Popen(
        [sys.executable, "-c", "import sys, time; from intertask.experiments.store import ResultsStore; s = ResultsStore(sys.argv[1]); print('held', flush=True); time.sleep(60)", str(d)],
        stdout=subprocess.PIPE, text=True,
    )
    try:
        assert holder.stdout.readline().strip() == "held"
        code, out, err = run_cli(["run", spec, "--quick", "--out", d, "--workers", "1"], capsys)
        assert_one_error_line(code, err, rf"in use by another intertask run \(pid {holder.pid} on ")
    finally:
        holder.kill()
        holder.wait(10)


def test_a_store_in_an_impossible_place_is_one_line(tmp_path):
    (tmp_path / "f").write_text("x")
    with pytest.raises(StoreError, match="cannot create the experiment directory"):
        ResultsStore(tmp_path / "f" / "exp")


# ---------------------------------------------------------------------- --json: no NaN or Infinity
def test_report_json_of_rows_without_trials_is_null_not_nan(tmp_path, capsys):
    from intertask.experiments.spec import load_spec

    p = tmp_path / "tiny.toml"
    p.write_text(TINY_SPEC)
    spec = load_spec(p, quick=True)
    with ResultsStore(tmp_path / "exp") as s:  # bound, no trial finished yet
        s.bind(spec.hash(), spec.to_json())
    code, out, err = run_cli(["report", tmp_path / "exp", "--json"], capsys)
    assert code == 0, err
    table = json.loads(out, parse_constant=lambda c: pytest.fail(f"{c} in --json output"))["table"]
    assert table and all(r["trials"] == 0 and r["target_hours_mean"] is None for r in table)


def test_eval_json_when_no_episode_finished_is_null_not_nan():
    from intertask.envs.keepaway.evaluate import ENDED_LIMIT, EvalResult

    r = EvalResult(3, 2, "hold", 20.0, 20.0, 9, 0, np.array([6000, 6000]), np.array([ENDED_LIMIT] * 2), 1.0, 12000, extra={"max_episode_s": 600.0})
    d = json.loads(json.dumps(r.to_dict(), allow_nan=False))
    assert d["mean_hold_finished_s"] is None and d["ended_out_of_finished"] is None
    assert "no episode ended by the rules" in r.summary()


# ---------------------------------------------------------------------- command-line values
def _learner_file(tmp_path, name="l", **task) -> Path:
    return CMACSarsa(Keepaway(3, 2, policy="external", **task), memory="dense", num_tilings=4).save(tmp_path / name)


def _hostile_learner(tmp_path, meta=None, arrays=None, name="h.npz") -> Path:
    src = _learner_file(tmp_path)
    with np.load(src) as f:
        a = {k: f[k] for k in f.files}
    m = json.loads(str(a["__metadata__"][()]))
    m = meta(m) if meta else m
    a["__metadata__"] = np.array(json.dumps(m))
    if arrays:
        arrays(a)
    np.savez(tmp_path / name, **a)
    return tmp_path / name


CLI_CASES = [
    # (id, argv builder (tmp_path -> argv), expected in the error line)
    ("--field 25x", lambda t: ["keepaway", "eval", "--field", "25x"], r"--field takes .*'25x'"),
    ("--field nan", lambda t: ["keepaway", "eval", "--field", "nan"], r"finite numbers .*'nan'"),
    ("--field inf", lambda t: ["keepaway", "eval", "--field", "inf"], r"finite numbers .*'inf'"),
    ("--field 20xinf", lambda t: ["keepaway", "eval", "--field", "20xinf"], r"finite numbers"),
    ("--field -20", lambda t: ["keepaway", "eval", "--field=-20"], r"finite numbers .* > 0"),
    ("--episodes 1e13", lambda t: ["keepaway", "eval", "--episodes", "10000000000000"], r"more than this command can play"),
    ("replay --name ../../x", lambda t: ["replay", "--out", t / "o", "--name", "../../x"], r"--name must be a file name stem"),
    ("replay --name ..", lambda t: ["replay", "--out", t / "o", "--name", ".."], r"--name must be a file name stem"),
    ("replay --name ''", lambda t: ["replay", "--out", t / "o", "--name", ""], r"--name must be a file name stem"),
    ("replay --out ''", lambda t: ["replay", "--out", ""], r"--out must name a directory"),
    ("replay --out FILE", lambda t: ["replay", "--out", _file(t)], r"is a file, not a directory"),
    ("replay --out under a file", lambda t: ["replay", "--out", _file(t) / "sub"], r"cannot write into --out"),
    ("replay: target is a directory", lambda t: ["replay", "--out", _dir_named(t, "replay.html").parent, "--html"], r"replay.html: it is a directory"),
    ("replay --learner random bytes", lambda t: ["replay", "--out", t / "o", "--learner", _bytes(t, os.urandom(2000))], r"not an \.npz archive"),
    ("replay --learner text file", lambda t: ["replay", "--out", t / "o", "--learner", _bytes(t, b"keepers,takers\n3,2\n")], r"not an \.npz archive"),
    ("replay --learner truncated", lambda t: ["replay", "--out", t / "o", "--learner", _truncated_learner(t)], r"truncated or damaged"),
    ("replay --learner metadata [1,2,3]", lambda t: ["replay", "--out", t / "o", "--learner", _hostile_learner(t, meta=lambda m: [1, 2, 3])], r"metadata are a list"),
    ("replay --learner metadata kind only", lambda t: ["replay", "--out", t / "o", "--learner", _hostile_learner(t, meta=lambda m: {"kind": m["kind"]})], r"metadata lack task"),
    ("replay --learner n_agents 1e9", lambda t: ["replay", "--out", t / "o", "--learner", _hostile_learner(t, meta=lambda m: {**m, "n_agents": 10**9})], r"metadata say 1000000000 weight set"),
    ("replay --learner NaN weights", lambda t: ["replay", "--out", t / "o", "--learner", _hostile_learner(t, arrays=lambda a: a["w"].__setitem__((0, 0), np.nan))], r"NaN or infinite weights"),
    ("replay --learner kind a list", lambda t: ["replay", "--out", t / "o", "--learner", _hostile_learner(t, meta=lambda m: {**m, "kind": ["cmac"]})], r"name no learner kind"),
    ("replay --learner for 3v2 --keepers 4", lambda t: ["replay", "--out", t / "o", "--learner", _learner_file(t), "--keepers", "4"], r"trained for 3v2"),
    ("replay --observation full --synch-mode", lambda t: ["replay", "--out", t / "o", "--observation", "full", "--synch-mode"], r"--synch-mode applies to the noisy observation only"),
]


def _file(t: Path) -> Path:
    (t / "a_file").write_text("x")
    return t / "a_file"


def _dir_named(t: Path, name: str) -> Path:
    (t / "o" / name).mkdir(parents=True)
    return t / "o" / name


def _bytes(t: Path, data: bytes) -> Path:
    (t / "bad.npz").write_bytes(data)
    return t / "bad.npz"


def _truncated_learner(t: Path) -> Path:
    data = _learner_file(t).read_bytes()
    return _bytes(t, data[: len(data) // 2])


@pytest.mark.parametrize("argv,expected", [c[1:] for c in CLI_CASES], ids=[c[0] for c in CLI_CASES])
def test_a_bad_command_line_is_one_line(tmp_path, capsys, argv, expected):
    args = argv(tmp_path)
    code, out, err = run_cli(args, capsys)
    last = assert_one_error_line(code, err, expected)
    assert "allow_pickle" not in last and "pickled data" not in last, "numpy's pickle message invites unsafe loading"
    assert not list(tmp_path.glob("**/replay.*")) or "is a directory" in last, "a refused replay wrote files"
    assert not (tmp_path.parent / "x.html").exists()


def test_replay_out_is_checked_before_recording(tmp_path, capsys, monkeypatch):
    import intertask.viz.replay as replay

    def no_recording(*a, **k):
        raise AssertionError("recorded before --out was checked")

    monkeypatch.setattr(replay, "record", no_recording)
    code, out, err = run_cli(["replay", "--out", _file(tmp_path)], capsys)
    assert_one_error_line(code, err, "is a file")


def test_eval_workers_are_capped_to_the_jobs(capsys):
    code, out, err = run_cli(["keepaway", "eval", "--episodes", "2", "--workers", "1000", "--json"], capsys)
    assert code == 0, err
    d = json.loads(out)
    assert d["episodes"] == 2 and d["workers"] == 1  # two episodes are one world: one process plays them


def test_a_learner_replayed_on_another_field_says_so(tmp_path, capsys):
    path = _learner_file(tmp_path, field=25.0)
    code, out, err = run_cli(["replay", "--learner", path, "--out", tmp_path / "o", "--field", "20", "--json"], capsys)
    assert code == 0, err
    assert "the learner was trained with field 25x25 m; replaying with --field 20x20 m" in err
    assert json.loads(out)["field"] == [20.0, 20.0]
    code, out, err = run_cli(["replay", "--learner", path, "--out", tmp_path / "o", "--json"], capsys)
    assert code == 0 and "note" not in err
    assert json.loads(out)["field"] == [25.0, 25.0], "the learner's own field, not the default 20 m"


# ---------------------------------------------------------------------- learner files (library)
SPEC = TaskSpec(name="t", variable_names=("a", "b"), tile_widths=(1.0, 1.0), max_values=(5.0, 5.0), n_actions=2, n_agents=2)


def test_a_failed_load_leaves_the_learner_untouched(tmp_path):
    path = NeuralSarsa(SPEC, n_hidden=3, seed=1).save(tmp_path / "nn.npz")
    with np.load(path) as f:
        a = {k: f[k] for k in f.files}
    a["b2"] = np.zeros((2, 9))  # the last array is the wrong one: W1, b1, W2 were overwritten before
    np.savez(tmp_path / "bad.npz", **a)
    L = NeuralSarsa(SPEC, n_hidden=3, seed=5)
    before = {k: getattr(L.kernel, k).copy() for k in L._weight_fields}
    with pytest.raises(ValueError, match=r"array 'b2' has shape \(2, 9\)"):
        L.load(tmp_path / "bad.npz")
    for k, v in before.items():
        np.testing.assert_array_equal(getattr(L.kernel, k), v)


def test_an_object_array_is_refused_not_unpickled(tmp_path):
    meta = NeuralSarsa(SPEC, n_hidden=3).metadata()
    np.savez(tmp_path / "obj.npz", __metadata__=np.array(json.dumps(meta)), W1=np.array([{"run": "code"}], dtype=object))
    with pytest.raises(ValueError, match="pickled .* refused"):
        NeuralSarsa.from_file(tmp_path / "obj.npz")


@pytest.mark.parametrize("cls,options,expected", [
    (CMACSarsa, {"memory_size": 100_000_000_000}, "GiB of memory"),
    (CMACSarsa, {"memory_size": float("inf")}, "memory_size must be an integer"),
    (CMACSarsa, {"num_tilings": float("nan")}, "num_tilings must be a positive integer"),
    (NeuralSarsa, {"n_hidden": 10**11}, "GiB of memory"),
    (NeuralSarsa, {"n_hidden": float("inf")}, "n_hidden must be a positive integer"),
])
def test_absurd_learner_options_are_refused_before_allocation(cls, options, expected):
    import tracemalloc

    tracemalloc.start()  # numpy reports its buffers to tracemalloc: a refused learner allocated nothing large
    try:
        with pytest.raises(ValueError, match=expected):
            cls(SPEC, **options)
        _, peak = tracemalloc.get_traced_memory()
    finally:
        tracemalloc.stop()
    assert peak < 50 * 2**20


def test_a_replay_archive_missing_an_array_is_one_line(tmp_path):
    from intertask.viz.replay import Replay, record

    path = record(3, 2, policy="hold", episodes=1, seed=0).save(tmp_path / "r.npz")
    with np.load(path) as f:
        a = {k: f[k] for k in f.files if k != "holder"}
    np.savez(tmp_path / "cut.npz", **a)
    with pytest.raises(ValueError, match="lacks the array.*holder"):
        Replay.load(tmp_path / "cut.npz")
    (tmp_path / "junk.npz").write_bytes(b"\x00" * 100)
    with pytest.raises(ValueError, match="not an .npz archive"):
        Replay.load(tmp_path / "junk.npz")


# ---------------------------------------------------------------------- Ctrl-C, SIGTERM, SIGKILL
def _children(pid: int) -> set[int]:
    out = set()
    for task in Path(f"/proc/{pid}/task").iterdir():
        out |= {int(c) for c in (task / "children").read_text().split()}
    return out


def _alive(pid: int) -> bool:
    try:
        return Path(f"/proc/{pid}/stat").read_text().split(")")[-1].split()[0] != "Z"
    except FileNotFoundError:
        return False


def _terminal_signals():
    """Ctrl-C as a terminal delivers it: a shell that starts a job in the background (``cmd &``) leaves SIGINT
    ignored for it, and its children inherit that; the command under test is a foreground one."""
    signal.signal(signal.SIGINT, signal.SIG_DFL)


def _start_eval_with_two_workers():
    proc = subprocess.Popen(
        [sys.executable, "-m", "intertask.cli", "keepaway", "eval", "--episodes", "1000000", "--workers", "2"],
        stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True, start_new_session=True, preexec_fn=_terminal_signals,
    )
    deadline = time.monotonic() + 60
    kids: set[int] = set()
    while time.monotonic() < deadline and len(kids) < 3:  # two workers and multiprocessing's resource tracker
        time.sleep(0.5)
        kids = _children(proc.pid) if proc.poll() is None else set()
    return proc, kids


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="reads /proc")
@pytest.mark.parametrize("how", ["ctrl-c", "sigterm", "sigkill"])
def test_stopping_eval_with_two_workers_stops_the_workers(how):
    proc, kids = _start_eval_with_two_workers()
    try:
        assert len(kids) >= 3, f"the workers did not start: {proc.stderr.read() if proc.poll() is not None else ''}"
        time.sleep(2.0)  # the workers are playing
        t0 = time.monotonic()
        if how == "ctrl-c":
            os.killpg(proc.pid, signal.SIGINT)  # a terminal sends it to the whole process group
        else:
            proc.send_signal(signal.SIGTERM if how == "sigterm" else signal.SIGKILL)
        proc.wait(20)
        assert time.monotonic() - t0 < 10, "the parent took too long to stop"
        if how == "ctrl-c":
            err = proc.stderr.read()
            assert proc.returncode == 130 and "intertask: interrupted" in err and "Traceback" not in err, err
        deadline = time.monotonic() + 10
        while time.monotonic() < deadline and any(_alive(k) for k in kids):
            time.sleep(0.2)
        assert not [k for k in kids if _alive(k)], "workers outlived their parent"
    finally:
        for k in kids:
            if _alive(k):
                os.kill(k, signal.SIGKILL)
        if proc.poll() is None:
            proc.kill()
            proc.wait(10)


# ---------------------------------------------------------------------- the harness: specs, run, train
def _spec_file(tmp_path, text=TINY_SPEC, name="tiny.toml") -> Path:
    (tmp_path / name).write_bytes(text.encode() if isinstance(text, str) else text)
    return tmp_path / name


def _spec_with(tmp_path, old, new):
    assert old in TINY_SPEC
    return _spec_file(tmp_path, TINY_SPEC.replace(old, new))


RUN_CASES = [
    ("controls differing only in case", lambda t: [_spec_file(t, TINY_SPEC + '[[control]]\nname = "Weights 1"\ninit = "constant"\nvalue = 1.0\n[[control]]\nname = "weights 1"\ninit = "constant"\nvalue = 1.0\n')], r"repeats the control name 'Weights 1'"),
    ("name ..", lambda t: [_spec_with(t, 'name = "tiny"', 'name = ".."')], r"spec field 'name'.*other than '\.' or '\.\.'"),
    ("name .", lambda t: [_spec_with(t, 'name = "tiny"', 'name = "."')], r"spec field 'name'"),
    ("--out ''", lambda t: [_spec_file(t), "--out", ""], r"--out must name a directory"),
    ("chunk_hours = inf", lambda t: [_spec_with(t, "chunk_hours = 0.01", "chunk_hours = inf")], r"chunk_hours.*finite"),
    ("a random control with high = inf", lambda t: [_spec_file(t, TINY_SPEC + '[[control]]\nname = "r"\ninit = "random"\nlow = 0.0\nhigh = inf\n')], r"control\[0\]\.high.*finite"),
    ("a control with value = nan", lambda t: [_spec_file(t, TINY_SPEC + '[[control]]\nname = "c"\ninit = "constant"\nvalue = nan\n')], r"control\[0\]\.value.*finite"),
    ("[quick] trials = true", lambda t: [_spec_with(t, "[quick]\ntrials = 1", "[quick]\ntrials = true")], r"quick\.trials.*got True"),
    ("duplicate thresholds", lambda t: [_spec_with(t, "thresholds = [3.5]", "thresholds = [3.5, 3.5]")], r"repeated values"),
    ("threshold inf", lambda t: [_spec_with(t, "thresholds = [3.5]", "thresholds = [inf]")], r"thresholds.*finite"),
    ("threshold 1e9", lambda t: [_spec_with(t, "thresholds = [3.5]", "thresholds = [1e9]")], r"can never be reached"),
    ("memory_size = 100000000000", lambda t: [_spec_with(t, 'memory = "dense"', 'memory = "hashed"\nmemory_size = 100000000000')], r"GiB of memory"),
    ("a directory as the spec", lambda t: [t], r"is a directory, not a TOML file"),
    ("a binary spec", lambda t: [_spec_file(t, b"\x89PNG\r\n\x1a\n\x00\xff\xfe", "bin.toml")], r"bin\.toml is not a UTF-8 text file"),
    ("a UTF-16 spec", lambda t: [_spec_file(t, TINY_SPEC.encode("utf-16"), "u16.toml")], r"u16\.toml is not a UTF-8 text file"),
    ("--address without --backend ray", lambda t: [_spec_file(t), "--address", "ray://example:10001"], r"--address .* needs --backend ray"),
    ("--reuse of a directory without results", lambda t: [_spec_file(t), "--reuse", t / "nowhere"], r"--reuse .*nowhere: no results there"),
    ("--reuse of the directory itself", lambda t: [_spec_file(t), "--out", t / "exp", "--reuse", t / "exp"], r"--reuse .* is the experiment directory itself"),
]


@pytest.mark.parametrize("argv,expected", [c[1:] for c in RUN_CASES], ids=[c[0] for c in RUN_CASES])
def test_a_bad_run_is_one_line_before_any_work(tmp_path, capsys, monkeypatch, argv, expected):
    monkeypatch.chdir(tmp_path)  # a spec that escaped --out would write here
    args = argv(tmp_path)
    out_args = [] if "--out" in args else ["--out", tmp_path / "exp"]
    code, out, err = run_cli(["run", *args, "--quick", "--workers", "1", *out_args], capsys)
    assert_one_error_line(code, err, expected)
    assert not (tmp_path / "exp" / DB_NAME).exists(), "a refused spec left a store bound to it"
    assert not (tmp_path / "report.md").exists() and not (tmp_path / "runs").exists()


def test_backend_ray_without_ray_says_how_to_install_it_and_binds_nothing(tmp_path, capsys, monkeypatch):
    monkeypatch.setitem(sys.modules, "ray", None)  # 'import ray' raises ImportError, as where it is not installed
    code, out, err = run_cli(["run", _spec_file(tmp_path), "--quick", "--out", tmp_path / "exp", "--backend", "ray"], capsys)
    assert_one_error_line(code, err, r"pip install 'intertask\[ray\]'")
    assert not (tmp_path / "exp" / DB_NAME).exists()


TRAIN_CASES = [
    ("--out an existing file", lambda t: ["--out", _file(t)], r"is a file, not a directory"),
    ("--out under a file", lambda t: ["--out", _file(t) / "sub"], r"cannot write into --out"),
    ("--out ''", lambda t: ["--out", ""], r"--out must name a directory"),
    ("--out with learner.npz a directory", lambda t: ["--out", _dir_named(t, "learner.npz").parent], r"learner\.npz: it is a directory"),
]


@pytest.mark.parametrize("argv,expected", [c[1:] for c in TRAIN_CASES], ids=[c[0] for c in TRAIN_CASES])
def test_train_out_is_checked_before_training(tmp_path, capsys, monkeypatch, argv, expected):
    import intertask.envs.keepaway.training as training

    def no_training(*a, **k):
        raise AssertionError("trained before --out was checked")

    monkeypatch.setattr(training, "train_keepaway", no_training)
    code, out, err = run_cli(["train", "keepaway", "--hours", "0.01", *argv(tmp_path)], capsys)
    assert_one_error_line(code, err, expected)


def test_train_too_short_for_one_episode_is_one_line(tmp_path, capsys):
    code, out, err = run_cli(["train", "keepaway", "--hours", "1e-6", "--out", tmp_path / "o"], capsys)
    assert_one_error_line(code, err, r"--hours 1e-06 is too short: no episode finished")
    assert not (tmp_path / "o" / "learner.npz").exists()


def _start_run_with_two_workers(tmp_path):
    # trials long enough to be interrupted: 4 of them, each several seconds even with the compiled code cached
    # (at 0.5 h, all 4 could finish within the test's 2 s wait on an idle machine)
    spec = _spec_with(tmp_path, "max_target_hours = 0.04", "max_target_hours = 3.0")
    spec.write_text(spec.read_text().replace("trials = 1\n", "trials = 2\n").replace("thresholds = [3.5]", "thresholds = [500.0]"))
    proc = subprocess.Popen(
        [sys.executable, "-m", "intertask.cli", "run", str(spec), "--quick", "--out", str(tmp_path / "exp"), "--workers", "2"],
        stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True, start_new_session=True, preexec_fn=_terminal_signals,
    )
    deadline = time.monotonic() + 60
    kids: set[int] = set()
    while time.monotonic() < deadline and len(kids) < 3:
        time.sleep(0.5)
        kids = _children(proc.pid) if proc.poll() is None else set()
    return proc, kids


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="reads /proc")
def test_ctrl_c_stops_a_run_with_two_workers_and_keeps_the_finished_trials(tmp_path):
    proc, kids = _start_run_with_two_workers(tmp_path)
    try:
        assert len(kids) >= 3, f"the workers did not start: {proc.stderr.read() if proc.poll() is not None else ''}"
        time.sleep(2.0)
        os.killpg(proc.pid, signal.SIGINT)
        proc.wait(20)
        err = proc.stderr.read()
        assert proc.returncode == 130 and "intertask: interrupted" in err and "Traceback" not in err, err
        deadline = time.monotonic() + 10
        while time.monotonic() < deadline and any(_alive(k) for k in kids):
            time.sleep(0.2)
        assert not [k for k in kids if _alive(k)], "workers outlived the interrupted run"
        with ResultsStore(tmp_path / "exp") as store:  # the lock was released; finished trials (if any) are kept
            assert len(store.done()) < 4
    finally:
        for k in kids:
            if _alive(k):
                os.kill(k, signal.SIGKILL)
        if proc.poll() is None:
            proc.kill()
            proc.wait(10)
