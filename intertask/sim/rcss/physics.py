"""Compiled rcssserver physics for one world of a batch.

One cycle of the server in ``play_on`` is, in order (see ``Stadium::step`` in
rcssserver):

1. each player's single body command of this cycle is executed
   (:func:`kick`, :func:`dash`, :func:`turn`); kicks add to the ball's
   acceleration, a dash adds to the player's, a turn changes the body
   direction at once (nothing else reads it before the movement);
2. every object moves (:func:`move_objects`): the acceleration is capped at
   ``*_accel_max``, added to the velocity, the speed capped at
   ``*_speed_max``, movement noise added, the position advanced by the
   velocity, the velocity multiplied by ``*_decay``;
3. overlapping objects are pushed apart (:func:`collisions`);
4. the referee looks at the result (task code);
5. stamina is updated (:func:`update_stamina`).

Every function takes the :class:`~intertask.sim.rcss.params.ServerParams` ``p``,
the batched :class:`~intertask.sim.rcss.world.World` ``w`` and the world index
``b``; random numbers come from world ``b``'s own generator.  The formulas
and constants are the server's, with the parameter names of ``serverparam``.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from intertask._jit import kernel
from intertask.rng import uniform, uniform01
from intertask.sim.rcss.geometry import DEG, RAD, normalize_angle
from intertask.sim.rcss.params import NOISE_POLAR


@njit(cache=True, inline="always")
def _clip(x, lo, hi):
    return lo if x < lo else (hi if x > hi else x)


@kernel
def kick(p, w, b, i, power, direction):
    """Player ``i`` kicks with ``power`` towards ``direction`` (degrees, relative to its body).

    Returns False (and does nothing) when the ball is outside the kickable
    area.  The effective power falls with the ball's angle off the body axis
    and its distance from the body edge::

        eff = power * kick_power_rate * (1 - 0.25 dir_diff/180 - 0.25 dist_ball/kickable_margin)
    """
    px = w.pos[b, i, 0]
    py = w.pos[b, i, 1]
    dx = w.ball_pos[b, 0] - px
    dy = w.ball_pos[b, 1] - py
    d = math.sqrt(dx * dx + dy * dy)
    if d > p.kickable_margin + p.player_size + p.ball_size:
        return False
    power = _clip(power, p.minpower, p.maxpower)
    direction = _clip(direction, p.minmoment, p.maxmoment)
    body = w.body[b, i]
    ball_dir = math.atan2(dy, dx) * RAD if d > 0.0 else 0.0  # PVector.th() of a null vector is 0
    dir_diff = abs(normalize_angle(ball_dir - body))
    dist_ball = d - p.player_size - p.ball_size
    eff = power * p.kick_power_rate * (1.0 - 0.25 * dir_diff / 180.0 - 0.25 * dist_ball / p.kickable_margin)
    a = (body + direction) * DEG
    ax = eff * math.cos(a)
    ay = eff * math.sin(a)
    if p.kick_rand > 0.0:
        # v12+ kick noise grows with the kick's difficulty and the ball's speed
        bvx = w.ball_vel[b, 0]
        bvy = w.ball_vel[b, 1]
        ball_speed = math.sqrt(bvx * bvx + bvy * bvy)
        pos_rate = 0.5 + 0.25 * (dir_diff / 180.0 + dist_ball / p.kickable_margin)
        speed_rate = 0.5 + 0.5 * (ball_speed / (p.ball_speed_max * p.ball_decay))
        max_rand = p.kick_rand * (abs(power) / p.maxpower) * (pos_rate + speed_rate)
        r = uniform(w.rng, b, 0.0, max_rand)
        th = uniform(w.rng, b, -math.pi, math.pi)
        ax += r * math.cos(th)
        ay += r * math.sin(th)
    w.ball_acc[b, 0] += ax
    w.ball_acc[b, 1] += ay
    return True


@kernel
def dash(p, w, b, i, power, direction, v9_rule=False):
    """Player ``i`` dashes with ``power`` (and, on v14+ servers, ``direction`` degrees off its body).

    v9: power in [minpower, maxpower]; a negative power pushes backwards and
    costs twice the stamina.  v14+ (``omni_dash``): power is clipped to
    [min_dash_power, max_dash_power] (0..100 since 17.0, so a negative power
    becomes 0), the direction is rounded to ``dash_angle_step`` and the power
    scaled by ``side_dash_rate`` / ``back_dash_rate`` off the body axis.

    ``v9_rule`` applies the v9 rule on any server: not a server's behaviour,
    a diagnostic's (``KeepawayConfig.back_dash_paths``).
    """
    stamina = w.stamina[b, i]
    if p.omni_dash and not v9_rule:
        power = _clip(power, p.min_dash_power, p.max_dash_power)
        direction = _clip(direction, p.min_dash_angle, p.max_dash_angle)
        if p.dash_angle_step > 0.0:
            direction = p.dash_angle_step * math.floor(direction / p.dash_angle_step + 0.5)
        back = power < 0.0
        need = -2.0 * power if back else power
        if need > stamina + p.extra_stamina:
            need = stamina + p.extra_stamina
            power = -need / 2.0 if back else need
        w.stamina[b, i] = max(0.0, stamina - need)
        dir_rate = _dash_dir_rate(p, direction)  # the rate of the requested direction, before a back flip
        if back:
            power = -power
            direction = normalize_angle(direction + 180.0)
        eff = w.effort[b, i] * power * p.dash_power_rate * dir_rate
    else:
        power = _clip(power, p.minpower, p.maxpower)
        direction = 0.0
        need = -2.0 * power if power < 0.0 else power
        if need > stamina + p.extra_stamina:
            need = stamina + p.extra_stamina
            power = -need / 2.0 if power < 0.0 else need
        w.stamina[b, i] = max(0.0, stamina - need)
        eff = w.effort[b, i] * power * p.dash_power_rate
    a = (w.body[b, i] + direction) * DEG
    w.acc[b, i, 0] += eff * math.cos(a)
    w.acc[b, i, 1] += eff * math.sin(a)


@kernel
def _dash_dir_rate(p, direction):
    """Power factor of a dash ``direction`` degrees off the body (rcssserver 14+)."""
    ad = abs(direction)
    if ad > 90.0:
        return p.back_dash_rate - (p.back_dash_rate - p.side_dash_rate) * (1.0 - (ad - 90.0) / 90.0)
    return p.side_dash_rate + (1.0 - p.side_dash_rate) * (1.0 - ad / 90.0)


@kernel
def turn(p, w, b, i, moment):
    """Player ``i`` turns by ``moment`` degrees, reduced by its speed and perturbed by player_rand.

    actual = (1 + U[-player_rand, player_rand]) * moment / (1 + inertia_moment * speed)
    """
    moment = _clip(moment, p.minmoment, p.maxmoment)
    vx = w.vel[b, i, 0]
    vy = w.vel[b, i, 1]
    speed = math.sqrt(vx * vx + vy * vy)
    noise = 1.0 + uniform(w.rng, b, -p.player_rand, p.player_rand) if p.player_rand > 0.0 else 1.0
    w.body[b, i] = normalize_angle(w.body[b, i] + noise * moment / (1.0 + p.inertia_moment * speed))


@kernel
def _move(p, w, b, vel, pos, acc, accel_max, speed_max, rand, decay):
    """``MPObject::_inc``: one object's update.  ``vel``/``pos``/``acc`` are length-2 views."""
    ax = acc[0]
    ay = acc[1]
    if ax != 0.0 or ay != 0.0:
        a = math.sqrt(ax * ax + ay * ay)
        if a > accel_max:
            ax *= accel_max / a
            ay *= accel_max / a
        vx = vel[0] + ax
        vy = vel[1] + ay
        s = math.sqrt(vx * vx + vy * vy)
        if s > speed_max:
            vx *= speed_max / s
            vy *= speed_max / s
    else:
        vx = vel[0]
        vy = vel[1]
    if rand > 0.0:
        s = math.sqrt(vx * vx + vy * vy)
        if s > 0.0:
            r = rand * s
            if p.noise_model == NOISE_POLAR:
                rr = uniform01(w.rng, b) * r
                th = uniform(w.rng, b, -math.pi, math.pi)
                vx += rr * math.cos(th)
                vy += rr * math.sin(th)
            else:
                vx += uniform(w.rng, b, -r, r)
                vy += uniform(w.rng, b, -r, r)
    pos[0] += vx
    pos[1] += vy
    vel[0] = vx * decay
    vel[1] = vy * decay
    acc[0] = 0.0
    acc[1] = 0.0


