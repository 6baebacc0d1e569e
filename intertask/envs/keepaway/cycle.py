"""Keepaway's compiled core: batched state, the cycle, the referee, the SMDP step.

One cycle of world ``b`` (``run_cycle`` / ``advance``):

1. every keeper thinks (``keeper()``); a keeper that can kick the ball makes
   a *decision* -- hold or pass(k) -- unless it is following through a pass
   that needs several kicks; a keeper whose policy is ``POLICY_EXTERNAL``
   hands that decision to the caller (:func:`advance` returns);
2. every taker thinks;
3. the commands are executed with the server's rules (whole-number power and
   direction, as the UvA client sends them), every object moves, collisions
   are resolved;
4. the referee (``KeepawayRef``) ends the episode when the ball has left the
   region ("o") or a taker has had the ball within 1.085 m for the turnover
   count ("t"), logs it, resets the field and the next episode starts in the
   same cycle;
5. stamina is updated.

The SMDP reward of a keeper's decision is the number of cycles since that
keeper's previous ball action (follow-through kicks count as actions, as in
the benchmark); the terminal reward of an episode is the cycles from the
keeper's last action to the episode's end.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
from numba import njit

from intertask._jit import kernel
from intertask.envs.keepaway.perception import INIT_THINK_PHASE, SAY_VEL, SAY_X, SAY_Y, TAKER_LAUNCH_THINKS, cycle_letter, fresh_see, late_see, pass_message, predict_belief, say_decode, see_update, senses_of, takes_heard_ball
from intertask.envs.keepaway.players import (
    NOT_COMPUTED,
    fastest_keeper_seen_by_keeper,
    fastest_opponent,
    hand_coded_action,
    keeper_state_vars,
    keeper_with_ball_command,
    keeper_without_ball_command,
    taker_command,
)
from intertask.envs.keepaway.predict import CMD_DASH, CMD_KICK, CMD_NONE, CMD_TURN, View, hypot, is_ang_in_interval, kick_dist, player_model, uva_dir
from intertask.envs.keepaway.skills import turn_body_to_point
from intertask.rng import randint, uniform
from intertask.sim.geometry import DEG, normalize_angle
from intertask.sim.params import ServerParams
from intertask.sim.physics import collisions, dash, kick, move_objects, turn, update_stamina
from intertask.sim.world import World, make_world

POLICY_HOLD = 0
POLICY_RANDOM = 1
POLICY_HAND = 2
POLICY_EXTERNAL = 3
POLICY_CODES = {"hold": POLICY_HOLD, "random": POLICY_RANDOM, "hand": POLICY_HAND, "external": POLICY_EXTERNAL}

EV_LIMIT = 0  # the cycle budget of the call ran out
EV_DECISION = 1  # an external keeper must choose an action (see ``pending``, ``obs``, ``reward``)
EV_EPISODE_END = 2  # an episode ended (see ``last_duration``, ``last_taken``, ``end_reward``)
EV_BAD_ACTION = -1

UNKNOWN_TIME = -1000
FASTEST_TO_RECOMPUTE = -2  # fastest_mate: no answer since the keeper's last see (-1 is "nobody")

ENDED_OUT = 0  # the ball left the region ("o" in the server's .kwy log)
ENDED_TAKEN = 1  # a taker won the ball ("t")
ENDED_LIMIT = 2  # the episode reached max_episode_cycles (not a server rule; see KeepawayConfig)


class KeepawayConfig(NamedTuple):
    """Task settings the compiled core reads (build it with :func:`make_config`)."""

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


class KeepawayState(NamedTuple):
    """Batched Keepaway state: world arrays (as :class:`~intertask.sim.world.World`) plus task state."""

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


def make_state(p: ServerParams, cfg: KeepawayConfig, n_worlds: int, seed: int, policies, first_world: int = 0) -> KeepawayState:
    """A batch of Keepaway worlds, each reset to the start of its first episode."""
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
    reset_all(p, cfg, S)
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


@njit(cache=True)  # slice copies need NRT; runs once per task
def reset_all(p, cfg, S):
    P = cfg.n_keepers + cfg.n_takers
    for b in range(S.ball_pos.shape[0]):
        reset_field(p, cfg, S, b)
        S.stuck[b, 0] = S.ball_pos[b, 0]
        S.stuck[b, 1] = S.ball_pos[b, 1]
        if cfg.noisy:
            S.see_offset[b] = randint(S.rng, b, 3)
            if cfg.synch_mode:
                # keepaway.sh's launch: the keepers' inits read at one think, the takers' 40 thinks later
                keepers_think = randint(S.rng, b, 3)
                takers_think = (keepers_think + TAKER_LAUNCH_THINKS) % 3
                for i in range(P):
                    S.see_phase[b, i] = INIT_THINK_PHASE[keepers_think if i < cfg.n_keepers else takers_think]
            for i in range(P):  # start from a perfect picture; the first see refreshes it anyway
                r = b * P + i
                S.bel_ball_pos[r] = S.ball_pos[b]
                S.bel_ball_vel[r] = S.ball_vel[b]
                S.bel_pos[r] = S.pos[b]
                S.bel_vel[r] = S.vel[b]
                S.bel_body[r] = S.body[b]
                S.bel_ls_pos[r] = S.pos[b]
                S.bel_ls_vel[r] = S.vel[b]
                S.bel_ls_body[r] = S.body[b]


@kernel
def reset_field(p, cfg, S, b):
    """KeepawayRef::resetField: keepers rotate through three corners (extra keepers near the
    centre), all takers in the fourth corner, the ball 4 m in from the first corner, at rest.
    Body directions are kept."""
    n = cfg.n_keepers
    hl = cfg.length / 2.0
    hw = cfg.width / 2.0
    k = randint(S.rng, b, n)
    for i in range(n):
        if k == 0:
            x = -hl + uniform(S.rng, b, 0.0, 3.0)
            y = -hw + uniform(S.rng, b, 0.0, 3.0)
        elif k == 1:
            x = hl - uniform(S.rng, b, 0.0, 3.0)
            y = -hw + uniform(S.rng, b, 0.0, 3.0)
        elif k == 2:
            x = hl - uniform(S.rng, b, 0.0, 3.0)
            y = hw - uniform(S.rng, b, 0.0, 3.0)
        else:
            x = uniform(S.rng, b, -1.0, 1.0)
            y = uniform(S.rng, b, -1.0, 1.0)
        S.pos[b, i, 0] = x
        S.pos[b, i, 1] = y
        k = (k + 1) % n
    for j in range(cfg.n_takers):
        i = n + j
        S.pos[b, i, 0] = -hl + uniform(S.rng, b, 0.0, 3.0)
        S.pos[b, i, 1] = hw - uniform(S.rng, b, 0.0, 3.0)
    P = n + cfg.n_takers
    for i in range(P):
        S.vel[b, i, 0] = 0.0
        S.vel[b, i, 1] = 0.0
        S.acc[b, i, 0] = 0.0
        S.acc[b, i, 1] = 0.0
        if cfg.stamina_recovery_on_reset:
            S.stamina[b, i] = p.stamina_max
            S.recovery[b, i] = 1.0
            S.effort[b, i] = p.effort_init
            S.capacity[b, i] = p.stamina_capacity
    S.ball_pos[b, 0] = -hl + 4.0
    S.ball_pos[b, 1] = -hw + 4.0
    S.ball_vel[b, 0] = 0.0
    S.ball_vel[b, 1] = 0.0
    S.ball_acc[b, 0] = 0.0
    S.ball_acc[b, 1] = 0.0
    S.take_time[b] = 0
    S.episode_start[b] = S.cycle[b]


@kernel
def referee(p, cfg, S, b):
    """BallStuckRef (if enabled) then KeepawayRef; True when the episode ended."""
    bx = S.ball_pos[b, 0]
    by = S.ball_pos[b, 1]
    if cfg.ball_stuck_area > 0.0 and cfg.drop_ball_time > 0:
        if hypot(bx - S.stuck[b, 0], by - S.stuck[b, 1]) <= cfg.ball_stuck_area:
            S.stuck[b, 2] += 1.0
            if S.stuck[b, 2] >= cfg.drop_ball_time:
                S.stuck[b, 0] = bx
                S.stuck[b, 1] = by
                S.stuck[b, 2] = 0.0
                S.ball_vel[b, 0] = 0.0  # awardDropBall at the same spot
                S.ball_vel[b, 1] = 0.0
        else:
            S.stuck[b, 0] = bx
            S.stuck[b, 1] = by
            S.stuck[b, 2] = 0.0
    inside = abs(bx) < cfg.length / 2.0 and abs(by) < cfg.width / 2.0
    if not inside:
        _end_episode(p, cfg, S, b, ENDED_OUT)
        return True
    if S.take_time[b] >= cfg.turnover_cycles:  # tested before this cycle's possession update
        _end_episode(p, cfg, S, b, ENDED_TAKEN)
        return True
    if cfg.max_episode_cycles > 0 and S.cycle[b] - S.episode_start[b] >= cfg.max_episode_cycles:
        _end_episode(p, cfg, S, b, ENDED_LIMIT)
        return True
    kmax = cfg.possession_radius if cfg.possession_radius > 0.0 else kick_dist(p)
    keeper_poss = False
    for i in range(cfg.n_keepers + cfg.n_takers):
        if hypot(S.pos[b, i, 0] - bx, S.pos[b, i, 1] - by) < kmax:
            if i < cfg.n_keepers:
                keeper_poss = True
            else:
                keeper_poss = False
                S.take_time[b] += 1
                break
    if keeper_poss:
        S.take_time[b] = 0
    return False


@kernel
def _end_episode(p, cfg, S, b, taken):
    now = S.cycle[b]
    S.last_duration[b] = now - S.episode_start[b]
    S.last_taken[b] = taken
    S.episodes[b] += 1
    for k in range(cfg.n_keepers):
        S.said_pass[b, k] = 0  # the new episode's referee message resets what the players heard
        t_last = S.t_last_action[b, k]
        S.end_reward[b, k] = now - t_last if t_last != UNKNOWN_TIME else -1
        S.t_last_action[b, k] = UNKNOWN_TIME
        S.last_action[b, k] = -1
    reset_field(p, cfg, S, b)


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
    """The physics arrays of the state as a :class:`~intertask.sim.world.World`."""
    return World(S.ball_pos, S.ball_vel, S.ball_acc, S.pos, S.vel, S.acc, S.body, S.stamina, S.effort, S.recovery, S.capacity, S.rng, S.cycle)


@kernel
def _begin_cycle(p, cfg, S, b):
    P = cfg.n_keepers + cfg.n_takers
    if cfg.noisy:
        Bel = belief_view(S)
        E = senses_of(S)
        k = player_model(p)
        for i in range(P):
            r = b * P + i
            fastest = -1
            see = fresh_see(E, b, i)
            if not see:
                # The opponent heuristic needs the fastest opponent of the old estimate: the
                # cache still holds last cycle's answers, computed on exactly that estimate.
                if i < cfg.n_keepers:
                    fastest = fastest_opponent(k, Bel, r, cfg.n_keepers, P, S.cyc_cache)
                else:
                    fastest = fastest_opponent(k, Bel, r, 0, cfg.n_keepers, S.cyc_cache)
            predict_belief(k, cfg, E, Bel, b, i, fastest)
            if see and i < cfg.n_keepers and _see_after_sense(cfg, E, b):
                S.kstage[b, i] = 0  # this keeper decides once on the prediction, then on the see
                _hear_pass(cfg, S, Bel, b, i)  # heard with the sense_body, before that see
            elif see:
                see_update(k, cfg, E, Bel, b, i)
                _new_picture(cfg, S, b, i)
            elif i < cfg.n_keepers:
                _hear_pass(cfg, S, Bel, b, i)
            S.cyc_cache[r, :, :] = NOT_COMPUTED
    else:
        S.cyc_cache[b, :, :] = NOT_COMPUTED
    S.phase[b] = 0


@njit(cache=True, inline="always")
def _see_after_sense(cfg, E, b):
    """Asynchronous runs (every player in phase 4): the see of cycle B arrives 50 ms after its
    sense_body, and the UvA player decides after each message -- twice that cycle."""
    return not cfg.synch_mode and cycle_letter(E, b) == 1


@kernel
def _searching(cfg, S, b, i):
    """Noisy mode: player i's confidences were reset and this first cycle brought it no see."""
    return cfg.noisy and S.episode_start[b] == S.cycle[b] and not fresh_see(S, b, i)


