"""The agent2d-like goalie (HFO's ``--defense-npcs 1``, defense unum 1), compiled.

Written from agent2d's goalie as the research notes describe it
(``shared/research/hfo_sjs_nfq.md`` §A.7: ``role_goalie.cpp``,
``bhv_goalie_basic_move.cpp``, ``bhv_goalie_chase_ball.cpp``), on the full
state and with the UvA client models of :mod:`intertask.players` (the
goalie is player 1, the right team: ``side`` -1, its own-frame 0 degrees
points at the field).  One behaviour per cycle, in agent2d's priority order:

1. **catch** when the ball is closer than the catchable area less 0.05 m
   (``catchable_area_l`` 1.2 x ``catchable_area_w`` 1.0: agent2d's
   ``catchableArea()`` = sqrt(1.2^2 + 0.5^2) = 1.30 m) and inside the penalty
   box shrunk by 1 m.  The server's ``catch_probability`` is 1, so a catch
   always holds the ball and HFO's referee ends the trial as captured; the
   5-cycle catch ban therefore never comes into play;
2. **clear** a kickable ball: a full-power kick away from the goal centre.
   HFO's referee ends the trial as soon as the ball is within the goalie's
   kickable distance, so only a hand-placed state reaches this branch;
3. **chase** in agent2d's ``is_ball_chase_situation`` (the ball next cycle
   within 8 m of the goal line and 3 m of the posts unless the striker is
   clearly faster; a shot on goal the goalie reaches first; an interception
   point inside the penalty box less 1 m that the striker reaches neither 2
   cycles sooner nor from 2 m closer) with UvA's ``intercept`` skill;
   the reach cycles come from UvA's ``predictNrCyclesToPoint``;
4. **hold** the line from the ball's position 5 cycles ahead to a base point
   7 m behind the goal centre, at 2.7 m in front of the goal line (agent2d's
   x = -49.8), or 1 m in front to cover the near post when the ball is within
   10 m of the goal line and wide of the posts (-51.5); y clamped to the goal
   half-width less 0.5 m.  Within 0.5-1 m of its point (8 % of the ball's
   distance) it turns to face the ball.

Left out: agent2d's tackle (the world has no tackle), its neck and view
control (the state is full), and its teammate checks (no teammates).
"""

from __future__ import annotations

import math

from intertask._jit import kernel
from intertask.envs.hfo.phases import GOAL_HALF_WIDTH, GOAL_LINE_X, HALF_WIDTH
from intertask.players.predict import CMD_DASH, CMD_KICK, CMD_NONE, CMD_TURN, ball_pred, cycles_to_point, hypot, kick_dist, uva_dir
from intertask.players.skills import intercept, move_to_pos, turn_body_to_ball
from intertask.sim.rcss.geometry import normalize_angle

GOALIE = 1  # the goalie's player index in an HFO world
STRIKER = 0
SIDE = -1.0  # the UvA skills' side of the right team

CATCH_CMD = 10  # a command kind beside the UvA CMD_* kinds: catch the ball
CATCHABLE_AREA = math.sqrt(1.2 * 1.2 + 0.5 * 0.5)  # agent2d's catchableArea() from catchable_area_l, _w
CATCH_MARGIN = 0.05
PENALTY_X = GOAL_LINE_X - 16.5
PENALTY_HALF_WIDTH = 20.16
BOX_SHRINK = 1.0  # the catch and the interception point stay 1 m inside the penalty box

BASE_POINT_X = GOAL_LINE_X + 7.0  # the ball-goal line's far end, behind the goal centre
HOLD_X = GOAL_LINE_X - 2.7  # agent2d's -49.8 in the right team's frame
NEAR_POST_X = GOAL_LINE_X - 1.0  # agent2d's -51.5: cover the near post
NEAR_POST_ZONE = 10.0  # ball within this many metres of the goal line and wide of the posts
HOLD_Y_MAX = GOAL_HALF_WIDTH - 0.5
BALL_LOOKAHEAD = 5  # cycles: the hold line starts at the ball's position this far ahead
FACE_BALL_WITHIN = 10.0  # degrees: close enough to facing the ball
HOLD_TURN_WITHIN = 15.0  # degrees: move_to_pos dashes if the hold point lies this close to the body line
HOLD_BACK_DIST = 3.0  # metres: a hold point this close behind is reached by a back dash
# metres: the goalie is at its hold point within 8 % of the ball's distance, kept in [0.5, 1.0]
# so that it still steps out from the goal line to its 2.7 m when the ball is far
HOLD_TOLERANCE_RATE, HOLD_TOLERANCE_MIN, HOLD_TOLERANCE_MAX = 0.08, 0.5, 1.0

REACH_HORIZON = 30  # cycles looked ahead for who reaches the ball (UvA's player_when_to_intercept)
NEVER = 100


@kernel
def reach_cycle(k, V, b, o, is_self):
    """The first cycle t <= 30 at which player ``o`` can be at the ball's position at t (NEVER if the ball leaves first).

    ``is_self`` selects UvA's exact self-simulation (the goalie's own run)
    over its closed-form model of another player.
    """
    kmax = kick_dist(k)
    px = V.pos[b, o, 0]
    py = V.pos[b, o, 1]
    for t in range(REACH_HORIZON + 1):
        bx, by, _, _ = ball_pred(k, V.ball_pos[b, 0], V.ball_pos[b, 1], V.ball_vel[b, 0], V.ball_vel[b, 1], t)
        if bx > GOAL_LINE_X or bx < 0.0 or abs(by) > HALF_WIDTH:
            return NEVER
        if hypot(bx - px, by - py) - kmax > t * k.player_speed_max:
            continue  # out of reach at the speed limit: no need to simulate the run
        n = cycles_to_point(k, px, py, V.vel[b, o, 0], V.vel[b, o, 1], V.body[b, o], bx, by, is_self, 0)
        if n <= t:
            return t
    return NEVER


