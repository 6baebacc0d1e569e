"""Keepaway's referee (rcssserver's ``KeepawayRef`` and ``BallStuckRef``), compiled.

* :func:`reset_field` -- ``KeepawayRef::resetField``, the start of every
  episode; :func:`reset_all` also gives each world, once, its see schedule
  (the noisy mode's phases: keepaway.sh's launch in synchronous mode).
* :func:`referee` -- after each cycle's movement: the ball out of the region
  ends the episode as :data:`ENDED_OUT`, a taker in possession for the
  turnover count as :data:`ENDED_TAKEN`, the ``max_episode_cycles`` guard as
  :data:`ENDED_LIMIT`; a ball stuck in one place is dropped (11.0+).
* :func:`end_episode` -- logs the episode (``last_duration``, ``last_taken``,
  the keepers' terminal rewards) and resets the field: the next episode
  starts in the same cycle, as on the server.
"""

from __future__ import annotations

from numba import njit

from intertask._jit import inlined, kernel
from intertask.envs.keepaway.state import UNKNOWN_TIME
from intertask.players.perception import INIT_THINK_PHASE, TAKER_LAUNCH_THINKS
from intertask.players.predict import hypot, kick_dist
from intertask.rng import randint, uniform

ENDED_OUT = 0  # the ball left the region ("o" in the server's .kwy log)
ENDED_TAKEN = 1  # a taker won the ball ("t")
ENDED_LIMIT = 2  # the episode reached max_episode_cycles (not a server rule; see KeepawayConfig)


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


@inlined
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
        end_episode(p, cfg, S, b, ENDED_OUT)
        return True
    if S.take_time[b] >= cfg.turnover_cycles:  # tested before this cycle's possession update
        end_episode(p, cfg, S, b, ENDED_TAKEN)
        return True
    if cfg.max_episode_cycles > 0 and S.cycle[b] - S.episode_start[b] >= cfg.max_episode_cycles:
        end_episode(p, cfg, S, b, ENDED_LIMIT)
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
def end_episode(p, cfg, S, b, taken):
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