@kernel
def move_objects(p, w, b):
    """Move the ball and every player by one cycle (step 2 of the cycle)."""
    _move(p, w, b, w.ball_vel[b], w.ball_pos[b], w.ball_acc[b], p.ball_accel_max, p.ball_speed_max, p.ball_rand, p.ball_decay)
    for i in range(w.pos.shape[1]):
        _move(p, w, b, w.vel[b, i], w.pos[b, i], w.acc[b, i], p.player_accel_max, p.player_speed_max, p.player_rand, p.player_decay)


@njit(cache=True, _nrt=True)  # allocates its scratch arrays; explicit, or a kernel caller's setting would be inherited
def collisions(p, w, b):
    """``Stadium::collisions``: push overlapping objects apart, then damp who collided.

    A ball and a player overlap when their centres are closer than
    ``ball_size + player_size`` (0.385 m), two players when closer than
    ``2 * player_size``.  In one pass every overlapping pair proposes, for each
    of its two objects, a position on the line through their midpoint at which
    they just touch; an object in several pairs moves to the mean of its
    proposals.  Passes repeat (at most 10) until nothing overlaps.  Each object
    that collided in any pass then has its velocity multiplied by
    ``collision_vel_factor`` (-0.1), once.
    """
    n = w.pos.shape[1]
    r_bp = p.ball_size + p.player_size
    r_pp = 2.0 * p.player_size
    if not _any_overlap(w, b, n, r_bp, r_pp):
        return
    # slot 0 is the ball, slot i + 1 player i
    tx = np.zeros(n + 1)
    ty = np.zeros(n + 1)
    cnt = np.zeros(n + 1, dtype=np.int64)
    collided = np.zeros(n + 1, dtype=np.bool_)
    for _ in range(10):
        tx[:] = 0.0
        ty[:] = 0.0
        cnt[:] = 0
        col = False
        bx = w.ball_pos[b, 0]
        by = w.ball_pos[b, 1]
        for i in range(n):
            if _dist2(bx, by, w.pos[b, i, 0], w.pos[b, i, 1]) < r_bp * r_bp:
                col = True
                _coll_pos(w, b, bx, by, w.pos[b, i, 0], w.pos[b, i, 1], r_bp, 0, i + 1, tx, ty, cnt)
        for i in range(n):
            for j in range(i + 1, n):
                if _dist2(w.pos[b, i, 0], w.pos[b, i, 1], w.pos[b, j, 0], w.pos[b, j, 1]) < r_pp * r_pp:
                    col = True
                    _coll_pos(w, b, w.pos[b, i, 0], w.pos[b, i, 1], w.pos[b, j, 0], w.pos[b, j, 1], r_pp, i + 1, j + 1, tx, ty, cnt)
        if not col:
            break
        if cnt[0] > 0:
            w.ball_pos[b, 0] = tx[0] / cnt[0]
            w.ball_pos[b, 1] = ty[0] / cnt[0]
            collided[0] = True
        for i in range(n):
            if cnt[i + 1] > 0:
                w.pos[b, i, 0] = tx[i + 1] / cnt[i + 1]
                w.pos[b, i, 1] = ty[i + 1] / cnt[i + 1]
                collided[i + 1] = True
    f = p.collision_vel_factor
    if collided[0]:
        w.ball_vel[b, 0] *= f
        w.ball_vel[b, 1] *= f
    for i in range(n):
        if collided[i + 1]:
            w.vel[b, i, 0] *= f
            w.vel[b, i, 1] *= f


