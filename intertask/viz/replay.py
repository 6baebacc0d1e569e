"""Recording Keepaway episodes cycle by cycle: :func:`record` and the :class:`Replay` it returns.

A replay holds, for every simulated cycle (a *frame*): the ball's position
and velocity, every player's position, velocity, body direction and stamina
(players are keepers ``0..N-1`` then takers), which keeper holds the ball
(the closest keeper within the kickable distance, -1 when none), which
keeper decided in that cycle and what (in a cycle with two decisions -- an
asynchronous run's late see -- the second, whose command is sent), the cycle
number and the episode the frame belongs to.  An episode's frames run from its start (the field just
reset) to the last cycle before its end: the server's referee resets the
field in the cycle that ends an episode, so that final position is never
seen (the next episode's first frame has the same cycle number).

Any policy can be recorded: the benchmark policies ``"hold"``, ``"random"``
and ``"hand"``, a saved learner (:func:`load_learner`), or a function
``policy(keeper, state) -> action``.  Every policy runs through the task's
external-decision interface; ``"random"`` draws from the world's own random
stream exactly as the built-in random keepers do, so a replay of a
benchmark policy has the same episodes as
``Keepaway(policy=..., seed=seed).run_episodes`` with the same seed.
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field, fields
from pathlib import Path
from typing import Callable

import numpy as np

from intertask.envs.keepaway.env import ENDINGS, MAX_EPISODE_S, Decision, EpisodeEnd, Keepaway

BENCHMARK_POLICIES = ("hold", "random", "hand")
_ARRAYS = ("cycle", "episode", "ball", "ball_vel", "pos", "vel", "body", "stamina", "effort", "recovery", "last_kind", "holder", "decider", "action", "durations", "endings")


@dataclass
class Replay:
    """Recorded Keepaway episodes, one frame per simulated cycle (see the module docstring)."""

    keepers: int
    takers: int
    length: float
    width: float
    server: int
    seed: int
    policy: str
    observation: str
    cycle: np.ndarray  # (T,) the world's cycle of each frame
    episode: np.ndarray  # (T,) 0-based episode of each frame
    ball: np.ndarray  # (T, 2)
    ball_vel: np.ndarray  # (T, 2)
    pos: np.ndarray  # (T, P, 2) keepers then takers
    vel: np.ndarray  # (T, P, 2)
    body: np.ndarray  # (T, P) degrees
    stamina: np.ndarray  # (T, P)
    effort: np.ndarray  # (T, P)
    recovery: np.ndarray  # (T, P)
    last_kind: np.ndarray  # (T, P) command executed in the previous cycle (0 none, 1 turn, 2 dash, 3 kick)
    holder: np.ndarray  # (T,) keeper within kickable distance of the ball (closest), -1 = none
    decider: np.ndarray  # (T,) keeper that made a decision in this cycle, -1 = none
    action: np.ndarray  # (T,) its action (0 hold, k pass to the k-th closest teammate), -1 = none
    durations: np.ndarray  # (E,) cycles
    endings: np.ndarray  # (E,) index into ENDINGS: 0 out, 1 taken, 2 limit
    kickable: float = 1.085
    player_size: float = 0.3
    ball_size: float = 0.085
    visible_angle: float = 360.0
    stamina_max: float = 8000.0
    extra: dict = field(default_factory=dict)

    # ------------------------------------------------------------------ shape
    @property
    def n_frames(self) -> int:
        return int(self.cycle.shape[0])

    @property
    def n_players(self) -> int:
        return self.keepers + self.takers

    @property
    def n_episodes(self) -> int:
        return int(self.durations.shape[0])

    @property
    def episode_start_frame(self) -> np.ndarray:
        """Index of each episode's first frame."""
        return np.searchsorted(self.episode, np.arange(self.n_episodes), side="left")

    @property
    def episode_frames(self) -> np.ndarray:
        """Frames of each episode (= its duration in cycles)."""
        return np.bincount(self.episode, minlength=self.n_episodes)

    @property
    def hold_s(self) -> np.ndarray:
        return self.durations / 10.0

    @property
    def action_names(self) -> tuple[str, ...]:
        from intertask.envs.keepaway.variables import action_names

        return action_names(self.keepers)

    @property
    def ended(self) -> list[str]:
        return [ENDINGS[int(e)] for e in self.endings]

    def describe(self) -> str:
        eps = ", ".join(f"{d / 10:.1f} s ({ENDINGS[int(e)]})" for d, e in zip(self.durations, self.endings))
        return f"keepaway {self.keepers}v{self.takers} {self.length:g}x{self.width:g} m, server {self.server}, {self.policy} keepers, seed {self.seed}: {self.n_episodes} episode(s) {eps}; {self.n_frames} frames"

    # ------------------------------------------------------------------ files
    def _meta(self) -> dict:
        return {f.name: getattr(self, f.name) for f in fields(self) if f.name not in _ARRAYS}

    def save(self, path) -> Path:
        """Write an ``.npz`` archive (read back with :meth:`load`; no pickle)."""
        path = Path(path)
        arrays = {name: getattr(self, name) for name in _ARRAYS}
        np.savez_compressed(path, __replay__=np.array(json.dumps(self._meta())), **arrays)
        return path if path.suffix == ".npz" else path.with_name(path.name + ".npz")

    @classmethod
    def load(cls, path) -> "Replay":
        """A replay written by :meth:`save`; a ValueError naming the file for anything else (never pickle)."""
        from intertask._npz import json_entry, read_npz

        path = Path(path)
        arrays = read_npz(path, "replay file")
        meta = json_entry(arrays, "__replay__", path, "replay file")
        missing = [k for k in _ARRAYS if k not in arrays]
        if missing:
            raise ValueError(f"{path} is not a complete replay file: it lacks the array(s) {', '.join(missing)}")
        names = {f.name for f in fields(cls)} - set(_ARRAYS)
        if set(meta) != names:
            wrong = sorted(set(meta) ^ names)
            raise ValueError(f"{path} is not a replay file of this version (metadata entries differ: {', '.join(wrong)})")
        try:
            return cls(**meta, **{k: arrays[k] for k in _ARRAYS})
        except (TypeError, ValueError, IndexError) as exc:
            raise ValueError(f"{path} is not a valid replay file ({exc})") from None

    def to_json_dict(self, digits: int = 2) -> dict:
        """The compact form the HTML player embeds (positions rounded to ``digits`` decimals)."""
        r = lambda a: np.round(np.asarray(a, dtype=float), digits).ravel().tolist()  # noqa: E731
        starts = self.episode_start_frame
        frames = self.episode_frames
        return {
            "keepers": self.keepers,
            "takers": self.takers,
            "length": self.length,
            "width": self.width,
            "server": self.server,
            "seed": self.seed,
            "policy": self.policy,
            "observation": self.observation,
            "frames": self.n_frames,
            "cycle": self.cycle.astype(int).tolist(),
            "episode": self.episode.astype(int).tolist(),
            "ball": r(self.ball),
            "pos": r(self.pos),
            "body": np.round(self.body).astype(int).ravel().tolist(),
            "holder": self.holder.astype(int).tolist(),
            "decider": self.decider.astype(int).tolist(),
            "action": self.action.astype(int).tolist(),
            "action_names": list(self.action_names),
            "episodes": [
                {"start": int(s), "frames": int(n), "duration": int(d), "ended": ENDINGS[int(e)]}
                for s, n, d, e in zip(starts, frames, self.durations, self.endings)
            ],
        }


