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

Which keeper is "fastest" is decided as the UvA world model decides it
(``createInterceptFeatures``): the first future cycle t <= 30 at which some
keeper is predicted to reach the ball's position at t in at most t cycles,
each player simulating itself exactly and the others with a simpler model.
The per-cycle tables of predicted cycles (player, t) are shared between all
players that look at the same view.
"""

from __future__ import annotations

from intertask._jit import kernel
from intertask.envs.keepaway.predict import (
    EPSILON,
    ball_pred,
    cycles_to_point,
    other_player_start,
    hypot,
    kick_dist,
)
from intertask.envs.keepaway.skills import (
    closest_in_range,
    get_open,
    hold_ball,
    intercept,
    kick_to,
    mark_most_open_opponent,
    sort_closest_to,
    turn_body_to_ball,
)
from intertask.sim.geometry import angle_between

NOT_COMPUTED = -1000000  # cache sentinel: predicted cycles may be negative
PASS_END_SPEED = 1.2  # PlayerSettings pass_end_speed (the compiled default; player.conf is not read)
HOLD_DIST_KEEPER = 0.7
HOLD_DIST_TAKER = 0.3
HORIZON = 30  # player_when_to_intercept


@kernel
def cached_cycles(p, V, vb, o, t, cache, is_opponent):
    """Cycles for player ``o`` (as *another* player) to reach the ball's position at ``t``.

    ``cache[vb]`` holds this cycle's answers of view ``vb`` (NOT_COMPUTED
    marks a missing one).  ``is_opponent`` only matters for information older
    than 3 cycles, which the noisy mode's per-observer rows can have; in the
    full-state view, shared by both teams, every age is 0.
    """
    k = cache[vb, o, t]
    if k == NOT_COMPUTED:
        bx, by, _, _ = ball_pred(p, V.ball_pos[vb, 0], V.ball_pos[vb, 1], V.ball_vel[vb, 0], V.ball_vel[vb, 1], t)
        px, py, vx, vy, body, n0 = other_player_start(V, vb, o, is_opponent, bx, by)
        k = cycles_to_point(p, px, py, vx, vy, body, bx, by, False, n0)
        cache[vb, o, t] = k
    return k


@kernel
def _self_cycles(p, V, vb, o, tx, ty):
    return cycles_to_point(p, V.pos[vb, o, 0], V.pos[vb, o, 1], V.vel[vb, o, 0], V.vel[vb, o, 1], V.body[vb, o], tx, ty, True, 0)


@kernel
def fastest_keeper_seen_by_keeper(p, V, vb, me, n_keepers, n_players, cache):
    """getFastestInSetTo(TEAMMATES, BALL) in keeper ``me``'s world model (-1 if none)."""
    smax = p.player_speed_max
    bx0 = V.ball_pos[vb, 0]
    by0 = V.ball_pos[vb, 1]
    bvx = V.ball_vel[vb, 0]
    bvy = V.ball_vel[vb, 1]
    fast_team = -1
    for t in range(HORIZON + 1):
        pbx, pby, _, _ = ball_pred(p, bx0, by0, bvx, bvy, t)
        min_opp = 100
        for o in range(n_players - 1, n_keepers - 1, -1):  # opponents first, high numbers first
            if hypot(V.pos[vb, o, 0] - pbx, V.pos[vb, o, 1] - pby) / smax < t + 1:
                k = cached_cycles(p, V, vb, o, t, cache, True)
                if k < min_opp:
                    min_opp = k
        min_team = 100
        for o in range(n_keepers - 1, -1, -1):
            if hypot(V.pos[vb, o, 0] - pbx, V.pos[vb, o, 1] - pby) / smax < t + 1:
                k = _self_cycles(p, V, vb, o, pbx, pby) if o == me else cached_cycles(p, V, vb, o, t, cache, False)
                if k < min_team:
                    min_team = k
                    fast_team = o
        if min_team <= t or t == HORIZON:
            return fast_team
        if min_opp <= t:
            # a taker gets there first: the keeper fastest to that taker's point
            best = -1
            n_min = 100
            for o in range(n_keepers - 1, -1, -1):
                if hypot(V.pos[vb, o, 0] - pbx, V.pos[vb, o, 1] - pby) / smax < n_min:
                    k = _self_cycles(p, V, vb, o, pbx, pby) if o == me else cached_cycles(p, V, vb, o, t, cache, False)
                    if k < n_min:
                        n_min = k
                        best = o
            return best
    return fast_team


@kernel
def fastest_opponent(p, V, vb, opp_lo, opp_hi, cache):
    """getFastestInSetTo(OPPONENTS, BALL): the first t at which an opponent (players
    opp_lo..opp_hi-1) is predicted to reach the ball's position at t (-1 if none)."""
    smax = p.player_speed_max
    bx0 = V.ball_pos[vb, 0]
    by0 = V.ball_pos[vb, 1]
    bvx = V.ball_vel[vb, 0]
    bvy = V.ball_vel[vb, 1]
    fast = -1
    for t in range(HORIZON + 1):
        pbx, pby, _, _ = ball_pred(p, bx0, by0, bvx, bvy, t)
        min_opp = 100
        for o in range(opp_hi - 1, opp_lo - 1, -1):
            if hypot(V.pos[vb, o, 0] - pbx, V.pos[vb, o, 1] - pby) / smax < t + 1:
                k = cached_cycles(p, V, vb, o, t, cache, True)
                if k < min_opp:
                    min_opp = k
                    fast = o
        if min_opp <= t:
            return fast
    return fast


