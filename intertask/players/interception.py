"""Who reaches the ball first, as the UvA world model predicts it (keepaway 0.6), compiled.

Which player is "fastest" to the ball is decided as the UvA world model
decides it (``createInterceptFeatures`` / ``getFastestInSetTo``): the first
future cycle t <= 30 at which some player of a set is predicted to reach the
ball's position at t in at most t cycles, each player simulating itself
exactly and the others with a simpler model (:func:`~.predict.cycles_to_point`).
The per-cycle tables of predicted cycles (player, t) are shared between all
players that look at the same view (``cache[vb]``, :data:`NOT_COMPUTED` marks
an entry not computed yet this cycle).

Teams are contiguous ranges of player indices: the first team is players
0..n-1, the second n..P-1 (Keepaway's keepers and takers, HFO's offense and
defense).
"""

from __future__ import annotations

from intertask._jit import kernel
from intertask.players.predict import EPSILON, ball_pred, cycles_to_point, hypot, other_player_start

NOT_COMPUTED = -1000000  # cache sentinel: predicted cycles may be negative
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
def fastest_teammate(p, V, vb, me, n_mates, n_players, cache):
    """getFastestInSetTo(TEAMMATES, BALL) in player ``me``'s world model (-1 if none).

    The teammates are players 0..n_mates-1 and ``me`` one of them; the opponents n_mates..n_players-1.
    """
    smax = p.player_speed_max
    bx0 = V.ball_pos[vb, 0]
    by0 = V.ball_pos[vb, 1]
    bvx = V.ball_vel[vb, 0]
    bvy = V.ball_vel[vb, 1]
    fast_team = -1
    for t in range(HORIZON + 1):
        pbx, pby, _, _ = ball_pred(p, bx0, by0, bvx, bvy, t)
        min_opp = 100
        for o in range(n_players - 1, n_mates - 1, -1):  # opponents first, high numbers first
            if hypot(V.pos[vb, o, 0] - pbx, V.pos[vb, o, 1] - pby) / smax < t + 1:
                k = cached_cycles(p, V, vb, o, t, cache, True)
                if k < min_opp:
                    min_opp = k
        min_team = 100
        for o in range(n_mates - 1, -1, -1):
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
            for o in range(n_mates - 1, -1, -1):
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