@njit(cache=True, inline="always")
def _set_cmd(S, b, i, kind, v1, v2):
    S.cmd_kind[b, i] = kind
    S.cmd_v1[b, i] = v1
    S.cmd_v2[b, i] = v2


@kernel
def _say(p, cfg, S, b, k, kind, v1, v2):
    """Keeper k's say message of this cycle, made after its first decision of the cycle.

    The benchmark players say something every cycle (``shallISaySomething``
    with hear_decay 1), once: a second decision in the same cycle (before and
    after a see) says nothing new.  Only a pass is kept -- the ball after the
    kick, as the keeper predicts it -- because it is the only message a
    teammate's world model takes (see ``_hear_pass``).  Noisy mode only.
    Called by the ball decisions (the only ones that kick) and, to mark the
    cycle as said, by a decision before a see that did not kick and by a
    decision after the think; a keeper that does not say in a cycle is not
    heard the next.
    """
    now = S.cycle[b]
    if not cfg.noisy or S.said_cycle[b, k] == now:
        return
    S.said_cycle[b, k] = now
    S.said_pass[b, k] = 0
    if kind != CMD_KICK or S.hold_back[b, k]:
        return  # no kick, or the client holds this cycle's commands back, its say message with them
    V, r = view_of(cfg, S, b, k)
    is_pass, x, y, vx, vy = pass_message(p, V, r, k, v1, v2)
    if is_pass:  # kept as the listeners will read it
        S.said_pass[b, k] = 1
        S.said_ball[b, k, 0] = say_decode(x, SAY_X[0], SAY_X[1])
        S.said_ball[b, k, 1] = say_decode(y, SAY_Y[0], SAY_Y[1])
        S.said_ball[b, k, 2] = say_decode(vx, SAY_VEL[0], SAY_VEL[1])
        S.said_ball[b, k, 3] = say_decode(vy, SAY_VEL[0], SAY_VEL[1])


