"""The noisy observation mode: each player's UvA world model, emulated.

In ``observation="noisy"`` every player decides on its own estimate of the
field, built the way the benchmark players' UvA Trilearn world model builds it
from what rcssserver sends (a player with 360-degree vision, ``change_view
normal high``):

* **See schedule.**  A visual message arrives in two cycles of every three;
  in an asynchronous run (the default) the client's view synchronisation
  makes the cycle without one the same for every player; in synchronous mode
  each player keeps the phase the server's reading of its ``(init)`` gave it:
  one for the keepers, launched together, another for the takers, launched
  2 s later (see ``SEE_FRESH`` below).
* **What a see tells** (rcssserver ``VisualSenderPlayer``): each object's
  distance quantized twice, ``Q(exp(Q(ln d, 0.1)), 0.1)`` (about 3 % rms
  error, a deterministic function of the distance), its direction rounded to a
  whole degree, and -- within 20 m, with a linear chance of loss from 20 to
  40 m -- the quantized distance change and direction change, and a player's
  body direction.  The player rebuilds positions from those, velocities from
  the changes (UvA ``calculateVelocityDynamicObject``), averages the ball's
  with the prediction when they agree within 0.1 |v| per axis, caps speeds,
  and takes the ball as *at rest* whenever an opponent is within 1.085 m of
  it and the observer is not.
* **Between sees** (UvA ``updateDynamicObjectForNextCycle``): the ball rolls
  on with decay (with the observer's own kick added, without noise), at rest
  if an opponent is within 1.085 m; teammates roll on, except teammate number
  1 whose estimate stays frozen; opponents ignore their velocity -- the one
  fastest to the ball moves 0.3 m towards it, the others shift 0.25 or 0.5 m
  along the observer's own x axis with the sign of the ball's x velocity.
* **Own state.**  The own velocity comes from ``sense_body`` (speed
  quantized to 0.01, direction truncated to a degree).  In see cycles the own
  position and body direction are exact (UvA's localisation from 55 flags is
  good to about 2 cm); in a cycle without a see the body is *predicted* from
  the last turn command without the server's turn noise, and the position
  moves on by the velocity sense_body implies for last cycle's move, which
  does not know of a push in a collision (``updateAgentAndBallAfterSense``).
* **Collisions the client infers** (the same update): it predicts its own
  velocity from its last turn or dash and compares it with sense_body's;
  a velocity that fell to zero or came back reversed and much smaller means
  it collided, and if the ball is nearer than any player the ball estimate
  goes to 0.2 m from it with its velocity times -0.1
  (:func:`_agent_and_ball_after_sense`).  A kick the server did not perform
  (the ball was out of reach) is left out of the ball prediction; after an
  inferred collision it also makes the client send nothing that cycle
  (``isQueuedActionPerformed``; the task's cycle keeps ``kick_failed`` and
  ``hold_back``).
* **Answers kept between sees** (UvA ``isFeatureRelevant``).  The client
  keeps its answer to "which teammate is fastest to the ball" until a see,
  a heard ball or its own performed kick makes it stale, so in a cycle
  without a see a keeper goes on with last cycle's answer
  (Keepaway: ``beliefs.new_picture``, ``KeepawayState.fastest_mate``).
* **Episode reset.**  The referee's message sets every confidence to 0; when
  the new episode's first cycle has no see, every player searches for the ball
  that cycle (``searchBall``).

* **Heard passes.**  Every keeper says something every cycle; when its
  command sends the ball away (the predicted ball ends more than the kickable
  distance + 0.2 m from it) the message carries the ball after the kick
  (:func:`pass_message`), coded as the players code it, to 1.45 m in x,
  0.93 m in y and 0.074 m/cycle (:func:`say_decode`).  Next cycle a teammate
  hears one teammate's message in full, chosen at random by the server, and
  takes the announced ball when
  it has no see yet, its own estimate of the ball's velocity is more than
  0.3 m/cycle off and the ball is more than 3 m away
  (:func:`takes_heard_ball`; Keepaway's bookkeeping is ``beliefs.say`` /
  ``beliefs.hear_pass``).  This is the one message that moves an estimate:
  with 360-degree vision a heard opponent or ball is never fresher than the
  listener's own picture otherwise (UvA ``WMBallInfo::process`` wants the
  ball's change information two cycles old, which 360-degree vision within
  20 m never leaves it), and teammates' positions are never used because of
  a sender-number bug in the client.  The takers' messages, which the
  keepers ignore and which never announce a pass, are left out.

Rows of the belief arrays are ``b * P + i`` for observer ``i`` of world ``b``.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
from numba import njit

from intertask._jit import kernel
from intertask.players.predict import CMD_DASH, CMD_KICK, CMD_NONE, CMD_TURN, EPSILON, ball_after_kick, hypot, kick_dist, sign, state_after_command, uva_dir
from intertask.rng import uniform01
from intertask.sim.rcss.geometry import DEG, RAD, normalize_angle

class Senses(NamedTuple):
    """What perception reads of the true world (a small view of the Keepaway state)."""

    ball_pos: np.ndarray
    ball_vel: np.ndarray
    pos: np.ndarray
    vel: np.ndarray
    body: np.ndarray
    last_kind: np.ndarray
    last_v1: np.ndarray
    last_v2: np.ndarray
    rng: np.ndarray
    cycle: np.ndarray
    see_offset: np.ndarray
    see_phase: np.ndarray
    kick_failed: np.ndarray  # the client's bookkeeping of its own commands (written here and by the task's cycle)
    hold_back: np.ndarray


@njit(cache=True, inline="always")
def senses_of(S):
    return Senses(S.ball_pos, S.ball_vel, S.pos, S.vel, S.body, S.last_kind, S.last_v1, S.last_v2, S.rng, S.cycle, S.see_offset, S.see_phase, S.kick_failed, S.hold_back)


CHANGE_INFO_FAR = 20.0  # unum_far_length: change info always sent below, lost linearly up to
CHANGE_INFO_TOO_FAR = 40.0  # unum_too_far_length


@njit(cache=True, inline="always")
def quantize(v, q):
    """rcssserver Quantize: rint(v / q) * q."""
    return round(v / q) * q


@njit(cache=True, inline="always")
def observed_distance(d, q):
    """The distance a see message reports: Quantize(exp(Quantize(ln(d + EPS), q)), 0.1)."""
    return quantize(math.exp(quantize(math.log(d + 1e-10), q)), 0.1)


# See schedule.  The server's visual ticks fall at 40, 80, 120, 150, 190, 230,
# 270, 300 ms of every 300 ms; with (change_view normal high) a player gets
# every fourth, so its "phase" 1..4 fixes which two of the three cycles A, B, C
# (the states after the steps at 0, 100, 200 ms) it sees.  After the client's
# view synchronisation in an asynchronous run (keepaway.sh's default) every
# player is in phase 4: sees in A and B, none in C.  In synchronous mode
# (synch_mode=1, think at 80 ms) players keep the phase they connected with.
# The synchronous server reads messages only while it waits for the (done)s
# of a think (Stadium::doSendThink, at 80, 180 and 280 ms), and a player's
# visual counter starts at its (init) (VisualSenderPlayer's M_sendcnt, 0,
# a see at every fourth tick): an init read at the think of A, B or C has
# its first counted tick at 120, 190 or 300 ms and its first see at 230,
# 300 or 120 ms, which puts the player in phase 2, 4 or 3
# (INIT_THINK_PHASE).  keepaway.sh launches the keepers back to back (their
# inits arrive within a few ms, inside one 50-ms pre-game think: assumed)
# and the takers 2 s later, and before kick-off the server thinks every 50
# ms (doSendThink sleeps 50 ms while time() <= 0), so the keepers share one
# phase and the takers are read 40 thinks later, one think of the 3-cycle
# pattern on (TAKER_LAUNCH_THINKS).  Phase 1 (a see in A; B's at 190 ms comes after B's
# think and is used, one cycle stale, for C) cannot arise that way; it is
# kept for the diagnostics that force it.
SEE_FRESH = ((True, False, False), (True, False, True), (False, True, True), (True, True, False))  # phase 1..4 x A, B, C
INIT_THINK_PHASE = (2, 4, 3)  # see phase of a player whose init the server read at the think of A, B, C
TAKER_LAUNCH_THINKS = 40  # keepaway.sh's 2 s between launching the keepers and the takers, at 50 ms a pre-game think


@kernel
def cycle_letter(S, b):
    """0, 1, 2 for the cycles A, B, C of world b's 3-cycle see pattern."""
    return (S.cycle[b] - S.see_offset[b]) % 3


