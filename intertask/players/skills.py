"""The benchmark players' skills (keepaway 0.6 ``BasicPlayer.cc``), compiled.

Each skill looks at a view ``V`` (row ``vb``; see :mod:`.predict`) from the
point of view of player ``me`` and returns one body command
``(kind, value1, value2)``: ``(CMD_TURN, moment, 0)``, ``(CMD_DASH, power,
tag)`` (the skill path, ``DASH_*`` below), ``(CMD_KICK, power, direction)`` or
``(CMD_NONE, 0, 0)``.

``side`` is +1 for a keeper (the left team) and -1 for a taker.  UvA players
of the right team see the field rotated by 180 degrees, so the few *global*
constants of the skills (the direction "0 degrees", the opponent goal at
(52.5, 0), the one-metre shift of the marking point) point the other way for a
taker; everything relative is the same.

Player ``i`` of a world is keeper ``i + 1`` for ``i < n_keepers`` and taker
``i - n_keepers + 1`` otherwise.  Where the original breaks an exact tie by
iterating over uniform numbers from high to low, so do these functions.
"""

from __future__ import annotations

import math

from numba import njit

from intertask._jit import kernel
from intertask.players.predict import (
    CMD_DASH,
    CMD_KICK,
    CMD_NONE,
    CMD_TURN,
    WHEN_TO_TURN,
    angle_for_turn,
    asin_deg,
    ball_after_kick,
    ball_pred,
    coast,
    command_to_move_to_pos,
    hypot,
    is_ang_in_interval,
    kick_dist,
    kick_power_rate,
    kick_speed_to_travel,
    move_step,
    power_for_dash,
    sign,
    state_after_command,
    state_after_turn,
    uva_dir,
)
from intertask.sim.rcss.geometry import DEG, normalize_angle

PENALTY_X = 36.0  # 52.5 - 16.5

# The third value of a dash command (unused by the server's dash) names the skill path that
# made it, so that a diagnostic can tell them apart (KeepawayConfig.back_dash_paths).  A turn
# keeps 0, a kick its direction; a dash from any other path is 0.
DASH_INTERCEPT = 1.0  # intercept: the planned approach (predictCommandToInterceptBall -> moveToPos, 2.5 m back-dash distance)
DASH_INTERCEPT_CLOSE = 2.0  # interceptClose: the one-dash interception and the stop dash
DASH_MOVE_TO_POS = 3.0  # moveToPos: the dash towards the target and the brake dash (GetOpen, marking)
DASH_COLLIDE = 4.0  # collideWithBall's dash, as interceptClose returns it
DASH_PATHS = {"intercept": DASH_INTERCEPT, "close": DASH_INTERCEPT_CLOSE, "getopen": DASH_MOVE_TO_POS, "collide": DASH_COLLIDE}


@njit(cache=True, inline="always")
def frame0(side):
    """The server direction of a player's own-frame 0 degrees."""
    return 0.0 if side > 0 else 180.0


# --------------------------------------------------------------------------- set queries


@kernel
def closest_in_range(V, vb, lo, hi, tx, ty, exclude):
    """getClosestInSetTo over players lo..hi-1 to (tx, ty): (index, distance).

    Visits high uniform numbers first with a strict '<', as the original.
    Returns (-1, 1000) when the range is empty.
    """
    best = -1
    dmin = 1000.0
    for i in range(hi - 1, lo - 1, -1):
        if i == exclude:
            continue
        d = hypot(V.pos[vb, i, 0] - tx, V.pos[vb, i, 1] - ty)
        if d < dmin:
            dmin = d
            best = i
    return best, dmin


@kernel
def sort_closest_to(V, vb, idx, n, tx, ty, dists):
    """sortClosestTo: the benchmark's in-place exchange sort of ``idx[:n]`` by distance."""
    for i in range(n):
        dists[i] = hypot(V.pos[vb, idx[i], 0] - tx, V.pos[vb, idx[i], 1] - ty)
    for i in range(n - 1):
        for j in range(i + 1, n):
            if dists[j] < dists[i]:
                t = idx[i]
                idx[i] = idx[j]
                idx[j] = t
                td = dists[i]
                dists[i] = dists[j]
                dists[j] = td


# --------------------------------------------------------------------------- movement


@kernel
def turn_body_to_point(p, V, vb, me, tx, ty, k):
    """turnBodyToPoint(pos, k): face the point as seen from the position after k coasting cycles."""
    px, py, _, _ = coast(p, V.pos[vb, me, 0], V.pos[vb, me, 1], V.vel[vb, me, 0], V.vel[vb, me, 1], k)
    ang = normalize_angle(uva_dir(tx - px, ty - py) - V.body[vb, me])
    return CMD_TURN, angle_for_turn(p, ang, hypot(V.vel[vb, me, 0], V.vel[vb, me, 1])), 0.0