@kernel
def _hear_pass(cfg, S, Bel, b, i):
    """Keeper i, with no see of this cycle yet, hears last cycle's messages of its teammates.

    rcssserver delivers a player one teammate message a cycle in full
    (hear_max 1), chosen at random among those said (``AudioSenderPlayerv8``),
    and every teammate says one, so a given teammate is heard with
    probability 1 / (keepers - 1).  UvA's ``WMBallInfo::process`` takes a
    heard pass if the observer has no change information of the ball this
    cycle (here: no see yet; a see that loses that information beyond 20 m
    is not counted), its estimate of the ball's velocity is more than
    0.3 m/cycle off and the ball is more than 3 m away; the estimate then
    becomes the announced ball.  The random draw is made only when some teammate's pass
    would be taken, so the rest of the run does not depend on it.
    """
    N = cfg.n_keepers
    r = b * (N + cfg.n_takers) + i
    then = S.cycle[b] - 1
    wanted = 0  # bit j: teammate j's pass of last cycle would be taken
    for j in range(N):
        if j != i and S.said_cycle[b, j] == then and S.said_pass[b, j] == 1 and takes_heard_ball(Bel, r, i, S.said_ball[b, j, 2], S.said_ball[b, j, 3]):
            wanted |= 1 << j
    if wanted == 0:
        return
    h = randint(S.rng, b, N - 1)
    j = h if h < i else h + 1  # the teammate whose message came through
    if (wanted >> j) & 1:
        _new_picture(cfg, S, b, i)
        Bel.ball_pos[r, 0] = S.said_ball[b, j, 0]
        Bel.ball_pos[r, 1] = S.said_ball[b, j, 1]
        Bel.ball_vel[r, 0] = S.said_ball[b, j, 2]
        Bel.ball_vel[r, 1] = S.said_ball[b, j, 3]


