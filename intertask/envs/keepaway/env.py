"""Keepaway N vs M: the task object and its native SMDP interface.

Description
    N keepers try to keep the ball inside an L x W region (20 m x 20 m by
    default) away from M takers, on the physics of the RoboCup Soccer Server
    (:mod:`intertask.sim.rcss`).  Players other than the learners play the UT-Austin
    benchmark behaviour (keepaway 0.6): keepers without the ball intercept it
    (the fastest one) or get open, takers chase (the two closest) or mark.

Decisions (actions)
    Only a keeper that can kick the ball decides, every cycle while it can,
    except while it follows through a pass that needs several kicks.  Its
    choices are ``0 = hold`` and ``k = pass(K{k+1})``, the k-th closest
    teammate, k = 1..N-1.

Observation
    The 4N + 2M - 3 benchmark state variables of
    :mod:`intertask.envs.keepaway.variables`, computed from the deciding
    keeper's picture of the field.  Every player -- learner or not -- decides
    on its own picture:

    * ``observation="noisy"`` (the default): an emulation of the benchmark
      players' UvA world model fed by what rcssserver sends a player with
      360-degree vision -- distances quantized, directions rounded to a
      degree, a see message on two cycles of every three and the client's
      predictions in between (:mod:`intertask.players.perception`).  This is what the papers'
      players saw: their "360-degree vision" is still the server's quantized
      vision, not the true state.
    * ``observation="full"``: the true state, every cycle.  Beware that the
      benchmark takers, given perfect information, are easily frozen by a
      keeper that holds the ball: each turns after the juggled ball every
      cycle and never dashes, so always-hold and hand-coded episodes last
      minutes instead of seconds (the aijunbai/keepaway full-state logs show
      the same effect, 16.7 s always-hold against 2.9 s).

Reward
    The number of cycles (100 ms each) since the deciding keeper's previous
    ball action; at the episode's end each keeper that acted receives the
    cycles from its last action to the end.  Episodes are undiscounted.

Episode end
    The ball leaves the region ("out"), or a taker has been within the
    kickable distance (1.085 m) of the ball for ``turnover`` consecutive
    cycles ("taken"; 4 since rcssserver 10.0.4, 5 before).  The field is reset
    at once (keepers rotate through three corners, takers in the fourth, the
    ball 4 m in from the first corner) and the next episode starts in the same
    cycle, as the server's keepaway referee does.

Arguments
    ``keepers``, ``takers``, ``field`` (a side, or ``(length, width)``),
    ``server`` (9 or 19, or a :class:`~intertask.sim.ServerParams`),
    ``turnover``, ``policy`` (one name for every keeper or one per keeper:
    ``hold``, ``random``, ``hand`` or ``external``), ``n_worlds``, ``seed``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from intertask.envs.keepaway import cycle
from intertask.envs.keepaway.decisions import EXTRA_DECISIONS, EXTRA_NONE
from intertask.envs.keepaway.policies import POLICY_CODES, POLICY_EXTERNAL
from intertask.envs.keepaway.state import KeepawayConfig
from intertask.envs.keepaway.variables import StateVariable, action_names, state_variables
from intertask.players.skills import DASH_PATHS
from intertask.sim.rcss.params import ServerParams, server_params

MIN_FIELD_SIDE = 8.0  # the corners' 3 m start areas and the ball's spot 4 m in from a corner must be distinct
PITCH = (105.0, 68.0)
POLICIES = ("hold", "random", "hand", "external")


def keepaway_server_params(server) -> ServerParams:
    """The server parameter set with the settings of keepaway.sh (stamina_inc_max 3500, 360-degree vision)."""
    p = server if isinstance(server, ServerParams) else server_params(server)
    return p._replace(stamina_inc_max=3500.0, visible_angle=360.0)


def _metres(v, what: str) -> float:
    """A side of the field as a float, or a ValueError naming what is wrong with it."""
    if isinstance(v, (bool, np.bool_)) or not isinstance(v, (int, float, np.integer, np.floating)):
        raise ValueError(f"field {what} must be a number of metres, got {v!r} of type {type(v).__name__}")
    if not np.isfinite(v):
        raise ValueError(f"field {what} must be a finite number of metres, got {v!r}")
    return float(v)


def _field(field) -> tuple[float, float]:
    if isinstance(field, (tuple, list)):
        if len(field) != 2:
            raise ValueError(f"field must be one side length or (length, width), got {field!r}")
        length, width = _metres(field[0], "length"), _metres(field[1], "width")
    else:
        length = width = _metres(field, "side")
    for name, v, limit in (("length", length, PITCH[0]), ("width", width, PITCH[1])):
        if v < MIN_FIELD_SIDE:
            raise ValueError(
                f"field {name} {v:g} m is too small for the start positions: keepers start within 3 m of three "
                f"corners and the ball 4 m in from the first one, so each side must be at least {MIN_FIELD_SIDE:g} m"
            )
        if v > limit:
            raise ValueError(f"field {name} {v:g} m does not fit on the {PITCH[0]:g} m x {PITCH[1]:g} m pitch")
    return length, width


def _policy_codes(policy, keepers: int) -> list[int]:
    names = [policy] * keepers if isinstance(policy, str) else list(policy)
    if len(names) != keepers:
        raise ValueError(f"policy lists {len(names)} keepers' policies, the task has {keepers} keepers")
    codes = []
    for name in names:
        if name not in POLICY_CODES:
            raise ValueError(f"unknown keeper policy {name!r}; choose one of: {', '.join(POLICIES)}")
        codes.append(POLICY_CODES[name])
    return codes


OBSERVATIONS = ("full", "noisy")


ENDINGS = ("out", "taken", "limit")  # indexed by referee.ENDED_OUT, ENDED_TAKEN, ENDED_LIMIT
MAX_EPISODE_S = 600.0


def make_task_config(keepers: int, takers: int, field=20.0, server=9, turnover: int = 4, observation: str = "noisy", max_episode_s: float | None = MAX_EPISODE_S, synch_mode: bool = False, possession_radius: float | None = None) -> tuple[ServerParams, KeepawayConfig]:
    """Validated (params, config) for N vs M Keepaway.

    ``max_episode_s`` is a guard, not a rule of the server: an episode that
    reaches it ends as "limit" (and is counted as such).  Normal episodes last
    seconds; on rcssserver 19 the benchmark takers cannot dash backwards and
    in about one always-hold episode in 2,000 they freeze next to a keeper
    that holds the ball, which without the guard would never end.  ``None``
    turns it off.

    ``synch_mode`` gives the noisy observation the see schedule of a
    synchronous-mode server run (``server::synch_mode=1``) started by
    keepaway.sh: each player keeps the visual phase it connected with, one
    for the keepers and, 40 pre-game thinks later, one for the takers
    (``perception.INIT_THINK_PHASE``).  keepaway.sh runs
    asynchronously by default (``False``); the rcssserver 19 reference numbers
    in the research notes were measured in synchronous mode.

    ``possession_radius`` is the distance (m) within which the keepaway
    referee counts a player as touching the ball; ``None`` = the kickable
    area, 1.085 m, as rcssserver has done since 10.0.4.  Its NEWS for 10.0.4
    says the area used before "was too small" without giving the old value,
    so the papers' 9.4.5 referee differed here by an unknown amount; this
    knob exists to study that (see the README), not as a calibrated setting.
    """
    for name, v in (("keepers", keepers), ("takers", takers)):
        if isinstance(v, (bool, np.bool_)) or not isinstance(v, (int, np.integer)):
            raise ValueError(f"{name} must be an integer (a number of players), got {v!r} of type {type(v).__name__}")
    if keepers < 2:
        raise ValueError(f"Keepaway needs at least 2 keepers (one to hold, one to pass to), got keepers={keepers!r}")
    if takers < 1:
        raise ValueError(f"Keepaway needs at least 1 taker, got takers={takers!r}")
    if keepers + takers > 22:
        raise ValueError(f"the server has 22 player slots; {keepers} keepers + {takers} takers is too many")
    if turnover not in (4, 5):
        raise ValueError(f"turnover must be 4 (rcssserver >= 10.0.4) or 5 (older servers), got {turnover!r}")
    if observation not in OBSERVATIONS:
        raise ValueError(f"unknown observation mode {observation!r}; choose one of: {', '.join(OBSERVATIONS)}")
    if not isinstance(synch_mode, (bool, np.bool_)):
        raise ValueError(f"synch_mode must be True or False, got {synch_mode!r} of type {type(synch_mode).__name__}")
    if synch_mode and observation != "noisy":
        raise ValueError(f"synch_mode is the see schedule of the noisy observation; observation={observation!r} has none (use observation='noisy' or synch_mode=False)")
    if possession_radius is not None and not (isinstance(possession_radius, (int, float, np.floating)) and not isinstance(possession_radius, bool) and np.isfinite(possession_radius) and possession_radius > 0):
        raise ValueError(f"possession_radius must be a positive distance in metres or None (the kickable area), got {possession_radius!r}")
    if max_episode_s is not None and (isinstance(max_episode_s, (bool, np.bool_)) or not isinstance(max_episode_s, (int, float, np.integer, np.floating)) or not (np.isfinite(max_episode_s) and max_episode_s > 0)):
        raise ValueError(f"max_episode_s must be a positive number of seconds or None, got {max_episode_s!r}")
    length, width = _field(field)
    p = keepaway_server_params(server)
    modern = p.version >= 11
    cfg = KeepawayConfig(
        n_keepers=int(keepers),
        n_takers=int(takers),
        length=length,
        width=width,
        turnover_cycles=int(turnover),
        ball_stuck_area=3.0 if modern else 0.0,  # BallStuckRef exists since rcssserver 11
        drop_ball_time=100 if p.version >= 12 else (200 if modern else 0),
        stamina_recovery_on_reset=p.version >= 12,
        noisy=observation == "noisy",
        max_episode_cycles=0 if max_episode_s is None else int(round(max_episode_s * p.cycles_per_second)),
        synch_mode=bool(synch_mode),
        possession_radius=0.0 if possession_radius is None else float(possession_radius),
    )
    return p, cfg


@dataclass(frozen=True)
class Decision:
    """A keeper's pending decision in world ``world``."""

    world: int
    keeper: int  # 0-based keeper index (keeper ``keeper + 1``)
    state: np.ndarray
    reward: int  # cycles since this keeper's previous action; -1 at its first decision of an episode
    cycle: int


