"""Replays of Middle Size League skill episodes (seed 003): a PNG, a GIF and a self-contained HTML player.

::

    from intertask.viz.msl import record_skill, write_skill_png, write_skill_gif, write_skill_html
    rep = record_skill("dribble", "hand", episodes=2, seed=0)        # or a network file from `intertask msl train`
    write_skill_html(rep, "dribble.html")

A frame is the world after one 33 ms control cycle (robot pose and velocity,
ball, grabber state), recorded by the world's ``trace``; receive's frames
include the warm-up cycles in which the pass rolls before the episode's
first decision.  What is drawn: the robot as a disc of its radius with a
line along its heading, the ball (white while free, gold while held in the
grabber), the paths of both, and the skill's target -- rotate's target
bearing and dribble's target direction as a dashed ray from the robot.
Receive has no target: the ball's path is the pass.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from intertask.sim.msl.physics import BX, BY, HEADING, X, Y

ROBOT_COLOR = "#4f8fd8"
BALL_FREE = "#f4f4f4"
BALL_HELD = "#f0c02c"
TARGET_COLOR = "#e85d5d"
GROUND = "#2d5a2d"


@dataclass
class SkillReplay:
    """Recorded episodes of one skill: per frame the robot ``(6,)``, the ball ``(4,)``, engaged, episode and target."""

    skill: str
    controller: str
    seed: int
    robot: np.ndarray  # (N, 6): x, y, heading, v_x, v_y, omega
    ball: np.ndarray  # (N, 4): x, y, v_x, v_y
    engaged: np.ndarray  # (N,) 0/1
    episode: np.ndarray  # (N,) the episode each frame belongs to
    target: np.ndarray  # (N,) world angle of the target direction (rad), NaN where the skill has none
    outcomes: list = field(default_factory=list)
    cycle_s: float = 0.033
    robot_radius: float = 0.19  # drawn: the world holds the ball at robot radius + ball radius (params.hold_distance)
    ball_radius: float = 0.11

    @property
    def n_frames(self) -> int:
        return int(self.robot.shape[0])

    def title(self) -> str:
        return f"MSL {self.skill}, {self.controller}, seed {self.seed}: {len(self.outcomes)} episode(s), {', '.join(self.outcomes)}"

    def to_dict(self) -> dict:
        """The frames as plain lists (rounded to the millimetre), for the HTML player."""
        r3 = lambda a: np.round(a, 3).tolist()  # noqa: E731
        return {"skill": self.skill, "title": self.title(), "cycle_s": self.cycle_s, "robot_radius": self.robot_radius,
                "ball_radius": self.ball_radius, "robot": r3(self.robot[:, :3]), "ball": r3(self.ball[:, :2]),
                "engaged": self.engaged.astype(int).tolist(), "episode": self.episode.astype(int).tolist(),
                "target": [None if math.isnan(t) else round(float(t), 4) for t in self.target], "outcomes": list(self.outcomes)}


def record_skill(skill: str, controller: str = "hand", episodes: int = 1, seed: int = 0) -> SkillReplay:
    """``episodes`` test episodes of ``skill`` under the stand-in (``"hand"``) or a saved network, every cycle a frame.

    The episodes are those of ``intertask msl eval`` with the same seed (:func:`intertask.envs.msl.cli.play`).
    """
    from intertask.envs.msl.cli import play
    from intertask.envs.msl.task import skill_task

    if isinstance(episodes, bool) or not isinstance(episodes, (int, np.integer)) or episodes < 1:
        raise ValueError(f"episodes must be a whole number >= 1, got {episodes!r}")
    task = skill_task(skill, seed=seed)
    robot, ball, engaged, episode, target, outcomes = [], [], [], [], [], []

    def take_frames(ep):
        """The frames the world traced during the episode that just ended, with its target."""
        aim = float(task.target) if skill in ("rotate", "dribble") else math.nan
        for r, b, e in task.world.trace:
            robot.append(r[0])
            ball.append(b[0])
            engaged.append(int(e[0]))
            episode.append(len(outcomes))
            target.append(aim)
        task.world.trace.clear()
        outcomes.append(ep.outcome)

    task.world.trace = []
    _, name = play(skill, controller, int(episodes), seed, task=task, after_each=take_frames)  # one-line ValueError for a bad network file
    task.world.trace = None
    return SkillReplay(skill, "stand-in" if controller == "hand" else Path(name).name, int(seed), np.array(robot),
                       np.array(ball), np.array(engaged), np.array(episode), np.array(target), outcomes,
                       task.params.cycle_s, task.params.hold_distance - task.params.ball_radius, task.params.ball_radius)


# --------------------------------------------------------------------------- matplotlib: PNG and GIF


def _extent(rep: SkillReplay, margin: float = 1.0):
    xs = np.concatenate([rep.robot[:, X], rep.ball[:, BX]])
    ys = np.concatenate([rep.robot[:, Y], rep.ball[:, BY]])
    cx, cy = (xs.min() + xs.max()) / 2, (ys.min() + ys.max()) / 2
    half = max(xs.max() - xs.min(), ys.max() - ys.min(), 2.0) / 2 + margin
    return cx - half, cx + half, cy - half, cy + half


def _figure(rep: SkillReplay, pixels: int):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(pixels / 100, pixels / 100), dpi=100)
    ax.set_facecolor(GROUND)
    x0, x1, y0, y1 = _extent(rep)
    ax.set_xlim(x0, x1)
    ax.set_ylim(y0, y1)
    ax.set_aspect("equal")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.set_title(rep.title(), fontsize=8)
    return fig, ax


def _draw_frame(ax, rep: SkillReplay, i: int, trail: int):
    """Robot, ball, target and the last ``trail`` frames of both paths of frame ``i``'s episode; returns the artists."""
    from matplotlib.patches import Circle

    lo = i
    while lo > 0 and rep.episode[lo - 1] == rep.episode[i] and i - lo < trail:
        lo -= 1
    artists = [ax.plot(rep.robot[lo:i + 1, X], rep.robot[lo:i + 1, Y], color=ROBOT_COLOR, lw=1, alpha=0.7)[0],
               ax.plot(rep.ball[lo:i + 1, BX], rep.ball[lo:i + 1, BY], color=BALL_FREE, lw=1, alpha=0.7, ls=":")[0]]
    x, y, h = rep.robot[i, X], rep.robot[i, Y], rep.robot[i, HEADING]
    artists.append(ax.add_patch(Circle((x, y), rep.robot_radius, color=ROBOT_COLOR, alpha=0.9)))
    artists.append(ax.plot([x, x + rep.robot_radius * 1.4 * math.cos(h)], [y, y + rep.robot_radius * 1.4 * math.sin(h)], color="white", lw=2)[0])
    if not math.isnan(rep.target[i]):
        t = rep.target[i]
        artists.append(ax.plot([x, x + 3 * math.cos(t)], [y, y + 3 * math.sin(t)], color=TARGET_COLOR, lw=1.5, ls="--")[0])
    artists.append(ax.add_patch(Circle((rep.ball[i, BX], rep.ball[i, BY]), rep.ball_radius, color=BALL_HELD if rep.engaged[i] else BALL_FREE, zorder=5)))
    return artists