@kernel
def _ball_action_command(p, cfg, S, b, k, action):
    """Record keeper ``k``'s ball action, work out its command and say it; returns the command.

    Alone, for a decision before a see that arrives later in the cycle (its
    command is never sent); :func:`apply_keeper_action` also sends it.
    """
    _record_action(S, b, k, action)
    V, vb = view_of(cfg, S, b, k)
    kind, v1, v2 = keeper_with_ball_command(player_model(p), V, vb, k, action, cfg.n_keepers, cfg.n_keepers + cfg.n_takers, S.kidx[b], S.dk[b])
    _say(p, cfg, S, b, k, kind, v1, v2)
    return kind, v1, v2


@kernel
def apply_keeper_action(p, cfg, S, b, k, action):
    """Record keeper ``k``'s ball action of this cycle and turn it into a command."""
    kind, v1, v2 = _ball_action_command(p, cfg, S, b, k, action)
    _set_cmd(S, b, k, kind, v1, v2)


@kernel
def _search_ball(p, cfg, S, b, i):
    """searchBall: turn about 60 degrees per cycle, towards the side the ball was last on."""
    V, vb = view_of(cfg, S, b, i)
    now = S.cycle[b]
    body = V.body[vb, i]
    px = V.pos[vb, i, 0]
    py = V.pos[vb, i, 1]
    if now - S.search[b, i, 0] > 3:
        a_ball = uva_dir(V.ball_pos[vb, 0] - px, V.ball_pos[vb, 1] - py)
        S.search[b, i, 1] = 1.0 if is_ang_in_interval(a_ball, body, normalize_angle(body + 180.0)) else -1.0
    S.search[b, i, 0] = now
    g = normalize_angle(body + 60.0 * S.search[b, i, 1]) * DEG
    kind, v1, v2 = turn_body_to_point(player_model(p), V, vb, i, px + math.cos(g), py + math.sin(g), 1)
    _set_cmd(S, b, i, kind, v1, v2)


