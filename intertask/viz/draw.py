"""Drawing Keepaway frames with matplotlib: RGB arrays, PNG pictures, animated GIFs.

Coordinates are the server's: x to the right, y *down* the screen (as
rcssmonitor and soccerwindow2 draw them); the region is centred on (0, 0).
Keepers (the left team in a game log) are gold, takers (right) red; the
keeper that holds the ball -- within the kickable distance -- wears a white
ring.  Players are drawn at 0.7 m radius, about twice their size, so that
they stay visible on a 20 m field.

Nothing here imports pyplot: figures are ``matplotlib.figure.Figure`` objects
on the Agg canvas, so drawing works without a display and leaves pyplot's
global state alone.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

KEEPER_COLOR = "#f2c12e"
TAKER_COLOR = "#d62728"
BALL_COLOR = "#ffffff"
GRASS = "#3a8f3a"
GRASS_OUT = "#2f7a2f"
LINE = "#f4f4f4"
HOLDER_RING = "#ffffff"
PLAYER_RADIUS = 0.7  # metres, as drawn
BALL_RADIUS = 0.35


def holder_of(ball: np.ndarray, pos: np.ndarray, keepers: int, kickable: float) -> np.ndarray:
    """Index of the keeper within ``kickable`` metres of the ball (the closest), else -1; batched over leading axes."""
    d = np.hypot(pos[..., :keepers, 0] - ball[..., None, 0], pos[..., :keepers, 1] - ball[..., None, 1])
    k = np.argmin(d, axis=-1)
    near = np.take_along_axis(d, k[..., None], axis=-1)[..., 0] < kickable
    return np.where(near, k, -1)


def state_frame(task, world: int = 0) -> dict:
    """The drawable picture of world ``world`` of a :class:`~intertask.envs.keepaway.env.Keepaway` task now."""
    S = task.state
    ball = S.ball_pos[world].copy()
    pos = S.pos[world].copy()
    kickable = task.params.kickable_margin + task.params.player_size + task.params.ball_size
    return {
        "ball": ball,
        "pos": pos,
        "body": S.body[world].copy(),
        "holder": int(holder_of(ball, pos, task.keepers, kickable)),
        "cycle": int(S.cycle[world]),
        "episode_cycles": int(S.cycle[world] - S.episode_start[world]),
    }


def view_box(length: float, width: float, margin: float = 3.0) -> tuple[float, float, float, float]:
    """(x0, x1, y0, y1) of the drawn area: the region and ``margin`` metres around it."""
    return (-length / 2 - margin, length / 2 + margin, -width / 2 - margin, width / 2 + margin)


class FieldPainter:
    """One figure with the region, players and ball; ``update(frame)`` moves them, ``rgb()`` renders.

    A frame is a dict with ``ball`` (2,), ``pos`` (P, 2), ``body`` (P,)
    degrees, ``holder`` (keeper index or -1) and optionally ``cycle``,
    ``episode_cycles``, ``caption`` (a line of text under the field) and
    ``trail`` (T, 2) ball positions to draw as a path.
    """

    def __init__(self, keepers: int, takers: int, length: float, width: float, pixels: int = 480, title: str | None = None):
        from matplotlib.backends.backend_agg import FigureCanvasAgg
        from matplotlib.figure import Figure
        from matplotlib.patches import Circle, Rectangle

        self.keepers, self.takers = int(keepers), int(takers)
        x0, x1, y0, y1 = view_box(length, width)
        aspect = (y1 - y0) / (x1 - x0)
        dpi = 100
        self.fig = Figure(figsize=(pixels / dpi, pixels / dpi * aspect + 0.5), dpi=dpi, facecolor=GRASS_OUT)
        self.canvas = FigureCanvasAgg(self.fig)
        ax = self.fig.add_axes((0.0, 0.5 / (pixels / dpi * aspect + 0.5), 1.0, 1.0 - 0.5 / (pixels / dpi * aspect + 0.5)))
        self.ax = ax
        ax.set_xlim(x0, x1)
        ax.set_ylim(y1, y0)  # y down, as the monitors draw it
        ax.set_aspect("equal")
        ax.axis("off")
        ax.add_patch(Rectangle((x0, y0), x1 - x0, y1 - y0, facecolor=GRASS_OUT, edgecolor="none", zorder=0))
        ax.add_patch(Rectangle((-length / 2, -width / 2), length, width, facecolor=GRASS, edgecolor=LINE, linewidth=2, zorder=1))
        (self.trail,) = ax.plot([], [], color=BALL_COLOR, alpha=0.45, linewidth=1.2, zorder=2)
        self.holder_ring = Circle((0, 0), PLAYER_RADIUS * 1.55, facecolor="none", edgecolor=HOLDER_RING, linewidth=2.5, zorder=3, visible=False)
        ax.add_patch(self.holder_ring)
        self.bodies, self.dirs, self.labels = [], [], []
        for i in range(self.keepers + self.takers):
            keeper = i < self.keepers
            c = Circle((0, 0), PLAYER_RADIUS, facecolor=KEEPER_COLOR if keeper else TAKER_COLOR, edgecolor="#202020", linewidth=1.0, zorder=4)
            ax.add_patch(c)
            self.bodies.append(c)
            (d,) = ax.plot([], [], color="#202020", linewidth=1.6, zorder=5)
            self.dirs.append(d)
            num = i + 1 if keeper else i - self.keepers + 1
            self.labels.append(ax.text(0, 0, str(num), ha="center", va="center", fontsize=7, fontweight="bold", color="#202020" if keeper else "#ffffff", zorder=6))
        self.ball = Circle((0, 0), BALL_RADIUS, facecolor=BALL_COLOR, edgecolor="#000000", linewidth=1.0, zorder=7)
        ax.add_patch(self.ball)
        self.caption = self.fig.text(0.02, 0.25 / (pixels / dpi * aspect + 0.5), "", color="#ffffff", fontsize=9, va="center", family="monospace")
        self.title = title
        if title:
            ax.text(x0 + 0.3, y0 + 0.3, title, color="#ffffff", fontsize=9, va="top", ha="left", zorder=8)

    def update(self, frame: dict) -> None:
        pos = np.asarray(frame["pos"], dtype=float)
        body = np.asarray(frame["body"], dtype=float)
        for i, (c, d, t) in enumerate(zip(self.bodies, self.dirs, self.labels)):
            x, y = pos[i]
            c.center = (x, y)
            a = math.radians(body[i])
            d.set_data([x + 0.35 * PLAYER_RADIUS * math.cos(a), x + 1.6 * PLAYER_RADIUS * math.cos(a)], [y + 0.35 * PLAYER_RADIUS * math.sin(a), y + 1.6 * PLAYER_RADIUS * math.sin(a)])
            t.set_position((x - 0.45 * PLAYER_RADIUS * math.cos(a), y - 0.45 * PLAYER_RADIUS * math.sin(a)))
        self.ball.center = tuple(np.asarray(frame["ball"], dtype=float))
        h = int(frame.get("holder", -1))
        self.holder_ring.set_visible(h >= 0)
        if h >= 0:
            self.holder_ring.center = tuple(pos[h])
        trail = frame.get("trail")
        if trail is not None and len(trail):
            trail = np.asarray(trail, dtype=float)
            self.trail.set_data(trail[:, 0], trail[:, 1])
        else:
            self.trail.set_data([], [])
        text = frame.get("caption")
        if text is None and "cycle" in frame:
            t = frame.get("episode_cycles", 0) / 10.0
            text = f"cycle {frame['cycle']:5d}   t {t:5.1f} s   " + (f"K{h + 1} holds the ball" if h >= 0 else "ball free")
        self.caption.set_text(text or "")

    def rgb(self, frame: dict | None = None) -> np.ndarray:
        """The figure as an (H, W, 3) uint8 array, after ``update(frame)`` if one is given."""
        if frame is not None:
            self.update(frame)
        self.canvas.draw()
        return np.asarray(self.canvas.buffer_rgba())[..., :3].copy()

    def save(self, path, frame: dict | None = None) -> Path:
        if frame is not None:
            self.update(frame)
        self.fig.savefig(path, dpi=self.fig.dpi, facecolor=self.fig.get_facecolor())
        return Path(path)

    def close(self) -> None:
        self.fig.clear()


def replay_frame(replay, i: int, trail: int = 0) -> dict:
    """Frame ``i`` of a :class:`~intertask.viz.replay.Replay` as a painter frame (``trail``: ball path of the last frames)."""
    e = int(replay.episode[i])
    start = int(replay.episode_start_frame[e])
    h = int(replay.holder[i])
    cap = f"cycle {int(replay.cycle[i]):5d}   t {(i - start) / 10:5.1f} s   episode {e + 1}/{replay.n_episodes}   " + (f"K{h + 1} holds" if h >= 0 else "ball free")
    a = int(replay.action[i])
    if a >= 0:
        cap += f" - {replay.action_names[a]}"
    fr = {"ball": replay.ball[i], "pos": replay.pos[i], "body": replay.body[i], "holder": h, "caption": cap}
    if trail:
        fr["trail"] = replay.ball[max(start, i - trail) : i + 1]
    return fr


def _painter_for(replay, pixels: int, title: str | None) -> FieldPainter:
    return FieldPainter(replay.keepers, replay.takers, replay.length, replay.width, pixels=pixels, title=title)


def default_title(replay) -> str:
    return f"Keepaway {replay.keepers}v{replay.takers}, {replay.length:g}x{replay.width:g} m - {replay.policy} keepers, seed {replay.seed}"


def write_png(replay, path, frame: int | None = None, trail: int | None = None, pixels: int = 640, title: str | None = None) -> Path:
    """A picture of one frame (default: the middle of the first episode) with the ball's path so far."""
    if frame is None:
        s, n = int(replay.episode_start_frame[0]), int(replay.episode_frames[0])
        frame = s + n // 2
    if not 0 <= frame < replay.n_frames:
        raise ValueError(f"frame {frame} is outside the replay's {replay.n_frames} frames")
    p = _painter_for(replay, pixels, default_title(replay) if title is None else title)
    try:
        return p.save(path, replay_frame(replay, frame, trail=replay.n_frames if trail is None else trail))
    finally:
        p.close()