@kernel
def turn_body_to_ball(p, V, vb, me):
    """turnBodyToObject(BALL): face the ball's position next cycle."""
    bx, by, _, _ = ball_pred(p, V.ball_pos[vb, 0], V.ball_pos[vb, 1], V.ball_vel[vb, 0], V.ball_vel[vb, 1], 1)
    return turn_body_to_point(p, V, vb, me, bx, by, 1)


@kernel
def dash_to_point(p, V, vb, me, tx, ty, k):
    px = V.pos[vb, me, 0]
    py = V.pos[vb, me, 1]
    return CMD_DASH, power_for_dash(p, tx - px, ty - py, V.body[vb, me], V.vel[vb, me, 0], V.vel[vb, me, 1], k), 0.0


@kernel
def move_to_pos(p, V, vb, me, tx, ty, when_turn, dist_back):
    """moveToPos: dash if the target lies within ``when_turn`` of the body, else directTowards."""
    px = V.pos[vb, me, 0]
    py = V.pos[vb, me, 1]
    vx = V.vel[vb, me, 0]
    vy = V.vel[vb, me, 1]
    body = V.body[vb, me]
    fx = px + vx / (1.0 - p.player_decay)  # predictFinalAgentPos
    fy = py + vy / (1.0 - p.player_decay)
    abs_to = uva_dir(tx - fx, ty - fy)
    ang_to = normalize_angle(abs_to - body)
    ang_back = normalize_angle(ang_to + 180.0)
    if abs(ang_to) < when_turn or (abs(ang_back) < when_turn and hypot(px - tx, py - ty) < dist_back):
        kind, power, _ = dash_to_point(p, V, vb, me, tx, ty, 1)
        return kind, power, DASH_MOVE_TO_POS
    # directTowards: how many turns until the body points at the target?
    a = normalize_angle(abs_to - body)
    sx, sy, svx, svy, sb = px, py, vx, vy, body
    k = 0
    while abs(a) > when_turn and k < 5:
        k += 1
        sx, sy, svx, svy, sb = state_after_turn(p, angle_for_turn(p, a, hypot(svx, svy)), sx, sy, svx, svy, sb)
        a = normalize_angle(abs_to - sb)
    if k == 0:
        return CMD_NONE, 0.0, 0.0
    if k <= 2:
        return turn_body_to_point(p, V, vb, me, tx, ty, 2)
    kind, power, _ = dash_to_point(p, V, vb, me, px, py, 1)  # too fast to turn: brake first
    return kind, power, DASH_MOVE_TO_POS


# --------------------------------------------------------------------------- ball handling


@kernel
def accelerate_ball_to_velocity(p, V, vb, me, vdx, vdy):
    """accelerateBallToVelocity: one exact kick, or a full-power kick parallel to the wish."""
    px = V.pos[vb, me, 0]
    py = V.pos[vb, me, 1]
    body = V.body[vb, me]
    bvx = V.ball_vel[vb, 0]
    bvy = V.ball_vel[vb, 1]
    rate = kick_power_rate(p, px, py, body, V.ball_pos[vb, 0], V.ball_pos[vb, 1])
    ax = vdx - bvx
    ay = vdy - bvy
    acc = hypot(ax, ay)
    if acc < p.ball_accel_max:
        power = acc / rate
        if power <= p.maxpower:
            return CMD_KICK, power, normalize_angle(uva_dir(ax, ay) - body)
    s = rate * p.maxpower
    dd = uva_dir(vdx, vdy)
    c = math.cos(-dd * DEG)
    sn = math.sin(-dd * DEG)
    perp = bvx * sn + bvy * c  # y of the ball velocity rotated by -dir(velDes)
    gdir = dd - asin_deg(perp / s)
    return CMD_KICK, p.maxpower, normalize_angle(gdir - body)