@kernel
def fresh_see(S, b, i):
    """Does player i's decision this cycle follow a see of this cycle's state?"""
    m = cycle_letter(S, b)
    ph = S.see_phase[b, i]
    if ph == 1:
        return m == 0
    if ph == 2:
        return m != 1
    if ph == 3:
        return m != 0
    return m != 2


@kernel
def late_see(S, b, i):
    """Does a see of this cycle's state reach player i only after its decision (phase 1, cycle B)?"""
    return S.see_phase[b, i] == 1 and cycle_letter(S, b) == 1


@kernel
def _own_velocity(S, b, i, body_est):
    """sense_body speed: |v| quantized to 0.01, direction truncated to a degree relative to the body."""
    vx = S.vel[b, i, 0]
    vy = S.vel[b, i, 1]
    speed = quantize(hypot(vx, vy), 0.01)
    rel = float(int(normalize_angle(uva_dir(vx, vy) - S.body[b, i])))
    a = (body_est + rel) * DEG
    return speed * math.cos(a), speed * math.sin(a)


@kernel
def _closest_in(Bel, r, lo, hi, x, y):
    best = -1
    dmin = 1000.0
    for o in range(hi - 1, lo - 1, -1):
        d = hypot(Bel.pos[r, o, 0] - x, Bel.pos[r, o, 1] - y)
        if d < dmin:
            dmin = d
            best = o
    return best, dmin


