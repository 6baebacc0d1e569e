"""The diagnostics in ``benchmarks/diagnostics/`` still measure what they say.

Each diagnostic switches on a real hook of the package -- a see schedule
written into a built task's state, or :meth:`Keepaway.set_diagnostic` -- so
these tests check behaviour, never source text: a hook left off is the
model exactly, a hook on changes the run only where it says it acts, and
the scripts play the same worlds as ``evaluate``.
"""

import importlib.util
import sys
from pathlib import Path

import numpy as np
import pytest

from intertask.envs.keepaway import cycle
from intertask.envs.keepaway.decisions import EXTRA_DECISIONS
from intertask.envs.keepaway.env import Keepaway
from intertask.players.predict import CMD_DASH
from intertask.players.skills import DASH_PATHS

ROOT = Path(__file__).resolve().parents[1]


def _load(name):
    """The diagnostic script ``benchmarks/diagnostics/<name>.py`` as a module."""
    spec = importlib.util.spec_from_file_location(name, ROOT / "benchmarks" / "diagnostics" / f"{name}.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def _episodes(server=19, synch=False, n=12, seed=0, policy="hand", **diagnostic):
    task = Keepaway(3, 2, server=server, policy=policy, seed=seed, observation="noisy", synch_mode=synch)
    if diagnostic:
        task.set_diagnostic(**diagnostic)
    return task.run_episodes(n)[0][0]


# ---------------------------------------------------------------------------- back dash


def test_dash_commands_carry_the_skill_path_that_made_them():
    task = Keepaway(3, 2, server=19, policy="hand", seed=1, observation="noisy")
    S = task.state
    tags = set()
    for _ in range(600):
        cycle.run_cycles(task.params, task.config, S, 1)
        for i in range(5):
            if S.last_kind[0, i] == CMD_DASH:
                tags.add(float(S.last_v2[0, i]))
            else:
                assert S.last_kind[0, i] != CMD_DASH
    assert tags <= {0.0, *DASH_PATHS.values()}
    # the paths every run takes: the planned interception, interceptClose and moveToPos (GetOpen)
    assert {DASH_PATHS["intercept"], DASH_PATHS["close"], DASH_PATHS["getopen"]} <= tags


def test_back_dash_off_is_the_model_and_on_a_v9_server_changes_nothing():
    model = _episodes()
    assert np.array_equal(_episodes(back_dash=()), model)
    # the v9 server has the backward dash already: the diagnostic's rule is its own rule
    assert np.array_equal(_episodes(server=9, back_dash=tuple(DASH_PATHS)), _episodes(server=9))


def test_back_dash_on_server_19_changes_the_run():
    assert not np.array_equal(_episodes(back_dash=tuple(DASH_PATHS), n=20), _episodes(n=20))


def test_v9_rule_pushes_backwards_at_twice_the_stamina_on_server_19():
    from intertask.sim.rcss import SERVER_19, make_world
    from intertask.sim.rcss.physics import dash

    clamped, v9 = make_world(SERVER_19, 1, 1), make_world(SERVER_19, 1, 1)
    dash(SERVER_19, clamped, 0, 0, -50.0, 0.0)
    dash(SERVER_19, v9, 0, 0, -50.0, 0.0, True)
    assert clamped.acc[0, 0, 0] == 0.0 and clamped.stamina[0, 0] == SERVER_19.stamina_max  # power clamped to 0
    assert v9.acc[0, 0, 0] < 0.0 and v9.stamina[0, 0] == SERVER_19.stamina_max - 100.0


def test_set_diagnostic_refuses_what_it_does_not_know():
    task = Keepaway(3, 2, policy="hand")
    with pytest.raises(ValueError, match="back-dash skill path"):
        task.set_diagnostic(back_dash=("sprint",))
    with pytest.raises(ValueError, match="extra_ball_decision"):
        task.set_diagnostic(extra_ball_decision="twice")
    with pytest.raises(ValueError, match="built-in keeper policies"):
        Keepaway(3, 2, policy="external").set_diagnostic(extra_ball_decision="think-after")
    task.set_diagnostic(back_dash="close", extra_ball_decision="see-race")
    task.set_diagnostic()
    assert task.config.back_dash_paths == 0 and task.config.extra_ball_decision == 0


# ---------------------------------------------------------------------------- extra ball decision


@pytest.mark.parametrize("variant", sorted(EXTRA_DECISIONS))
def test_extra_ball_decision_acts_on_its_own_schedule_only(variant):
    # random keepers: every added decision draws an action, so one added decision shows in the run
    # (a deterministic policy asked twice on the same picture may well answer the same)
    own_synch = variant != "async-a"
    model = _episodes(synch=own_synch, n=15, policy="random")
    assert not np.array_equal(_episodes(synch=own_synch, n=15, policy="random", extra_ball_decision=variant), model)
    # on the other see schedule the case never arises: the run is the model's
    other = _episodes(synch=not own_synch, n=15, policy="random")
    assert np.array_equal(_episodes(synch=not own_synch, n=15, policy="random", extra_ball_decision=variant), other)


def test_decisions_per_cycle_plays_every_variant_on_its_schedule():
    mod = _load("decisions_per_cycle")
    assert set(mod.SCHEDULES) == set(EXTRA_DECISIONS)
    assert {v for v, s in mod.SCHEDULES.items() if s == "async"} == {"async-a"}


# ---------------------------------------------------------------------------- see phases and launches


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


def test_diagnostic_rows_play_the_worlds_of_evaluate():
    from intertask.envs.keepaway.evaluate import evaluate

    mod = _load("see_phase")
    durations, _ = mod.play("async", "hand", 19, 0, 0, [6], {"back_dash": ()})
    assert np.array_equal(durations, evaluate(3, 2, "hand", 6, 20.0, 19, seed=0, observation="noisy").durations)


def test_launch_timing_plays_the_models_launches_and_the_others():
    from intertask.players.perception import TAKER_LAUNCH_THINKS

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


@pytest.mark.parametrize("script, args", [("keeper_back_dash", ["--paths", "close,getopen"]), ("decisions_per_cycle", ["--variant", "async-a"])])
def test_diagnostic_scripts_run(script, args, monkeypatch, capsys):
    mod = _load(script)
    monkeypatch.setattr(sys, "argv", [script, *args, "--episodes", "2"])
    assert mod.main() == 0
    out = capsys.readouterr().out
    assert "DIAGNOSTIC" in out and "rcssserver 19" in out and out.count(" | hand ") == 3
