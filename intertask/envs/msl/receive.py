"""Receive a pass: seed 003 §4.7, in the MSL world (:mod:`intertask.sim.msl`).

A ball rolls toward the robot, a little off target; the robot must put
itself on the ball's path and take its speed off so that the grabber
engages it, moving as little as it can.  Only the linear motion is learned:
facing the ball is left to a PID (§4.7.2), here the CAMBADA rotate PID of
the rotate stand-in (p = 3, d = 15 per cycle; the thesis names no gains).

The frame (§4.7.2, Fig 4.12)
    origin at the ball, X along the ball's velocity, Y 90 degrees to its
    left; when the ball moves slower than ``slow_ball`` (0.3 m/s, printed
    "0.3m/s^2") X points from the ball to the robot instead.  It is rebuilt
    every cycle.
Observation (6 values, the order of the thesis's state vector)
    ``(BALLVEL, ROBOTPOS_X, |ROBOTPOS_Y|, ROBOTVEL_X, ROBOTVEL_Y', CYCLESENGAGED)``:
    the ball's velocity along X (m/s), the robot's position in the frame
    (m; X > 0 while the ball has yet to reach it), only the absolute value of
    its Y, its world velocity in the frame (m/s) with ``ROBOTVEL_Y' =
    ROBOTVEL_Y sign(Y)`` (negative: toward the ball's line Y = 0, the same
    mirror as the actions'), and the number of consecutive cycles the ball
    has been engaged, 0..5.  ``observation_noise`` adds Gaussian noise to the
    first five when asked.
Action (6, discrete)
    the thesis's target velocities ``(v_x, v_y)`` in the ball's frame (m/s):
    (0, 0), (0, -1), (1, 0), (1, -1), (0, -0.5), (1, -0.5); the symmetry
    trick: ``v_y`` is sent as ``v_y sign(Y)``, so negative v_y always moves
    toward the ball's line, and ``v_x = 1`` backs off along the ball's motion.
    The command to the holonomic robot is that world velocity in its own
    frame plus the facing PID's omega, whatever its heading.
Cost (lower is better)
    eq 4.4 on ``s_{t+1}``: 0 in S+ (engaged for 5 consecutive cycles); 1 in
    S- (ROBOTPOS_X < -0.5 m: the ball has passed the robot); otherwise
    ``0.01 + 0.01 tanh^2(|Y| w) + 0.01 tanh^2(ROBOTVEL_X w)``, at most 0.03
    per cycle.  As printed, ``w = atanh(sqrt(0.95)/0.1)`` is undefined; we read
    it as ``w = atanh(sqrt(0.95)) / delta = 21.78`` with delta = 0.1
    (:func:`~intertask.envs.msl.rotate.tanh2_cost`).
Termination
    **terminal success** in S+ (the ball engaged 5 cycles in a row); S- is not
    terminal ("the robot may still act to engage the ball", §4.7.2); an
    episode that never reaches S+ ends by its time limit, 100 cycles (3.3 s)
    -- a **failure**, "ball passed" when it ended in S- (the ball behind the
    robot), else "time limit".
Start
    the robot at rest at the field's centre, facing the ball; the ball at a
    distance uniform in [4, 6] m and a bearing uniform in (-pi, pi]; it is
    passed at ``pass_speed`` (2.5 m/s, fixed in :mod:`~intertask.sim.msl.params`
    with its reason) toward a point uniform in the disc of 1 m around the
    robot (an inaccurate pass, §4.7.3), and rolls ``receive_warmup_cycles``
    (5) cycles, the robot standing and facing it, before the episode starts
    (the thesis's "some control cycles", to settle the ball's velocity
    estimate).

Ten episodes make one learning iteration (at most 1,000 tuples).  Every
random number comes from ``np.random.default_rng(seed)``.
"""

from __future__ import annotations

import math

import numpy as np

from intertask.envs.msl.rotate import Episode, SkillTask, RotatePID, _wrap, tanh2_cost
from intertask.sim.msl.params import MSLParams
from intertask.sim.msl.physics import BVX, BVY, BX, BY, HEADING, VX, VY, X, Y
from intertask.sim.msl.world import make_world