PASS_MESSAGE_MARGIN = 0.2  # m beyond the kickable distance: makeSayMessage's test for "the ball leaves me"
HEARD_BALL_MIN_DV = 0.3  # m/cycle: WMBallInfo::process takes a heard ball only if its velocity differs this much
HEARD_BALL_MIN_DIST = 3.0  # m: ... and the ball is farther than this (the visible distance, hard-coded)


@kernel
def pass_message(p, Bel, r, i, power, direction):
    """The ball a keeper announces with a kick (``makeSayMessage``), or nothing.

    The client says the ball after its kick only when the kick sends the ball
    away: the predicted ball ends more than the kickable distance + 0.2 m from
    the player's own predicted position (it coasts one cycle).  Returns
    (is_pass, x, y, vx, vy) from observer row ``r``'s estimate.
    """
    mx = Bel.pos[r, i, 0]
    my = Bel.pos[r, i, 1]
    nbx, nby, nvx, nvy = ball_after_kick(p, mx, my, Bel.body[r, i], Bel.ball_pos[r, 0], Bel.ball_pos[r, 1], Bel.ball_vel[r, 0], Bel.ball_vel[r, 1], power, direction)
    ax = mx + Bel.vel[r, i, 0]
    ay = my + Bel.vel[r, i, 1]
    return hypot(nbx - ax, nby - ay) > kick_dist(p) + PASS_MESSAGE_MARGIN, nbx, nby, nvx, nvy


# The say-message code of the benchmark players (``SayMsgDataTypes.h``): each number is one of 73
# characters, ``(int)((v - lo) / span * 73)`` in single precision, clamped to the 73, and read back
# as the lower edge of its step -- 1.45 m in x, 0.93 m in y, 0.074 m/cycle in velocity.  (The C++
# codes a velocity in double precision, its literals being doubles; that changes the character for
# about 5 values in 2 million, and is left so.)
SAY_CHARS = 73
SAY_X = (-53.0, 106.0)
SAY_Y = (-34.0, 68.0)
SAY_VEL = (-2.7, 5.4)


@kernel
def say_decode(v, lo, span):
    """What a teammate reads of ``v`` sent in a say message: encoded, then decoded."""
    t = (np.float32(v) - np.float32(lo)) / np.float32(span) * np.float32(SAY_CHARS)
    k = int(t)  # C's cast truncates towards zero
    k = min(max(k, 0), SAY_CHARS - 1)
    return float(np.float32(float(np.float32(k) / np.float32(SAY_CHARS)) * span + lo))


@kernel
def takes_heard_ball(Bel, r, i, vx, vy):
    """WMBallInfo::process for a pass message (cycleno 0) heard by an observer without a see this cycle."""
    if hypot(Bel.ball_vel[r, 0] - vx, Bel.ball_vel[r, 1] - vy) <= HEARD_BALL_MIN_DV:
        return False
    return hypot(Bel.ball_pos[r, 0] - Bel.pos[r, i, 0], Bel.ball_pos[r, 1] - Bel.pos[r, i, 1]) > HEARD_BALL_MIN_DIST


