"""Keepaway's batched state: the task settings, the arrays, and the views of them.

:class:`KeepawayConfig` holds the task settings the compiled code reads (built
and validated by :func:`.env.make_task_config`); :class:`KeepawayState` holds
``n_worlds`` worlds: the physics arrays of :class:`~intertask.sim.rcss.world.World`,
this cycle's commands, the keepers' decision bookkeeping, the referee's
counters, the outputs of the SMDP interface, and -- in the noisy observation
mode -- each player's emulated world model (:mod:`intertask.players.perception`).
Every array has the world index first.

The views (:func:`view_of` and the others) are the same arrays seen as what
a player reads (a :class:`~intertask.players.predict.View`) or as what the
physics moves (a ``World``); they are compiled inline into their callers.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
from numba import njit

from intertask.players.interception import NOT_COMPUTED
from intertask.players.predict import View
from intertask.sim.rcss.params import ServerParams
from intertask.sim.rcss.world import World, make_world

UNKNOWN_TIME = -1000  # t_last_action, said_cycle: no such event this episode
FASTEST_TO_RECOMPUTE = -2  # fastest_mate: no answer since the keeper's last see (-1 is "nobody")


class KeepawayConfig(NamedTuple):
    """Task settings the compiled code reads (build it with :func:`.env.make_task_config`)."""

    n_keepers: int
    n_takers: int
    length: float  # keepaway_length (x extent), metres
    width: float  # keepaway_width (y extent), metres
    turnover_cycles: int  # KeepawayRef TURNOVER_TIME: 4 since rcssserver 10.0.4, 5 before
    ball_stuck_area: float  # BallStuckRef (11.0+); 0 disables it
    drop_ball_time: int  # BallStuckRef cycles; 0 disables it
    stamina_recovery_on_reset: bool  # rcssserver 12+ refills stamina at every reset
    noisy: bool  # players decide on emulated UvA world models (see perception.py), not the true state
    max_episode_cycles: int  # a guard, not a server rule: end an episode this long (0 = never)
    synch_mode: bool  # noisy mode's see schedule of a synchronous-mode run (phases set by keepaway.sh's launch)
    possession_radius: float  # KeepawayRef's possession distance; 0 = the kickable area (1.085 m, rcssserver >= 10.0.4)
    # Diagnostics, not the model (benchmarks/diagnostics/; 0 = off, the model):
    back_dash_paths: int = 0  # bit t set: a keeper's negative dash tagged t (players.skills.DASH_*) pushes backwards by the v9 rule
    extra_ball_decision: int = 0  # decisions.EXTRA_*: the keeper with the ball decides a second time, unsent, in the named case


class KeepawayState(NamedTuple):
    """Batched Keepaway state: world arrays (as :class:`~intertask.sim.rcss.world.World`) plus task state."""

    ball_pos: np.ndarray
    ball_vel: np.ndarray
    ball_acc: np.ndarray
    pos: np.ndarray
    vel: np.ndarray
    acc: np.ndarray
    body: np.ndarray
    stamina: np.ndarray
    effort: np.ndarray
    recovery: np.ndarray
    capacity: np.ndarray
    rng: np.ndarray
    cycle: np.ndarray
    # this cycle's commands
    cmd_kind: np.ndarray  # (B, P)
    cmd_v1: np.ndarray
    cmd_v2: np.ndarray
    # keepers' decision bookkeeping
    policy: np.ndarray  # (N,) policy code of each keeper
    last_action: np.ndarray  # (B, N), -1 = none this episode
    t_last_action: np.ndarray  # (B, N), UNKNOWN_TIME = none this episode
    # players' persistent memory (intercept statics): time, x, y
    icpt_mem: np.ndarray  # (B, P, 3)
    # referee
    take_time: np.ndarray  # (B,)
    episode_start: np.ndarray  # (B,)
    episodes: np.ndarray  # (B,) episodes finished
    stuck: np.ndarray  # (B, 3): anchor x, anchor y, count
    # progress through a cycle
    phase: np.ndarray  # (B,) stage of the cycle: -1 not begun, k < N keeper k thinks, N takers, N + 1 + k keeper k's decision after the think
    pending: np.ndarray  # (B,) keeper awaiting an external action, -1 = none
    # outputs of the SMDP interface
    obs: np.ndarray  # (B, n_vars) state variables of the pending decision
    reward: np.ndarray  # (B,) reward of the pending decision (-1 at an episode's first decision)
    end_reward: np.ndarray  # (B, N) terminal rewards of the last episode (-1: keeper never acted)
    last_duration: np.ndarray  # (B,) cycles
    last_taken: np.ndarray  # (B,) how the last episode ended: ENDED_OUT, ENDED_TAKEN or ENDED_LIMIT
    # noisy observation mode: each player's world model, rows b * P + i (one dummy row otherwise)
    bel_ball_pos: np.ndarray
    bel_ball_vel: np.ndarray
    bel_pos: np.ndarray
    bel_vel: np.ndarray
    bel_body: np.ndarray
    bel_ls_pos: np.ndarray
    bel_ls_vel: np.ndarray
    bel_ls_body: np.ndarray
    bel_ls_age: np.ndarray
    bel_ls_pos_age: np.ndarray
    see_offset: np.ndarray  # (B,) cycle c is A, B or C of the see pattern as (c - see_offset) % 3 is 0, 1, 2
    see_phase: np.ndarray  # (B, P) each player's see phase 1..4 (see perception.py)
    last_kind: np.ndarray  # (B, P) the command each player executed last cycle
    last_v1: np.ndarray
    last_v2: np.ndarray
    kick_failed: np.ndarray  # (B, P) noisy mode: the last command was a kick the server did not perform
    hold_back: np.ndarray  # (B, P) noisy mode: the client sends nothing this cycle (see perception.predict_belief)
    said_cycle: np.ndarray  # (B, N) noisy mode: the cycle of each keeper's last say message
    said_pass: np.ndarray  # (B, N) 1 = that message announced a pass: the ball in said_ball
    said_ball: np.ndarray  # (B, N, 4) x, y, vx, vy of the ball after the announced kick
    fastest_mate: np.ndarray  # (B, N) noisy mode: the teammate each keeper last found fastest to the ball (FASTEST_TO_RECOMPUTE: none since its last see)
    search: np.ndarray  # (B, P, 2) searchBall statics: time of the last search, turn sign
    zero_age: np.ndarray  # (B, P) zeros: the information ages of the full-state view
    kstage: np.ndarray  # (B, N) asynchronous noisy mode, cycle B: 0 = decide before the see, 2 = see to apply, 1 = done
    pre_see: np.ndarray  # (B,) the pending decision is the one before the see (its command is never sent)
    # per-cycle caches and scratch
    cyc_cache: np.ndarray  # (views, P, 31) predicted cycles of player o to the ball at t
    kidx: np.ndarray
    tidx: np.ndarray
    dk: np.ndarray
    dt: np.ndarray


def n_state_vars(n_keepers: int, n_takers: int) -> int:
    return 4 * n_keepers + 2 * n_takers - 3


def new_state(p: ServerParams, cfg: KeepawayConfig, n_worlds: int, seed: int, policies, first_world: int = 0) -> KeepawayState:
    """The arrays of a batch of Keepaway worlds, before the referee's first reset (see :func:`.cycle.make_state`)."""
    B = n_worlds
    N = cfg.n_keepers
    M = cfg.n_takers
    P = N + M
    policy = np.asarray(policies, dtype=np.int64)
    world = make_world(p, B, P, seed, first_world)
    world.body[:, N:] = 180.0  # takers enter facing the other way
    S = KeepawayState(
        **world._asdict(),
        cmd_kind=np.zeros((B, P), dtype=np.int64),
        cmd_v1=np.zeros((B, P)),
        cmd_v2=np.zeros((B, P)),
        policy=policy,
        last_action=np.full((B, N), -1, dtype=np.int64),
        t_last_action=np.full((B, N), UNKNOWN_TIME, dtype=np.int64),
        icpt_mem=np.full((B, P, 3), -1000.0),
        take_time=np.zeros(B, dtype=np.int64),
        episode_start=np.zeros(B, dtype=np.int64),
        episodes=np.zeros(B, dtype=np.int64),
        stuck=np.zeros((B, 3)),
        phase=np.full(B, -1, dtype=np.int64),
        pending=np.full(B, -1, dtype=np.int64),
        obs=np.zeros((B, n_state_vars(N, M))),
        reward=np.zeros(B, dtype=np.int64),
        end_reward=np.full((B, N), -1, dtype=np.int64),
        last_duration=np.zeros(B, dtype=np.int64),
        last_taken=np.zeros(B, dtype=np.int64),
        **_belief_arrays(B * P if cfg.noisy else 1, P),
        see_offset=np.zeros(B, dtype=np.int64),
        see_phase=np.full((B, P), 4, dtype=np.int64),
        last_kind=np.zeros((B, P), dtype=np.int64),
        last_v1=np.zeros((B, P)),
        last_v2=np.zeros((B, P)),
        kick_failed=np.zeros((B, P), dtype=np.int64),
        hold_back=np.zeros((B, P), dtype=np.int64),
        said_cycle=np.full((B, N), UNKNOWN_TIME, dtype=np.int64),
        said_pass=np.zeros((B, N), dtype=np.int64),
        said_ball=np.zeros((B, N, 4)),
        fastest_mate=np.full((B, N), FASTEST_TO_RECOMPUTE, dtype=np.int64),
        search=np.full((B, P, 2), -1000.0),
        zero_age=np.zeros((B, P), dtype=np.int64),
        kstage=np.ones((B, N), dtype=np.int64),
        pre_see=np.zeros(B, dtype=np.int64),
        cyc_cache=np.full((B * P if cfg.noisy else B, P, 31), NOT_COMPUTED, dtype=np.int64),
        kidx=np.zeros((B, N), dtype=np.int64),
        tidx=np.zeros((B, M), dtype=np.int64),
        dk=np.zeros((B, N)),
        dt=np.zeros((B, M)),
    )
    return S


