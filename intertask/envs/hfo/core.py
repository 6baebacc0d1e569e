"""Half Field Offense's compiled core: the state, the referee, the features and the built-in strikers.

The world is :mod:`intertask.sim.rcss` (its kick, dash with direction, turn,
movement noise, collisions, stamina); this module adds what HFO's patched
server (``HFORef`` in mhauskn/rcssserver ``referee.cpp``) and its client
(``lowlevel_feature_extractor.cpp``) add on top.  Player 0 is the striker
(offense unum 11); player 1, when there is one, is the goalie (defense unum 1).

One cycle of world ``b`` (:func:`step_world`):

1. the striker's command: ``Dash(power, direction)``, ``Turn(direction)``,
   ``Tackle(direction)`` (offense cannot tackle in HFO: nothing happens and the
   last-action flag is -1) or ``Kick(power, direction)`` (no effect unless the
   ball is kickable);
2. the goalie's command: the stationary goalie sends none; the agent2d-like
   goalie (:mod:`.goalie`) decides on the state at the cycle's start and, at
   capacity p < 1, acts only in the cycles an independent draw from the
   world's seeded generator (``uniform01 < p``) lets it: otherwise it sends no
   command (the ball still moves, collides and is captured as always).  At
   p = 1 no draw is made.  A catch holds the ball: the trial ends as captured;
3. every object moves, overlaps are resolved (the server's order);
4. the referee: a **goal** when the ball's path crossed the goal line between
   the posts; **out** when the ball left x in [0, 52.5], |y| <= 34 (players may
   leave); **captured** as soon as the ball lies within the goalie's kickable
   area (HFO needs no catch); **out of time** after ``max_cycles`` striker
   actions (500 in seed 004 §3.3) or, when ``untouched_time`` > 0, when no
   player could kick the ball for that many cycles (HFO's rule, off by
   default: the paper lists four ends);
5. stamina is updated; the features are written to ``S.obs[b]``.

The goal posts are not physical objects here (the world has no posts): a ball
that would bounce off a post passes or misses by its centre's crossing point.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
from numba import njit

from intertask._jit import kernel
from intertask.envs.hfo.goalie import CATCH_CMD, GOALIE, goalie_command
from intertask.envs.hfo.perception import (
    BALL_RPOS_VALID, BALL_VEL_VALID, PLAYER_POS_VALID, PLAYER_VEL_VALID, SELF_POS_VALID, ball_lost, body_to_ball, look, perceive, reset_beliefs,
)
from intertask.envs.hfo.phases import GOAL_HALF_WIDTH, GOAL_LINE_X, HALF_WIDTH
from intertask.players.predict import CMD_DASH, CMD_KICK, CMD_NONE, CMD_TURN, View, ball_pred, hypot, player_model
from intertask.players.skills import accelerate_ball_to_velocity, kick_to, move_to_pos
from intertask.rng import randint, uniform, uniform01, world_seeds
from intertask.sim.rcss.geometry import DEG, RAD, normalize_angle
from intertask.sim.rcss.physics import collisions, dash, kick, move_objects, turn, update_stamina

# HFO's status codes (hfo/hfo.py)
IN_GAME, GOAL, CAPTURED, OUT_OF_BOUNDS, OUT_OF_TIME = 0, 1, 2, 3, 4
STATUS_NAMES = ("in_game", "goal", "captured", "out", "timeout")

# the four low-level actions, in HFO's order (and the actor's score order)
DASH, TURN, TACKLE, KICK = 0, 1, 2, 3
# the flat parameter vector: [dash power, dash dir, turn dir, tackle dir, kick power, kick dir]
P_DASH_POWER, P_DASH_DIR, P_TURN_DIR, P_TACKLE_DIR, P_KICK_POWER, P_KICK_DIR = 0, 1, 2, 3, 4, 5
N_PARAMS = 6

GOALIE_NONE, GOALIE_STATIONARY, GOALIE_AGENT2D = 0, 1, 2
GOALIES = {"none": GOALIE_NONE, "stationary": GOALIE_STATIONARY, "agent2d": GOALIE_AGENT2D}

STRIKER_RANDOM, STRIKER_HAND = 0, 1

# the 2017-08..2018-09 feature layout (seed 004's era): proximity over 62.5 m, out-of-bounds over 52.5 / 68
MAX_HFO_DIST = math.sqrt(52.5 * 52.5 + 34.0 * 34.0)
SELF_SPEED_MAX = 0.46
PLAYER_SPEED_MAX = 0.75
BALL_SPEED_MAX = 5.0
STAMINA_NORM = 8000.0
N_BASIC_FEATURES = 58
GOALIE_UNUM = 1

# HFO resetField's ten offsets of offense players from the ball, in units of 10.5 m
_OFFENSE_OFFSETS = np.array([[-1, -1], [-1, 1], [1, 1], [1, -1], [0, 2], [0, -2], [-2, -2], [-2, 2], [2, 2], [2, -2]], dtype=np.float64)

# the landmarks of features 13-45, in order: goal centre, goal posts, penalty box centre/top/bottom,
# the left-middle of the half field, the four corners
_LANDMARKS = np.array(
    [
        [52.5, 0.0], [52.5, -GOAL_HALF_WIDTH], [52.5, GOAL_HALF_WIDTH],
        [52.5 - 16.5, 0.0], [36.0, -20.16], [36.0, 20.16], [0.0, 0.0],
        [0.0, -34.0], [52.5, -34.0], [52.5, 34.0], [0.0, 34.0],
    ]
)


def n_features(goalie: int) -> int:
    """58 basic features + 9 per other player + the last-action flag: 59 alone, 68 with a goalie."""
    return N_BASIC_FEATURES + (9 if goalie != GOALIE_NONE else 0) + 1


class HFOConfig(NamedTuple):
    """The scalars of one HFO task (compiled code reads them by value)."""

    goalie: int
    ball_x_lo: float
    ball_x_hi: float
    ball_y_lo: float
    ball_y_hi: float
    striker_dist: float  # < 0: HFO's default placement
    max_cycles: int
    untouched_time: int  # 0: off
    shaped: bool
    shaping_scale: float
    goalie_capacity: float  # the agent2d goalie acts in this fraction of the cycles, 0 < p <= 1
    partial: bool  # the striker's features come from its world model (:mod:`.perception`), not the truth


class HFOState(NamedTuple):
    """A batch of HFO worlds: the rcss :class:`~intertask.sim.rcss.world.World` fields, then the task's."""

    ball_pos: np.ndarray
    ball_vel: np.ndarray
    ball_acc: np.ndarray
    pos: np.ndarray
    vel: np.ndarray
    acc: np.ndarray
    body: np.ndarray
    stamina: np.ndarray
    effort: np.ndarray
    recovery: np.ndarray
    capacity: np.ndarray
    rng: np.ndarray
    cycle: np.ndarray
    # the task's
    status: np.ndarray  # (B,) int64: IN_GAME or how the episode ended
    ep_cycle: np.ndarray  # (B,) int64: striker actions this episode
    last_ok: np.ndarray  # (B,) bool: the last action could take effect (HFO's last-action flag)
    untouched: np.ndarray  # (B,) int64: cycles since a player could kick the ball
    touched: np.ndarray  # (B,) bool: the striker kicked the ball last (shaping credit)
    prev_goal_dist: np.ndarray  # (B,) ball-goal distance in normalised feature units, last cycle
    reward: np.ndarray  # (B,) the reward of the last step
    obs: np.ndarray  # (B, F) the features
    goalie_mem: np.ndarray  # (B, 3) the goalie's interception memory (UvA's statics: time, x, y)
    info_age: np.ndarray  # (B, P) int64 zeros: the full state's ages of last-seen information
    # the striker's world model in the partial observation (:mod:`.perception`; unused in full state)
    neck: np.ndarray  # (B,) the striker's neck angle off its body, degrees
    view_width: np.ndarray  # (B,) int64: narrow, normal, wide
    see_wait: np.ndarray  # (B,) int64: cycles since the last see
    dir_count: np.ndarray  # (B, 72) int64: cycles since each 5-degree direction was in view (librcsc dirCount)
    bel_ball_pos: np.ndarray  # (B, 2) the striker's estimate of the ball
    bel_ball_vel: np.ndarray
    ball_count: np.ndarray  # (B, 2) int64: cycles since the ball's position, velocity were seen
    ball_seen_pos: np.ndarray  # (B, 2) where the ball was last seen
    ball_lost_count: np.ndarray  # (B,) int64: cycles without a sighting this episode (findBall's search clock)
    ball_ever_seen: np.ndarray  # (B,) bool: the ball was seen this episode
    own_kick: np.ndarray  # (B, 2) the striker's kick of the last cycle (its acceleration), which its world model adds
    bel_pos: np.ndarray  # (B, P, 2) estimates of the players (row 0: the striker itself)
    bel_vel: np.ndarray
    bel_body: np.ndarray  # (B, P)
    player_count: np.ndarray  # (B, P, 2) int64: cycles since a player's position, velocity were seen