@kernel
def predict_belief(p, cfg, S, Bel, b, i, fastest_opp):
    """UvA's sense update for observer ``i``: roll every estimate on by one cycle."""
    N = cfg.n_keepers
    P = N + cfg.n_takers
    r = b * P + i
    kmax = kick_dist(p)
    is_keeper = i < N
    side = 1.0 if is_keeper else -1.0
    opp_lo = N if is_keeper else 0
    opp_hi = P if is_keeper else N
    team_lo = 0 if is_keeper else N
    # own body: predicted from the last turn, without the server's turn noise
    body = Bel.body[r, i]
    if S.last_kind[b, i] == CMD_TURN:
        v_before = hypot(Bel.vel[r, i, 0], Bel.vel[r, i, 1])
        body = normalize_angle(body + float(int(S.last_v1[b, i])) / (1.0 + p.inertia_moment * v_before))
    # ball: the own kick, or decay; at rest if an opponent has it
    bx = Bel.ball_pos[r, 0]
    by = Bel.ball_pos[r, 1]
    bvx = Bel.ball_vel[r, 0]
    bvy = Bel.ball_vel[r, 1]
    mx = Bel.pos[r, i, 0]
    my = Bel.pos[r, i, 1]
    if S.last_kind[b, i] == CMD_KICK and hypot(bx - mx, by - my) < kmax:
        nbx, nby, nvx, nvy = ball_after_kick(p, mx, my, Bel.body[r, i], bx, by, bvx, bvy, S.last_v1[b, i], S.last_v2[b, i])
    else:
        nbx = bx + bvx
        nby = by + bvy
        nvx = bvx * p.ball_decay
        nvy = bvy * p.ball_decay
        o, _ = _closest_in(Bel, r, opp_lo, opp_hi, bx, by)
        if o >= 0 and hypot(nbx - Bel.pos[r, o, 0], nby - Bel.pos[r, o, 1]) < kmax:
            nvx = 0.0
            nvy = 0.0
    # own velocity from sense_body, and the collision the client infers from it
    ovx, ovy = _own_velocity(S, b, i, body)
    collided, own_x, own_y, nbx, nby, nvx, nvy = _agent_and_ball_after_sense(p, S, Bel, b, i, r, P, nbx, nby, nvx, nvy, ovx, ovy)
    # After an inferred collision the client skips the loop that marks last cycle's commands as
    # processed, so a kick the server did not perform makes ActHandler::sendCommands send nothing
    # this cycle (WorldModel::isQueuedActionPerformed); after any other sense update it sends.
    S.hold_back[b, i] = 1 if collided and S.kick_failed[b, i] else 0
    # other players
    for o in range(P):
        if o == i:
            continue
        if (o < N) == is_keeper:
            if o != team_lo:  # teammate number 1 is never predicted
                Bel.pos[r, o, 0] += Bel.vel[r, o, 0]
                Bel.pos[r, o, 1] += Bel.vel[r, o, 1]
                Bel.vel[r, o, 0] *= p.player_decay
                Bel.vel[r, o, 1] *= p.player_decay
        else:
            if o == fastest_opp:
                a = uva_dir(bx - Bel.pos[r, o, 0], by - Bel.pos[r, o, 1]) * DEG
                Bel.pos[r, o, 0] += 0.3 * math.cos(a)
                Bel.pos[r, o, 1] += 0.3 * math.sin(a)
            elif abs(Bel.pos[r, o, 0]) <= 41.0:  # PENALTY_X + 5, in the observer's own frame
                vx_own = side * nvx
                if vx_own > 0.0:
                    shift = 0.5 if vx_own > 1.0 else 0.25
                else:
                    shift = -0.5 if vx_own < -1.0 else -0.25
                Bel.pos[r, o, 0] += side * shift
            Bel.vel[r, o, 0] *= p.player_decay
            Bel.vel[r, o, 1] *= p.player_decay
        Bel.ls_age[r, o] += 1
        Bel.ls_pos_age[r, o] += 1
    Bel.ball_pos[r, 0] = nbx
    Bel.ball_pos[r, 1] = nby
    Bel.ball_vel[r, 0] = nvx
    Bel.ball_vel[r, 1] = nvy
    # own state: the position as the client predicts it (a see then localises it, see_update)
    Bel.pos[r, i, 0] = own_x
    Bel.pos[r, i, 1] = own_y
    Bel.body[r, i] = body
    Bel.vel[r, i, 0] = ovx
    Bel.vel[r, i, 1] = ovy
    _copy_self_to_last_seen(Bel, r, i)


