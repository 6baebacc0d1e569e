"""Replays of MSL skill episodes: the frames are the world's cycles, and the three formats carry them."""

from __future__ import annotations

import json
import re

import numpy as np
import pytest

from intertask.viz.msl import record_skill, write_skill_gif, write_skill_html, write_skill_png


def test_frames_are_the_cycles_of_the_eval_episodes():
    from intertask.envs.msl.cli import play
    from intertask.envs.msl.receive import ReceiveTask

    for skill in ("rotate", "dribble", "receive"):
        rep = record_skill(skill, "hand", episodes=2, seed=3)
        episodes, _ = play(skill, "hand", 2, 3)
        assert rep.outcomes == [e.outcome for e in episodes]  # the same test episodes as `intertask msl eval`
        warmup = ReceiveTask().params.receive_warmup_cycles if skill == "receive" else 0
        assert [int((rep.episode == k).sum()) for k in range(2)] == [len(e) + warmup for e in episodes]
        assert rep.robot.shape == (rep.n_frames, 6) and rep.ball.shape == (rep.n_frames, 4)
        again = record_skill(skill, "hand", episodes=2, seed=3)
        assert np.array_equal(again.robot, rep.robot) and np.array_equal(again.ball, rep.ball)
    dribble = record_skill("dribble", "hand", 1, seed=0)
    assert dribble.engaged.all() and not np.isnan(dribble.target).any()  # the stand-in keeps the ball; a target direction
    receive = record_skill("receive", "hand", 1, seed=0)
    assert np.isnan(receive.target).all() and receive.engaged[-1] == 1 and receive.engaged[0] == 0


def test_the_three_formats_hold_every_frame(tmp_path):
    from PIL import Image

    rep = record_skill("rotate", "hand", episodes=1, seed=0)
    png = write_skill_png(rep, tmp_path / "r.png")
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    gif = write_skill_gif(rep, tmp_path / "r.gif", every=7, pixels=200)
    with Image.open(gif) as im:
        assert im.n_frames == len(range(0, rep.n_frames, 7))
    page = write_skill_html(rep, tmp_path / "r.html").read_text()
    data = json.loads(re.search(r"const R = (\{.*?\});\n", page).group(1))
    assert len(data["robot"]) == rep.n_frames == 70 and data["outcomes"] == ["time limit"]
    assert data["robot"][-1][2] == pytest.approx(rep.robot[-1, 2], abs=1e-3)
    with pytest.raises(ValueError, match="frame must be in 0..69"):
        write_skill_png(rep, tmp_path / "x.png", frame=70)


def test_a_learned_network_replays_and_another_skills_is_refused(tmp_path):
    from intertask.envs.msl.rotate import RotateTask
    from intertask.learners.nfq import NFQ

    task = RotateTask(seed=0)
    learner = NFQ.build(task, seed=1, inner_loops=1, epochs=3)
    learner.iterate(task.gather)
    path = learner.save(tmp_path / "rotate.npz")
    rep = record_skill("rotate", str(path), episodes=1, seed=0)
    assert rep.n_frames == 70 and rep.controller == "rotate.npz"
    hand = record_skill("rotate", "hand", episodes=1, seed=0)
    assert np.array_equal(hand.robot[0], rep.robot[0])  # the same start ...
    assert not np.array_equal(hand.robot, rep.robot)  # ... played by the network, not by the stand-in
    assert np.array_equal(record_skill("rotate", str(path), episodes=1, seed=0).robot, rep.robot)
    with pytest.raises(ValueError, match="network of the 'rotate' skill, not 'dribble'"):
        record_skill("dribble", str(path))
    with pytest.raises(ValueError, match="episodes must be a whole number >= 1"):
        record_skill("rotate", "hand", episodes=0)


def test_replay_cli_writes_what_it_is_asked_and_refuses_a_file_as_out(tmp_path, capsys):
    from intertask.cli import main

    assert main(["msl", "replay", "--skill", "dribble", "--out", str(tmp_path / "rp"), "--png", "--html"]) == 0
    assert sorted(p.name for p in (tmp_path / "rp").iterdir()) == ["dribble.html", "dribble.png"]
    capsys.readouterr()
    blocker = tmp_path / "file"
    blocker.write_text("x")
    assert main(["msl", "replay", "--skill", "rotate", "--out", str(blocker)]) != 0
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "exists and is not a directory" in err[0] and blocker.read_text() == "x"


def test_train_msl_is_msl_train(tmp_path, capsys):
    import csv

    from intertask.cli import main

    common = ["--skill", "rotate", "--iterations", "1", "--inner-loops", "1", "--epochs", "3", "--seed", "2", "--json"]
    assert main(["train", "msl", *common, "--out", str(tmp_path / "a")]) == 0
    assert main(["msl", "train", *common, "--out", str(tmp_path / "b")]) == 0
    rows = [list(csv.reader(open(tmp_path / d / "iterations.csv"))) for d in ("a", "b")]
    assert rows[0] == rows[1] and len(rows[0]) == 2