def new_state(p, goalie: int, n_worlds: int, seed: int) -> HFOState:
    B, P = n_worlds, 1 if goalie == GOALIE_NONE else 2
    return HFOState(
        ball_pos=np.zeros((B, 2)), ball_vel=np.zeros((B, 2)), ball_acc=np.zeros((B, 2)),
        pos=np.zeros((B, P, 2)), vel=np.zeros((B, P, 2)), acc=np.zeros((B, P, 2)), body=np.zeros((B, P)),
        stamina=np.full((B, P), p.stamina_max), effort=np.full((B, P), p.effort_init), recovery=np.ones((B, P)),
        capacity=np.full((B, P), p.stamina_capacity), rng=world_seeds(seed, B), cycle=np.zeros(B, dtype=np.int64),
        status=np.zeros(B, dtype=np.int64), ep_cycle=np.zeros(B, dtype=np.int64), last_ok=np.ones(B, dtype=np.bool_),
        untouched=np.zeros(B, dtype=np.int64), touched=np.zeros(B, dtype=np.bool_), prev_goal_dist=np.zeros(B),
        reward=np.zeros(B), obs=np.zeros((B, n_features(goalie))),
        goalie_mem=np.full((B, 3), -1000.0), info_age=np.zeros((B, P), dtype=np.int64),
        neck=np.zeros(B), view_width=np.zeros(B, dtype=np.int64), see_wait=np.zeros(B, dtype=np.int64), dir_count=np.zeros((B, 72), dtype=np.int64),
        bel_ball_pos=np.zeros((B, 2)), bel_ball_vel=np.zeros((B, 2)), ball_count=np.zeros((B, 2), dtype=np.int64), ball_seen_pos=np.zeros((B, 2)), ball_lost_count=np.zeros(B, dtype=np.int64), ball_ever_seen=np.zeros(B, dtype=np.bool_), own_kick=np.zeros((B, 2)),
        bel_pos=np.zeros((B, P, 2)), bel_vel=np.zeros((B, P, 2)), bel_body=np.zeros((B, P)),
        player_count=np.zeros((B, P, 2), dtype=np.int64),
    )