@kernel
def _record_action(S, b, k, action):
    S.last_action[b, k] = action
    S.t_last_action[b, k] = S.cycle[b]


@kernel
def _policy_action(cfg, S, b, k):
    pol = S.policy[k]
    if pol == POLICY_HOLD:
        return 0
    if pol == POLICY_RANDOM:
        return randint(S.rng, b, cfg.n_keepers)
    return hand_coded_action(S.obs[b], cfg.n_keepers, cfg.n_takers)


@kernel
def _decide_before_see(p, cfg, S, b, k):
    """The decision a keeper makes on its predicted picture, before a see that arrives later in
    the cycle (asynchronous runs, cycle B).  Its command is replaced by the next decision's, but
    it is a real SMDP step: the learner is asked, and the follow-through and the time of the last
    action are updated.  True when an external decision is needed."""
    if S.episode_start[b] == S.cycle[b]:
        _say(p, cfg, S, b, k, CMD_NONE, 0.0, 0.0)
        return False  # confidences were just reset: the player would only search
    return _decide_unsent(p, cfg, S, b, k, False)


@kernel
def _decide_after_think(p, cfg, S, b, k):
    """The decision a keeper makes on a see that reached it after the cycle's think
    (synchronous runs, phase 1, cycle B; see ``perception.late_see``).

    The UvA client decides on every new see (``KeepawayPlayer::mainLoop``), but it has sent this
    cycle's commands with its ``(done)`` and sends at most one set a cycle, so the command is
    never sent; like the decision before a see it is a real SMDP step, and a pass chosen here is
    what the next cycle's decision follows through.  It says nothing either: the keeper said its
    message with the think's decision.  True when an external decision is needed."""
    _say(p, cfg, S, b, k, CMD_NONE, 0.0, 0.0)  # marks this cycle's message, if the think's decision did not
    return _decide_unsent(p, cfg, S, b, k, True)