@kernel
def freeze_ball(p, V, vb, me):
    """freezeBall: stop the ball; if that would leave it outside the kickable area, pull it in."""
    px = V.pos[vb, me, 0]
    py = V.pos[vb, me, 1]
    body = V.body[vb, me]
    bx = V.ball_pos[vb, 0]
    by = V.ball_pos[vb, 1]
    bvx = V.ball_vel[vb, 0]
    bvy = V.ball_vel[vb, 1]
    rate = kick_power_rate(p, px, py, body, bx, by)
    power = hypot(bvx, bvy) / rate
    if power > p.maxpower:
        power = p.maxpower
    kdir = normalize_angle(uva_dir(bvx, bvy) + 180.0 - body)
    nbx, nby, _, _ = ball_after_kick(p, px, py, body, bx, by, bvx, bvy, power, kdir)
    qx = px + V.vel[vb, me, 0]
    qy = py + V.vel[vb, me, 1]
    kmax = kick_dist(p)
    if hypot(nbx - qx, nby - qy) < 0.8 * kmax:
        return CMD_KICK, power, kdir
    d = min(0.7 * kmax, hypot(bx - qx, by - qy) - 0.1)
    a = uva_dir(bx - qx, by - qy) * DEG
    tx = qx + d * math.cos(a)
    ty = qy + d * math.sin(a)
    return accelerate_ball_to_velocity(p, V, vb, me, tx - bx, ty - by)


@kernel
def kick_ball_close_to_body(p, V, vb, me, ang, kick_ratio):
    """kickBallCloseToBody: put the ball at body-relative ``ang`` next to the body next cycle."""
    px = V.pos[vb, me, 0]
    py = V.pos[vb, me, 1]
    body = V.body[vb, me]
    bx = V.ball_pos[vb, 0]
    by = V.ball_pos[vb, 1]
    bvx = V.ball_vel[vb, 0]
    bvy = V.ball_vel[vb, 1]
    dist = p.player_size + p.ball_size + p.kickable_margin * kick_ratio
    g = normalize_angle(body + ang) * DEG
    ppx = px + V.vel[vb, me, 0]
    ppy = py + V.vel[vb, me, 1]
    ca = math.cos(g)
    sa = math.sin(g)
    qx = ppx + dist * ca
    qy = ppy + dist * sa
    if abs(qy) > 34.0 or abs(qx) > 52.5:
        # off the pitch: stop 0.2 m short of the side line along the same direction.  The
        # original builds the end-line case through (0, +-52.5) at 90 degrees, i.e. the
        # line x = 0; kept.  (Frame-independent: both lines are symmetric under the flip.)
        t = math.nan
        if abs(qy) > 34.0:
            if abs(sa) > 1e-12:
                t = (sign(qy) * 34.0 - ppy) / sa
        elif abs(ca) > 1e-12:
            t = (0.0 - ppx) / ca
        if not math.isnan(t):
            d_side = abs(t) - 0.2
            qx = ppx + d_side * ca
            qy = ppy + d_side * sa
    sx = qx - bx - bvx
    sy = qy - by - bvy
    rate = kick_power_rate(p, px, py, body, bx, by)
    power = hypot(sx, sy) / rate
    kdir = normalize_angle(uva_dir(sx, sy) - body)
    if power > p.maxpower:
        if hypot(bvx, bvy) > 0.1:
            return freeze_ball(p, V, vb, me)
        power = p.maxpower
    return CMD_KICK, power, kdir


@kernel
def hold_ball(p, V, vb, me, side, opp_lo, opp_hi, dist_thr):
    """holdBall: keep the ball on the far side from the closest opponent, or turn to goal.

    The "already in place" test of the original measures the body-relative
    angle as if it were global, from the current (not predicted) position;
    that quirk is kept.
    """
    px = V.pos[vb, me, 0]
    py = V.pos[vb, me, 1]
    body = V.body[vb, me]
    bx = V.ball_pos[vb, 0]
    by = V.ball_pos[vb, 1]
    opp, d_opp = closest_in_range(V, vb, opp_lo, opp_hi, bx, by, -1)
    ang = 0.0
    if opp >= 0 and d_opp < 5.0:
        a0 = uva_dir(px - V.pos[vb, opp, 0], py - V.pos[vb, opp, 1])
        i_sign = -sign(normalize_angle(V.body[vb, opp] - a0))
        ang = normalize_angle(a0 + 45.0 * i_sign - body)
    g = (ang + frame0(side)) * DEG  # the quirk: a relative angle used in the player's own frame
    if hypot(bx - (px + dist_thr * math.cos(g)), by - (py + dist_thr * math.sin(g))) < 0.3:
        kind, m, _ = turn_body_to_point(p, V, vb, me, 52.5 * side, 0.0, 1)
        qx = px + V.vel[vb, me, 0]
        qy = py + V.vel[vb, me, 1]
        if hypot(qx - bx - V.ball_vel[vb, 0], qy - by - V.ball_vel[vb, 1]) < 0.85 * kick_dist(p):
            return kind, m, 0.0
    return kick_ball_close_to_body(p, V, vb, me, ang, dist_thr)


