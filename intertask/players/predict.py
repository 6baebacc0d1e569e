"""The benchmark players' world-model predictions (UvA Trilearn, keepaway 0.6).

These are the client-side models a player uses to plan: where the ball will
be after n cycles (decay only), how a player moves after a dash or a turn,
whether to turn or dash towards a point, and how many cycles a player needs to
reach a point.  They are deliberately *the client's* models, not the server's
physics: the players plan with them, and the players' mistakes (no noise, no
collisions, a simpler model of other players than of themselves) are part of
the benchmark's behaviour.

A "view" is anything with the fields ``ball_pos, ball_vel, pos, vel, body``
indexed by a row ``vb`` -- the true :class:`~intertask.sim.rcss.world.World` in
full-state mode, or one player's belief in the noisy mode.  Angles are
degrees; commands are returned as ``(kind, value)`` with the kinds below.

Sources: ``WorldModelPredict.cc``, ``WorldModelHighLevel.cc`` and
``Geometry.cc`` of keepaway 0.6, paraphrased in the project's research notes.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
from numba import njit

from intertask._jit import inlined, kernel
from intertask.sim.rcss.geometry import DEG, RAD, normalize_angle

class View(NamedTuple):
    """What a player knows of the field: row ``vb`` of each array.

    ``ball_pos`` .. ``body`` are the current estimates (UvA's
    ``getGlobalPosition`` etc.); the ``ls_`` fields are what was last *seen*
    of each player (``getGlobalPositionLastSee``, ``getGlobalVelocityLastSee``,
    ``getGlobalBodyAngleLastSee``) with the age in cycles of its velocity /
    body information and of its position.  The model of *another* player's
    run (:func:`cycles_to_point`) starts from the last-seen values; everything
    else uses the current estimates.  In full-state mode both are the truth
    and the ages are 0.
    """

    ball_pos: np.ndarray  # (R, 2)
    ball_vel: np.ndarray  # (R, 2)
    pos: np.ndarray  # (R, P, 2)
    vel: np.ndarray  # (R, P, 2)
    body: np.ndarray  # (R, P) degrees
    ls_pos: np.ndarray  # (R, P, 2)
    ls_vel: np.ndarray  # (R, P, 2)
    ls_body: np.ndarray  # (R, P)
    ls_age: np.ndarray  # (R, P) int64: now - time of the last velocity/body information
    ls_pos_age: np.ndarray  # (R, P) int64: now - time the position was last seen


class PlayerModel(NamedTuple):
    """The server parameters the players' own models use (a small subset of ServerParams).

    The skills take this instead of the whole parameter set: numba passes a
    namedtuple field by field, and the skills are called many times a cycle.
    """

    kickable_margin: float
    player_size: float
    ball_size: float
    ball_decay: float
    player_decay: float
    player_speed_max: float
    player_rand: float
    ball_rand: float
    inertia_moment: float
    maxmoment: float
    minmoment: float
    dash_power_rate: float
    maxpower: float
    minpower: float
    kick_power_rate: float
    ball_speed_max: float
    ball_accel_max: float
    quantize_step: float


@njit(cache=True, inline="always")
def player_model(p):
    """The :class:`PlayerModel` of server parameters ``p`` (inside compiled code)."""
    return PlayerModel(p.kickable_margin, p.player_size, p.ball_size, p.ball_decay, p.player_decay, p.player_speed_max, p.player_rand, p.ball_rand, p.inertia_moment, p.maxmoment, p.minmoment, p.dash_power_rate, p.maxpower, p.minpower, p.kick_power_rate, p.ball_speed_max, p.ball_accel_max, p.quantize_step)


CMD_NONE = 0  # UvA's CMD_ILLEGAL: "no command"
CMD_TURN = 1
CMD_DASH = 2
CMD_KICK = 3

EPSILON = 1e-4  # Geometry.h
WHEN_TO_TURN = 7.0  # PlayerSettings player_when_to_turn
WHEN_TO_INTERCEPT = 30  # PlayerSettings player_when_to_intercept
UNKNOWN_CYCLES = 100


@njit(cache=True, inline="always")
def kick_dist(p):
    """getMaximalKickDist: kickable_margin + player_size + ball_size (1.085 m)."""
    return p.kickable_margin + p.player_size + p.ball_size


@njit(cache=True, inline="always")
def uva_dir(x, y):
    """atan2Deg, which answers 0 for a vector shorter than EPSILON on both axes."""
    if abs(x) < EPSILON and abs(y) < EPSILON:
        return 0.0
    return math.atan2(y, x) * RAD


@njit(cache=True, inline="always")
def sign(x):
    """Geometry.cc sign: sign(0) is -1."""
    return 1.0 if x > 0.0 else -1.0


@njit(cache=True, inline="always")
def hypot(x, y):
    return math.sqrt(x * x + y * y)


@njit(cache=True, inline="always")
def line_distance(px, py, ang, qx, qy):
    """Distance from q to the line through p with direction ``ang`` (degrees)."""
    c = math.cos(ang * DEG)
    s = math.sin(ang * DEG)
    return abs((qx - px) * s - (qy - py) * c)


@njit(cache=True, inline="always")
def is_ang_in_interval(a, lo, hi):
    """Geometry.cc isAngInInterval on [0, 360)."""
    if a < 0.0:
        a += 360.0
    if lo < 0.0:
        lo += 360.0
    if hi < 0.0:
        hi += 360.0
    if lo < hi:
        return lo < a < hi
    return not (hi < a < lo)


@njit(cache=True, inline="always")
def asin_deg(x):
    if x >= 1.0:
        return 90.0
    if x <= -1.0:
        return -90.0
    return math.asin(x) * RAD


# --------------------------------------------------------------------------- decay powers

# The planning loops raise the two decays to a cycle count many thousand times
# a second (the ball's roll in every interception step, the first-speed factor
# of every simulated dash).  A table built by compiled code holds exactly the
# compiled ``decay ** n`` (numba's integer power, not libm's pow, which can
# differ in the last bit), so looking it up changes no result.
POWER_TABLE_N = 64
TABLED_BALL_DECAY = 0.94  # ball_decay of both parameter sets
TABLED_PLAYER_DECAY = 0.4  # player_decay of both parameter sets


@njit(cache=True)
def _power_table(base, n):
    out = np.empty(n)
    for i in range(n):
        out[i] = base ** i
    return out


BALL_DECAY_POW = _power_table(TABLED_BALL_DECAY, POWER_TABLE_N)
PLAYER_DECAY_POW = _power_table(TABLED_PLAYER_DECAY, POWER_TABLE_N)


@njit(cache=True, inline="always")
def decay_power(table, decay, n):
    """``decay ** n``: from ``table`` when it was built for ``decay`` and holds ``n``."""
    if 0 <= n < table.shape[0] and decay == table[1]:
        return table[n]
    return decay ** n


# --------------------------------------------------------------------------- ball


@inlined
def ball_pred(p, bx, by, vx, vy, n):
    """Ball position and velocity after ``n`` cycles of decay (no noise, no bounds).

    The distance is the geometric sum |v| (1 - decay^n) / (1 - decay) along
    dir(v); as atan2Deg, a velocity shorter than EPSILON on both axes counts
    as pointing along +x.
    """
    speed = hypot(vx, vy)
    dn = decay_power(BALL_DECAY_POW, p.ball_decay, n)
    d = speed * (1.0 - dn) / (1.0 - p.ball_decay)
    if abs(vx) < EPSILON and abs(vy) < EPSILON:
        return bx + d, by, vx * dn, vy * dn
    return bx + d * vx / speed, by + d * vy / speed, vx * dn, vy * dn


# --------------------------------------------------------------------------- players


@njit(cache=True, inline="always")
def angle_for_turn(p, ang, speed):
    """getAngleForTurn: the moment to send for an actual turn of ``ang`` at ``speed``."""
    m = ang * (1.0 + p.inertia_moment * speed)
    if m > p.maxmoment:
        return p.maxmoment
    if m < p.minmoment:
        return p.minmoment
    return m


@njit(cache=True, inline="always")
def state_after_dash(p, power, px, py, vx, vy, dir_deg):
    """predictStateAfterDash with effort 1 (stamina is unlimited in keepaway)."""
    acc = power * p.dash_power_rate
    a = dir_deg * DEG
    vx += acc * math.cos(a)
    vy += acc * math.sin(a)
    return _cap_move_decay(p, px, py, vx, vy)


@njit(cache=True, inline="always")
def _cap_move_decay(p, px, py, vx, vy):
    """The rest of a predicted cycle: speed cap, move, decay."""
    s = hypot(vx, vy)
    if s > p.player_speed_max:
        vx *= p.player_speed_max / s
        vy *= p.player_speed_max / s
    px += vx
    py += vy
    return px, py, vx * p.player_decay, vy * p.player_decay


@njit(cache=True, inline="always")
def _state_after_no_dash(p, px, py, vx, vy, body):
    """``state_after_dash(p, 0.0, ...)`` to the last bit, without its cos and sin.

    A zero-power dash adds 0.0 * cos and 0.0 * sin to the velocity, which
    leaves a non-zero component exactly as it is; only a component that is
    zero can change (its sign takes the sign of the cosine or sine), so the
    trigonometry is done for that case alone.  Simulated turns make up much
    of a player's planning, and each used to pay for a sincos here.
    """
    if vx == 0.0 or vy == 0.0:
        return state_after_dash(p, 0.0, px, py, vx, vy, body)
    return _cap_move_decay(p, px, py, vx, vy)


@inlined
def state_after_turn(p, moment, px, py, vx, vy, body):
    """predictStateAfterTurn: turn by moment / (1 + inertia * speed), then coast one cycle."""
    body = normalize_angle(body + moment / (1.0 + p.inertia_moment * hypot(vx, vy)))
    px, py, vx, vy = _state_after_no_dash(p, px, py, vx, vy, body)
    return px, py, vx, vy, body


@kernel
def state_after_command(p, kind, value, px, py, vx, vy, body):
    """predictStateAfterCommand for a turn or a dash (a kick: coast, as dash(0)).

    The original models "no command" as dash(0.01); no skill here predicts
    one, so that case is not needed.
    """
    if kind == CMD_TURN:
        return state_after_turn(p, value, px, py, vx, vy, body)
    if kind == CMD_DASH:
        px, py, vx, vy = state_after_dash(p, value, px, py, vx, vy, body)
        return px, py, vx, vy, body
    px, py, vx, vy = _state_after_no_dash(p, px, py, vx, vy, body)
    return px, py, vx, vy, body


@inlined
def coast(p, px, py, vx, vy, n):
    """predictAgentPos(n, 0): position after n cycles without a command."""
    for _ in range(n):
        px += vx
        py += vy
        vx *= p.player_decay
        vy *= p.player_decay
    return px, py, vx, vy


@njit(cache=True, inline="always")
def _first_speed_factor(p, n):
    """(1 - decay) / (1 - decay^n): getFirstSpeedFromDist(d, n, player_decay) / d."""
    if n <= 1:
        return 1.0
    return (1.0 - p.player_decay) / (1.0 - decay_power(PLAYER_DECAY_POW, p.player_decay, n))


@njit(cache=True, inline="always")
def _power_for_dash_cs(p, relx, rely, c, s, vx, vy, n):
    along = relx * c + rely * s
    spd = along * _first_speed_factor(p, n)
    if spd > p.player_speed_max:
        spd = p.player_speed_max
    spd -= vx * c + vy * s
    power = spd / p.dash_power_rate
    if power > p.maxpower:
        return p.maxpower
    if power < p.minpower:
        return p.minpower
    return power


@kernel
def power_for_dash(p, relx, rely, body, vx, vy, n):
    """getPowerForDash: power to cover the along-body distance in ``n`` cycles.

    The first speed is d (1 - decay) / (1 - decay^n), capped at
    player_speed_max (backward requests are limited by the power range only),
    minus the current along-body speed, divided by dash_power_rate.
    """
    return _power_for_dash_cs(p, relx, rely, math.cos(body * DEG), math.sin(body * DEG), vx, vy, n)


@inlined
def _turn_towards_cs(p, tx, ty, n_cycles, dist_back, px, py, vx, vy, body, c, s):
    """command_turn_towards with cos/sin of the body given; the no-turn case needs no atan2."""
    kmax = kick_dist(p)
    qx, qy, _, _ = coast(p, px, py, vx, vy, min(n_cycles, 4))
    dx = tx - qx
    dy = ty - qy
    perp = abs(dx * s - dy * c)
    d0 = hypot(px - tx, py - ty)
    ratio = 3.0 if d0 > 20.0 else (2.0 if d0 > 10.0 else 0.9)
    d_pred = hypot(dx, dy)
    if abs(dx) < EPSILON and abs(dy) < EPSILON:
        ang_to = normalize_angle(-body)  # atan2Deg of a null vector is 0
        aligned = ang_to == 0.0
        behind = abs(ang_to) > 90.0
    else:
        dot = dx * c + dy * s
        aligned = dot > 0.0 and dy * c - dx * s == 0.0
        behind = dot < 0.0
    # The original's 7-degree test reads (angTo + moveBack) != 0 through an
    # operator-precedence slip, so it only stops a turn when angTo is exactly 0.
    if aligned or not (perp > ratio * kmax or (d_pred > dist_back and behind)):
        return math.nan
    first = math.nan
    turns = 0
    sx, sy, svx, svy, sb = px, py, vx, vy, body
    go_dir = uva_dir(dx, dy)
    while (perp > ratio * kmax or (d_pred > dist_back and behind)) and turns < 5:
        a = normalize_angle(go_dir - sb)
        m = angle_for_turn(p, a, hypot(svx, svy))
        if turns == 0:
            first = m
        sx, sy, svx, svy, sb = state_after_turn(p, m, sx, sy, svx, svy, sb)
        cb = math.cos(sb * DEG)
        sn = math.sin(sb * DEG)
        perp = abs(dx * sn - dy * cb)
        behind = dx * cb + dy * sn < 0.0
        turns += 1
    if turns > 1 and n_cycles < 4 and d_pred < dist_back:
        a = normalize_angle(go_dir + 180.0 - body)
        m = angle_for_turn(p, a, hypot(vx, vy))
        _, _, _, _, nb = state_after_turn(p, m, px, py, vx, vy, body)
        if line_distance(qx, qy, nb, tx, ty) < 0.9 * kmax:
            return m
    return first


@kernel
def command_turn_towards(p, tx, ty, n_cycles, dist_back, px, py, vx, vy, body):
    """predictCommandTurnTowards (moveBack = false): a turn moment, or NaN for "dash".

    Turns while the target is more than 0.9 / 2 / 3 kick distances off the
    body line (target within 10 / 20 / beyond 20 m) or lies behind and farther
    than ``dist_back``; the position is first rolled out min(n, 4) cycles.
    The 7-degree test of the original is disabled by an operator-precedence
    slip in the C++ (``angTo + moveBack != 0``): it only stops a turn when the
    angle is exactly 0.  Reproduced here.
    """
    return _turn_towards_cs(p, tx, ty, n_cycles, dist_back, px, py, vx, vy, body, math.cos(body * DEG), math.sin(body * DEG))


@kernel
def command_to_move_to_pos(p, tx, ty, n_cycles, dist_back, px, py, vx, vy, body):
    """predictCommandToMoveToPos: (CMD_TURN, moment) or (CMD_DASH, power)."""
    return _command_to_move_to_pos_cs(p, tx, ty, n_cycles, dist_back, px, py, vx, vy, body, math.cos(body * DEG), math.sin(body * DEG))


@kernel
def _command_to_move_to_pos_cs(p, tx, ty, n_cycles, dist_back, px, py, vx, vy, body, c, s):
    """command_to_move_to_pos with cos/sin of the body given."""
    m = _turn_towards_cs(p, tx, ty, n_cycles, dist_back, px, py, vx, vy, body, c, s)
    if not math.isnan(m):
        return CMD_TURN, m
    return CMD_DASH, _power_for_dash_cs(p, tx - px, ty - py, c, s, vx, vy, n_cycles)


@inlined
def move_step(p, tx, ty, n_cycles, dist_back, px, py, vx, vy, body, c, s):
    """One simulated cycle of predictCommandToMoveToPos followed by predictStateAfterCommand.

    ``c, s`` are cos and sin of ``body`` and are returned updated, so that a
    run of dashes needs no trigonometry at all.
    """
    m = _turn_towards_cs(p, tx, ty, n_cycles, dist_back, px, py, vx, vy, body, c, s)
    if not math.isnan(m):
        px, py, vx, vy, body = state_after_turn(p, m, px, py, vx, vy, body)
        return px, py, vx, vy, body, math.cos(body * DEG), math.sin(body * DEG)
    acc = _power_for_dash_cs(p, tx - px, ty - py, c, s, vx, vy, n_cycles) * p.dash_power_rate
    vx += acc * c
    vy += acc * s
    sp = hypot(vx, vy)
    if sp > p.player_speed_max:
        vx *= p.player_speed_max / sp
        vy *= p.player_speed_max / sp
    return px + vx, py + vy, vx * p.player_decay, vy * p.player_decay, body, c, s


@kernel
def cycles_for_distance(p, dist, speed):
    """predictNrCyclesForDistance: the closed-form run of *another* player (full dashes)."""
    kmax = kick_dist(p)
    speed_prev = -1.0
    n = 0
    while dist > kmax and (abs(speed - speed_prev) > EPSILON or speed < 0.3) and n < 40:
        speed_prev = speed
        speed += p.maxpower * p.dash_power_rate
        if speed > p.player_speed_max:
            speed = p.player_speed_max
        dist = max(0.0, dist - speed)
        speed *= p.player_decay
        n += 1
    speed /= p.player_decay
    if dist > kmax:
        n += int(math.ceil((dist - kmax) / speed))
    return max(0, n)


@kernel
def cycles_to_point(p, px, py, vx, vy, body, tx, ty, is_self, n0):
    """predictNrCyclesToPoint: cycles for a player to get within kick distance of (tx, ty).

    A player simulates *itself* cycle by cycle with its own move commands;
    it estimates *other* players with a turn phase followed by the closed form
    of :func:`cycles_for_distance`.  The asymmetry is the benchmark's: two
    keepers can disagree about which of them is faster to the ball.  ``n0``
    starts the count (minus the age of another player's information; see
    :func:`other_player_start`).
    """
    kmax = kick_dist(p)
    if hypot(tx - px, ty - py) < kmax:
        return 0
    # The direction to the target from the start only matters after a backward dash, which is
    # rare: its atan2 is taken the first time it is needed (the same value as taken here).
    ang_des = math.nan
    px0 = px
    py0 = py
    n = n0
    # cos and sin of the body angle, kept up to date with it: each is needed several times
    c = math.cos(body * DEG)
    s = math.sin(body * DEG)
    kind, val = _command_to_move_to_pos_cs(p, tx, ty, 1, 2.5, px, py, vx, vy, body, c, s)
    guard = 0
    while guard < 60:  # while turning, or dashing backwards more than 20 degrees off the target
        if kind != CMD_TURN:
            if not (kind == CMD_DASH and val < 0.0):
                break
            if math.isnan(ang_des):
                ang_des = uva_dir(tx - px0, ty - py0)
            if not abs(normalize_angle(body - ang_des)) > 20.0:
                break
        guard += 1
        n += 1
        px, py, vx, vy, body = state_after_command(p, kind, val, px, py, vx, vy, body)
        if hypot(tx - px, ty - py) < kmax:
            return n
        if kind == CMD_TURN:
            c = math.cos(body * DEG)
            s = math.sin(body * DEG)
        kind, val = _command_to_move_to_pos_cs(p, tx, ty, 1, 2.5, px, py, vx, vy, body, c, s)
    if not is_self:
        return n + cycles_for_distance(p, hypot(px - tx, py - ty), vx * c + vy * s)
    guard = 0
    while hypot(px - tx, py - ty) > kmax and guard < 200:
        guard += 1
        px, py, vx, vy, body, c, s = move_step(p, tx, ty, 1, 2.5, px, py, vx, vy, body, c, s)
        n += 1
    return n


@kernel
def other_player_start(V, vb, o, is_opponent, tx, ty):
    """Where predictNrCyclesToPoint starts for another player: (x, y, vx, vy, body, n0).

    From the last-seen position; with velocity and body information older
    than 3 cycles the player is assumed to run at 0.3 m/cycle towards the
    target (and an opponent is given a 2-cycle head start).
    """
    px = V.ls_pos[vb, o, 0]
    py = V.ls_pos[vb, o, 1]
    age = V.ls_age[vb, o]
    if age > 3:
        ang = uva_dir(tx - px, ty - py)
        a = ang * DEG
        vx = 0.3 * math.cos(a)
        vy = 0.3 * math.sin(a)
        body = ang
        n0 = -2 if is_opponent else 0
    else:
        vx = V.ls_vel[vb, o, 0]
        vy = V.ls_vel[vb, o, 1]
        body = V.ls_body[vb, o]
        n0 = -age
    pos_age = V.ls_pos_age[vb, o]
    if pos_age < age and -pos_age > n0:
        n0 = -pos_age
    return px, py, vx, vy, body, n0


# --------------------------------------------------------------------------- kicking


@njit(cache=True, inline="always")
def kick_power_rate(p, px, py, body, bx, by):
    """getActualKickPowerRate for the ball at (bx, by)."""
    dx = bx - px
    dy = by - py
    dir_diff = abs(normalize_angle(uva_dir(dx, dy) - body))
    d = hypot(dx, dy) - p.player_size - p.ball_size
    return p.kick_power_rate * (1.0 - 0.25 * dir_diff / 180.0 - 0.25 * d / p.kickable_margin)


@kernel
def ball_after_kick(p, mx, my, body, bx, by, bvx, bvy, power, direction):
    """predictBallInfoAfterCommand for a kick: the ball one cycle later, without the server's noise.

    ``power`` and ``direction`` are the kick as commanded; the client prints
    them with %d, so they are truncated here as the server will read them.
    """
    rate = kick_power_rate(p, mx, my, body, bx, by)
    a = normalize_angle(float(int(direction)) + body) * DEG
    pw = float(int(power))
    nvx = bvx + rate * pw * math.cos(a)
    nvy = bvy + rate * pw * math.sin(a)
    ns = hypot(nvx, nvy)
    if ns > p.ball_speed_max:
        nvx *= p.ball_speed_max / ns
        nvy *= p.ball_speed_max / ns
    return bx + nvx, by + nvy, nvx * p.ball_decay, nvy * p.ball_decay


@njit(cache=True, inline="always")
def kick_speed_to_travel(p, d, end_speed):
    """getKickSpeedToTravel: first speed so that the ball has ``end_speed`` after ``d`` metres."""
    if end_speed < 0.0001:
        return d * (1.0 - p.ball_decay)
    r = 1.0 / p.ball_decay
    arg = d * (r - 1.0) / end_speed + 1.0
    n = math.log(arg) / math.log(r) if arg > 0.0 else -1.0
    return end_speed * r ** round(n)
