"""The striker's partial observation (seed 004, experiment 1, Phase 6): a view cone, noise and a world model.

In ``observation="partial"`` the striker's features are written from its own
estimate of the field instead of the truth (HFO without ``--fullstate``).
Seed 004 §3.2 says only "noisy and limited sensors (standard view used in
RoboCup competitions)" and an "underlying layer which updates an approximate
world model ... [and] governs the focus and direction of the visual sensor",
not controlled by the learner.  In HFO that layer is agent2d's world model
(librcsc) with ``View_Tactical`` and a neck behaviour set before every action
(LARG/HFO ``src/agent.cpp``).  What is modelled here, and where it comes from:

* **What the server sends** (rcssserver's standard view, server parameters
  ``visible_angle`` 90, ``visible_distance`` 3, ``quantize_step`` 0.1):
  an object is seen when its direction lies within half the view width of
  the face direction (body + neck); in synch_see mode the view width is 60,
  120 or 180 degrees (narrow, normal, wide: ``visible_angle`` x 2/3, 4/3, 2;
  rcssserver ``Player::change_view``, librcsc ``ViewWidth::width``).  A seen
  object's distance is quantized twice, ``Q(exp(Q(ln d, 0.1)), 0.1)``, its
  direction rounded to a degree, and its distance and direction change (from
  which the client takes its velocity) come within 20 m, with a linear chance
  of loss from 20 to 40 m (:func:`intertask.players.perception._observe`, the
  same sender model as Keepaway's noisy mode).  Objects outside the cone but
  within ``visible_distance`` are sent by distance and direction only,
  without change information (the "close" region).
* **When** (synchronous HFO; HFO's team config sets ``synch_see : on``): a
  see every cycle in the narrow view, every 2nd in the normal, every 3rd in
  the wide view (:data:`SEE_INTERVAL`), counted from the last see.
* **The view width** (agent2d ``View_Tactical::doDefault`` for a field
  player): wide when the ball's position is not valid or the ball is more
  than 40 m away, normal beyond 20 m, wide beyond 10 m when the ball lies
  more than 120 degrees off the next body direction, normal when the ball
  and the goalie are both far (goalie > 5 m and ball > 10 m from the ball and
  striker), otherwise narrow (``View_Synch`` in synch_see mode).  The
  distance is to the ball where the striker or the goalie first reaches it
  (:func:`_reach_cycle`, a straight run at full speed, for librcsc's
  intercept table), the striker's kick of this cycle included.
* **The neck** (librcsc ``Neck_TurnToBallOrScan`` with its default count
  threshold 0, which HFO's ``Agent::actionImpl`` sets after every action):
  scan when the ball was seen this cycle or lies beyond the neck's reach
  (90 degrees + half the next view width + 2 off the next body direction);
  otherwise turn the face to the ball's next position.  The scan is
  ``Neck_ScanField``'s default: of the windows one view width (less 7.5
  degrees) wide within the neck's reach, face the one whose directions were
  seen least recently (a 72-sector grid of cycles since each direction was
  in view, librcsc ``dirCount``).  The neck is limited to +-90 degrees off
  the body.
* **Ball lost** (HFO ``Agent::doPreprocess``): when the ball has not been
  seen for more than 5 cycles the agent turns its body and neck to the
  ball's estimate (``Bhv_NeckBodyToBall``) instead of the learner's action,
  which is dropped that cycle (the last-action flag is then -1: inferred).
  Once the estimate is no longer valid it searches (librcsc
  ``Bhv_ScanField::findBall``): the wide view, the body and face turned to
  where the ball was last seen (the field's centre, (0, 0), before any
  sighting), or to the opposite direction in every other 3 cycles of the
  search; no turn in a cycle without a new see.
* **The world model**: the striker's own position and body are exact in a
  see cycle (localisation from the flags, a few cm in agent2d) and moved by
  the sensed velocity in between; its velocity comes from ``sense_body``
  (speed to 0.01, direction to a degree) every cycle.  An object not seen
  rolls on: the ball with ``ball_decay`` (plus the striker's own kick,
  which the client knows) while its velocity is valid, the goalie by its
  velocity without decay (librcsc ``BallObject::update``,
  ``PlayerObject::update``).  librcsc's counts of cycles since an estimate
  was seen decide validity: the ball's position for the view and neck while
  < 10, its relative position for HFO's ball feature flag while < 5, its
  velocity while < 10; a player's position while < 30, its velocity while
  < 5.  HFO writes an invalid object's features as 0 with its flag -1.  The goalie, when seen, is always
  identified (HFO's extractor needs its uniform number; a lone opponent is
  matched to it in librcsc).

Left out: the goalie's own world model (it plays on the full state), the
noise of the striker's localisation, turn noise in the predicted body
between sees, librcsc's velocity from two successive seen positions, and
``Neck_ScanField``'s special cases (the wide view near the pitch's edge,
``Neck_ScanPlayers``).  The facts above were read in rcssserver
``player.cpp``, ``visualsenderplayer.cpp``;
librcsc ``view_mode.cpp``, ``neck_turn_to_ball_or_scan``,
``neck_scan_field.cpp``, ``ball_object``, ``player_object``; LARG/HFO
``agent.cpp``, ``view_tactical.cpp``, ``lowlevel_feature_extractor.cpp``.
"""