@kernel
def _decide_unsent(p, cfg, S, b, k, keeps_fastest):
    """keeper() for a decision whose command is never sent (see the two callers): only a ball
    decision leaves a trace (the SMDP step, the follow-through, the say message) -- and, with
    ``keeps_fastest`` (a decision on a see), the answer to who is fastest, which the next cycle,
    without a see of its own, goes on with (see _new_picture)."""
    V, vb = view_of(cfg, S, b, k)
    if hypot(V.pos[vb, k, 0] - V.ball_pos[vb, 0], V.pos[vb, k, 1] - V.ball_pos[vb, 1]) >= kick_dist(p):
        _say(p, cfg, S, b, k, CMD_NONE, 0.0, 0.0)  # it would intercept or get open: no pass to announce
        if keeps_fastest and not _searching(cfg, S, b, k):
            _fastest_mate(p, cfg, S, b, k, V, vb)
        return False
    return _keeper_with_ball(p, cfg, S, b, k, False)


@kernel
def _keeper_with_ball(p, cfg, S, b, k, send):
    """keeperWithBall: follow a pass through, or ask the policy; ``send`` the command or not.

    True when an external decision is needed first (``pre_see`` marks one whose command will
    not be sent)."""
    now = S.cycle[b]
    t_last = S.t_last_action[b, k]
    if t_last != UNKNOWN_TIME and t_last == now - 1 and S.last_action[b, k] > 0:
        action = S.last_action[b, k]  # follow-through of a pass
    else:
        V, vb = view_of(cfg, S, b, k)
        keeper_state_vars(V, vb, cfg.n_keepers, cfg.n_takers, S.obs[b], S.kidx[b], S.tidx[b], S.dk[b], S.dt[b])
        if S.policy[k] == POLICY_EXTERNAL:
            S.pending[b] = k
            S.pre_see[b] = 0 if send else 1
            S.reward[b] = -1 if t_last == UNKNOWN_TIME else now - t_last
            return True
        action = _policy_action(cfg, S, b, k)
    if send:
        apply_keeper_action(p, cfg, S, b, k, action)
    else:
        _ball_action_command(p, cfg, S, b, k, action)
    return False


@kernel
def _keeper_think(p, cfg, S, b, k):
    """keeper() for keeper k; True when an external decision is needed first."""
    N = cfg.n_keepers
    P = N + cfg.n_takers
    now = S.cycle[b]
    if S.kstage[b, k] == 0:
        S.kstage[b, k] = 2
        if _decide_before_see(p, cfg, S, b, k):
            S.phase[b] = k  # think again for this keeper after the answer
            return True
    if S.kstage[b, k] == 2:
        see_update(player_model(p), cfg, senses_of(S), belief_view(S), b, k)
        _new_picture(cfg, S, b, k)
        S.cyc_cache[b * P + k, :, :] = NOT_COMPUTED
        S.kstage[b, k] = 1
    if _searching(cfg, S, b, k):
        _search_ball(p, cfg, S, b, k)
        return False
    V, vb = view_of(cfg, S, b, k)
    if hypot(V.pos[vb, k, 0] - V.ball_pos[vb, 0], V.pos[vb, k, 1] - V.ball_pos[vb, 1]) < kick_dist(p):
        return _keeper_with_ball(p, cfg, S, b, k, True)
    fastest = _fastest_mate(p, cfg, S, b, k, V, vb)
    kind, v1, v2 = keeper_without_ball_command(player_model(p), V, vb, k, fastest, N, P, cfg.length, cfg.width, now, S.cyc_cache, S.icpt_mem[b], k)
    _set_cmd(S, b, k, kind, v1, v2)
    return False