# ---------------------------------------------------------------------- learners
def load_learner(path):
    """A saved learner (any kind in :data:`intertask.learners.LEARNERS`) from its ``.npz`` file.

    Raises FileNotFoundError naming the path when it does not exist, and
    ValueError when it is not a learner file.
    """
    from intertask.learners import LEARNERS, get_learner
    from intertask.learners.base import Learner

    p = Path(path)
    meta, _ = Learner.read_file(p)  # FileNotFoundError / ValueError naming the file and what is wrong with it
    kind = meta.get("kind")
    if not isinstance(kind, str) or kind not in LEARNERS:
        raise ValueError(f"{p} holds a learner of unknown kind {kind!r}; known kinds: {', '.join(sorted(LEARNERS))}")
    return get_learner(kind).from_file(p)


def _learner_policy(learner, task: Keepaway, seed: int) -> Callable[[int, np.ndarray], int]:
    from intertask.rng import world_seeds

    spec = learner.spec
    if spec.n_vars != len(task.variables) or spec.n_actions != task.n_actions:
        raise ValueError(
            f"the learner was trained for {spec.name} ({spec.n_vars} state variables, {spec.n_actions} actions); "
            f"the replay task is {task.name} ({len(task.variables)} variables, {task.n_actions} actions)"
        )
    if spec.n_agents not in (1, task.keepers):
        raise ValueError(f"the learner has {spec.n_agents} agents; a {task.keepers}-keeper task needs 1 (shared) or {task.keepers}")
    rng = world_seeds(seed, 1, first_world=1 << 40)  # the learner's own stream, as in training
    shared = spec.n_agents == 1

    def act(keeper: int, state: np.ndarray) -> int:
        return learner.greedy_action(0 if shared else keeper, state, rng, 0)

    return act