def _belief_arrays(n_rows: int, P: int) -> dict:
    return dict(
        bel_ball_pos=np.zeros((n_rows, 2)),
        bel_ball_vel=np.zeros((n_rows, 2)),
        bel_pos=np.zeros((n_rows, P, 2)),
        bel_vel=np.zeros((n_rows, P, 2)),
        bel_body=np.zeros((n_rows, P)),
        bel_ls_pos=np.zeros((n_rows, P, 2)),
        bel_ls_vel=np.zeros((n_rows, P, 2)),
        bel_ls_body=np.zeros((n_rows, P)),
        bel_ls_age=np.zeros((n_rows, P), dtype=np.int64),
        bel_ls_pos_age=np.zeros((n_rows, P), dtype=np.int64),
    )


@njit(cache=True, inline="always")
def full_view(S):
    """The true state as a :class:`View` (full-state observation)."""
    return View(S.ball_pos, S.ball_vel, S.pos, S.vel, S.body, S.pos, S.vel, S.body, S.zero_age, S.zero_age)


@njit(cache=True, inline="always")
def belief_view(S):
    """The players' world models as a :class:`View` (row b * P + i is player i of world b)."""
    return View(S.bel_ball_pos, S.bel_ball_vel, S.bel_pos, S.bel_vel, S.bel_body, S.bel_ls_pos, S.bel_ls_vel, S.bel_ls_body, S.bel_ls_age, S.bel_ls_pos_age)


@njit(cache=True, inline="always")
def view_of(cfg, S, b, i):
    """(view, row) through which player ``i`` of world ``b`` sees the field."""
    if cfg.noisy:
        return belief_view(S), b * (cfg.n_keepers + cfg.n_takers) + i
    return full_view(S), b


@njit(cache=True, inline="always")
def world_of(S):
    """The physics arrays of the state as a :class:`~intertask.sim.rcss.world.World`."""
    return World(S.ball_pos, S.ball_vel, S.ball_acc, S.pos, S.vel, S.acc, S.body, S.stamina, S.effort, S.recovery, S.capacity, S.rng, S.cycle)


@njit(cache=True, inline="always")
def set_cmd(S, b, i, kind, v1, v2):
    S.cmd_kind[b, i] = kind
    S.cmd_v1[b, i] = v1
    S.cmd_v2[b, i] = v2