from __future__ import annotations

import math

from intertask._jit import kernel
from intertask.players.perception import _observe, quantize
from intertask.players.predict import hypot, uva_dir
from intertask.sim.rcss.geometry import DEG, normalize_angle

VIEW_NARROW, VIEW_NORMAL, VIEW_WIDE = 0, 1, 2
SEE_INTERVAL = (1, 2, 3)  # cycles between sees, synch_see mode, by view width
VIEW_WIDTH_FACTOR = (2.0 / 3.0, 4.0 / 3.0, 2.0)  # view width / visible_angle in synch_see mode
MAX_NECK_ANGLE = 90.0  # rcssserver maxneckang / -minneckang
# librcsc's validity thresholds (cycles since an estimate was seen; PlayerConfig defaults)
SELF_POS_VALID = 20  # the striker's own position
BALL_POS_VALID = 10  # posValid: the view and neck decisions
BALL_RPOS_VALID = 5  # rposValid: HFO's ball-position feature flag
BALL_VEL_VALID = 10
PLAYER_POS_VALID = 30
PLAYER_VEL_VALID = 5
BALL_LOST_COUNT = 5  # HFO doPreprocess: beyond this many unseen cycles, Bhv_NeckBodyToBall
BALL_LOOK_COUNT = 0  # Neck_TurnToBallOrScan's default count_thr: scan when the ball was seen this recently
DIR_SECTORS = 72  # librcsc's direction grid (DIR_CONF_DIVS), 5 degrees each
DIR_STEP = 360.0 / DIR_SECTORS
NEVER = 1000  # the count of an object not seen this episode (librcsc caps counts at 1000)


@kernel
def _half_width(p, width):
    """Half the view cone, degrees."""
    return 0.5 * p.visible_angle * VIEW_WIDTH_FACTOR[width]


@kernel
def _visible(p, S, b, face, half, x, y):
    """0: not seen; 1: in the view cone; 2: close (outside the cone, within visible_distance)."""
    dx = x - S.pos[b, 0, 0]
    dy = y - S.pos[b, 0, 1]
    d = hypot(dx, dy)
    if d == 0.0 or abs(normalize_angle(uva_dir(dx, dy) - face)) < half:
        return 1
    if d <= p.visible_distance:
        return 2
    return 0


@kernel
def reset_beliefs(p, S, b):
    """A new episode: nothing is known yet, the neck straight, the view narrow; then the first see."""
    S.neck[b] = 0.0
    S.view_width[b] = VIEW_NARROW
    for j in range(2):
        S.ball_count[b, j] = NEVER
        S.bel_ball_pos[b, j] = 0.0
        S.bel_ball_vel[b, j] = 0.0
    for i in range(S.pos.shape[1]):
        S.player_count[b, i, 0] = NEVER
        S.player_count[b, i, 1] = NEVER
        for j in range(2):
            S.bel_pos[b, i, j] = 0.0
            S.bel_vel[b, i, j] = 0.0
        S.bel_body[b, i] = 0.0
    for k in range(DIR_SECTORS):
        S.dir_count[b, k] = NEVER
    S.see_wait[b] = 0
    S.ball_lost_count[b] = 0
    S.ball_ever_seen[b] = False
    S.own_kick[b, 0] = 0.0
    S.own_kick[b, 1] = 0.0
    _sense_and_see(p, S, b, True)


@kernel
def perceive(p, S, b):
    """After a cycle: sense_body, and a see when the view width's interval has passed."""
    S.see_wait[b] += 1
    see = S.see_wait[b] >= SEE_INTERVAL[S.view_width[b]]
    if see:
        S.see_wait[b] = 0
    _sense_and_see(p, S, b, see)