@kernel
def kick_to(p, V, vb, me, opp_lo, opp_hi, tx, ty, end_speed):
    """kickTo: pass so that the ball arrives at (tx, ty) with ``end_speed`` (1.2 for PASS_NORMAL)."""
    px = V.pos[vb, me, 0]
    py = V.pos[vb, me, 1]
    body = V.body[vb, me]
    bx = V.ball_pos[vb, 0]
    by = V.ball_pos[vb, 1]
    bvx = V.ball_vel[vb, 0]
    bvy = V.ball_vel[vb, 1]
    trx = tx - bx
    try_ = ty - by
    v0 = kick_speed_to_travel(p, hypot(trx, try_), end_speed)
    a = uva_dir(trx, try_) * DEG
    vdx = v0 * math.cos(a)
    vdy = v0 * math.sin(a)
    qx = px + V.vel[vb, me, 0]
    qy = py + V.vel[vb, me, 1]
    if hypot(qx - bx - vdx, qy - by - vdy) < p.ball_size + p.player_size:
        # the ball would hit my own body next cycle: shorten or lengthen the kick
        ux = vdx / v0
        uy = vdy / v0
        along = (px - bx) * ux + (py - by) * uy
        jx = bx + along * ux
        jy = by + along * uy
        dd = hypot(bx - jx, by - jy)
        dd = dd - 0.385 if v0 < dd else dd + 0.385
        vdx = dd * ux
        vdy = dd * uy
    _, d_opp = closest_in_range(V, vb, opp_lo, opp_hi, bx, by, -1)
    vdes = hypot(vdx, vdy)
    rate = kick_power_rate(p, px, py, body, bx, by)
    if vdes > p.ball_speed_max:
        s = rate * p.maxpower
        dd = uva_dir(vdx, vdy)
        c = math.cos(-dd * DEG)
        sn = math.sin(-dd * DEG)
        perp = bvx * sn + bvy * c
        g = (dd - asin_deg(perp / s)) * DEG
        pred = hypot(bvx + s * math.cos(g), bvy + s * math.sin(g))
        if pred > 0.85 * p.ball_accel_max:  # player_when_to_kick 0.85
            return accelerate_ball_to_velocity(p, V, vb, me, vdx, vdy)
        if rate > 0.85 * p.kick_power_rate:
            return freeze_ball(p, V, vb, me)
        return kick_ball_close_to_body(p, V, vb, me, 0.0, 0.16)
    power = hypot(vdx - bvx, vdy - bvy) / rate
    if power <= 1.05 * p.maxpower or (d_opp < 2.0 and power <= 1.30 * p.maxpower):
        return accelerate_ball_to_velocity(p, V, vb, me, vdx, vdy)
    return kick_ball_close_to_body(p, V, vb, me, 0.0, 0.16)


# --------------------------------------------------------------------------- intercepting


@kernel
def _collide_with_ball(p, V, vb, me, side):
    """collideWithBall: a turn or dash that runs into the ball next cycle, if one exists."""
    px = V.pos[vb, me, 0]
    py = V.pos[vb, me, 1]
    vx = V.vel[vb, me, 0]
    vy = V.vel[vb, me, 1]
    body = V.body[vb, me]
    bvx = V.ball_vel[vb, 0]
    bvy = V.ball_vel[vb, 1]
    if hypot(V.ball_pos[vb, 0] - px, V.ball_pos[vb, 1] - py) > hypot(bvx, bvy) + p.player_speed_max:
        return CMD_NONE, 0.0
    b1x, b1y, _, _ = ball_pred(p, V.ball_pos[vb, 0], V.ball_pos[vb, 1], bvx, bvy, 1)
    r = p.ball_size + p.player_size
    kind, m, _ = turn_body_to_point(p, V, vb, me, px + side, py, 1)  # face own-frame 0 degrees
    qx, qy, _, _, _ = state_after_command(p, kind, m, px, py, vx, vy, body)
    if hypot(qx - b1x, qy - b1y) < r:
        return kind, m
    kind, pw, _ = dash_to_point(p, V, vb, me, b1x, b1y, 1)
    qx, qy, _, _, _ = state_after_command(p, kind, pw, px, py, vx, vy, body)
    if hypot(qx - b1x, qy - b1y) < r:
        return kind, pw
    return CMD_NONE, 0.0


