"""Replays: recording any policy, RoboCup game logs, GIF / PNG / HTML files and the replay command."""

import json
import re

import numpy as np
import pytest

from intertask.envs.keepaway.env import Keepaway
from intertask.envs.keepaway.policies import hand_coded_action
from intertask.learners import CMACSarsa
from intertask.rng import world_seeds
from intertask.viz import Replay, load_learner, read_rcg, record, write_gif, write_html, write_png, write_rcg
from intertask.viz.cli import main as replay_main


@pytest.fixture(scope="module")
def hand_replay():
    return record(3, 2, policy="hand", episodes=2, seed=7)


@pytest.mark.parametrize("policy", ["hold", "random", "hand"])
def test_recorded_episodes_are_the_native_ones(policy):
    rep = record(3, 2, policy=policy, episodes=3, seed=9)
    native, ended = Keepaway(3, 2, policy=policy, seed=9).run_episodes(3)
    assert rep.durations.tolist() == native[0].tolist()
    assert rep.endings.tolist() == ended[0].tolist()
    assert rep.episode_frames.tolist() == rep.durations.tolist(), "one frame per cycle of every episode"


def test_frames_describe_every_cycle(hand_replay):
    rep = hand_replay
    T, P = rep.n_frames, rep.n_players
    assert rep.pos.shape == (T, P, 2) and rep.body.shape == (T, P) and rep.ball.shape == (T, 2)
    assert np.all(np.diff(rep.cycle) == 1), "frames are consecutive cycles (episodes follow each other in the world)"
    starts = rep.episode_start_frame
    assert starts.tolist() == [0, rep.durations[0]]
    for s in starts:  # an episode starts with the field reset: the ball 4 m in from the first corner, at rest
        assert np.allclose(rep.ball[s], [-6.0, -6.0]) and np.allclose(rep.ball_vel[s], 0.0)
    d = np.hypot(*(rep.pos[:, :3] - rep.ball[:, None]).transpose(2, 0, 1))
    held = rep.holder >= 0
    assert np.all(d[np.arange(T)[held], rep.holder[held]] < rep.kickable)
    assert np.all(d[~held].min(axis=1) >= rep.kickable)
    assert held.mean() > 0.3
    dec = rep.decider >= 0
    assert dec.sum() > 20 and np.all(rep.action[dec] >= 0) and np.all(rep.action[~dec] == -1)


def test_full_observation_deciders_hold_the_ball():
    rep = record(4, 3, policy="hand", episodes=1, seed=2, field=25, observation="full", max_episode_s=30)
    dec = np.flatnonzero(rep.decider >= 0)
    d = np.hypot(*(rep.pos[dec, rep.decider[dec]] - rep.ball[dec]).T)
    assert np.all(d < rep.kickable), "with the true state, a keeper decides only when it can kick the ball"


def test_a_saved_learner_replays_with_its_own_random_stream(tmp_path):
    task = Keepaway(3, 2, policy="external")
    learner = CMACSarsa(task, memory="dense", num_tilings=4)
    path = learner.save(tmp_path / "learner")
    loaded = load_learner(path)
    rep = record(3, 2, policy=loaded, episodes=2, seed=5)
    assert rep.policy == "cmac learner"
    # the same greedy decisions, fed through the native interface with the learner's stream of seed 5
    rng = world_seeds(5, 1, first_world=1 << 40)
    t = Keepaway(3, 2, policy="external", seed=5)
    ev, durations = t.next_event(), []
    while len(durations) < 2:
        if hasattr(ev, "keeper"):
            ev = t.next_event(action=loaded.greedy_action(ev.keeper, ev.state, rng, 0))
        else:
            durations.append(ev.duration)
            ev = t.next_event()
    assert rep.durations.tolist() == durations
    with pytest.raises(ValueError, match="keepaway-3v2"):
        record(4, 3, policy=loaded, seed=0)