@kernel
def _sense_and_see(p, S, b, see):
    # sense_body: the own velocity, |v| to 0.01 and its direction to a degree off the face
    vx = S.vel[b, 0, 0]
    vy = S.vel[b, 0, 1]
    face = S.body[b, 0] + S.neck[b]
    speed = quantize(hypot(vx, vy), 0.01)
    rel = float(round(normalize_angle(uva_dir(vx, vy) - face))) if speed > 0.0 else 0.0
    a = (face + rel) * DEG
    my_vx = speed * math.cos(a)
    my_vy = speed * math.sin(a)
    if see:  # localisation from the flags: the position to a few cm, taken as exact
        S.bel_pos[b, 0, 0] = S.pos[b, 0, 0]
        S.bel_pos[b, 0, 1] = S.pos[b, 0, 1]
        S.player_count[b, 0, 0] = 0
    else:  # moved by last cycle's velocity, which is this one's before the decay
        S.bel_pos[b, 0, 0] += my_vx / p.player_decay
        S.bel_pos[b, 0, 1] += my_vy / p.player_decay
        S.player_count[b, 0, 0] = min(S.player_count[b, 0, 0] + 1, NEVER)
    S.bel_vel[b, 0, 0] = my_vx
    S.bel_vel[b, 0, 1] = my_vy
    S.player_count[b, 0, 1] = 0
    S.bel_body[b, 0] = S.body[b, 0]
    half = _half_width(p, S.view_width[b])
    for k in range(DIR_SECTORS):
        S.dir_count[b, k] = min(S.dir_count[b, k] + 1, NEVER)
    if see:
        for k in range(DIR_SECTORS):
            if abs(normalize_angle((k + 0.5) * DIR_STEP - 180.0 - face)) < half:
                S.dir_count[b, k] = 0
    # the ball: first what the client knows of last cycle's own kick (BallObject::update), then the see
    if S.ball_count[b, 1] < BALL_VEL_VALID:
        kvx = S.bel_ball_vel[b, 0] + S.own_kick[b, 0]
        kvy = S.bel_ball_vel[b, 1] + S.own_kick[b, 1]
        sp = hypot(kvx, kvy)
        if sp > p.ball_speed_max:
            kvx *= p.ball_speed_max / sp
            kvy *= p.ball_speed_max / sp
        S.bel_ball_vel[b, 0] = kvx
        S.bel_ball_vel[b, 1] = kvy
    S.own_kick[b, 0] = 0.0
    S.own_kick[b, 1] = 0.0
    seen = _visible(p, S, b, face, half, S.ball_pos[b, 0], S.ball_pos[b, 1]) if see else 0
    if seen > 0:
        x, y, info, bvx, bvy = _observe(p, S, b, 0, S.ball_pos[b, 0], S.ball_pos[b, 1], S.ball_vel[b, 0], S.ball_vel[b, 1], face, my_vx, my_vy)
        S.bel_ball_pos[b, 0] = x
        S.bel_ball_pos[b, 1] = y
        S.ball_seen_pos[b, 0] = x
        S.ball_seen_pos[b, 1] = y
        S.ball_ever_seen[b] = True
        S.ball_count[b, 0] = 0
        S.ball_lost_count[b] = 0
        if info and seen == 1:
            S.bel_ball_vel[b, 0] = bvx
            S.bel_ball_vel[b, 1] = bvy
            S.ball_count[b, 1] = 0
        else:
            _roll_ball_velocity(p, S, b)
    else:
        if S.ball_count[b, 1] < BALL_VEL_VALID:
            for j in range(2):
                S.bel_ball_pos[b, j] += S.bel_ball_vel[b, j]
        _roll_ball_velocity(p, S, b)
        S.ball_count[b, 0] = min(S.ball_count[b, 0] + 1, NEVER)
        S.ball_lost_count[b] += 1
    # the goalie (the only other player)
    for i in range(1, S.pos.shape[1]):
        seen = _visible(p, S, b, face, half, S.pos[b, i, 0], S.pos[b, i, 1]) if see else 0
        if seen > 0:
            x, y, info, gvx, gvy = _observe(p, S, b, 0, S.pos[b, i, 0], S.pos[b, i, 1], S.vel[b, i, 0], S.vel[b, i, 1], face, my_vx, my_vy)
            S.bel_pos[b, i, 0] = x
            S.bel_pos[b, i, 1] = y
            S.player_count[b, i, 0] = 0
            if info and seen == 1:
                S.bel_vel[b, i, 0] = gvx
                S.bel_vel[b, i, 1] = gvy
                S.bel_body[b, i] = normalize_angle(face + float(round(normalize_angle(S.body[b, i] - face))))
                S.player_count[b, i, 1] = 0
            else:
                S.player_count[b, i, 1] = min(S.player_count[b, i, 1] + 1, NEVER)
        else:
            if S.player_count[b, i, 1] < PLAYER_VEL_VALID:
                for j in range(2):
                    S.bel_pos[b, i, j] += S.bel_vel[b, i, j]
            S.player_count[b, i, 0] = min(S.player_count[b, i, 0] + 1, NEVER)
            S.player_count[b, i, 1] = min(S.player_count[b, i, 1] + 1, NEVER)