@kernel
def _any_overlap(w, b, n, r_bp, r_pp):
    bx = w.ball_pos[b, 0]
    by = w.ball_pos[b, 1]
    for i in range(n):
        if _dist2(bx, by, w.pos[b, i, 0], w.pos[b, i, 1]) < r_bp * r_bp:
            return True
        for j in range(i + 1, n):
            if _dist2(w.pos[b, i, 0], w.pos[b, i, 1], w.pos[b, j, 0], w.pos[b, j, 1]) < r_pp * r_pp:
                return True
    return False


@njit(cache=True, inline="always")
def _dist2(ax, ay, bx, by):
    return (ax - bx) * (ax - bx) + (ay - by) * (ay - by)


_COLL_EPS = 1e-10


@kernel
def _coll_pos(w, b, ax, ay, cx, cy, min_d, ka, kc, tx, ty, cnt):
    """``Stadium::calcCollPos``: touching positions for objects ``ka`` at a and ``kc`` at c."""
    mx = 0.5 * (ax + cx)
    my = 0.5 * (ay + cy)
    h = 0.5 * min_d + _COLL_EPS
    dax = ax - mx
    day = ay - my
    da = math.sqrt(dax * dax + day * day)
    dcx = cx - mx
    dcy = cy - my
    dc = math.sqrt(dcx * dcx + dcy * dcy)
    if (ax == cx and ay == cy) or (da < _COLL_EPS and dc < _COLL_EPS):
        th = uniform(w.rng, b, -math.pi, math.pi)
        max_ = h * math.cos(th)
        may = h * math.sin(th)
        mcx = -max_
        mcy = -may
    else:
        max_ = dax / max(da, _COLL_EPS) * h
        may = day / max(da, _COLL_EPS) * h
        mcx = dcx / max(dc, _COLL_EPS) * h
        mcy = dcy / max(dc, _COLL_EPS) * h
    k = 0
    while _dist2(mx + max_, my + may, mx + mcx, my + mcy) < min_d * min_d and k < 10:
        max_ *= 1.0001
        may *= 1.0001
        mcx *= 1.0001
        mcy *= 1.0001
        k += 1
    tx[ka] += mx + max_
    ty[ka] += my + may
    cnt[ka] += 1
    tx[kc] += mx + mcx
    ty[kc] += my + mcy
    cnt[kc] += 1