@kernel
def _fastest_mate(p, cfg, S, b, k, V, vb):
    """The keeper that keeper k, without the ball, takes as fastest to it in picture ``V[vb]``.

    Noisy mode answers from the kept answer while it is fresh and keeps a new one (see
    :func:`_new_picture`); full state computes it afresh every time."""
    fastest = S.fastest_mate[b, k]
    if fastest == FASTEST_TO_RECOMPUTE:
        fastest = fastest_keeper_seen_by_keeper(player_model(p), V, vb, k, cfg.n_keepers, cfg.n_keepers + cfg.n_takers, S.cyc_cache)
        if cfg.noisy:
            S.fastest_mate[b, k] = fastest
    return fastest


@kernel
def _new_picture(cfg, S, b, i):
    """Keeper i's world model changed beyond its own prediction: a see, a heard ball, its own kick.

    UvA's ``getFastestInSetTo`` keeps its answer as a *feature* stamped with
    the times of the last see and of the last heard information it used, and
    answers from it again until either is newer or the client's own kick was
    performed (``WorldModel::isFeatureRelevant``).  So in a cycle with none of
    these -- one cycle in three, without a see -- a keeper without the ball
    goes on with the teammate it found fastest last cycle: a receiver that did
    not hear the pass gets open for one more cycle before it runs for the ball.
    """
    if i < cfg.n_keepers:
        S.fastest_mate[b, i] = FASTEST_TO_RECOMPUTE


@kernel
def _takers_think(p, cfg, S, b):
    """Takers think; then the sees that arrive after this cycle's think are taken in."""
    N = cfg.n_keepers
    P = N + cfg.n_takers
    now = S.cycle[b]
    for i in range(N, P):
        if _searching(cfg, S, b, i):
            _search_ball(p, cfg, S, b, i)
            continue
        V, vb = view_of(cfg, S, b, i)
        kind, v1, v2 = taker_command(player_model(p), V, vb, i, N, P, now, S.cyc_cache, S.icpt_mem[b], i, S.tidx[b], S.dt[b])
        _set_cmd(S, b, i, kind, v1, v2)
    if cfg.noisy and cfg.synch_mode:
        Bel = belief_view(S)
        E = senses_of(S)
        for i in range(P):  # sees that arrive after this cycle's think (applied before the next one)
            if late_see(E, b, i):
                see_update(player_model(p), cfg, E, Bel, b, i)
                _new_picture(cfg, S, b, i)
                S.cyc_cache[b * P + i, :, :] = NOT_COMPUTED  # answers of the estimate before this see
    S.phase[b] = N + 1


@kernel
def _finish_cycle(p, cfg, S, b):
    """Commands run, the world moves, the referee judges. True at an episode end."""
    P = cfg.n_keepers + cfg.n_takers
    W = world_of(S)
    for i in range(P):
        kind = S.cmd_kind[b, i]
        if S.hold_back[b, i]:
            S.hold_back[b, i] = 0
            kind = CMD_NONE
        S.kick_failed[b, i] = 0
        S.last_kind[b, i] = kind
        S.last_v1[b, i] = S.cmd_v1[b, i]
        S.last_v2[b, i] = S.cmd_v2[b, i]
        # the UvA client prints commands with %d: power and direction truncate towards zero
        if kind == CMD_TURN:
            turn(p, W, b, i, float(int(S.cmd_v1[b, i])))
        elif kind == CMD_DASH:
            dash(p, W, b, i, float(int(S.cmd_v1[b, i])), 0.0)
        elif kind == CMD_KICK:
            if kick(p, W, b, i, float(int(S.cmd_v1[b, i])), float(int(S.cmd_v2[b, i]))):
                _new_picture(cfg, S, b, i)  # a performed kick makes UvA recompute its features
            elif cfg.noisy:
                # the ball was out of reach: sense_body's kick count does not move, so the
                # client leaves the kick out of its ball prediction (and may hold back, see hold_back)
                S.kick_failed[b, i] = 1
                S.last_kind[b, i] = CMD_NONE
        S.cmd_kind[b, i] = 0
    move_objects(p, W, b)
    collisions(p, W, b)
    S.cycle[b] += 1
    ended = referee(p, cfg, S, b)
    for i in range(P):
        update_stamina(p, W, b, i)
    S.phase[b] = -1
    return ended