def full_state_view(S: HFOState) -> View:
    """The players' view in full-state mode: the truth, last seen now (ages 0)."""
    return View(S.ball_pos, S.ball_vel, S.pos, S.vel, S.body, S.pos, S.vel, S.body, S.info_age, S.info_age)


@njit(cache=True, inline="always")
def _state_view(S):
    """:func:`full_state_view` inside compiled code."""
    return View(S.ball_pos, S.ball_vel, S.pos, S.vel, S.body, S.pos, S.vel, S.body, S.info_age, S.info_age)


def belief_view(S: HFOState) -> View:
    """The striker's view in the partial observation: its world model's estimates (the goalie's rows are unused)."""
    return View(S.bel_ball_pos, S.bel_ball_vel, S.bel_pos, S.bel_vel, S.bel_body, S.bel_pos, S.bel_vel, S.bel_body, S.info_age, S.info_age)


def striker_view(S: HFOState, partial: bool) -> View:
    """What the built-in strikers decide on: the truth, or the world model in the partial observation."""
    return belief_view(S) if partial else full_state_view(S)


# --------------------------------------------------------------------------- features


@njit(cache=True, inline="always")
def _flag(x):
    return 1.0 if x else -1.0


@njit(cache=True, inline="always")
def _norm(v, lo, hi):
    """Linear map of [lo, hi] onto [-1, 1], clipped."""
    v = lo if v < lo else (hi if v > hi else v)
    return 2.0 * (v - lo) / (hi - lo) - 1.0