def test_missing_or_broken_learner_files(tmp_path):
    with pytest.raises(FileNotFoundError, match="learner file .*nope.npz does not exist"):
        load_learner(tmp_path / "nope.npz")
    bad = tmp_path / "bad.npz"
    bad.write_text("not a zip")
    with pytest.raises(ValueError, match="bad.npz is not an intertask learner file"):
        load_learner(bad)


def test_policy_functions_and_bad_policies():
    rep = record(3, 2, policy=lambda k, s: int(hand_coded_action(s, 3, 2)), episodes=1, seed=9)
    assert rep.durations.tolist() == record(3, 2, policy="hand", episodes=1, seed=9).durations.tolist()
    with pytest.raises(ValueError, match="unknown keeper policy"):
        record(policy="greedy")
    with pytest.raises(ValueError, match="actions are integers 0..2"):
        record(policy=lambda k, s: 3)
    with pytest.raises(TypeError, match="policy must be"):
        record(policy=42)
    with pytest.raises(ValueError, match="positive integer"):
        record(episodes=0)


def test_npz_round_trip(hand_replay, tmp_path):
    path = hand_replay.save(tmp_path / "r.npz")
    back = Replay.load(path)
    assert back.describe() == hand_replay.describe()
    assert np.array_equal(back.pos, hand_replay.pos) and np.array_equal(back.holder, hand_replay.holder)
    with pytest.raises(FileNotFoundError, match="does not exist"):
        Replay.load(tmp_path / "missing.npz")


# a show line as the v4 parsers of rcssmonitor / librcsc read it
_PLAYER_V4 = (
    r"\(\((?P<side>[lr]) (?P<unum>\d+)\) (?P<type>\d+) (?P<state>0x[0-9a-f]+|0) (?:-?\d+(?:\.\d+)? ){6}"
    r"\(v h \d+(?:\.\d+)?\) \(s (?:-?\d+(?:\.\d+)? ){2}-?\d+(?:\.\d+)?\) \(c(?: \d+){11}\)\)"
)


