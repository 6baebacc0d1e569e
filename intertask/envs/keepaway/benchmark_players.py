"""Keepers and takers of the benchmark (keepaway 0.6 ``KeepawayPlayer.cc``), compiled.

Per cycle every player looks at its view of the field and chooses one body
command.

Keeper (``KeepawayPlayer::keeper``)::

    if the ball is kickable (closer than 1.085 m):  keeperWithBall -- the decision point
    elif I am the fastest keeper to the ball:         intercept      ("GoToBall")
    else:                                            GetOpen towards the least congested
                                                     grid point with an open pass lane

Taker (``KeepawayPlayer::taker``)::

    if the ball is kickable and I am the taker closest to it:  holdBall(0.3)
    elif more than 2 takers and I am not one of the 2 closest to the ball:
                                                   mark the most open keeper
    elif another taker is the closest player and has the ball: face the ball
    else:                                          intercept

Which keeper is "fastest" is UvA's answer (:mod:`intertask.players.interception`);
the skills are :mod:`intertask.players.skills`.  What the keeper with the
ball decides is the task's policy (:mod:`.policies`); this module turns the
decision into a command.
"""

from __future__ import annotations

from intertask._jit import kernel
from intertask.players.interception import cycles_to_ball, fastest_opponent
from intertask.players.predict import ball_pred, hypot, kick_dist
from intertask.players.skills import closest_in_range, get_open, hold_ball, intercept, kick_to, mark_most_open_opponent, sort_closest_to, turn_body_to_ball

PASS_END_SPEED = 1.2  # PlayerSettings pass_end_speed (the compiled default; player.conf is not read)
HOLD_DIST_KEEPER = 0.7
HOLD_DIST_TAKER = 0.3


@kernel
def keeper_with_ball_command(p, V, vb, me, action, n_keepers, n_players, kidx, dk):
    """interpretKeeperAction: holdBall(0.7), or kickTo the ``action``-th closest teammate at 1.2 m/s end speed."""
    if action == 0:
        return hold_ball(p, V, vb, me, 1.0, n_keepers, n_players, HOLD_DIST_KEEPER)
    for i in range(n_keepers):
        kidx[i] = i
    sort_closest_to(V, vb, kidx, n_keepers, V.pos[vb, me, 0], V.pos[vb, me, 1], dk)
    tgt = kidx[action]
    return kick_to(p, V, vb, me, n_keepers, n_players, V.pos[vb, tgt, 0], V.pos[vb, tgt, 1], PASS_END_SPEED)


@kernel
def keeper_without_ball_command(p, V, vb, me, fastest, n_keepers, n_players, length, width, now, cache, mem, mi):
    """GoToBall for the keeper that believes itself ``fastest``, GetOpen for the others."""
    if fastest == me:
        return intercept(p, V, vb, me, 1.0, n_keepers, n_players, now, mem, mi)
    n = cycles_to_ball(p, V, vb, fastest, cache)
    fx, fy, _, _ = ball_pred(p, V.ball_pos[vb, 0], V.ball_pos[vb, 1], V.ball_vel[vb, 0], V.ball_vel[vb, 1], n)
    return get_open(p, V, vb, me, n_players, n_keepers, n_players, length, width, fx, fy)


@kernel
def taker_command(p, V, vb, me, n_keepers, n_players, now, cache, mem, mi, tidx, dt):
    """KeepawayPlayer::taker for taker ``me`` (a world index >= n_keepers)."""
    kmax = kick_dist(p)
    bx = V.ball_pos[vb, 0]
    by = V.ball_pos[vb, 1]
    n_takers = n_players - n_keepers
    if hypot(V.pos[vb, me, 0] - bx, V.pos[vb, me, 1] - by) < kmax:
        closest_taker, _ = closest_in_range(V, vb, n_keepers, n_players, bx, by, -1)
        if closest_taker == me:
            return hold_ball(p, V, vb, me, -1.0, 0, n_keepers, HOLD_DIST_TAKER)
    if n_takers > 2:
        for j in range(n_takers):
            tidx[j] = n_keepers + j
        sort_closest_to(V, vb, tidx, n_takers, bx, by, dt)
        if tidx[0] != me and tidx[1] != me:
            with_ball = fastest_opponent(p, V, vb, 0, n_keepers, cache)
            return mark_most_open_opponent(p, V, vb, me, -1.0, with_ball, n_keepers, n_players)
    # closest player of all to the ball: keepers are visited before takers on ties
    best_t, d_t = closest_in_range(V, vb, n_keepers, n_players, bx, by, -1)
    best_k, d_k = closest_in_range(V, vb, 0, n_keepers, bx, by, -1)
    if best_t >= 0 and best_t != me and d_t < d_k and d_t < kmax:
        return turn_body_to_ball(p, V, vb, me)
    return intercept(p, V, vb, me, -1.0, 0, n_keepers, now, mem, mi)