@kernel
def _agent_and_ball_after_sense(p, S, Bel, b, i, r, P, bx, by, bvx, bvy, ovx, ovy):
    """UvA's ``updateAgentAndBallAfterSense`` for observer i: returns (collided, own position, ball estimate).

    The client predicts its own position and velocity from last cycle's turn
    or dash (a kick or no command leaves both as they were) and compares that
    velocity with the one sense_body reports.  It assumes it collided when
    the reported speed is zero though it expected to move, with the ball
    within 0.8 m; or when the ball is inside its body and the reported speed
    is zero; or when the ball is within kickable + 0.5 m and the reported
    velocity has lost three quarters of the expected one with both axes
    reversed or below 0.08.  If the ball is then nearer than any other
    player, it is the ball it hit: the estimate goes to 0.2 m from the
    predicted own position, on the ball's side, with its velocity times -0.1
    (``updateBallForCollision``).  Other players' positions are last cycle's
    estimates, as they are at that point of the client's update.
    """
    px = Bel.pos[r, i, 0]
    py = Bel.pos[r, i, 1]
    vx = Bel.vel[r, i, 0]
    vy = Bel.vel[r, i, 1]
    kind = S.last_kind[b, i]
    if kind == CMD_TURN or kind == CMD_DASH:
        px, py, vx, vy, _ = state_after_command(p, kind, float(int(S.last_v1[b, i])), px, py, vx, vy, Bel.body[r, i])
    d_ball = hypot(bx - px, by - py)
    sense_speed = hypot(ovx, ovy)
    speed = hypot(vx, vy)
    collided = (sense_speed < EPSILON and speed > 0.01 and d_ball < 0.8) or (d_ball < p.player_size + p.ball_size and sense_speed < EPSILON)
    if not collided and d_ball < kick_dist(p) + 0.5 and sense_speed > EPSILON and sense_speed < 0.25 * speed:
        collided = (sign(vx) != sign(ovx) or abs(vx) < 0.08) and (sign(vy) != sign(ovy) or abs(vy) < 0.08)
    if not collided:
        # the own position moves on by the velocity sense_body implies for last cycle's move
        # (UvA: predictStateAfterDash(0) from that velocity / player_decay)
        mx, my, _, _, _ = state_after_command(p, CMD_NONE, 0.0, Bel.pos[r, i, 0], Bel.pos[r, i, 1], ovx / p.player_decay, ovy / p.player_decay, Bel.body[r, i])
        return False, mx, my, bx, by, bvx, bvy
    d_player = 1000.0
    for o in range(P):
        if o != i:
            d_player = min(d_player, hypot(Bel.pos[r, o, 0] - Bel.pos[r, i, 0], Bel.pos[r, o, 1] - Bel.pos[r, i, 1]))
    if d_ball >= d_player:
        return True, px, py, bx, by, bvx, bvy  # a collision with a player: the ball estimate stays
    a = uva_dir(bx - px, by - py) * DEG
    return True, px, py, px + 0.2 * math.cos(a), py + 0.2 * math.sin(a), -0.1 * bvx, -0.1 * bvy


@kernel
def _copy_self_to_last_seen(Bel, r, i):
    Bel.ls_pos[r, i, 0] = Bel.pos[r, i, 0]
    Bel.ls_pos[r, i, 1] = Bel.pos[r, i, 1]
    Bel.ls_vel[r, i, 0] = Bel.vel[r, i, 0]
    Bel.ls_vel[r, i, 1] = Bel.vel[r, i, 1]
    Bel.ls_body[r, i] = Bel.body[r, i]
    Bel.ls_age[r, i] = 0
    Bel.ls_pos_age[r, i] = 0


@kernel
def _observe(p, S, b, i, jx, jy, jvx, jvy, body_i, my_vx, my_vy):
    """One object in a see: (x, y, has change info, vx, vy) as the client reconstructs them."""
    px = S.pos[b, i, 0]
    py = S.pos[b, i, 1]
    dx = jx - px
    dy = jy - py
    d = hypot(dx, dy)
    dq = observed_distance(d, p.quantize_step)
    rel = float(round(normalize_angle(uva_dir(dx, dy) - body_i)))
    g = (rel + body_i) * DEG
    ux = math.cos(g)
    uy = math.sin(g)
    x = px + dq * ux
    y = py + dq * uy
    if dq > CHANGE_INFO_FAR:
        prob_lost = min(1.0, (dq - CHANGE_INFO_FAR) / (CHANGE_INFO_TOO_FAR - CHANGE_INFO_FAR))
        if uniform01(S.rng, b) < prob_lost:
            return x, y, False, 0.0, 0.0
    if d == 0.0:
        return x, y, True, my_vx, my_vy
    # the server's distance / direction change (VisualSender calcVel) ...
    rvx = jvx - S.vel[b, i, 0]
    rvy = jvy - S.vel[b, i, 1]
    ex = dx / d
    ey = dy / d
    dist_chg_raw = rvx * ex + rvy * ey
    dir_chg_raw = (rvy * ex - rvx * ey) / d * RAD
    dir_chg = 0.0 if dir_chg_raw == 0.0 else quantize(dir_chg_raw, 0.1)
    dist_chg = dq * quantize(dist_chg_raw / d, 0.02)
    # ... and the client's inversion of it
    tang = dir_chg * DEG * dq
    vx = dist_chg * ux - tang * uy + my_vx
    vy = dist_chg * uy + tang * ux + my_vy
    return x, y, True, vx, vy


