"""Replays of Half Field Offense episodes (seed 004): a game log (.rcg), a PNG, a GIF and an HTML player.

::

    from intertask.viz.hfo import record_hfo, write_hfo_rcg, write_hfo_html
    rep = record_hfo("hand", phase=6, goalie="agent2d", observation="partial", episodes=2, seed=0)
    write_hfo_html(rep, "striker.html")      # or a P-DDPG learner file from `intertask hfo curriculum`

A frame is the field at the start of an episode or after one cycle: the ball,
the striker (player 0, the left team's number 11 in the game log, as HFO's
offense) and the goalie when there is one (the right team's number 1), with
positions, velocities, body directions and stamina; the striker's neck and
view width, whether it saw the ball in that cycle (always, on the full state)
and the action it took.  An episode's last frame is the field as the
referee ended it (the ball in the goal, at the goalie, out, or the time up).

What is drawn: HFO's half field with the goal and the penalty box, the
striker (blue) and the goalie (red) as discs with a line along the body, the
ball (white; grey while the striker has not seen it) with its recent path,
and on the partial observation the striker's view cone (body + neck, half the
view width each side).  The game log is rcssserver's text format version 4
(:mod:`intertask.viz.rcg`), which rcssmonitor and soccerwindow2 play.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass, field, fields
from pathlib import Path

import numpy as np

from intertask.envs.hfo import core
from intertask.envs.hfo.perception import VIEW_WIDTH_FACTOR, ball_lost
from intertask.envs.hfo.phases import GOAL_HALF_WIDTH, GOAL_LINE_X, HALF_WIDTH

STRIKER_COLOR = "#4f8fd8"
GOALIE_COLOR = "#e85d5d"
BALL_SEEN = "#f4f4f4"
BALL_UNSEEN = "#8c8c8c"
GROUND = "#2d5a2d"
LINES = "#d8e8d8"
CONE = "#f0e68c"
PENALTY_X = GOAL_LINE_X - 16.5
PENALTY_HALF_WIDTH = 20.16
STATE_KICK_FAULT = 0x4  # rcssserver: a kick that missed the ball
STATE_GOALIE = 0x8
STRIKER_UNUM = 11
GOALIE_UNUM = 1
KIND_NAMES = ("dash", "turn", "tackle", "kick")
_ARRAYS = ("time", "episode", "ep_cycle", "ball", "pos", "vel", "body", "stamina", "neck", "view_angle", "ball_seen", "kind", "kick_ok", "durations", "status")


@dataclass
class HFOReplay:
    """Recorded HFO episodes, one frame per cycle (see the module docstring)."""

    striker: str
    phase: int
    goalie: str
    capacity: float | None
    observation: str
    seed: int
    server: int
    time: np.ndarray  # (T,) show time, growing through the episodes
    episode: np.ndarray  # (T,) 0-based episode of each frame
    ep_cycle: np.ndarray  # (T,) cycles into its episode
    ball: np.ndarray  # (T, 4) x, y, vx, vy
    pos: np.ndarray  # (T, P, 2) striker, goalie
    vel: np.ndarray  # (T, P, 2)
    body: np.ndarray  # (T, P) degrees
    stamina: np.ndarray  # (T, P)
    neck: np.ndarray  # (T,) the striker's neck off its body, degrees (0 on the full state)
    view_angle: np.ndarray  # (T,) the striker's view width, degrees
    ball_seen: np.ndarray  # (T,) 1 when the striker saw the ball in that cycle
    kind: np.ndarray  # (T,) the striker's executed action that led to the frame (0 dash, 1 turn, 2 tackle, 3 kick), -1 at a start
    kick_ok: np.ndarray  # (T,) 1 when that action was a kick that moved the ball
    durations: np.ndarray  # (E,) cycles
    status: np.ndarray  # (E,) how each episode ended (index into core.STATUS_NAMES)
    player_size: float = 0.3
    ball_size: float = 0.085
    kickable: float = 1.085
    stamina_max: float = 8000.0
    extra: dict = field(default_factory=dict)

    @property
    def n_frames(self) -> int:
        return int(self.time.shape[0])

    @property
    def n_episodes(self) -> int:
        return int(self.durations.shape[0])

    @property
    def ended(self) -> list[str]:
        return [core.STATUS_NAMES[int(s)] for s in self.status]

    def title(self) -> str:
        cap = "" if self.capacity is None else f" at capacity {self.capacity:g}"
        eps = ", ".join(f"{e} after {int(d)} cycles" for e, d in zip(self.ended, self.durations))
        return (f"HFO phase {self.phase}, {self.striker} striker, goalie {self.goalie}{cap}, {self.observation} observation, "
                f"seed {self.seed}: {eps}")

    # ------------------------------------------------------------------ files
    def save(self, path) -> Path:
        """Write an ``.npz`` archive (read back with :meth:`load`; no pickle)."""
        meta = {f.name: getattr(self, f.name) for f in fields(self) if f.name not in _ARRAYS}
        path = Path(path)
        np.savez_compressed(path, __hfo_replay__=np.array(json.dumps(meta)), **{k: getattr(self, k) for k in _ARRAYS})
        return path if path.suffix == ".npz" else path.with_name(path.name + ".npz")

    @classmethod
    def load(cls, path) -> "HFOReplay":
        from intertask._npz import json_entry, read_npz

        path = Path(path)
        arrays = read_npz(path, "HFO replay file")
        meta = json_entry(arrays, "__hfo_replay__", path, "HFO replay file")
        missing = [k for k in _ARRAYS if k not in arrays]
        if missing:
            raise ValueError(f"{path} is not a complete HFO replay file: it lacks {', '.join(missing)}")
        return cls(**meta, **{k: arrays[k] for k in _ARRAYS})

    def to_dict(self) -> dict:
        """The frames as plain lists (to the centimetre), for the HTML player."""
        r2 = lambda a: np.round(np.asarray(a, dtype=float), 2).tolist()  # noqa: E731
        return {
            "title": self.title(), "players": int(self.pos.shape[1]), "ball": r2(self.ball[:, :2]), "pos": r2(self.pos),
            "body": np.round(self.body).astype(int).tolist(), "neck": np.round(self.neck).astype(int).tolist(),
            "view": np.round(self.view_angle).astype(int).tolist(), "seen": self.ball_seen.astype(int).tolist(),
            "partial": self.observation == "partial", "kind": self.kind.astype(int).tolist(), "kinds": list(KIND_NAMES),
            "episode": self.episode.astype(int).tolist(), "ep_cycle": self.ep_cycle.astype(int).tolist(), "ended": self.ended,
            "player_size": self.player_size, "ball_size": self.ball_size,
            "field": {"goal_x": GOAL_LINE_X, "half_width": HALF_WIDTH, "goal_half_width": GOAL_HALF_WIDTH,
                      "penalty_x": PENALTY_X, "penalty_half_width": PENALTY_HALF_WIDTH},
        }


def record_hfo(striker: str = "hand", phase: int = 5, goalie: str = "none", episodes: int = 1, seed: int = 0,
               observation: str = "full", capacity: float | None = None, server: int = 15, y_reading: str = "table") -> HFOReplay:
    """``episodes`` episodes of one field (seed ``seed``) under the hand-coded, the random or a saved P-DDPG striker (greedy)."""
    from intertask.envs.hfo.env import HalfFieldOffense

    if isinstance(episodes, bool) or not isinstance(episodes, (int, np.integer)) or episodes < 1:
        raise ValueError(f"episodes must be a whole number >= 1, got {episodes!r}")
    task = HalfFieldOffense(phase=phase, goalie=goalie, n_worlds=1, seed=seed, observation=observation, capacity=capacity,
                            server=server, y_reading=y_reading)
    learner = None
    if striker not in ("hand", "random"):
        from intertask.learners.pddpg import PDDPG

        learner = PDDPG.from_file(striker, n_features=task.n_features)  # one-line ValueError for a wrong file
    S, p, par = task.state, task.params, task._par[0]
    names = ("episode", "ep_cycle", "ball", "pos", "vel", "body", "stamina", "neck", "view_angle", "ball_seen", "kind", "kick_ok")
    rows = {k: [] for k in names}
    durations, status_list = [], []

    def frame(e, kind):
        rows["episode"].append(e)
        rows["ep_cycle"].append(int(S.ep_cycle[0]))
        rows["ball"].append(np.concatenate([S.ball_pos[0], S.ball_vel[0]]))
        rows["pos"].append(S.pos[0].copy())
        rows["vel"].append(S.vel[0].copy())
        rows["body"].append(S.body[0].copy())
        rows["stamina"].append(S.stamina[0].copy())
        partial = task.cfg.partial
        rows["neck"].append(float(S.neck[0]) if partial else 0.0)
        rows["view_angle"].append(p.visible_angle * (VIEW_WIDTH_FACTOR[int(S.view_width[0])] if partial else 1.0))
        rows["ball_seen"].append(int(S.ball_count[0, 0] == 0) if partial else 1)
        rows["kind"].append(kind)
        rows["kick_ok"].append(int(kind == core.KICK and bool(S.last_ok[0])))

    for e in range(int(episodes)):
        obs = task.reset()
        frame(e, -1)
        st = core.IN_GAME
        while st == core.IN_GAME:
            # in the partial observation HFO's preprocess may turn to a lost ball instead: record what was executed
            overridden = task.cfg.partial and bool(ball_lost(S, 0))
            if learner is not None:
                k, pr, _ = learner.act(obs, explore=False)
                kind = int(k[0])
                par[:] = pr[0]
                obs, _, sts = task.step([kind], par[None, :])
                st = int(sts[0])
            else:
                kind = core.hand_action(p, S, task.view, 0, par) if striker == "hand" else core.random_action(S, 0, par)
                st = core.step_world(p, task.cfg, S, 0, kind, par)
            frame(e, core.TURN if overridden else int(kind))
        durations.append(int(S.ep_cycle[0]))
        status_list.append(st)
    a = {k: np.asarray(v) for k, v in rows.items()}
    return HFOReplay(
        striker=striker if learner is None else Path(striker).name, phase=int(phase), goalie=goalie, capacity=capacity,
        observation=observation, seed=int(seed), server=int(p.version), time=np.arange(a["episode"].shape[0], dtype=np.int64) + 1,
        durations=np.asarray(durations, dtype=np.int64), status=np.asarray(status_list, dtype=np.int64),
        player_size=p.player_size, ball_size=p.ball_size, kickable=p.kickable_margin + p.player_size + p.ball_size,
        stamina_max=p.stamina_max, **{k: a[k] for k in names},
    )


# --------------------------------------------------------------------------- the game log


def write_hfo_rcg(rep: HFOReplay, path) -> Path:
    """A version 4 text game log: the striker as base_left 11, the goalie as base_right 1, the other slots parked.

    The striker's command counts are its executed actions; the goalie's are not recorded (0).
    """
    from intertask.viz.rcg import MAX_PLAYER, STATE_KICK, STATE_STAND, _ang, _disabled_player, _num

    path = Path(path)
    starts = set(np.searchsorted(rep.episode, np.arange(rep.n_episodes), side="left").tolist())
    pairs = [("goal_width", f"{2 * GOAL_HALF_WIDTH:g}"), ("ball_size", f"{rep.ball_size:g}"), ("player_size", f"{rep.player_size:g}"),
             ("kickable_margin", f"{rep.kickable - rep.player_size - rep.ball_size:.4g}"), ("stamina_max", f"{rep.stamina_max:g}"),
             ("half_time", -1)]
    counts = np.zeros((2, 3), dtype=np.int64)  # kick, dash, turn
    with open(path, "w", encoding="ascii", newline="\n") as f:
        f.write("ULG4\n")
        f.write("(server_param " + " ".join(f"({k} {v})" for k, v in pairs) + ")\n")
        f.write(f"(playmode {int(rep.time[0]) if rep.n_frames else 0} play_on)\n")
        f.write(f"(team {int(rep.time[0]) if rep.n_frames else 0} base_left base_right 0 0)\n")
        for t in range(rep.n_frames):
            T = int(rep.time[t])
            e = int(rep.episode[t])
            if t in starts:
                f.write(f'(msg {T} 1 "HFO episode {e + 1}: {rep.ended[e]} after {int(rep.durations[e])} cycles")\n')
            k = int(rep.kind[t])
            counts[0, 0] += k == core.KICK
            counts[0, 1] += k == core.DASH
            counts[0, 2] += k == core.TURN
            bx, by, bvx, bvy = rep.ball[t]
            players = []
            for i in range(rep.pos.shape[1]):
                side, unum = ("l", STRIKER_UNUM) if i == 0 else ("r", GOALIE_UNUM)
                state = STATE_STAND
                if i == 0 and k == core.KICK:
                    state |= STATE_KICK if rep.kick_ok[t] else STATE_KICK_FAULT
                if i == 1:
                    state |= STATE_GOALIE
                x, y = rep.pos[t, i]
                vx, vy = rep.vel[t, i]
                neck = rep.neck[t] if i == 0 else 0.0
                width = rep.view_angle[t] if i == 0 else 90.0
                kc, dc, tc = counts[i]
                players.append((side, unum,
                                f"(({side} {unum}) 0 {state:#x} {_num(x)} {_num(y)} {_num(vx)} {_num(vy)} {_ang(rep.body[t, i])} {_ang(neck)}"
                                f" (v h {_num(width, 0.001)}) (s {_num(rep.stamina[t, i])} 1 1) (c {kc} {dc} {tc} 0 0 0 0 0 0 0 0))"))
            left = [_disabled_player("l", u) for u in range(1, MAX_PLAYER + 1)]
            right = [_disabled_player("r", u) for u in range(1, MAX_PLAYER + 1)]
            for side, unum, text in players:
                (left if side == "l" else right)[unum - 1] = text
            f.write(" ".join([f"(show {T}", f"((b) {_num(bx)} {_num(by)} {_num(bvx)} {_num(bvy)})"] + left + right) + ")\n")
            last = t + 1 == rep.n_frames or int(rep.episode[t + 1]) != e
            if last and rep.ended[e] == "goal":
                f.write(f"(playmode {T} goal_l)\n(playmode {T} play_on)\n")
    return path


# --------------------------------------------------------------------------- matplotlib: PNG and GIF


def _figure(rep: HFOReplay, pixels: int):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.patches import Rectangle

    fig, ax = plt.subplots(figsize=(pixels / 100, pixels * 68 / 56 / 100), dpi=100)
    ax.set_facecolor(GROUND)
    ax.set_xlim(-2.0, GOAL_LINE_X + 3.5)
    ax.set_ylim(HALF_WIDTH + 2.0, -HALF_WIDTH - 2.0)  # the server's y points down the monitor
    ax.set_aspect("equal")
    ax.add_patch(Rectangle((0.0, -HALF_WIDTH), GOAL_LINE_X, 2 * HALF_WIDTH, fill=False, ec=LINES, lw=1))
    ax.add_patch(Rectangle((PENALTY_X, -PENALTY_HALF_WIDTH), 16.5, 2 * PENALTY_HALF_WIDTH, fill=False, ec=LINES, lw=1))
    ax.add_patch(Rectangle((GOAL_LINE_X, -GOAL_HALF_WIDTH), 2.0, 2 * GOAL_HALF_WIDTH, fill=True, fc="#bbbbbb", ec=LINES, lw=1))
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.set_title(rep.title(), fontsize=7, wrap=True)
    return fig, ax


def _draw_frame(ax, rep: HFOReplay, i: int, trail: int):
    from matplotlib.patches import Circle, Wedge

    lo = i
    while lo > 0 and rep.episode[lo - 1] == rep.episode[i] and i - lo < trail:
        lo -= 1
    arts = [ax.plot(rep.ball[lo:i + 1, 0], rep.ball[lo:i + 1, 1], color=BALL_SEEN, lw=1, alpha=0.6)[0],
            ax.plot(rep.pos[lo:i + 1, 0, 0], rep.pos[lo:i + 1, 0, 1], color=STRIKER_COLOR, lw=1, alpha=0.6)[0]]
    sx, sy = rep.pos[i, 0]
    if rep.observation == "partial":
        face = rep.body[i, 0] + rep.neck[i]
        half = rep.view_angle[i] / 2
        arts.append(ax.add_patch(Wedge((sx, sy), 20.0, face - half, face + half, fc=CONE, alpha=0.18, ec="none")))
    for j in range(rep.pos.shape[1]):
        x, y = rep.pos[i, j]
        col = STRIKER_COLOR if j == 0 else GOALIE_COLOR
        arts.append(ax.add_patch(Circle((x, y), 0.6, color=col)))
        a = math.radians(rep.body[i, j])
        arts.append(ax.plot([x, x + 1.2 * math.cos(a)], [y, y + 1.2 * math.sin(a)], color="white", lw=1.5)[0])
    bx, by = rep.ball[i, :2]
    arts.append(ax.add_patch(Circle((bx, by), 0.4, color=BALL_SEEN if rep.ball_seen[i] else BALL_UNSEEN)))
    e = int(rep.episode[i])
    arts.append(ax.text(1.0, -HALF_WIDTH + 2.5, f"episode {e + 1} ({rep.ended[e]}), cycle {int(rep.ep_cycle[i])}", color="white", fontsize=8))
    return arts


def write_hfo_png(rep: HFOReplay, path, frame: int | None = None, pixels: int = 560) -> Path:
    """One frame (default: the last) with the whole path of its episode."""
    import matplotlib.pyplot as plt

    if rep.n_frames == 0:
        raise ValueError("the replay has no frames")
    i = rep.n_frames - 1 if frame is None else int(frame)
    if not 0 <= i < rep.n_frames:
        raise ValueError(f"frame must be in 0..{rep.n_frames - 1}, got {frame!r}")
    fig, ax = _figure(rep, pixels)
    _draw_frame(ax, rep, i, trail=rep.n_frames)
    path = Path(path)
    fig.savefig(path)
    plt.close(fig)
    return path


def write_hfo_gif(rep: HFOReplay, path, every: int = 1, pixels: int = 400, trail: int = 20) -> Path:
    """An animated GIF in real time (10 cycles a second; ``every=k`` keeps every k-th frame and plays k times faster)."""
    from intertask.viz.draw import write_frames_gif

    if not (isinstance(every, (int, np.integer)) and every >= 1):
        raise ValueError(f"every must be a positive integer, got {every!r}")
    if rep.n_frames == 0:
        raise ValueError("the replay has no frames")
    fig, ax = _figure(rep, pixels)
    return write_frames_gif(fig, path, 10.0, rep.n_frames, every, lambda i: _draw_frame(ax, rep, i, trail))


# --------------------------------------------------------------------------- HTML

_DRAW_JS = r"""const F = R.field, n = R.ball.length;
const x0 = -2, x1 = F.goal_x + 3.5, y0 = -F.half_width - 2, y1 = F.half_width + 2;
const sc = cv.width / (x1 - x0);
const px = x => (x - x0) * sc, py = y => (y - y0) * sc;  // the server's y points down, as on the canvas
function field() {
  g.strokeStyle = "@@LINES@@"; g.lineWidth = 1;
  g.strokeRect(px(0), py(-F.half_width), F.goal_x * sc, 2 * F.half_width * sc);
  g.strokeRect(px(F.penalty_x), py(-F.penalty_half_width), (F.goal_x - F.penalty_x) * sc, 2 * F.penalty_half_width * sc);
  g.fillStyle = "#bbbbbb"; g.fillRect(px(F.goal_x), py(-F.goal_half_width), 2 * sc, 2 * F.goal_half_width * sc);
}
function disc(x, y, r, col) { g.fillStyle = col; g.beginPath(); g.arc(px(x), py(y), r * sc, 0, 2 * Math.PI); g.fill(); }
function draw(i) {
  g.clearRect(0, 0, cv.width, cv.height); field();
  let lo = i; while (lo > 0 && R.episode[lo - 1] === R.episode[i] && i - lo < 30) lo--;
  g.strokeStyle = "@@BALL@@"; g.globalAlpha = 0.6; g.beginPath();
  for (let k = lo; k <= i; k++) { const b = R.ball[k]; k === lo ? g.moveTo(px(b[0]), py(b[1])) : g.lineTo(px(b[0]), py(b[1])); }
  g.stroke(); g.globalAlpha = 1;
  const s = R.pos[i][0];
  if (R.partial) {
    const face = (R.body[i][0] + R.neck[i]) * Math.PI / 180, half = R.view[i] * Math.PI / 360;
    g.fillStyle = "@@CONE@@"; g.globalAlpha = 0.18; g.beginPath(); g.moveTo(px(s[0]), py(s[1]));
    g.arc(px(s[0]), py(s[1]), 20 * sc, face - half, face + half); g.closePath(); g.fill(); g.globalAlpha = 1;
  }
  for (let j = 0; j < R.players; j++) {
    const p = R.pos[i][j], a = R.body[i][j] * Math.PI / 180;
    disc(p[0], p[1], 0.6, j === 0 ? "@@STRIKER@@" : "@@GOALIE@@");
    g.strokeStyle = "white"; g.lineWidth = 2; g.beginPath(); g.moveTo(px(p[0]), py(p[1]));
    g.lineTo(px(p[0] + 1.2 * Math.cos(a)), py(p[1] + 1.2 * Math.sin(a))); g.stroke(); g.lineWidth = 1;
  }
  disc(R.ball[i][0], R.ball[i][1], 0.4, R.seen[i] ? "@@BALL@@" : "@@UNSEEN@@");
  const e = R.episode[i], k = R.kind[i];
  status.textContent = `episode ${e + 1} (${R.ended[e]}), cycle ${R.ep_cycle[i]}` + (k >= 0 ? `, ${R.kinds[k]}` : "");
}
"""


def write_hfo_html(rep: HFOReplay, path) -> Path:
    """A self-contained page (no network) that plays the replay in real time, with pause and a seek bar."""
    if rep.n_frames == 0:
        raise ValueError("the replay has no frames")
    from intertask.viz.html import canvas_player_page

    colors = {"LINES": LINES, "BALL": BALL_SEEN, "UNSEEN": BALL_UNSEEN, "CONE": CONE, "STRIKER": STRIKER_COLOR, "GOALIE": GOALIE_COLOR}
    page = canvas_player_page(rep.title(), rep.to_dict(), _DRAW_JS, width=560, height=680, max_width=640, ground=GROUND,
                              frame_ms=100, handle="hfoReplay", colors=colors)
    path = Path(path)
    path.write_text(page)
    return path