def write_skill_png(rep: SkillReplay, path, frame: int | None = None, pixels: int = 600) -> Path:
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


def write_skill_gif(rep: SkillReplay, path, every: int = 1, pixels: int = 400, trail: int = 30) -> Path:
    """An animated GIF in real time (one frame per 33 ms cycle; ``every=k`` keeps every k-th and plays k times faster)."""
    from intertask.viz.draw import write_frames_gif

    if not (isinstance(every, (int, np.integer)) and every >= 1):
        raise ValueError(f"every must be a positive integer, got {every!r}")
    fig, ax = _figure(rep, pixels)
    return write_frames_gif(fig, path, 1.0 / rep.cycle_s, rep.n_frames, every, lambda i: _draw_frame(ax, rep, i, trail))


# --------------------------------------------------------------------------- HTML

_DRAW_JS = r"""const n = R.robot.length;
let xs = R.robot.map(r => r[0]).concat(R.ball.map(b => b[0])), ys = R.robot.map(r => r[1]).concat(R.ball.map(b => b[1]));
const cx = (Math.min(...xs) + Math.max(...xs)) / 2, cy = (Math.min(...ys) + Math.max(...ys)) / 2;
const half = Math.max(Math.max(...xs) - Math.min(...xs), Math.max(...ys) - Math.min(...ys), 2) / 2 + 1;
const px = x => (x - cx + half) / (2 * half) * cv.width, py = y => cv.height - (y - cy + half) / (2 * half) * cv.height;
const sc = cv.width / (2 * half);
function draw(i) {
  g.clearRect(0, 0, cv.width, cv.height);
  let lo = i; while (lo > 0 && R.episode[lo - 1] === R.episode[i]) lo--;
  for (const [pts, col] of [[R.robot, "@@ROBOT@@"], [R.ball, "@@BALL@@"]]) {
    g.strokeStyle = col; g.globalAlpha = 0.6; g.beginPath();
    for (let k = lo; k <= i; k++) { const p = pts[k]; k === lo ? g.moveTo(px(p[0]), py(p[1])) : g.lineTo(px(p[0]), py(p[1])); }
    g.stroke(); g.globalAlpha = 1;
  }
  const [x, y, h] = R.robot[i];
  if (R.target[i] !== null) { g.strokeStyle = "@@TARGET@@"; g.setLineDash([6, 4]); g.beginPath(); g.moveTo(px(x), py(y));
    g.lineTo(px(x + 3 * Math.cos(R.target[i])), py(y + 3 * Math.sin(R.target[i]))); g.stroke(); g.setLineDash([]); }
  g.fillStyle = "@@ROBOT@@"; g.beginPath(); g.arc(px(x), py(y), R.robot_radius * sc, 0, 2 * Math.PI); g.fill();
  g.strokeStyle = "white"; g.lineWidth = 3; g.beginPath(); g.moveTo(px(x), py(y));
  g.lineTo(px(x + 1.4 * R.robot_radius * Math.cos(h)), py(y + 1.4 * R.robot_radius * Math.sin(h))); g.stroke(); g.lineWidth = 1;
  g.fillStyle = R.engaged[i] ? "@@HELD@@" : "@@BALL@@"; g.beginPath(); g.arc(px(R.ball[i][0]), py(R.ball[i][1]), R.ball_radius * sc, 0, 2 * Math.PI); g.fill();
  status.textContent = `frame ${i + 1}/${n}, episode ${R.episode[i] + 1} (${R.outcomes[R.episode[i]]}), ${(i * R.cycle_s).toFixed(2)} s`;
}
"""


def write_skill_html(rep: SkillReplay, path) -> Path:
    """A self-contained page (no network) that plays the replay in real time, with pause and a seek bar."""
    if rep.n_frames == 0:
        raise ValueError("the replay has no frames")
    from intertask.viz.html import canvas_player_page

    colors = {"ROBOT": ROBOT_COLOR, "BALL": BALL_FREE, "HELD": BALL_HELD, "TARGET": TARGET_COLOR}
    page = canvas_player_page(rep.title(), rep.to_dict(), _DRAW_JS, width=640, height=640, max_width=720, ground=GROUND,
                              frame_ms=1000 * rep.cycle_s, handle="mslReplay", colors=colors)
    path = Path(path)
    path.write_text(page)
    return path