@kernel
def see_update(p, cfg, S, Bel, b, i):
    """UvA's see update for observer ``i``: overwrite estimates with what this cycle's see tells."""
    N = cfg.n_keepers
    P = N + cfg.n_takers
    r = b * P + i
    kmax = kick_dist(p)
    is_keeper = i < N
    opp_lo = N if is_keeper else 0
    opp_hi = P if is_keeper else N
    body_i = S.body[b, i]  # localisation from the field lines gives the body (neck) direction
    Bel.body[r, i] = body_i
    Bel.pos[r, i, 0] = S.pos[b, i, 0]  # ... and from the flags the position (to about 2 cm)
    Bel.pos[r, i, 1] = S.pos[b, i, 1]
    my_vx, my_vy = _own_velocity(S, b, i, body_i)
    Bel.vel[r, i, 0] = my_vx
    Bel.vel[r, i, 1] = my_vy
    _copy_self_to_last_seen(Bel, r, i)
    vmax_player = (1.0 + p.player_rand) * p.player_speed_max
    for o in range(P):
        if o == i:
            continue
        x, y, info, vx, vy = _observe(p, S, b, i, S.pos[b, o, 0], S.pos[b, o, 1], S.vel[b, o, 0], S.vel[b, o, 1], body_i, my_vx, my_vy)
        Bel.pos[r, o, 0] = x
        Bel.pos[r, o, 1] = y
        Bel.ls_pos[r, o, 0] = x
        Bel.ls_pos[r, o, 1] = y
        Bel.ls_pos_age[r, o] = 0
        if info:
            sp = hypot(vx, vy)
            if sp >= vmax_player:
                vx *= p.player_speed_max / sp
                vy *= p.player_speed_max / sp
            Bel.vel[r, o, 0] = vx
            Bel.vel[r, o, 1] = vy
            rb = float(round(normalize_angle(S.body[b, o] - body_i)))
            Bel.body[r, o] = normalize_angle(body_i + rb)
            Bel.ls_vel[r, o, 0] = vx
            Bel.ls_vel[r, o, 1] = vy
            Bel.ls_body[r, o] = Bel.body[r, o]
            Bel.ls_age[r, o] = 0
    # the ball, after the players (the "an opponent has it" test uses this see's positions)
    pvx = Bel.ball_vel[r, 0]
    pvy = Bel.ball_vel[r, 1]
    x, y, info, vx, vy = _observe(p, S, b, i, S.ball_pos[b, 0], S.ball_pos[b, 1], S.ball_vel[b, 0], S.ball_vel[b, 1], body_i, my_vx, my_vy)
    if info:
        tol = 2.0 * p.ball_rand * hypot(pvx, pvy)
        if abs(vx - pvx) <= tol and abs(vy - pvy) <= tol:
            vx = 0.5 * (vx + pvx)
            vy = 0.5 * (vy + pvy)
    else:
        vx = pvx
        vy = pvy
    opp_near = False
    for o in range(opp_lo, opp_hi):
        if hypot(Bel.pos[r, o, 0] - x, Bel.pos[r, o, 1] - y) < kmax:
            opp_near = True
            break
    if opp_near and hypot(x - S.pos[b, i, 0], y - S.pos[b, i, 1]) > kmax:
        vx = 0.0
        vy = 0.0
    else:
        sp = hypot(vx, vy)
        if sp > (1.0 + p.ball_rand) * p.ball_speed_max:
            vx *= p.ball_speed_max / sp
            vy *= p.ball_speed_max / sp
    Bel.ball_pos[r, 0] = x
    Bel.ball_pos[r, 1] = y
    Bel.ball_vel[r, 0] = vx
    Bel.ball_vel[r, 1] = vy