@kernel
def advance(p, cfg, S, b, action, max_cycles):
    """Run world ``b`` to its next event; ``action`` answers a pending decision (else ignored).

    Returns EV_DECISION, EV_EPISODE_END, EV_LIMIT (``max_cycles`` cycles
    passed) or EV_BAD_ACTION (the action is outside 0..N-1; nothing changed).
    """
    N = cfg.n_keepers
    if S.pending[b] >= 0:
        if action < 0 or action >= N:
            return EV_BAD_ACTION
        k = S.pending[b]
        S.pending[b] = -1
        if S.pre_see[b]:
            S.pre_see[b] = 0
            _ball_action_command(p, cfg, S, b, k, action)  # its command would be replaced by the next decision's
        else:
            apply_keeper_action(p, cfg, S, b, k, action)
    start = S.cycle[b]
    while S.cycle[b] - start < max_cycles:
        if S.phase[b] < 0:
            _begin_cycle(p, cfg, S, b)
        while S.phase[b] < N:
            k = S.phase[b]
            S.phase[b] = k + 1
            if _keeper_think(p, cfg, S, b, k):
                return EV_DECISION
        if S.phase[b] == N:
            _takers_think(p, cfg, S, b)
        while S.phase[b] <= 2 * N:  # phase N + 1 + k: keeper k's decision on a see after the think
            k = S.phase[b] - N - 1
            S.phase[b] += 1
            if cfg.noisy and cfg.synch_mode and late_see(senses_of(S), b, k) and _decide_after_think(p, cfg, S, b, k):
                return EV_DECISION
        if _finish_cycle(p, cfg, S, b):
            return EV_EPISODE_END
    return EV_LIMIT


@kernel
def run_episodes(p, cfg, S, n_episodes, durations, taken, max_cycles):
    """Play ``n_episodes`` more episodes in every world with the keepers' internal policies.

    Writes episode e of world b to ``durations[b, e]`` (cycles) and
    ``taken[b, e]`` (ENDED_OUT, ENDED_TAKEN or ENDED_LIMIT); stops a world early after
    ``max_cycles`` cycles.  Returns the number of cycles simulated.
    """
    total = 0
    for b in range(S.ball_pos.shape[0]):
        done = 0
        start = S.cycle[b]
        while done < n_episodes and S.cycle[b] - start < max_cycles:
            ev = advance(p, cfg, S, b, 0, max_cycles - (S.cycle[b] - start))
            if ev == EV_EPISODE_END:
                durations[b, done] = S.last_duration[b]
                taken[b, done] = S.last_taken[b]
                done += 1
            elif ev == EV_DECISION:  # an external keeper in an internal run: hold
                advance(p, cfg, S, b, 0, 0)
        total += S.cycle[b] - start
    return total


@kernel
def run_cycles(p, cfg, S, n_cycles):
    """Advance every world by ``n_cycles`` cycles with the internal policies; returns episodes ended."""
    ended = 0
    for b in range(S.ball_pos.shape[0]):
        stop = S.cycle[b] + n_cycles
        while S.cycle[b] < stop:
            ev = advance(p, cfg, S, b, 0, stop - S.cycle[b])
            if ev == EV_EPISODE_END:
                ended += 1
            elif ev == EV_DECISION:
                advance(p, cfg, S, b, 0, 0)
    return ended