@kernel
def cycles_to_ball(p, V, vb, o, cache):
    """predictNrCyclesToObject(o, BALL) for another player ``o`` (101 if unknown or far)."""
    if o < 0:
        return 101
    bx0 = V.ball_pos[vb, 0]
    by0 = V.ball_pos[vb, 1]
    bvx = V.ball_vel[vb, 0]
    bvy = V.ball_vel[vb, 1]
    ox = V.pos[vb, o, 0]
    oy = V.pos[vb, o, 1]
    if hypot(ox - bx0, oy - by0) > 40.0:
        return 101
    if hypot(bvx, bvy) < 0.01:
        return cached_cycles(p, V, vb, o, 0, cache, False)
    t = 0
    res = 100
    qx = 0.0
    qy = 0.0
    prx = -1000.0
    pry = -1000.0
    while t <= res and t < HORIZON and hypot(qx - prx, qy - pry) > EPSILON:
        t += 1
        prx = qx
        pry = qy
        qx, qy, _, _ = ball_pred(p, bx0, by0, bvx, bvy, t)
        if hypot(ox - qx, oy - qy) / p.player_speed_max < t + 1:
            res = cached_cycles(p, V, vb, o, t, cache, False)
    return res


@kernel
def keeper_state_vars(V, vb, n_keepers, n_takers, out, kidx, tidx, dk, dt):
    """WorldModel::keeperStateVars: the 4N + 2M - 3 variables seen by the keeper with the ball.

    Returns the index of K1, the keeper closest to the ball.  ``kidx``,
    ``tidx``, ``dk``, ``dt`` are scratch arrays of length N and M; on return
    ``kidx`` holds K1..KN and ``tidx`` T1..TM.
    """
    n = n_keepers
    m = n_takers
    bx = V.ball_pos[vb, 0]
    by = V.ball_pos[vb, 1]
    pb, _ = closest_in_range(V, vb, 0, n, bx, by, -1)
    px = V.pos[vb, pb, 0]
    py = V.pos[vb, pb, 1]
    for i in range(n):
        kidx[i] = i
    for j in range(m):
        tidx[j] = n + j
    sort_closest_to(V, vb, kidx, n, px, py, dk)
    sort_closest_to(V, vb, tidx, m, px, py, dt)
    c = 0
    out[c] = hypot(px, py)
    c += 1
    for i in range(1, n):
        out[c] = dk[i]
        c += 1
    for j in range(m):
        out[c] = dt[j]
        c += 1
    for i in range(1, n):
        out[c] = hypot(V.pos[vb, kidx[i], 0], V.pos[vb, kidx[i], 1])
        c += 1
    for j in range(m):
        out[c] = hypot(V.pos[vb, tidx[j], 0], V.pos[vb, tidx[j], 1])
        c += 1
    for i in range(1, n):
        kx = V.pos[vb, kidx[i], 0]
        ky = V.pos[vb, kidx[i], 1]
        best = hypot(V.pos[vb, tidx[0], 0] - kx, V.pos[vb, tidx[0], 1] - ky)
        for j in range(1, m):
            d = hypot(V.pos[vb, tidx[j], 0] - kx, V.pos[vb, tidx[j], 1] - ky)
            if d < best:
                best = d
        out[c] = best
        c += 1
    for i in range(1, n):
        kx = V.pos[vb, kidx[i], 0] - px
        ky = V.pos[vb, kidx[i], 1] - py
        best = angle_between(kx, ky, V.pos[vb, tidx[0], 0] - px, V.pos[vb, tidx[0], 1] - py)
        for j in range(1, m):
            a = angle_between(kx, ky, V.pos[vb, tidx[j], 0] - px, V.pos[vb, tidx[j], 1] - py)
            if a < best:
                best = a
        out[c] = best
        c += 1
    return pb


@kernel
def hand_coded_action(state, n_keepers, n_takers):
    """HandCodedAgent::handCoded: hold unless the nearest taker is within 5 m, then the best
    of hold (score 90) and pass(Ki) scored 4 * min_dist(Ki,T) + min_ang(Ki,K1,T)."""
    n = n_keepers
    m = n_takers
    if state[n] > 5.0:  # dist(K1,T1)
        return 0
    dist_base = 1 + (n - 1) + m + (n - 1) + m
    ang_base = dist_base + (n - 1)
    best = 0
    best_score = 90.0
    for i in range(1, n):
        score = 4.0 * state[dist_base + i - 1] + state[ang_base + i - 1]
        if score > best_score:
            best_score = score
            best = i
    return best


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