@kernel
def _roll_ball_velocity(p, S, b):
    """librcsc: an estimate not renewed decays (a velocity no longer valid is taken as 0)."""
    valid = S.ball_count[b, 1] < BALL_VEL_VALID
    for j in range(2):
        S.bel_ball_vel[b, j] = S.bel_ball_vel[b, j] * p.ball_decay if valid else 0.0
    S.ball_count[b, 1] = min(S.ball_count[b, 1] + 1, NEVER)


@kernel
def ball_lost(S, b):
    """HFO's preprocess takes over (Bhv_NeckBodyToBall) when the ball was not seen for more than 5 cycles."""
    return S.ball_count[b, 0] > BALL_LOST_COUNT


@kernel
def _find_ball_face(S, b):
    """Bhv_ScanField::findBall's face direction: the last sighting (or the centre), reversed every other 3 cycles."""
    mx = S.bel_pos[b, 0, 0] + S.bel_vel[b, 0, 0]
    my = S.bel_pos[b, 0, 1] + S.bel_vel[b, 0, 1]
    if S.ball_ever_seen[b]:
        face = uva_dir(S.ball_seen_pos[b, 0] - mx, S.ball_seen_pos[b, 1] - my)
    else:
        face = uva_dir(-mx, -my)
    if (S.ball_lost_count[b] // 3) % 2 == 1:
        face += 180.0
    return normalize_angle(face)


@kernel
def body_to_ball(p, S, b):
    """The preprocess's turn moment (at most 180): to the ball's estimate, or findBall's direction once it is not valid."""
    if S.ball_count[b, 0] < BALL_POS_VALID:  # Bhv_NeckBodyToPoint: from the next own position to the ball's next
        target = uva_dir(S.bel_ball_pos[b, 0] + S.bel_ball_vel[b, 0] - S.bel_pos[b, 0, 0] - S.bel_vel[b, 0, 0],
                         S.bel_ball_pos[b, 1] + S.bel_ball_vel[b, 1] - S.bel_pos[b, 0, 1] - S.bel_vel[b, 0, 1])
    elif S.see_wait[b] > 0:
        return 0.0  # findBall: no see since the last decision
    else:
        target = _find_ball_face(S, b)
    a = normalize_angle(target - S.bel_body[b, 0])
    moment = a * (1.0 + p.inertia_moment * hypot(S.bel_vel[b, 0, 0], S.bel_vel[b, 0, 1]))
    return min(max(moment, -180.0), 180.0)


@kernel
def _reach_cycle(p, sx, sy, bx, by, bvx, bvy):
    """Cycles until the striker, running straight at full speed, reaches the ball rolling on (at most 50)."""
    kickable = p.kickable_margin + p.player_size + p.ball_size
    for n in range(50):
        if hypot(bx - sx, by - sy) - kickable <= n * p.player_speed_max:
            return n, bx, by
        bx += bvx
        by += bvy
        bvx *= p.ball_decay
        bvy *= p.ball_decay
    return 50, bx, by


@kernel
def _scan_face(S, b, body, half):
    """Neck_ScanField's default angle: the window within the neck's reach seen least recently (global degrees)."""
    w = max(2.0 * half - 1.5 * DIR_STEP, DIR_STEP)
    lo = body - MAX_NECK_ANGLE - half + 0.5 * w
    hi = body + MAX_NECK_ANGLE + half - 0.5 * w
    best = body
    best_sum = -1
    c = lo
    while c <= hi + 1e-9:
        total = 0
        for k in range(DIR_SECTORS):
            if abs(normalize_angle((k + 0.5) * DIR_STEP - 180.0 - c)) < 0.5 * w:
                total += S.dir_count[b, k]
        if total > best_sum:
            best_sum = total
            best = c
        c += DIR_STEP
    return best


@kernel
def look(p, S, b):
    """The view width and the neck for the next see, after the striker's command (its next body and position known).

    ``S.body`` already holds the body after this cycle's turn and ``S.acc`` the
    dash's and kick's accelerations, as the client's queued command knows them.
    """
    nsx = S.pos[b, 0, 0] + S.vel[b, 0, 0] + S.acc[b, 0, 0]
    nsy = S.pos[b, 0, 1] + S.vel[b, 0, 1] + S.acc[b, 0, 1]
    body = S.body[b, 0]
    S.own_kick[b, 0] = S.ball_acc[b, 0]  # this cycle's kick (the goalie's comes later): the world model adds it next cycle
    S.own_kick[b, 1] = S.ball_acc[b, 1]
    ball_valid = S.ball_count[b, 0] < BALL_POS_VALID
    # the ball next cycle as the client predicts it: its estimate rolled on, plus its own kick
    nbx = S.bel_ball_pos[b, 0] + S.bel_ball_vel[b, 0] + S.ball_acc[b, 0]
    nby = S.bel_ball_pos[b, 1] + S.bel_ball_vel[b, 1] + S.ball_acc[b, 1]
    # View_Tactical::doDefault for a field player
    width = VIEW_NARROW  # View_Synch in synch_see mode
    if not ball_valid:
        width = VIEW_WIDE
    else:
        # the ball where the first player reaches it (the striker or the goalie; librcsc's intercept table), own kick included
        bvx0 = S.bel_ball_vel[b, 0] + S.ball_acc[b, 0]
        bvy0 = S.bel_ball_vel[b, 1] + S.ball_acc[b, 1]
        n, rx, ry = _reach_cycle(p, S.bel_pos[b, 0, 0], S.bel_pos[b, 0, 1], S.bel_ball_pos[b, 0], S.bel_ball_pos[b, 1], bvx0, bvy0)
        for i in range(1, S.pos.shape[1]):
            if S.player_count[b, i, 0] < PLAYER_POS_VALID:
                m, gx, gy = _reach_cycle(p, S.bel_pos[b, i, 0], S.bel_pos[b, i, 1], S.bel_ball_pos[b, 0], S.bel_ball_pos[b, 1], bvx0, bvy0)
                if m < n:
                    n, rx, ry = m, gx, gy
        reach_dist = hypot(rx - nsx, ry - nsy)
        ball_angle = abs(normalize_angle(uva_dir(nbx - nsx, nby - nsy) - body))
        goalie_ball = 1000.0
        for i in range(1, S.pos.shape[1]):
            if S.player_count[b, i, 0] < PLAYER_POS_VALID:
                goalie_ball = min(goalie_ball, hypot(S.bel_pos[b, i, 0] - S.bel_ball_pos[b, 0], S.bel_pos[b, i, 1] - S.bel_ball_pos[b, 1]))
        ball_dist = hypot(S.bel_ball_pos[b, 0] - S.bel_pos[b, 0, 0], S.bel_ball_pos[b, 1] - S.bel_pos[b, 0, 1])
        if reach_dist > 40.0:
            width = VIEW_WIDE
        elif reach_dist > 20.0:
            width = VIEW_NORMAL
        elif reach_dist > 10.0 and ball_angle > 120.0:
            width = VIEW_WIDE
        elif goalie_ball > 5.0 and reach_dist > 10.0 and ball_dist > 10.0:
            width = VIEW_NORMAL
    S.view_width[b] = width
    half = _half_width(p, width)
    if not ball_valid:  # findBall: the face with the body (or the neck left as it was without a new see)
        if S.see_wait[b] == 0:
            S.neck[b] = min(max(normalize_angle(_find_ball_face(S, b) - body), -MAX_NECK_ANGLE), MAX_NECK_ANGLE)
        return
    # Neck_TurnToBallOrScan(count_thr 0)
    ball_dir = normalize_angle(uva_dir(nbx - nsx, nby - nsy) - body)
    if S.ball_count[b, 0] <= BALL_LOOK_COUNT or abs(ball_dir) > MAX_NECK_ANGLE + half + 2.0:
        neck = normalize_angle(_scan_face(S, b, body, half) - body)
    else:
        neck = ball_dir
    S.neck[b] = min(max(neck, -MAX_NECK_ANGLE), MAX_NECK_ANGLE)
