"""The diagnostics in ``benchmarks/diagnostics/`` still measure what they say.

``keeper_back_dash.py`` rewrites a scratch copy of the package by exact
string replacement; if the skill code it targets changes, the diagnostic
must fail loudly rather than measure something else.  This checks the patch
against the current source (without compiling the copy).  ``see_phase.py``
plays the model's own worlds with the players' see phases overridden; its
"model" row must be exactly the model's synchronous run, and
``launch_timing.py``'s default launches must be the model's own.
"""

import ast
import importlib.util
import shutil
from pathlib import Path

import numpy as np
import pytest

import intertask

ROOT = Path(__file__).resolve().parents[1]


def _load(name="keeper_back_dash"):
    """The diagnostic script ``benchmarks/diagnostics/<name>.py`` as a module."""
    spec = importlib.util.spec_from_file_location(name, ROOT / "benchmarks" / "diagnostics" / f"{name}.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


@pytest.fixture
def package_copy(tmp_path):
    """An unpatched copy of the installed package."""
    pkg = tmp_path / "intertask"
    shutil.copytree(Path(intertask.__file__).parent, pkg, ignore=shutil.ignore_patterns("__pycache__"))
    return pkg


@pytest.fixture
def scratch(package_copy):
    """The diagnostic module and an unpatched copy of the installed package."""
    return _load(), package_copy


def test_patch_applies_and_tags_every_path(scratch):
    mod, pkg = scratch
    mod.patch(pkg, (2.0,))
    skills = (pkg / "envs" / "keepaway" / "skills.py").read_text()
    core = (pkg / "envs" / "keepaway" / "core.py").read_text()
    physics = (pkg / "sim" / "physics.py").read_text()
    for text in (skills, core, physics):
        ast.parse(text)
    # each path's dashes leave the skills with the path's mark
    assert skills.count("return kind, val, 1.0") == 1  # intercept
    assert skills.count("dash1_pw, 2.0") == 3 and skills.count("bpw, 2.0") == 1  # close
    assert skills.count("return k_, v_, 3.0") == 2  # getopen
    assert skills.count("(4.0 if c_kind == CMD_DASH else 0.0)") == 2  # collide
    assert sorted(mod.TAGS.values()) == [1.0, 2.0, 3.0, 4.0]
    assert "S.cmd_v2[b, i] in (2.0,)" in core
    assert "def dash(p, w, b, i, power, direction, v9_rule=False):" in physics
    assert "if p.omni_dash and not v9_rule:" in physics
    # the installed package itself is untouched
    assert "v9_rule" not in (Path(intertask.__file__).parent / "sim" / "physics.py").read_text()


def test_patch_refuses_code_it_does_not_recognise(scratch):
    mod, pkg = scratch
    skills = pkg / "envs" / "keepaway" / "skills.py"
    skills.write_text(skills.read_text().replace("return CMD_DASH, bpw, 0.0", "return CMD_DASH, bpw + 0.0, 0.0"))
    with pytest.raises(SystemExit, match="bpw"):
        mod.patch(pkg, (2.0,))


def test_see_phase_model_row_is_the_models_own_synchronous_run():
    from intertask.envs.keepaway.evaluate import evaluate

    mod = _load("see_phase")
    durations, endings = mod.play("model", "hand", 19, 0, 0, [6])
    r = evaluate(3, 2, "hand", 6, 20.0, 19, seed=0, observation="noisy", synch_mode=True)
    assert np.array_equal(durations, r.durations)
    forced, _ = mod.play("1", "hand", 19, 0, 0, [6])
    assert not np.array_equal(forced, durations)  # putting every player in phase 1 changes the run
    per_player, _ = mod.play("11111", "hand", 19, 0, 0, [6])
    assert np.array_equal(per_player, forced)  # one digit per player, the same phases
    assert mod._per_player("34444") and not mod._per_player("3444") and not mod._per_player("35444")
    assert mod.reference_19()["hand"]["mean"] == 10.16  # read from fidelity.py, not copied


def test_launch_timing_plays_the_models_launches_and_the_others():
    from intertask.envs.keepaway.env import Keepaway
    from intertask.envs.keepaway.perception import TAKER_LAUNCH_THINKS

    mod = _load("launch_timing")
    see_phase = _load("see_phase")
    assert [mod.launch_schedule(k, 0) for k in range(3)] == ["22222", "44444", "33333"]
    model = {mod.launch_schedule(k, TAKER_LAUNCH_THINKS % 3) for k in range(3)}
    assert model == {"22244", "44433", "33322"}
    assert {mod.launch_schedule(k, 2) for k in range(3)} == {"22233", "44422", "33344"}
    seen = set()
    for world in range(12):
        task = Keepaway(3, 2, 20.0, 19, 4, "hand", n_worlds=1, seed=0, first_world=world, observation="noisy", synch_mode=True)
        schedule = "".join(str(int(x)) for x in task.state.see_phase[0])
        seen.add(schedule)
        if world < 2:  # forcing a world's own launch replays it exactly
            own, _ = see_phase.play("model", "hand", 19, 0, world, [4])
            forced, _ = see_phase.play(schedule, "hand", 19, 0, world, [4])
            assert np.array_equal(own, forced)
    assert seen <= model and len(seen) > 1
    rows = [{"finished": 10, "mean_hold_finished_s": 4.0, "ended_out_of_finished": 0.5}, {"finished": 30, "mean_hold_finished_s": 8.0, "ended_out_of_finished": 0.1}]
    assert mod.pooled(rows) == pytest.approx({"mean_hold_finished_s": 7.0, "ended_out_of_finished": 0.2})


@pytest.mark.parametrize("variant", ["think-after", "think-before", "see-race", "async-a"])
def test_decisions_per_cycle_patch_adds_one_unsent_ball_decision(package_copy, variant):
    mod = _load("decisions_per_cycle")
    pkg = package_copy
    mod.patch(pkg, variant)
    core = (pkg / "envs" / "keepaway" / "core.py").read_text()
    tree = ast.parse(core)
    think = next(n for n in tree.body if isinstance(n, ast.FunctionDef) and n.name == "_keeper_think")
    calls = [c for c in ast.walk(think) if isinstance(c, ast.Call) and getattr(c.func, "id", "") == "_keeper_with_ball"]
    sent = [c for c in calls if isinstance(c.args[-1], ast.Constant) and c.args[-1].value is True]
    unsent = [c for c in calls if isinstance(c.args[-1], ast.Constant) and c.args[-1].value is False]
    # see-race has a sent and an unsent decision on each of its two paths
    assert (len(sent), len(unsent)) == ((2, 2) if variant == "see-race" else (1, 1))
    assert mod.VARIANTS[variant][0] == ("async" if variant == "async-a" else "synch")
    assert "DIAGNOSTIC" not in (Path(intertask.__file__).parent / "envs" / "keepaway" / "core.py").read_text()


def test_decisions_per_cycle_patch_refuses_code_it_does_not_recognise(package_copy):
    mod = _load("decisions_per_cycle")
    core = package_copy / "envs" / "keepaway" / "core.py"
    core.write_text(core.read_text().replace("return _keeper_with_ball(p, cfg, S, b, k, True)", "return _keeper_with_ball(p, cfg, S, b, k, send=True)"))
    with pytest.raises(SystemExit, match="_keeper_think"):
        mod.patch(package_copy, "think-after")