@njit(cache=True, inline="always")
def _proximity(d, dmax):
    """HFO's proximity: 1 - clip(d / dmax, 0, 1), rescaled from [0, 1] to [-1, 1] (1 = here, -1 = dmax away)."""
    r = d / dmax
    r = 0.0 if r < 0.0 else (1.0 if r > 1.0 else r)
    return 2.0 * (1.0 - r) - 1.0


@kernel
def _landmark(o, i, sx, sy, body, lx, ly):
    """(sin, cos) of the landmark's direction relative to the body, then its proximity."""
    dx = lx - sx
    dy = ly - sy
    ang = (math.atan2(dy, dx) * RAD if (dx != 0.0 or dy != 0.0) else 0.0) - body
    o[i] = math.sin(ang * DEG)
    o[i + 1] = math.cos(ang * DEG)
    o[i + 2] = _proximity(math.sqrt(dx * dx + dy * dy), MAX_HFO_DIST)


@kernel
def _angle(o, i, deg):
    o[i] = math.sin(deg * DEG)
    o[i + 1] = math.cos(deg * DEG)


@kernel
def write_features(p, cfg, S, b):
    """HFO's low-level features of the striker into ``S.obs[b]`` (every value in [-1, 1]).

    Full state: from the truth, every object valid.  Partial observation: from
    the striker's world model (:mod:`.perception`), with HFO's validity flags
    (an invalid object's values are 0).
    """
    if cfg.partial:
        _write_features(p, cfg, S, b, S.bel_ball_pos, S.bel_ball_vel, S.bel_pos, S.bel_vel, S.bel_body,
                        S.player_count[b, 0, 0] < SELF_POS_VALID, S.ball_count[b, 0] < BALL_RPOS_VALID,
                        S.ball_count[b, 1] < BALL_VEL_VALID)
    else:
        _write_features(p, cfg, S, b, S.ball_pos, S.ball_vel, S.pos, S.vel, S.body, True, True, True)