RECEIVE_ACTIONS = np.array([[0.0, 0.0], [0.0, -1.0], [1.0, 0.0], [1.0, -1.0], [0.0, -0.5], [1.0, -0.5]])  # §4.7.2
SUCCESS_CYCLES = 5  # §4.7.2: S+ after 5 consecutive engaged cycles
PASSED_X = -0.5  # m, §4.7.2: S- when the robot's X in the ball's frame is below this
PASS_DISTANCE = (4.0, 6.0)  # m, §4.7.3
PASS_SPREAD = 1.0  # m, §4.7.3: the pass aims at most this far from the robot
WORK_COST = 0.01  # eq 4.4: the constant cost of a working cycle


class ReceiveTask(SkillTask):
    """The receive skill on one robot (see the module docstring)."""

    name = "receive"
    variable_names = ("ball_speed", "robot_x", "abs_robot_y", "robot_vx", "robot_vy_mirrored", "cycles_engaged")
    action_values = RECEIVE_ACTIONS  # one row per action (the network's two action inputs)
    action_names = ("stay", "to the line 1.0", "back off 1.0", "back off 1.0, to the line 1.0", "to the line 0.5",
                    "back off 1.0, to the line 0.5")
    n_agents = 1
    max_cycles = 100  # §4.7.3
    episodes_per_iteration = 10  # §4.7.3
    gamma = 1.0  # §4.7.3
    hidden = (20, 20)  # §4.7.3: an 8-20-20-1 network
    # §4.7.3 prints <0, 0, 0, 0, 5>, five values for six variables; the missing one is read as a zero velocity
    hint_states = np.array([[0.0, 0.0, 0.0, 0.0, 0.0, 5.0]])

    def __init__(self, params: MSLParams | None = None, seed: int = 0):
        self.params = params or MSLParams()
        self.rng = np.random.default_rng(seed)
        self.world = make_world(1, self.params)
        self.cycles = 0  # robot cycles simulated so far (episode cycles; the warm-up is not counted)
        self.engaged_cycles = 0
        self.axis = np.array([1.0, 0.0])  # X of the ball's frame in the world
        self.frame = np.zeros(4)  # the robot's x, y, v_x, v_y in that frame
        self.ball_speed_x = 0.0  # the ball's velocity along X (m/s)
        self.error = 0.0  # the robot's signed Y (its sign mirrors the actions)
        self.pid = RotatePID()
        self._command = np.zeros((1, 3))

    # ---- the frame and the state
    def _update_frame(self) -> None:
        robot, ball = self.world.robot[0], self.world.ball[0]
        speed = math.hypot(ball[BVX], ball[BVY])
        rel = np.array([robot[X] - ball[BX], robot[Y] - ball[BY]])
        if speed >= self.params.slow_ball:
            self.axis = np.array([ball[BVX], ball[BVY]]) / speed
        elif np.hypot(*rel) > 1e-9:  # slow: from the ball toward the robot (else keep the last axis)
            self.axis = rel / np.hypot(*rel)
        ux, uy = self.axis
        h = robot[HEADING]
        fx, fy = math.cos(h), math.sin(h)
        vwx, vwy = robot[VY] * fx + robot[VX] * fy, robot[VY] * fy - robot[VX] * fx  # the robot's world velocity
        self.frame[:] = (rel[0] * ux + rel[1] * uy, -rel[0] * uy + rel[1] * ux, vwx * ux + vwy * uy, -vwx * uy + vwy * ux)
        self.ball_speed_x = ball[BVX] * ux + ball[BVY] * uy
        self.error = self.frame[1]

    def _observe(self) -> np.ndarray:
        x, y, vx, vy = self.frame
        sign = 1.0 if y >= 0.0 else -1.0
        obs = np.array([self.ball_speed_x, x, abs(y), vx, vy * sign, float(self.engaged_cycles)])
        if self.params.observation_noise > 0.0:
            obs[:5] += self.rng.normal(0.0, self.params.observation_noise, 5)
        return obs

    def _face_ball(self) -> float:
        robot, ball = self.world.robot[0], self.world.ball[0]
        bearing = math.atan2(ball[BY] - robot[Y], ball[BX] - robot[X])
        return self.pid(None, _wrap(bearing - robot[HEADING]))[1]

    # ---- the scenario
    def begin(self) -> np.ndarray:
        """Reset robot and ball, pass the ball, let it roll the warm-up cycles; the state s_0."""
        w, p = self.world, self.params
        distance = self.rng.uniform(*PASS_DISTANCE)
        bearing = self.rng.uniform(-math.pi, math.pi)
        r, a = PASS_SPREAD * math.sqrt(self.rng.random()), self.rng.uniform(-math.pi, math.pi)  # uniform in the disc
        w.robot[0] = 0.0
        w.robot[0, HEADING] = bearing  # facing the ball (the facing PID's job)
        bx, by = distance * math.cos(bearing), distance * math.sin(bearing)
        dx, dy = r * math.cos(a) - bx, r * math.sin(a) - by
        n = math.hypot(dx, dy)
        w.ball[0] = [bx, by, p.pass_speed * dx / n, p.pass_speed * dy / n]
        w.engaged[0] = 0
        self.pid = RotatePID()
        self.engaged_cycles = 0
        self._command[0] = 0.0
        for _ in range(p.receive_warmup_cycles):
            self._command[0, 2] = self._face_ball()
            w.step(self._command)
        self._update_frame()
        return self._observe()

    def command(self, action: int) -> np.ndarray:
        """The ball-frame velocity an action index asks for, ``v_y`` mirrored by sign(Y)."""
        return self.action_values[action].copy()

    def advance(self, velocity):
        """One cycle toward the ball-frame velocity ``(v_x, v_y')`` (v_y' mirrored): ``(s_{t+1}, cost, terminal)``."""
        vx_rel, vy_rel = float(velocity[0]), float(velocity[1]) * (1.0 if self.error >= 0.0 else -1.0)
        ux, uy = self.axis
        wx, wy = vx_rel * ux - vy_rel * uy, vx_rel * uy + vy_rel * ux  # the world velocity asked for
        h = self.world.robot[0, HEADING]
        fx, fy = math.cos(h), math.sin(h)
        self._command[0] = (wx * fy - wy * fx, wx * fx + wy * fy, self._face_ball())  # robot frame: right, forward, omega
        self.world.step(self._command)
        self.cycles += 1
        self.engaged_cycles = min(self.engaged_cycles + 1, SUCCESS_CYCLES) if self.world.engaged[0] else 0
        self._update_frame()
        if self.engaged_cycles >= SUCCESS_CYCLES:
            return self._observe(), 0.0, True
        x, y, vx, _ = self.frame
        if x < PASSED_X:
            return self._observe(), 1.0, False
        return self._observe(), WORK_COST + float(tanh2_cost(y)) + float(tanh2_cost(vx)), False

    def outcome(self, terminal: bool) -> str:
        return "success" if terminal else ("ball passed" if self.frame[0] < PASSED_X else "time limit")