def _policy_function(policy, task: Keepaway, seed: int) -> tuple[Callable[[int, np.ndarray], int], str]:
    from intertask.envs.keepaway.policies import hand_coded_action
    from intertask.rng import randint

    N, M = task.keepers, task.takers
    if isinstance(policy, str):
        if policy == "hold":
            return (lambda k, s: 0), "always-hold"
        if policy == "random":
            rng = task.state.rng
            return (lambda k, s: int(randint(rng, 0, N))), "random"
        if policy == "hand":
            return (lambda k, s: int(hand_coded_action(s, N, M))), "hand-coded"
        raise ValueError(f"unknown keeper policy {policy!r}; choose one of: {', '.join(BENCHMARK_POLICIES)}, or pass a learner or a function")
    if hasattr(policy, "greedy_action") and hasattr(policy, "spec"):
        return _learner_policy(policy, task, seed), f"{getattr(policy, 'kind', 'learned')} learner"
    if callable(policy):
        return policy, getattr(policy, "__name__", "custom")
    raise TypeError(f"policy must be one of {BENCHMARK_POLICIES}, a learner (with greedy_action) or a function policy(keeper, state) -> action; got {type(policy).__name__}")


def record(keepers: int = 3, takers: int = 2, policy="hand", episodes: int = 1, seed: int = 0, field=20.0, server=9, turnover: int = 4, observation: str = "noisy", synch_mode: bool = False, max_episode_s: float | None = MAX_EPISODE_S, max_frames: int | None = None, label: str | None = None) -> Replay:
    """Play ``episodes`` episodes of ``policy`` keepers from world 0 of ``seed`` and record every cycle.

    ``max_frames`` stops early (the last episode is then cut short and not
    counted).  ``label`` names the policy in the replay's title.
    """
    if not isinstance(episodes, (int, np.integer)) or isinstance(episodes, bool) or episodes < 1:
        raise ValueError(f"the number of episodes must be a positive integer, got {episodes!r}")
    if max_frames is not None and (not isinstance(max_frames, (int, np.integer)) or max_frames < 1):
        raise ValueError(f"max_frames must be a positive integer or None, got {max_frames!r}")
    task = Keepaway(keepers, takers, field=field, server=server, turnover=turnover, policy="external", seed=seed, observation=observation, max_episode_s=max_episode_s, synch_mode=synch_mode)
    choose, name = _policy_function(policy, task, seed)
    N, P = task.keepers, task.keepers + task.takers
    S = task.state
    cols = {k: [] for k in ("cycle", "episode", "ball", "ball_vel", "pos", "vel", "body", "stamina", "effort", "recovery", "last_kind")}
    decider: list[int] = []
    action: list[int] = []
    durations: list[int] = []
    endings: list[int] = []
    ep = 0

    def snap():
        cols["cycle"].append(int(S.cycle[0]))
        cols["episode"].append(ep)
        cols["ball"].append(S.ball_pos[0].copy())
        cols["ball_vel"].append(S.ball_vel[0].copy())
        cols["pos"].append(S.pos[0].copy())
        cols["vel"].append(S.vel[0].copy())
        cols["body"].append(S.body[0].copy())
        cols["stamina"].append(S.stamina[0].copy())
        cols["effort"].append(S.effort[0].copy())
        cols["recovery"].append(S.recovery[0].copy())
        cols["last_kind"].append(S.last_kind[0].copy())
        decider.append(-1)
        action.append(-1)

    snap()
    pending = None
    while ep < episodes:
        ev = task.next_event(0, action=pending, max_cycles=1)
        pending = None
        if isinstance(ev, Decision):
            a = choose(ev.keeper, ev.state)
            if isinstance(a, (bool, np.bool_)) or not isinstance(a, (int, np.integer)) or not 0 <= a < N:
                raise ValueError(f"the policy chose {a!r} for keeper {ev.keeper + 1}; actions are integers 0..{N - 1}")
            decider[-1], action[-1] = ev.keeper, int(a)
            pending = int(a)
            continue
        if isinstance(ev, EpisodeEnd):
            durations.append(ev.duration)
            endings.append(ENDINGS.index(ev.ended))
            ep += 1
            if ep == episodes:
                break
        if max_frames is not None and len(decider) >= max_frames:
            break
        snap()
    T = len(decider)
    if len(durations) < ep or T == 0:  # pragma: no cover - defensive
        raise RuntimeError("recording produced no frames")
    keep = np.asarray(cols["episode"]) < len(durations)  # frames of a cut-short last episode are dropped
    arr = {k: np.asarray(v)[keep] for k, v in cols.items()}
    p = task.params
    kickable = p.kickable_margin + p.player_size + p.ball_size
    from intertask.viz.draw import holder_of

    holder = holder_of(arr["ball"], arr["pos"], N, kickable)
    if not keep.any():
        raise ValueError(f"max_frames={max_frames} ended the recording before the first episode finished")
    return Replay(
        keepers=N,
        takers=task.takers,
        length=task.config.length,
        width=task.config.width,
        server=p.version,
        seed=int(seed),
        policy=label or name,
        observation=observation,
        cycle=arr["cycle"].astype(np.int64),
        episode=arr["episode"].astype(np.int64),
        ball=arr["ball"],
        ball_vel=arr["ball_vel"],
        pos=arr["pos"].reshape(-1, P, 2),
        vel=arr["vel"].reshape(-1, P, 2),
        body=arr["body"].reshape(-1, P),
        stamina=arr["stamina"].reshape(-1, P),
        effort=arr["effort"].reshape(-1, P),
        recovery=arr["recovery"].reshape(-1, P),
        last_kind=arr["last_kind"].reshape(-1, P).astype(np.int64),
        holder=holder.astype(np.int64),
        decider=np.asarray(decider, dtype=np.int64)[keep],
        action=np.asarray(action, dtype=np.int64)[keep],
        durations=np.asarray(durations, dtype=np.int64),
        endings=np.asarray(endings, dtype=np.int64),
        kickable=float(kickable),
        player_size=float(p.player_size),
        ball_size=float(p.ball_size),
        visible_angle=float(p.visible_angle),
        stamina_max=float(p.stamina_max),
        extra={"field": [task.config.length, task.config.width], "turnover": int(turnover), "synch_mode": bool(synch_mode)},
    )