@kernel
def _write_features(p, cfg, S, b, ball_pos, ball_vel, pos, vel, body_of, self_valid, ball_valid, ball_vel_valid):
    o = S.obs[b]
    for j in range(o.shape[0]):
        o[j] = 0.0
    sx = pos[b, 0, 0]
    sy = pos[b, 0, 1]
    vx = vel[b, 0, 0]
    vy = vel[b, 0, 1]
    body = body_of[b, 0]
    speed = math.sqrt(vx * vx + vy * vy)
    vel_dir = math.atan2(vy, vx) * RAD if speed > 0.0 else 0.0
    bx = ball_pos[b, 0]
    by = ball_pos[b, 1]
    d_ball = math.sqrt((bx - sx) ** 2 + (by - sy) ** 2)
    o[0] = _flag(self_valid)
    o[1] = 1.0  # self velocity valid: sense_body every cycle
    _angle(o, 2, body - vel_dir)
    o[4] = _norm(speed, 0.0, SELF_SPEED_MAX)
    _angle(o, 5, body)
    o[7] = _norm(S.stamina[b, 0], 0.0, STAMINA_NORM)
    o[8] = -1.0  # frozen: nobody tackles the striker
    # colliding (sense_body reports it; the server leaves colliding objects just touching): the truth
    tx = S.pos[b, 0, 0]
    ty = S.pos[b, 0, 1]
    o[9] = _flag(math.sqrt((S.ball_pos[b, 0] - tx) ** 2 + (S.ball_pos[b, 1] - ty) ** 2) < p.ball_size + p.player_size + 0.01)
    near_player = False
    for i in range(1, S.pos.shape[1]):
        if math.sqrt((S.pos[b, i, 0] - tx) ** 2 + (S.pos[b, i, 1] - ty) ** 2) < 2.0 * p.player_size + 0.01:
            near_player = True
    o[10] = _flag(near_player)
    o[11] = -1.0  # colliding with a post: the world has no posts
    o[12] = _flag(ball_valid and d_ball <= p.kickable_margin + p.player_size + p.ball_size)
    for k in range(_LANDMARKS.shape[0]):  # HFO zeroes these only for an own position never localised (not modelled)
        _landmark(o, 13 + 3 * k, sx, sy, body, _LANDMARKS[k, 0], _LANDMARKS[k, 1])
    if self_valid:  # HFO: the out-of-bounds distances need a valid own position
        o[46] = _proximity(sx, GOAL_LINE_X)  # out-of-bounds left
        o[47] = _proximity(GOAL_LINE_X - sx, GOAL_LINE_X)  # right
        o[48] = _proximity(HALF_WIDTH + sy, 2.0 * HALF_WIDTH)  # top
        o[49] = _proximity(HALF_WIDTH - sy, 2.0 * HALF_WIDTH)  # bottom
    o[50] = _flag(ball_valid)
    if ball_valid:
        _landmark(o, 51, sx, sy, body, bx, by)
    o[54] = _flag(ball_vel_valid)
    if ball_vel_valid:
        bvx = ball_vel[b, 0]
        bvy = ball_vel[b, 1]
        bspeed = math.sqrt(bvx * bvx + bvy * bvy)
        o[55] = _norm(bspeed, 0.0, BALL_SPEED_MAX)
        _angle(o, 56, math.atan2(bvy, bvx) * RAD if bspeed > 0.0 else 0.0)
    i = N_BASIC_FEATURES
    if cfg.goalie != GOALIE_NONE:
        gx = pos[b, 1, 0]
        gy = pos[b, 1, 1]
        known = not cfg.partial or S.player_count[b, 1, 0] < PLAYER_POS_VALID
        if known and gx > 0.0:  # HFO lists only the players its world model knows, inside the half field
            gvx = vel[b, 1, 0]
            gvy = vel[b, 1, 1]
            gspeed = math.sqrt(gvx * gvx + gvy * gvy)
            _landmark(o, i, sx, sy, body, gx, gy)
            _angle(o, i + 3, body_of[b, 1])
            if not cfg.partial or S.player_count[b, 1, 1] < PLAYER_VEL_VALID:  # HFO: speed and direction only with a valid velocity
                o[i + 5] = _norm(gspeed, 0.0, PLAYER_SPEED_MAX)
                _angle(o, i + 6, math.atan2(gvy, gvx) * RAD if gspeed > 0.0 else 0.0)
            o[i + 8] = GOALIE_UNUM / 100.0
        else:
            o[i + 8] = -1.0
        i += 9
    o[i] = _flag(S.last_ok[b])


@njit(cache=True, inline="always")
def _goal_dist_units(bx, by):
    """The ball-goal distance in normalised feature units (1 - proximity, in [0, 2]), as dqn-hfo's shaping reads it."""
    d = math.sqrt((GOAL_LINE_X - bx) ** 2 + by * by)
    return 1.0 - _proximity(d, MAX_HFO_DIST)


# --------------------------------------------------------------------------- reset and step