@kernel
def _line_circle_first(px, py, ang, cx, cy, r, side):
    """Intersections of the line through p with direction ``ang`` and a circle.

    Returns (count, s1x, s1y, s2x, s2y) with s1 the solution of larger x (of
    larger y for a vertical line) *in the player's own frame*, as UvA's
    getCircleIntersectionPoints orders them; for a taker (side -1) that is
    the smaller server x.
    """
    c = math.cos(ang * DEG)
    s = math.sin(ang * DEG)
    # p + t*(c, s); |p + t u - C|^2 = r^2
    dx = px - cx
    dy = py - cy
    bq = dx * c + dy * s
    cq = dx * dx + dy * dy - r * r
    disc = bq * bq - cq
    if disc < 0.0:
        return 0, 0.0, 0.0, 0.0, 0.0
    sq = math.sqrt(disc)
    t1 = -bq + sq
    t2 = -bq - sq
    x1 = px + t1 * c
    y1 = py + t1 * s
    x2 = px + t2 * c
    y2 = py + t2 * s
    vertical = abs(c) < 1e-4
    swap = (side * y2 > side * y1) if vertical else (side * x2 > side * x1)
    if swap:
        x1, y1, x2, y2 = x2, y2, x1, y1
    if sq < 1e-4:
        return 1, x1, y1, x2, y2
    return 2, x1, y1, x2, y2


@kernel
def intercept_close(p, V, vb, me, side, opp_lo, opp_hi):
    """interceptClose: kick-free ways to have the ball in one or two cycles."""
    kmax = kick_dist(p)
    px = V.pos[vb, me, 0]
    py = V.pos[vb, me, 1]
    vx = V.vel[vb, me, 0]
    vy = V.vel[vb, me, 1]
    body = V.body[vb, me]
    bx = V.ball_pos[vb, 0]
    by = V.ball_pos[vb, 1]
    bvx = V.ball_vel[vb, 0]
    bvy = V.ball_vel[vb, 1]
    far = 3.0 * p.player_speed_max + (1.0 + p.ball_decay) * p.ball_speed_max + kmax
    ready = hypot(bx - px, by - py) > far
    c_kind, c_val = _collide_with_ball(p, V, vb, me, side)
    des_body = frame0(side)  # own-frame 0 degrees ...
    if side * px > PENALTY_X - 5.0:  # ... or, deep in the opponents' half, towards their goal
        des_body = uva_dir(52.5 * side - px, -py)
    _, d_opp = closest_in_range(V, vb, opp_lo, opp_hi, px, py, -1)
    opp_close = d_opp < 3.0
    ang_turn = normalize_angle(des_body - body)
    p1x, p1y, _, _ = coast(p, px, py, vx, vy, 1)
    p2x, p2y, _, _ = coast(p, px, py, vx, vy, 2)
    b1x, b1y, _, _ = ball_pred(p, bx, by, bvx, bvy, 1)
    b2x, b2y, _, _ = ball_pred(p, bx, by, bvx, bvy, 2)
    d1 = hypot(p1x - b1x, p1y - b1y)
    d2 = hypot(p2x - b2x, p2y - b2y)
    # one dash that brings the ball within kicking distance
    dash1 = False
    dash1_pw = 0.0
    r = p.player_size + p.ball_size + p.kickable_margin / 6.0
    ns, s1x, s1y, s2x, s2y = _line_circle_first(p1x, p1y, body, b1x, b1y, r, side)
    if ns >= 1:
        pw = power_for_dash(p, s1x - px, s1y - py, body, vx, vy, 1)
        qx, qy, _, _, _ = state_after_command(p, CMD_DASH, float(int(pw)), px, py, vx, vy, body)
        if hypot(qx - b1x, qy - b1y) < 0.95 * kmax:
            dash1 = True
            dash1_pw = pw
        else:
            pw = power_for_dash(p, s2x - px, s2y - py, body, vx, vy, 1)
            qx, qy, _, _, _ = state_after_command(p, CMD_DASH, float(int(pw)), px, py, vx, vy, body)
            if hypot(qx - b1x, qy - b1y) < 0.95 * kmax:
                dash1 = True
                dash1_pw = pw
    if not dash1:
        _, pw, _ = dash_to_point(p, V, vb, me, b1x, b1y, 1)
        qx, qy, _, _, _ = state_after_command(p, CMD_DASH, pw, px, py, vx, vy, body)
        if hypot(qx - b1x, qy - b1y) < 0.95 * kmax:
            dash1 = True
            dash1_pw = pw
    g = des_body * DEG
    if not ready:
        if opp_close and dash1:
            return CMD_DASH, dash1_pw, DASH_INTERCEPT_CLOSE
        t_kind, t_val, _ = turn_body_to_point(p, V, vb, me, p1x + math.cos(g), p1y + math.sin(g), 1)
        qx, qy, qvx, qvy, qb = state_after_command(p, t_kind, t_val, px, py, vx, vy, body)
        turn_ok = False
        if hypot(qx - b1x, qy - b1y) < 0.8 * kmax:
            turn_ok = True
            if abs(normalize_angle(des_body - qb)) < 25.0:
                return t_kind, t_val, 0.0
        m2 = angle_for_turn(p, normalize_angle(des_body - qb), hypot(qvx, qvy))
        rx, ry, _, _, rb = state_after_turn(p, m2, qx, qy, qvx, qvy, qb)
        if hypot(rx - b2x, ry - b2y) < 0.8 * kmax:
            turn_ok = True
            if abs(normalize_angle(des_body - rb)) < 25.0:
                return t_kind, t_val, 0.0
        if c_kind != CMD_NONE and abs(ang_turn) > 25.0:
            return c_kind, c_val, DASH_COLLIDE if c_kind == CMD_DASH else 0.0
        if abs(ang_turn) > 25.0:
            _, bpw, _ = dash_to_point(p, V, vb, me, px, py, 1)
            qx, qy, _, _, _ = state_after_command(p, CMD_DASH, bpw, px, py, vx, vy, body)
            if hypot(qx - b2x, qy - b2y) < 0.8 * kmax:
                return CMD_DASH, bpw, DASH_INTERCEPT_CLOSE
        if turn_ok:
            return t_kind, t_val, 0.0
        if dash1:
            return CMD_DASH, dash1_pw, DASH_INTERCEPT_CLOSE
        return CMD_NONE, 0.0, 0.0
    if abs(ang_turn) > 25.0 and not opp_close and d1 < 0.7 * kmax:
        return turn_body_to_point(p, V, vb, me, p1x + math.cos(g), p1y + math.sin(g), 1)
    if not opp_close and d2 < 0.7 * kmax:
        return turn_body_to_point(p, V, vb, me, p2x + math.cos(g), p2y + math.sin(g), 2)
    if c_kind != CMD_NONE and abs(ang_turn) > 25.0:
        return c_kind, c_val, DASH_COLLIDE if c_kind == CMD_DASH else 0.0
    if dash1:
        return CMD_DASH, dash1_pw, DASH_INTERCEPT_CLOSE
    return CMD_NONE, 0.0, 0.0