class ReceiveHand:
    """Hand-coded receive, a STAND-IN: the thesis does not describe its baseline (§4.7.4: it "moves backwards" more).

    In the ball's frame, from the (mirrored) state: move onto the ball's
    line at ``min(1.5, 3 |Y|)`` m/s, and, once the ball is within 0.8 m
    (``0 < X < 0.8``), back off along its motion at the ball's speed less
    0.35 m/s, so that it meets the grabber at about 0.35 m/s relative speed
    (the grabber takes at most 0.5); the whole velocity capped at 2.0 m/s
    (CAMBADA's configured linear cap, research note §1.2).  Fixed before any
    receive result was measured and not tuned after.  Its command is
    continuous, not one of the six actions.
    """

    lateral_gain, max_lateral = 3.0, 1.5  # 1/s, m/s
    back_off_within, closing_speed, max_speed = 0.8, 0.35, 2.0  # m, m/s, m/s

    def __call__(self, state, y):
        ball_speed, x, abs_y = state[0], state[1], state[2]
        vy = -min(self.max_lateral, self.lateral_gain * abs_y)
        vx = max(0.0, ball_speed - self.closing_speed) if 0.0 < x < self.back_off_within else 0.0
        n = math.hypot(vx, vy)
        if n > self.max_speed:
            vx, vy = vx * self.max_speed / n, vy * self.max_speed / n
        return -1, np.array([vx, vy])


def run_hand(task: ReceiveTask, n_episodes: int) -> list[Episode]:
    """``n_episodes`` of the stand-in."""
    hand = ReceiveHand()
    return [task.episode(hand) for _ in range(n_episodes)]