@kernel
def reset_world(p, cfg, S, b):
    """HFORef::resetField for world ``b``: the phase's start region, the goalie at the goal's centre."""
    bx = uniform(S.rng, b, cfg.ball_x_lo, cfg.ball_x_hi) if cfg.ball_x_hi > cfg.ball_x_lo else cfg.ball_x_lo
    by = uniform(S.rng, b, cfg.ball_y_lo, cfg.ball_y_hi) if cfg.ball_y_hi > cfg.ball_y_lo else cfg.ball_y_lo
    S.ball_pos[b, 0] = bx
    S.ball_pos[b, 1] = by
    kickable = p.kickable_margin + p.player_size + p.ball_size
    if cfg.striker_dist == 0.0:  # --offense-on-ball
        sx = bx - 0.1
        sy = by
    elif cfg.striker_dist > 0.0:
        sx = bx - (kickable + cfg.striker_dist)
        sy = by
    else:
        k = randint(S.rng, b, _OFFENSE_OFFSETS.shape[0])
        sx = bx + 10.5 * (uniform(S.rng, b, 0.0, 1.0) + _OFFENSE_OFFSETS[k, 0])
        sy = by + 10.5 * (uniform(S.rng, b, 0.0, 1.0) + _OFFENSE_OFFSETS[k, 1])
        sx = min(max(sx, -0.1), GOAL_LINE_X)
        sy = min(max(sy, -27.2), 27.2)
    S.pos[b, 0, 0] = sx
    S.pos[b, 0, 1] = sy
    S.body[b, 0] = normalize_angle(uniform(S.rng, b, -180.0, 180.0))
    if cfg.goalie != GOALIE_NONE:
        S.pos[b, 1, 0] = GOAL_LINE_X
        S.pos[b, 1, 1] = 0.0
        S.body[b, 1] = 180.0  # facing the field
        S.goalie_mem[b, 0] = -1000.0  # no interception remembered from the last episode
    for i in range(S.pos.shape[1]):
        for a in range(2):
            S.vel[b, i, a] = 0.0
            S.acc[b, i, a] = 0.0
        S.stamina[b, i] = p.stamina_max
        S.effort[b, i] = p.effort_init
        S.recovery[b, i] = 1.0
        S.capacity[b, i] = p.stamina_capacity
    for a in range(2):
        S.ball_vel[b, a] = 0.0
        S.ball_acc[b, a] = 0.0
    S.status[b] = IN_GAME
    S.ep_cycle[b] = 0
    S.last_ok[b] = True
    S.untouched[b] = 0
    S.touched[b] = False
    S.prev_goal_dist[b] = _goal_dist_units(bx, by)
    S.reward[b] = 0.0
    if cfg.partial:
        reset_beliefs(p, S, b)
    write_features(p, cfg, S, b)