REACH_MARGIN = 1e-9  # m: a bound proves a run hopeless only with room for rounding


@njit(cache=True, inline="always")
def reach_bound(p, k, speed):
    """An upper bound on how far the players' own motion model (full dashes, effort 1) carries
    a player in ``k`` cycles from ``speed`` (its velocity after the last decay).

    Cycle j moves the player by at most g_j, g_1 = min(player_speed_max, speed + a) and
    g_{j+1} = decay * g_j + a, with a = maxpower * dash_power_rate the largest dash: the sum
    is k f + (g_1 - f)(1 - decay^k)/(1 - decay) with f = a/(1 - decay), bounded here without
    the power, and by k * player_speed_max.  Over a few cycles it is much tighter than the
    latter alone, because f (1.0 m) is below the speed cap.
    """
    if k <= 0:
        return 0.0
    a = p.maxpower * p.dash_power_rate
    f = a / (1.0 - p.player_decay)
    g1 = min(p.player_speed_max, speed + a)
    if g1 < f:
        bound = (k - 1) * f + g1
    else:
        bound = k * f + (g1 - f) / (1.0 - p.player_decay)
    return min(bound, k * p.player_speed_max)


@kernel
def intercept(p, V, vb, me, side, opp_lo, opp_hi, now, mem, mi):
    """intercept(): interceptClose for a ball within reach, else the planned interception.

    ``mem[mi]`` holds the player's persistent (time last intercepted, x, y of
    the last interception point) -- function statics in the original.
    """
    kmax = kick_dist(p)
    px = V.pos[vb, me, 0]
    py = V.pos[vb, me, 1]
    vx = V.vel[vb, me, 0]
    vy = V.vel[vb, me, 1]
    body = V.body[vb, me]
    bx0 = V.ball_pos[vb, 0]
    by0 = V.ball_pos[vb, 1]
    bvx0 = V.ball_vel[vb, 0]
    bvy0 = V.ball_vel[vb, 1]
    if now - mem[mi, 0] > 2:
        mem[mi, 1] = -1000.0
        mem[mi, 2] = -1000.0
    mem[mi, 0] = now
    oldx = mem[mi, 1]
    oldy = mem[mi, 2]
    min_cyc = 100
    first = 100
    old_cyc = -1000
    dist_icpt = 10.0
    min_old = 100.0
    prev_bx = 0.0
    prev_by = 0.0
    t = 0
    pbx = 0.0
    pby = 0.0
    cos_body = math.cos(body * DEG)  # every simulated run starts from the same body angle
    sin_body = math.sin(body * DEG)
    while t <= 30 and t <= first + 20 and -51.5 < pbx < 51.5 and -33.0 < pby < 33.0:
        nbx, nby, _, _ = ball_pred(p, bx0, by0, bvx0, bvy0, t)
        if t == 0:
            vbx = bvx0
            vby = bvy0
        else:
            vbx = nbx - prev_bx
            vby = nby - prev_by
        pbx = nbx
        pby = nby
        prev_bx = nbx
        prev_by = nby
        qx, qy, _, _ = coast(p, px, py, vx, vy, min(t, 4))
        if hypot(qx - pbx, qy - pby) / p.player_speed_max > t + kmax or not (-51.5 < pbx < 51.5 and -33.0 < pby < 33.0):
            t += 1
            continue
        # The simulated run below only matters if the point could become the
        # first, the stable or a safer point; test those cheap conditions first.
        d_old = hypot(pbx - oldx, pby - oldy)
        stable_possible = d_old < min(1.0, min_old) and hypot(vbx, vby) > 0.6
        # UvA's safer-point test, less the run's own distance: near the best or old point, on the
        # field, and only while the current interception is farther than half the kickable distance
        safer_possible = (t <= min_cyc + 3 or t <= old_cyc + 3) and abs(pby) < 32.0 and abs(pbx) < 50.0 and dist_icpt > 0.50 * kmax
        if min_cyc != 100 and not stable_possible and not safer_possible:
            t += 1
            continue
        if hypot(px - pbx, py - pby) - reach_bound(p, t, hypot(vx, vy)) >= kmax + REACH_MARGIN:
            t += 1  # the run cannot end within kmax: skip it (it would change nothing)
            continue
        sx, sy, svx, svy, sb = px, py, vx, vy, body
        cb = cos_body
        sn = sin_body
        reachable = True
        for i in range(t):
            sx, sy, svx, svy, sb, cb, sn = move_step(p, pbx, pby, t - i, 2.5, sx, sy, svx, svy, sb, cb, sn)
            # stop a hopeless run early: the distance left minus the most the remaining cycles can cover
            gap = hypot(sx - pbx, sy - pby)
            if gap - (t - i - 1) * p.player_speed_max >= kmax or gap - reach_bound(p, t - i - 1, hypot(svx, svy)) >= kmax + REACH_MARGIN:
                reachable = False
                break
        if not reachable:
            t += 1
            continue
        d_me = hypot(sx - pbx, sy - pby)
        if d_me < kmax:
            if min_cyc == 100:
                first = t
                min_cyc = t
            if stable_possible and d_me < 0.70 * kmax:
                old_cyc = t
                dist_icpt = d_me
                min_old = d_old
            elif d_me < dist_icpt and safer_possible:  # safer_possible holds the 0.5 kmax test
                min_cyc = t
                dist_icpt = d_me
                if old_cyc == min_cyc - 1:
                    old_cyc = min_cyc
        t += 1
    if old_cyc != -1000 and not (min_cyc > old_cyc + 2):
        n = old_cyc
    else:
        n = first
    tbx, tby, _, _ = ball_pred(p, bx0, by0, bvx0, bvy0, n)
    mem[mi, 1] = tbx
    mem[mi, 2] = tby
    qx, qy, _, _ = coast(p, px, py, vx, vy, min(n, 4))
    if n < 3:
        # interceptClose has no side effects, so it is only computed when its answer is used
        close_kind, close_v1, close_tag = intercept_close(p, V, vb, me, side, opp_lo, opp_hi)
        if close_kind != CMD_NONE:
            return close_kind, close_v1, close_tag
    if hypot(qx - tbx, qy - tby) < 0.5:
        kind = CMD_NONE
        val = 0.0
    else:
        kind, val = command_to_move_to_pos(p, tbx, tby, n, 2.5, px, py, vx, vy, body)
    if kind == CMD_NONE:
        g = frame0(side) * DEG
        return turn_body_to_point(p, V, vb, me, px + math.cos(g), py + math.sin(g), 1)
    return kind, val, DASH_INTERCEPT if kind == CMD_DASH else 0.0