@kernel
def _shot_on_goal(k, V, b):
    """The ball rolls towards the goal mouth (within 1 m of a post) and reaches the goal line."""
    bx = V.ball_pos[b, 0]
    by = V.ball_pos[b, 1]
    vx = V.ball_vel[b, 0]
    vy = V.ball_vel[b, 1]
    if vx <= 0.0:
        return False
    if bx + vx / (1.0 - k.ball_decay) < GOAL_LINE_X:
        return False
    y_at_line = by + vy * (GOAL_LINE_X - bx) / vx
    return abs(y_at_line) < GOAL_HALF_WIDTH + 1.0


@kernel
def chase_situation(k, V, b, self_min, opp_min):
    """agent2d's is_ball_chase_situation, as the research notes summarise it (no teammates here)."""
    bx = V.ball_pos[b, 0]
    by = V.ball_pos[b, 1]
    gx = V.pos[b, GOALIE, 0]
    gy = V.pos[b, GOALIE, 1]
    next_x = bx + V.ball_vel[b, 0]
    next_y = by + V.ball_vel[b, 1]
    if next_x > GOAL_LINE_X - 8.0 and abs(next_y) < GOAL_HALF_WIDTH + 3.0:
        if hypot(bx - gx, by - gy) < 3.0 and self_min <= 3:
            return True
        if self_min > opp_min + 3 and opp_min < 7:
            return False  # the striker is clearly faster: keep the goal
        return True
    if self_min >= NEVER:
        return False
    if _shot_on_goal(k, V, b) and self_min < opp_min:
        return True
    ix, iy, _, _ = ball_pred(k, bx, by, V.ball_vel[b, 0], V.ball_vel[b, 1], self_min)
    if ix > PENALTY_X + BOX_SHRINK and abs(iy) < PENALTY_HALF_WIDTH - BOX_SHRINK:
        striker_closer = hypot(ix - V.pos[b, STRIKER, 0], iy - V.pos[b, STRIKER, 1]) < hypot(ix - gx, iy - gy) - 2.0
        if opp_min > self_min - 2 and not striker_closer:
            return True
    return False


@kernel
def hold_point(k, V, b):
    """Where the goalie stands when it does not chase: on the line from the ball 5 cycles ahead to the base point."""
    bx, by, _, _ = ball_pred(k, V.ball_pos[b, 0], V.ball_pos[b, 1], V.ball_vel[b, 0], V.ball_vel[b, 1], BALL_LOOKAHEAD)
    bx = min(bx, GOAL_LINE_X)
    x = NEAR_POST_X if (bx > GOAL_LINE_X - NEAR_POST_ZONE and abs(by) > GOAL_HALF_WIDTH) else HOLD_X
    y = by * (BASE_POINT_X - x) / (BASE_POINT_X - bx)
    return x, min(max(y, -HOLD_Y_MAX), HOLD_Y_MAX)


@kernel
def goalie_command(p, k, V, b, now, mem):
    """The goalie's command this cycle: ``(kind, value1, value2)`` with kind CATCH_CMD or a UvA CMD_* kind.

    ``k`` is the UvA player model of ``p``; ``mem[b]`` the goalie's
    interception memory (UvA's function statics); ``now`` the world's cycle.
    A dash is sent as (power >= 0, direction): a backward one as direction 180,
    which every server with dash directions accepts.
    """
    bx = V.ball_pos[b, 0]
    by = V.ball_pos[b, 1]
    gx = V.pos[b, GOALIE, 0]
    gy = V.pos[b, GOALIE, 1]
    d_ball = hypot(bx - gx, by - gy)
    in_box = bx > PENALTY_X + BOX_SHRINK and abs(by) < PENALTY_HALF_WIDTH - BOX_SHRINK
    if d_ball < CATCHABLE_AREA - CATCH_MARGIN and in_box:
        return CATCH_CMD, 0.0, 0.0
    if d_ball <= kick_dist(k):
        away = uva_dir(bx - GOAL_LINE_X, by)  # from the goal centre through the ball
        return CMD_KICK, p.maxpower, normalize_angle(away - V.body[b, GOALIE])
    self_min = reach_cycle(k, V, b, GOALIE, True)
    opp_min = reach_cycle(k, V, b, STRIKER, False)
    if chase_situation(k, V, b, self_min, opp_min):
        kind, v1, _ = intercept(k, V, b, GOALIE, SIDE, STRIKER, STRIKER + 1, now, mem, b)
    else:
        tx, ty = hold_point(k, V, b)
        if hypot(tx - gx, ty - gy) < min(max(HOLD_TOLERANCE_MIN, HOLD_TOLERANCE_RATE * d_ball), HOLD_TOLERANCE_MAX):
            bnx, bny, _, _ = ball_pred(k, bx, by, V.ball_vel[b, 0], V.ball_vel[b, 1], 1)
            if abs(normalize_angle(uva_dir(bnx - gx, bny - gy) - V.body[b, GOALIE])) < FACE_BALL_WITHIN:
                return CMD_NONE, 0.0, 0.0
            kind, v1, _ = turn_body_to_ball(k, V, b, GOALIE)
        else:
            kind, v1, _ = move_to_pos(k, V, b, GOALIE, tx, ty, HOLD_TURN_WITHIN, HOLD_BACK_DIST)
    if kind == CMD_DASH:
        return (CMD_DASH, v1, 0.0) if v1 >= 0.0 else (CMD_DASH, -v1, 180.0)
    if kind == CMD_TURN:
        return CMD_TURN, v1, 0.0
    return CMD_NONE, 0.0, 0.0