def write_gif(replay, path, fps: float = 10.0, every: int = 1, pixels: int = 400, title: str | None = None, trail: int = 10) -> Path:
    """An animated GIF of the replay, drawn by matplotlib and written by its PillowWriter.

    ``fps=10`` plays in real time (10 cycles per second); ``every=k`` keeps
    every k-th frame (the GIF then plays k times faster at the same ``fps``).
    """
    from matplotlib.animation import PillowWriter

    if not (isinstance(every, (int, np.integer)) and every >= 1):
        raise ValueError(f"every must be a positive integer, got {every!r}")
    if not (fps > 0 and math.isfinite(fps)):
        raise ValueError(f"fps must be a positive number, got {fps!r}")
    p = _painter_for(replay, pixels, default_title(replay) if title is None else title)
    writer = PillowWriter(fps=fps)
    path = Path(path)
    try:
        writer.setup(p.fig, str(path), dpi=p.fig.dpi)
        for i in range(0, replay.n_frames, int(every)):
            p.update(replay_frame(replay, i, trail=trail))
            writer.grab_frame(facecolor=p.fig.get_facecolor())
        writer.finish()
    finally:
        p.close()
    return path


def write_frames_gif(fig, path, fps: float, n_frames: int, every: int, draw) -> Path:
    """Write ``fig`` as an animated GIF: ``draw(i)`` adds frame ``i``'s artists and returns them (removed after grabbing).

    Shared by the replays that redraw their moving parts each frame (MSL skills, HFO); closes ``fig``.
    """
    import matplotlib.pyplot as plt
    from matplotlib.animation import PillowWriter

    writer = PillowWriter(fps=fps)
    path = Path(path)
    try:
        writer.setup(fig, str(path), dpi=fig.dpi)
        for i in range(0, n_frames, int(every)):
            artists = draw(i)
            writer.grab_frame(facecolor=fig.get_facecolor())
            for a in artists:
                a.remove()
        writer.finish()
    finally:
        plt.close(fig)
    return path
