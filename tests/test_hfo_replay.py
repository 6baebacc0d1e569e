"""HFO replays (seed 004): recording, the game log, PNG, GIF, HTML and the `intertask hfo replay` command."""

from __future__ import annotations

import json
import re

import numpy as np
import pytest

from intertask.envs.hfo import core
from intertask.envs.hfo.env import HalfFieldOffense
from intertask.viz.hfo import HFOReplay, record_hfo, write_hfo_gif, write_hfo_html, write_hfo_png, write_hfo_rcg
from intertask.viz.rcg import MAX_PLAYER, read_rcg

STRIKER_SLOT = 10  # the left team's number 11 (HFO's offense)


@pytest.fixture(scope="module")
def rep():
    return record_hfo("hand", phase=6, goalie="agent2d", observation="partial", episodes=3, seed=2)


def test_the_recording_is_the_episodes_the_compiled_loop_plays(rep):
    task = HalfFieldOffense(phase=6, goalie="agent2d", n_worlds=1, seed=2, observation="partial")
    status = np.zeros(3, dtype=np.int64)
    cycles = np.zeros(3, dtype=np.int64)
    core.run_episodes(task.params, task.cfg, task.state, task.view, core.STRIKER_HAND, 3, task._par, status, cycles)
    assert np.array_equal(rep.status, status) and np.array_equal(rep.durations, cycles)
    assert rep.n_frames == int(cycles.sum()) + 3  # each episode's start, then one frame a cycle
    assert (rep.kind[np.searchsorted(rep.episode, np.arange(3))] == -1).all()
    assert set(np.unique(rep.view_angle)) <= {60.0, 120.0, 180.0} and (rep.ball_seen == 0).any()
    for e, end in enumerate(rep.ended):
        last = np.flatnonzero(rep.episode == e)[-1]
        if end == "goal":
            assert rep.ball[last, 0] > 52.5 and abs(rep.ball[last, 1]) < 7.01


def test_the_game_log_reads_back(rep, tmp_path):
    log = read_rcg(write_hfo_rcg(rep, tmp_path / "s.rcg"))
    assert np.array_equal(log["time"], rep.time)
    striker = log["players"][:, STRIKER_SLOT]
    goalie = log["players"][:, MAX_PLAYER]  # the right team's number 1
    assert np.allclose(striker[:, :2], rep.pos[:, 0], atol=6e-5) and np.allclose(goalie[:, :2], rep.pos[:, 1], atol=6e-5)
    assert np.allclose(striker[:, 5], rep.neck, atol=6e-4) and np.allclose(log["ball"][:, :2], rep.ball[:, :2], atol=6e-5)
    assert np.allclose(striker[:, 4], rep.body[:, 0], atol=6e-4) and np.allclose(goalie[:, 4], rep.body[:, 1], atol=6e-4)
    assert not np.isnan(log["players"][:, :, 0]).any()  # all 22 slots on every line, the unused ones parked
    assert (goalie[:, 6].astype(int) & 0x8).all()  # the goalie's state bit
    shows = [ln for ln in (tmp_path / "s.rcg").read_text().splitlines() if ln.startswith("(show ")]
    widths = [float(re.search(r"\(\(l 11\) .*? \(v h (\S+)\)", ln).group(1)) for ln in shows]
    assert np.allclose(widths, rep.view_angle)
    kicks = rep.kind == core.KICK
    assert ((striker[kicks, 6].astype(int) & 0x6) != 0).all() and np.array_equal(striker[kicks, 6].astype(int) & 0x2 > 0, rep.kick_ok[kicks] == 1)
    assert len(log["messages"]) == rep.n_episodes and rep.ended[0] in log["messages"][0][1]


def test_save_load_and_the_pictures(rep, tmp_path):
    from PIL import Image

    back = HFOReplay.load(rep.save(tmp_path / "r.npz"))
    assert back.title() == rep.title() and np.array_equal(back.pos, rep.pos) and back.capacity is None
    assert write_hfo_png(rep, tmp_path / "r.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    with Image.open(write_hfo_gif(rep, tmp_path / "r.gif", every=9, pixels=160)) as im:
        assert im.n_frames == len(range(0, rep.n_frames, 9))
    page = write_hfo_html(rep, tmp_path / "r.html").read_text()
    data = json.loads(re.search(r"const R = (\{.*?\});\n", page).group(1))
    assert len(data["ball"]) == rep.n_frames and data["ended"] == rep.ended and data["partial"]
    with pytest.raises(ValueError, match=f"frame must be in 0..{rep.n_frames - 1}"):
        write_hfo_png(rep, tmp_path / "x.png", frame=rep.n_frames)
    np.savez(tmp_path / "other.npz", a=np.zeros(3))
    with pytest.raises(ValueError, match="other.npz"):
        HFOReplay.load(tmp_path / "other.npz")


def test_a_saved_learner_replays_and_a_wrong_one_is_refused(tmp_path):
    from intertask.learners.pddpg import PDDPG, PDDPGConfig

    small = PDDPGConfig(hidden=(16, 8), replay_capacity=100, learning_starts=50, batch_size=8)
    path = PDDPG(59, seed=1, config=small).save(tmp_path / "striker.npz")
    r = record_hfo(str(path), phase=1, episodes=1, seed=0, observation="partial")
    assert r.striker == "striker.npz" and r.n_frames == r.durations[0] + 1
    hand = record_hfo("hand", phase=1, episodes=1, seed=0, observation="partial")
    assert np.array_equal(hand.ball[0], r.ball[0]) and not np.array_equal(hand.ball[: r.n_frames], r.ball[: hand.n_frames])
    with pytest.raises(ValueError, match="59 features; this task has 68"):
        record_hfo(str(path), phase=1, goalie="stationary")


def test_replay_command_writes_what_it_is_asked_and_refuses_a_file_as_out(tmp_path, capsys):
    from intertask.cli import main

    out = tmp_path / "rp"
    assert main(["hfo", "replay", "--phase", "1", "--out", str(out), "--rcg", "--html"]) == 0
    assert sorted(p.name for p in out.iterdir()) == ["striker.html", "striker.npz", "striker.rcg"]
    capsys.readouterr()
    blocker = tmp_path / "file"
    blocker.write_text("x")
    assert main(["hfo", "replay", "--out", str(blocker)]) != 0
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "is not a directory" in err[0]


def test_a_title_with_placeholders_stays_as_written(tmp_path):
    from intertask.viz.html import canvas_player_page

    page = canvas_player_page("run @@HANDLE@@ @@DATA@@ <b>", {"a": "</script>"}, "const n = 1; function draw(i) {}",
                              width=10, height=10, max_width=20, ground="#000", frame_ms=100, handle="h", colors={})
    assert "<title>run @@HANDLE@@ @@DATA@@ &lt;b&gt;</title>" in page
    assert page.count("</script>") == 1 and json.loads(re.search(r"const R = (\{.*?\});\n", page).group(1)) == {"a": "</script>"}