# --------------------------------------------------------------------------- get open and mark


@kernel
def nr_in_cone(V, vb, lo, hi, width, sx, sy, ex, ey):
    """getNrInSetInCone: players lo..hi-1 inside the cone with apex (sx, sy) towards (ex, ey)."""
    lx = ex - sx
    ly = ey - sy
    ll = hypot(lx, ly)
    if ll == 0.0:
        return 0  # degenerate cone: the last test of the original is '< 0'
    ux = lx / ll
    uy = ly / ll
    count = 0
    for i in range(lo, hi):
        qx = V.pos[vb, i, 0]
        qy = V.pos[vb, i, 1]
        along = (qx - sx) * ux + (qy - sy) * uy
        lateral = abs(-(qx - sx) * uy + (qy - sy) * ux)
        if lateral < width * abs(along) and 0.0 <= along <= ll and hypot(qx - sx, qy - sy) < ll:
            count += 1
    return count


@kernel
def least_congested_point(V, vb, me, n_players, opp_lo, opp_hi, length, width, fromx, fromy):
    """leastCongestedPointForPassInRectangle: the 5x5 grid point with the lowest sum of 1/d
    over the other players whose pass lane from ``from`` holds no opponent."""
    mesh_x = length * (1.0 - 2.0 * 0.15) / 4.0
    mesh_y = width * (1.0 - 2.0 * 0.15) / 4.0
    best_c = 1000.0
    best_x = 0.0
    best_y = 0.0
    x = -length / 2.0 + 0.15 * length
    for _ in range(5):
        y = -width / 2.0 + 0.15 * width
        for _ in range(5):
            c = 0.0
            # the original sums opponents (takers) from the highest number, then teammates:
            # for a keeper that is every player index from high to low
            for o in range(n_players - 1, -1, -1):
                if o == me:
                    continue
                ox = V.pos[vb, o, 0]
                oy = V.pos[vb, o, 1]
                if ox != x or oy != y:
                    c += 1.0 / hypot(ox - x, oy - y)
            if c < best_c and nr_in_cone(V, vb, opp_lo, opp_hi, 0.3, fromx, fromy, x, y) == 0:
                best_c = c
                best_x = x
                best_y = y
            y += mesh_y
        x += mesh_x
    return best_x, best_y