@kernel
def update_stamina(p, w, b, i):
    """End-of-cycle stamina, recovery and effort update of player ``i``."""
    st = w.stamina[b, i]
    if st <= p.recover_dec_thr * p.stamina_max:
        if w.recovery[b, i] > p.recover_min:
            w.recovery[b, i] = max(p.recover_min, w.recovery[b, i] - p.recover_dec)
    if st <= p.effort_dec_thr * p.stamina_max:
        if w.effort[b, i] > p.effort_min:
            w.effort[b, i] = max(p.effort_min, w.effort[b, i] - p.effort_dec)
    # rcssserver before 12 tested the effort increase against effort_dec_thr (a slip kept here)
    inc_thr = p.effort_dec_thr if p.version < 12 else p.effort_inc_thr
    if st >= inc_thr * p.stamina_max:
        if w.effort[b, i] < 1.0:
            w.effort[b, i] = min(1.0, w.effort[b, i] + p.effort_inc)
    inc = min(w.recovery[b, i] * p.stamina_inc_max, p.stamina_max - st)
    if p.stamina_capacity >= 0.0:
        inc = min(inc, w.capacity[b, i])
        w.capacity[b, i] = max(0.0, w.capacity[b, i] - inc)
    w.stamina[b, i] = min(p.stamina_max, st + inc)