def test_rcg_is_a_version_4_text_log(hand_replay, tmp_path):
    rep = hand_replay
    path = write_rcg(rep, tmp_path / "game.rcg")
    lines = path.read_text().splitlines()
    assert lines[0] == "ULG4"
    assert lines[1].startswith("(server_param ") and "(keepaway 1)" in lines[1] and "(keepaway_length 20)" in lines[1]
    assert "(playmode 0 play_on)" in lines and "(team 0 keepers takers 0 0)" in lines
    shows = [ln for ln in lines if ln.startswith("(show ")]
    assert len(shows) == rep.n_frames
    for ln in shows[:: max(1, len(shows) // 25)]:
        m = re.fullmatch(r"\(show (\d+) \(\(b\)(?: -?\d+(?:\.\d+)?){4}\) (.*)\)", ln)
        assert m, ln[:120]
        players = list(re.finditer(_PLAYER_V4, m.group(2)))
        assert len(players) == 22, "all 22 player slots, as the server writes them"
        assert [(p["side"], int(p["unum"])) for p in players] == [("l", u) for u in range(1, 12)] + [("r", u) for u in range(1, 12)]
        active = [int(p["state"], 16) for p in players]
        assert all(a & 0x1 for a in active[:3] + active[11:13]) and not any(active[3:11] + active[13:])
    # read back: positions to the server's 0.0001 m, cycles, episode messages
    g = read_rcg(path)
    assert g["time"].tolist() == rep.cycle.tolist()
    assert np.allclose(g["ball"][:, :2], rep.ball, atol=6e-5)
    assert np.allclose(g["players"][:, :3, :2], rep.pos[:, :3], atol=6e-5)
    assert np.allclose(g["players"][:, 11:13, :2], rep.pos[:, 3:], atol=6e-5)
    assert np.allclose(g["players"][:, :3, 4], rep.body[:, :3], atol=6e-4)
    assert [t for t, _ in g["messages"]] == rep.cycle[rep.episode_start_frame].tolist()
    kicks = np.array([int(p.group(0).split("(c ")[1].split()[0]) for p in re.finditer(_PLAYER_V4, shows[-1])])
    assert kicks[:3].sum() == (rep.last_kind[:, :3] == 3).sum() > 0, "cumulative kick counts"


def test_read_rcg_rejects_other_files(tmp_path):
    p = tmp_path / "x.rcg"
    p.write_text("ULG3\n")
    with pytest.raises(ValueError, match="ULG4 or ULG5"):
        read_rcg(p)
    with pytest.raises(FileNotFoundError):
        read_rcg(tmp_path / "none.rcg")


def test_gif_and_png(tmp_path):
    PIL = pytest.importorskip("PIL.Image")
    rep = record(3, 2, policy="hold", episodes=1, seed=1)
    gif = write_gif(rep, tmp_path / "r.gif", every=3, pixels=200)
    with PIL.open(gif) as im:
        assert im.format == "GIF" and im.n_frames == len(range(0, rep.n_frames, 3))
        im.seek(0)
        first = np.asarray(im.convert("RGB"))
        im.seek(im.n_frames - 1)
        assert not np.array_equal(first, np.asarray(im.convert("RGB"))), "the players move"
    png = write_png(rep, tmp_path / "r.png", pixels=300)
    with PIL.open(png) as im:
        assert im.format == "PNG" and im.size[0] == 300
    with pytest.raises(ValueError, match="every"):
        write_gif(rep, tmp_path / "x.gif", every=0)


def test_html_is_self_contained(hand_replay, tmp_path):
    path = write_html(hand_replay, tmp_path / "r.html", title="<b>3v2</b>")
    page = path.read_text()
    assert "&lt;b&gt;3v2&lt;/b&gt;" in page and "<b>3v2</b>" not in page
    assert not re.search(r"https?:|wss?:|ftp:", page), "no network references"
    for ref in ("<link", " src=", "href=", "@import", "url(", "fetch(", "XMLHttpRequest", "import("):
        assert ref not in page, ref
    data = json.loads(re.search(r'<script id="replay-data" type="application/json">(.*?)</script>', page, re.S).group(1))
    assert data == json.loads(json.dumps(hand_replay.to_json_dict()))
    assert len(data["pos"]) == hand_replay.n_frames * 5 * 2 and data["episodes"][1]["start"] == hand_replay.durations[0]


def test_replay_command_writes_the_files(tmp_path, capsys):
    out = tmp_path / "out"
    assert replay_main(["replay", "--keepers", "3", "--takers", "2", "--policy", "hold", "--episodes", "2", "--seed", "4", "--out", str(out), "--html", "--rcg", "--npz", "--json"]) == 0
    summary = json.loads(capsys.readouterr().out)
    assert summary["episodes"] == 2 and len(summary["files"]) == 3
    assert (out / "replay.html").is_file() and (out / "replay.rcg").is_file()
    native, _ = Keepaway(3, 2, policy="hold", seed=4).run_episodes(2)
    assert Replay.load(out / "replay.npz").durations.tolist() == native[0].tolist()
    assert replay_main(["replay", "--out", str(tmp_path / "d"), "--seed", "1"]) == 0  # default: hand keepers, html + rcg
    assert sorted(p.name for p in (tmp_path / "d").iterdir()) == ["replay.html", "replay.rcg"]


def test_replay_command_errors_are_one_line(tmp_path, capsys):
    missing = tmp_path / "no_such_learner.npz"
    assert replay_main(["replay", "--learner", str(missing), "--out", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err
    assert err == f"intertask: error: learner file {missing} does not exist\n"
    path = CMACSarsa(Keepaway(3, 2, policy="external"), memory="dense", num_tilings=4).save(tmp_path / "l")
    assert replay_main(["replay", "--learner", str(path), "--keepers", "4", "--out", str(tmp_path / "o")]) == 2
    assert "trained for 3v2" in capsys.readouterr().err
    with pytest.raises(SystemExit):
        replay_main(["replay", "--policy", "hand", "--learner", str(path), "--out", "x"])
    capsys.readouterr()
    assert replay_main(["replay", "--learner", str(path), "--out", str(tmp_path / "o"), "--episodes", "1"]) == 0
    assert "cmac learner (l.npz) keepers" in capsys.readouterr().out