@kernel
def step_world(p, cfg, S, b, kind, par):
    """One cycle of world ``b`` with the striker's action ``kind`` and the flat parameters ``par`` (6,).

    Returns the status after the cycle; a world whose episode has ended is left as it is (reset it).
    """
    if S.status[b] != IN_GAME:
        return S.status[b]
    # the goalie decides on the cycle's start, as the striker does
    g_kind = CMD_NONE
    g1 = 0.0
    g2 = 0.0
    if cfg.goalie == GOALIE_AGENT2D and (cfg.goalie_capacity >= 1.0 or uniform01(S.rng, b) < cfg.goalie_capacity):
        g_kind, g1, g2 = goalie_command(p, player_model(p), _state_view(S), b, S.cycle[b], S.goalie_mem)
    ok = True
    if cfg.partial and ball_lost(S, b):
        # HFO's preprocess (Bhv_NeckBodyToBall) turns to the ball instead of the learner's action
        turn(p, S, b, 0, body_to_ball(p, S, b))
        ok = False
    elif kind == DASH:
        dash(p, S, b, 0, par[P_DASH_POWER], par[P_DASH_DIR])
    elif kind == TURN:
        turn(p, S, b, 0, par[P_TURN_DIR])
    elif kind == TACKLE:
        ok = False  # HFO: offense players cannot tackle
    else:
        ok = kick(p, S, b, 0, min(max(par[P_KICK_POWER], 0.0), p.maxpower), par[P_KICK_DIR])
        if ok:
            S.touched[b] = True
    S.last_ok[b] = ok
    if cfg.partial:
        look(p, S, b)  # the world-model layer's view width and neck, set with the command (seed 004 §3.2)
    caught = False
    if g_kind == CATCH_CMD:
        caught = True  # catch_probability 1: the goalie holds the ball, which moves no more
        for a in range(2):
            S.ball_vel[b, a] = 0.0
            S.ball_acc[b, a] = 0.0
    elif g_kind == CMD_DASH:
        dash(p, S, b, GOALIE, g1, g2)
    elif g_kind == CMD_TURN:
        turn(p, S, b, GOALIE, g1)
    elif g_kind == CMD_KICK:
        kick(p, S, b, GOALIE, g1, g2)
    bx0 = S.ball_pos[b, 0]
    by0 = S.ball_pos[b, 1]
    move_objects(p, S, b)
    collisions(p, S, b)
    status = _referee(p, cfg, S, b, bx0, by0, caught)
    reward = 5.0 if status == GOAL else 0.0
    if cfg.shaped:
        d = _goal_dist_units(S.ball_pos[b, 0], S.ball_pos[b, 1])
        if status == IN_GAME and S.touched[b]:  # dqn-hfo: credited while the striker has the ball; zero at the end
            reward += cfg.shaping_scale * (S.prev_goal_dist[b] - d)
        S.prev_goal_dist[b] = d
    for i in range(S.pos.shape[1]):
        update_stamina(p, S, b, i)
    S.reward[b] = reward
    S.status[b] = status
    S.cycle[b] += 1
    if cfg.partial:
        perceive(p, S, b)
    write_features(p, cfg, S, b)
    return status


@kernel
def _referee(p, cfg, S, b, bx0, by0, caught):
    """HFORef::analyse after the cycle's movement: goal, out of bounds, captured, out of time, in that order.

    A ball the goalie ``caught`` this cycle is held (HFO: captured as soon as the goalie is the holder).
    """
    S.ep_cycle[b] += 1
    if caught:
        return CAPTURED
    bx = S.ball_pos[b, 0]
    by = S.ball_pos[b, 1]
    kickable = p.kickable_margin + p.player_size + p.ball_size
    if bx > GOAL_LINE_X:
        t = (GOAL_LINE_X - bx0) / (bx - bx0) if bx != bx0 else 0.0
        y_cross = by0 + t * (by - by0)
        return GOAL if abs(y_cross) < GOAL_HALF_WIDTH else OUT_OF_BOUNDS
    if bx < 0.0 or abs(by) > HALF_WIDTH:
        return OUT_OF_BOUNDS
    anyone_kickable = False
    for i in range(S.pos.shape[1]):
        d = math.sqrt((S.pos[b, i, 0] - bx) ** 2 + (S.pos[b, i, 1] - by) ** 2)
        if d <= kickable:
            anyone_kickable = True
            if i == 1:
                return CAPTURED  # the goalie: at once, no catch needed
    if anyone_kickable:
        S.untouched[b] = 0
    else:
        S.untouched[b] += 1
    if cfg.untouched_time > 0 and S.untouched[b] > cfg.untouched_time:
        return OUT_OF_TIME
    if S.ep_cycle[b] >= cfg.max_cycles:
        return OUT_OF_TIME
    return IN_GAME


# --------------------------------------------------------------------------- the built-in strikers

SHOOT_RANGE = 20.0  # metres from the goal centre within which the hand-coded striker shoots
DRIBBLE_SPEED = 0.9  # ball speed of a dribble kick (m/cycle): the striker (1.05 max) catches up
POST_MARGIN = 1.0  # aim this far inside the post