@dataclass(frozen=True)
class EpisodeEnd:
    world: int
    duration: int  # cycles
    ended: str  # "out" (the ball left the region), "taken" (a taker won it) or "limit" (max_episode_s)
    keeper_rewards: np.ndarray  # (N,) cycles from each keeper's last action to the end; -1 if it never acted
    cycle: int

    @property
    def taken(self) -> bool:
        return self.ended == "taken"


class Keepaway:
    """N vs M Keepaway in ``n_worlds`` independent worlds (see the module docstring)."""

    def __init__(self, keepers: int = 3, takers: int = 2, field=20.0, server=9, turnover: int = 4, policy="hand", n_worlds: int = 1, seed: int = 0, first_world: int = 0, observation: str = "noisy", max_episode_s: float | None = MAX_EPISODE_S, synch_mode: bool = False, possession_radius: float | None = None):
        self.params, self.config = make_task_config(keepers, takers, field, server, turnover, observation, max_episode_s, synch_mode, possession_radius)
        self.observation = observation
        if not isinstance(n_worlds, (int, np.integer)) or n_worlds < 1:
            raise ValueError(f"n_worlds must be a positive integer, got {n_worlds!r}")
        if not isinstance(seed, (int, np.integer)) or seed < 0:
            raise ValueError(f"seed must be a non-negative integer, got {seed!r}")
        self.policy_codes = _policy_codes(policy, keepers)
        self.seed = int(seed)
        self.state = cycle.make_state(self.params, self.config, int(n_worlds), self.seed, self.policy_codes, first_world)
        self.variables: tuple[StateVariable, ...] = state_variables(keepers, takers, self.config.length, self.config.width)
        self.actions: tuple[str, ...] = action_names(keepers)

    # ------------------------------------------------------------------ description
    @property
    def keepers(self) -> int:
        return self.config.n_keepers

    @property
    def takers(self) -> int:
        return self.config.n_takers

    @property
    def n_worlds(self) -> int:
        return self.state.ball_pos.shape[0]

    @property
    def n_actions(self) -> int:
        return self.config.n_keepers

    @property
    def name(self) -> str:
        """The task as a learner's weight file names it: ``keepaway-3v2``."""
        return f"keepaway-{self.config.n_keepers}v{self.config.n_takers}"

    def describe(self) -> str:
        c = self.config
        return f"keepaway {c.n_keepers}v{c.n_takers} {c.length:g}x{c.width:g} m, server {self.params.version}, {self.observation} observation"

    @property
    def task_options(self) -> dict:
        """What rebuilds this task (saved in learner files): keepers, takers, field, server, turnover, observation, synch_mode."""
        c = self.config
        return {
            "keepers": c.n_keepers, "takers": c.n_takers, "field": [float(c.length), float(c.width)],
            "server": int(self.params.version), "turnover": int(c.turnover_cycles), "observation": self.observation,
            "synch_mode": bool(c.synch_mode),
        }

    # the fields a learner's TaskSpec reads (intertask.learners.TaskSpec.coerce(task))
    @property
    def n_agents(self) -> int:
        return self.config.n_keepers

    @property
    def variable_names(self) -> tuple[str, ...]:
        return tuple(v.name for v in self.variables)

    @property
    def tile_widths(self) -> tuple[float, ...]:
        return tuple(v.tile_width for v in self.variables)

    @property
    def max_values(self) -> tuple[float, ...]:
        return tuple(v.max_value for v in self.variables)

    @property
    def action_names(self) -> tuple[str, ...]:
        return self.actions

    @property
    def cycles(self) -> np.ndarray:
        """Simulated cycles so far in each world."""
        return self.state.cycle.copy()

    # ------------------------------------------------------------------ diagnostics
    def set_diagnostic(self, back_dash: tuple[str, ...] = (), extra_ball_decision: str | None = None) -> None:
        """Turn this task into a diagnostic variant -- *not the model* (``benchmarks/diagnostics/``).

        ``back_dash`` names skill paths (of :data:`~intertask.players.skills.DASH_PATHS`:
        ``intercept``, ``close``, ``getopen``, ``collide``) whose keepers' negative-power
        dashes push backwards by the v9 rule (twice the stamina) on any server; every other
        dash is clamped as the server clamps it.  ``extra_ball_decision`` (one of
        :data:`~intertask.envs.keepaway.decisions.EXTRA_DECISIONS`) has the keeper with the
        ball decide a second time, unsent, in that case; it plays built-in policies only.
        Empty arguments give the model back.
        """
        back_dash = (back_dash,) if isinstance(back_dash, str) else tuple(back_dash)
        unknown = [x for x in back_dash if x not in DASH_PATHS]
        if unknown:
            raise ValueError(f"unknown back-dash skill path(s) {unknown}; choose from {', '.join(DASH_PATHS)}")
        if extra_ball_decision is not None and extra_ball_decision not in EXTRA_DECISIONS:
            raise ValueError(f"unknown extra_ball_decision {extra_ball_decision!r}; choose None or one of: {', '.join(EXTRA_DECISIONS)}")
        if extra_ball_decision is not None and POLICY_EXTERNAL in self.policy_codes:
            raise ValueError("extra_ball_decision plays the built-in keeper policies only; this task has an external keeper")
        mask = sum(1 << int(DASH_PATHS[x]) for x in set(back_dash))
        extra = EXTRA_NONE if extra_ball_decision is None else EXTRA_DECISIONS[extra_ball_decision]
        self.config = self.config._replace(back_dash_paths=mask, extra_ball_decision=extra)

    # ------------------------------------------------------------------ internal policies
    def run_episodes(self, n: int, max_cycles: int = 10**12):
        """Play ``n`` episodes in every world.

        Returns (durations in cycles, endings) of shape (n_worlds, n); an
        ending is an index into :data:`ENDINGS` (0 out, 1 taken, 2 limit).
        """
        if not isinstance(n, (int, np.integer)) or n < 1:
            raise ValueError(f"the number of episodes must be a positive integer, got {n!r}")
        if POLICY_EXTERNAL in self.policy_codes:
            raise ValueError("run_episodes plays the built-in policies; a keeper with policy 'external' needs next_event()")
        dur = np.zeros((self.n_worlds, n), dtype=np.int64)
        ended = np.zeros((self.n_worlds, n), dtype=np.int64)
        cycle.run_episodes(self.params, self.config, self.state, int(n), dur, ended, int(max_cycles))
        return dur, ended

    # ------------------------------------------------------------------ SMDP interface
    def next_event(self, world: int = 0, action: int | None = None, max_cycles: int = 10**9):
        """Advance ``world`` to its next event and describe it.

        Answer a pending :class:`Decision` with ``action``; returns the next
        :class:`Decision` or :class:`EpisodeEnd` (or ``None`` when
        ``max_cycles`` cycles passed without one).
        """
        S = self.state
        if not 0 <= world < self.n_worlds:
            raise IndexError(f"world {world} does not exist (n_worlds={self.n_worlds})")
        pending = int(S.pending[world])
        if pending >= 0:
            if action is None:
                raise ValueError(f"keeper {pending + 1} is waiting for an action in world {world}; pass action=0..{self.n_actions - 1}")
            if not isinstance(action, (int, np.integer)) or not 0 <= int(action) < self.n_actions:
                raise ValueError(f"action {action!r} is out of range: {self.keepers}v{self.takers} Keepaway has actions 0..{self.n_actions - 1} ({', '.join(self.actions)})")
        ev = cycle.advance(self.params, self.config, S, int(world), -1 if action is None else int(action), int(max_cycles))
        if ev == cycle.EV_DECISION:
            return Decision(world, int(S.pending[world]), S.obs[world].copy(), int(S.reward[world]), int(S.cycle[world]))
        if ev == cycle.EV_EPISODE_END:
            return EpisodeEnd(world, int(S.last_duration[world]), ENDINGS[int(S.last_taken[world])], S.end_reward[world].copy(), int(S.cycle[world]))
        return None