@kernel
def get_open(p, V, vb, me, n_players, opp_lo, opp_hi, length, width, fromx, fromy):
    """getOpenForPassFromInRectangle: go to the least congested open point, or face the ball there."""
    tx, ty = least_congested_point(V, vb, me, n_players, opp_lo, opp_hi, length, width, fromx, fromy)
    if hypot(V.pos[vb, me, 0] - tx, V.pos[vb, me, 1] - ty) < 1.5:
        return turn_body_to_point(p, V, vb, me, V.ball_pos[vb, 0], V.ball_pos[vb, 1], 1)
    return move_to_pos(p, V, vb, me, tx, ty, WHEN_TO_TURN, 0.0)


@kernel
def mark(p, V, vb, me, side, o):
    """mark(o, 4.0, MARK_BALL): stand 4 m from keeper ``o`` towards the ball."""
    bx = V.ball_pos[vb, 0]
    by = V.ball_pos[vb, 1]
    ox = V.pos[vb, o, 0]
    oy = V.pos[vb, o, 1]
    if side * ox > -48.5:  # own frame: pos - (1, 0) unless at the own goal line
        ox -= side
    a = uva_dir(bx - ox, by - oy) * DEG
    mx = ox + 4.0 * math.cos(a)
    my = oy + 4.0 * math.sin(a)
    if abs(mx) > 50.5:
        mx = sign(mx) * 50.5
    px = V.pos[vb, me, 0]
    py = V.pos[vb, me, 1]
    if hypot(px - mx, py - my) < 2.0:
        a_opp = uva_dir(V.pos[vb, o, 0] - px, V.pos[vb, o, 1] - py)
        a_ball = uva_dir(bx - px, by - py)
        if is_ang_in_interval(a_ball, a_opp, normalize_angle(a_opp + 180.0)):
            a_opp += 80.0
        else:
            a_opp -= 80.0
        g = normalize_angle(a_opp) * DEG
        return turn_body_to_point(p, V, vb, me, px + math.cos(g), py + math.sin(g), 1)
    return move_to_pos(p, V, vb, me, mx, my, 25.0, 3.0)


@kernel
def mark_most_open_opponent(p, V, vb, me, side, with_ball, n_keepers, n_players):
    """markMostOpenOpponent: mark the highest-numbered keeper with no taker in its lane.

    The keeper with the ball is a candidate too and its (degenerate) lane is
    always empty, as in the original.
    """
    if with_ball >= 0:
        fx = V.pos[vb, with_ball, 0]
        fy = V.pos[vb, with_ball, 1]
    else:
        fx = -1000.0
        fy = -1000.0
    best = with_ball
    min_num = 11
    for o in range(n_keepers - 1, -1, -1):
        if abs(V.pos[vb, o, 1]) == 37.0:
            continue
        num = nr_in_cone(V, vb, n_keepers, n_players, 0.3, fx, fy, V.pos[vb, o, 0], V.pos[vb, o, 1])
        if num < min_num:
            min_num = num
            best = o
    if best < 0:
        return turn_body_to_ball(p, V, vb, me)
    return mark(p, V, vb, me, side, best)