@kernel
def random_action(S, b, par):
    """dqn-hfo's random actor output: scores U(-1, 1) with Tackle masked (so Dash, Turn, Kick uniform), params in HFO's ranges."""
    c = randint(S.rng, b, 3)
    kind = DASH if c == 0 else (TURN if c == 1 else KICK)
    par[P_DASH_POWER] = uniform(S.rng, b, -100.0, 100.0)
    par[P_DASH_DIR] = uniform(S.rng, b, -180.0, 180.0)
    par[P_TURN_DIR] = uniform(S.rng, b, -180.0, 180.0)
    par[P_TACKLE_DIR] = uniform(S.rng, b, -180.0, 180.0)
    par[P_KICK_POWER] = uniform(S.rng, b, 0.0, 100.0)
    par[P_KICK_DIR] = uniform(S.rng, b, -180.0, 180.0)
    return kind


@kernel
def hand_action(p, S, V, b, par):
    """The hand-coded striker: intercept the ball, dribble towards the goal, shoot at the far corner from the goalie.

    Built from the UvA skills of :mod:`intertask.players.skills` on the view ``V``: the full state, or the
    striker's world model in the partial observation (its neck and view are the world model's, as a learner's).
    """
    k = player_model(p)
    for j in range(N_PARAMS):
        par[j] = 0.0
    sx = V.pos[b, 0, 0]
    sy = V.pos[b, 0, 1]
    bx = V.ball_pos[b, 0]
    by = V.ball_pos[b, 1]
    n_players = S.pos.shape[1]
    kickable = p.kickable_margin + p.player_size + p.ball_size
    if hypot(bx - sx, by - sy) <= kickable:
        keeper_y = V.pos[b, 1, 1] if n_players > 1 else 0.0
        if keeper_y != 0.0:
            side = -1.0 if keeper_y > 0.0 else 1.0
        else:
            side = -1.0 if by > 0.0 else 1.0  # a goalie at the centre: across the goal mouth (the near post times out, see docs/hfo.md)
        ty = side * (GOAL_HALF_WIDTH - POST_MARGIN)
        if hypot(GOAL_LINE_X - bx, by) < SHOOT_RANGE:
            kind, v1, v2 = kick_to(k, V, b, 0, 1, n_players, GOAL_LINE_X + 2.0, ty, 2.5)
        else:  # dribble: a short kick along the line to the goal's centre
            a = math.atan2(-by, GOAL_LINE_X - bx)
            kind, v1, v2 = accelerate_ball_to_velocity(k, V, b, 0, DRIBBLE_SPEED * math.cos(a), DRIBBLE_SPEED * math.sin(a))
        if kind == CMD_KICK:
            par[P_KICK_POWER] = min(max(v1, 0.0), p.maxpower)
            par[P_KICK_DIR] = v2
            return KICK
        if kind == CMD_TURN:
            par[P_TURN_DIR] = v1
            return TURN
        par[P_DASH_POWER] = v1 if kind == CMD_DASH else 0.0
        return DASH
    # intercept: the first predicted ball position the striker can reach in time
    tx = bx
    ty = by
    for n in range(1, 40):
        qx, qy, _, _ = ball_pred(k, bx, by, V.ball_vel[b, 0], V.ball_vel[b, 1], n)
        if hypot(qx - sx, qy - sy) - 0.8 * kickable <= n * p.player_speed_max * 0.9:
            tx = qx
            ty = qy
            break
        tx = qx
        ty = qy
    kind, v1, _ = move_to_pos(k, V, b, 0, tx, ty, 7.0, 0.0)
    if kind == CMD_TURN:
        par[P_TURN_DIR] = v1
        return TURN
    par[P_DASH_POWER] = v1 if kind == CMD_DASH else 0.0
    return DASH


@kernel
def run_episodes(p, cfg, S, V, striker, per_world, par, out_status, out_cycles):
    """``per_world`` episodes in each world with a built-in striker; episode e of world b goes to row b * per_world + e."""
    for b in range(S.ball_pos.shape[0]):
        for e in range(per_world):
            reset_world(p, cfg, S, b)
            status = IN_GAME
            while status == IN_GAME:
                kind = hand_action(p, S, V, b, par[b]) if striker == STRIKER_HAND else random_action(S, b, par[b])
                status = step_world(p, cfg, S, b, kind, par[b])
            out_status[b * per_world + e] = status
            out_cycles[b * per_world + e] = S.ep_cycle[b]
