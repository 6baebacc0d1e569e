"""Dribble the ball in a given direction: seed 003 §4.6, in the MSL world (:mod:`intertask.sim.msl`).

The robot already holds the ball in its grabber; it must turn to a target
direction of movement and drive along it as fast as it can without losing
the ball.

Observation (5 values, the order of the thesis's hint pattern)
    ``(|e|, V_X', V_Y, V_A', BALLENGAGED)``: the absolute orientation error
    ``|e|`` in [0, pi] rad (``e`` the target direction less the heading), the
    robot's own velocity in its frame (y forward, x to its right, §4.6.2):
    ``V_X' = V_X sign(e)`` and ``V_Y`` in m/s, ``V_A' = omega sign(e)`` in
    rad/s (positive turns toward the target), and the filtered engaged flag:
    1 while the ball is held, 0 only once it has been out of the grabber for
    ``lost_after_cycles`` (5) cycles in a row (§4.6.2: one or two cycles out
    and back are not punished).  ``observation_noise`` adds Gaussian noise to
    the first four when asked.
Action (6, discrete)
    the thesis's velocity tuples ``(v_x, v_y, v_theta)`` in the robot frame
    (m/s, m/s, rad/s): (0, 2.5, 0), (0, 2, 2), (0, 1.5, 2.5), (1.5, 1.5, 2.5),
    (1, 1, 3), (-1, 1, 3).  The symmetry trick of §4.6.2 ("use its sign to
    modify actions"): the command sent is ``(v_x sign(e), v_y, v_theta
    sign(e))``, the action mirrored about the robot's forward axis, the same
    mirror that makes ``V_X'`` and ``V_A'`` of the state (``sign(0) = +1``).
    The world then applies its acceleration clip and wheel saturation.
Cost (lower is better)
    eq 4.3: 1 when ``s_{t+1}`` is the failure state (ball lost), otherwise
    ``0.01 tanh^2(|e_{t+1}| w)``, C = 0.01, delta = 0.1 rad.  As printed,
    ``w = atanh(sqrt(0.95)/delta)`` is undefined for delta = 0.1; we read it
    as ``w = atanh(sqrt(0.95)) / delta = 21.78`` (95 % of C at |e| = delta),
    :func:`~intertask.envs.msl.rotate.tanh2_cost`.  No success set and no
    speed term: speed pays only through gamma = 0.99 and the hint state's
    V_Y = 2.5.
Termination
    **terminal failure**, cost 1, when the ball has been out of the grabber
    for 5 cycles in a row (the world drops it when the grip it needs exceeds
    ``grip_accel``, :mod:`intertask.sim.msl.physics`); otherwise the episode
    ends by its time limit, 100 cycles (3.3 s), a time-limit end that
    learners bootstrap through.
Start
    after a loss (and at first) the world is reset: the robot at the field's
    centre, at rest, the ball held at its front, its heading uniform in
    (-pi, pi] relative to the target direction (the thesis puts the ball on
    a circle around the robot, uniformly, and lets the robot turn to it and
    grab it: it then faces the ball's random bearing, §4.6.3; that approach
    is not simulated).  After an episode that kept the ball for 100 cycles
    the next one starts at once **without reset**, the target direction
    flipped by 180 degrees (§4.6.3).

Fifteen episodes make one learning iteration (at most 1,500 tuples, 49.5 s
of robot time).  Every random number comes from ``np.random.default_rng(seed)``.
"""

from __future__ import annotations

import math

import numpy as np

from intertask.envs.msl.rotate import Episode, SkillTask, _wrap, tanh2_cost
from intertask.sim.msl.params import MSLParams
from intertask.sim.msl.physics import HEADING, OMEGA, VX, VY
from intertask.sim.msl.world import make_world

# §4.6.2: (v_x, v_y, v_theta), y forward; adapted by the thesis from Riedmiller et al. [10]
DRIBBLE_ACTIONS = np.array([
    [0.0, 2.5, 0.0],
    [0.0, 2.0, 2.0],
    [0.0, 1.5, 2.5],
    [1.5, 1.5, 2.5],
    [1.0, 1.0, 3.0],
    [-1.0, 1.0, 3.0],
])
MIRROR = np.array([1.0, 0.0, 1.0])  # the components of an action (and of the state's velocities) that sign(e) flips


class DribbleTask(SkillTask):
    """The dribble skill on one robot (see the module docstring)."""

    name = "dribble"
    variable_names = ("abs_error", "vx_mirrored", "vy", "omega_toward", "ball_engaged")
    action_values = DRIBBLE_ACTIONS  # one row per action (the network's three action inputs)
    action_names = ("forward 2.5", "forward 2.0 turn 2.0", "forward 1.5 turn 2.5", "diagonal 1.5 turn 2.5",
                    "diagonal 1.0 turn 3.0", "back-diagonal 1.0 turn 3.0")
    n_agents = 1
    max_cycles = 100  # §4.6.3
    episodes_per_iteration = 15  # §4.6.3
    gamma = 0.99  # §4.6.3
    hidden = (20, 20)  # §4.6.3: an 8-20-20-1 network
    hint_states = np.array([[0.0, 0.0, 2.5, 0.0, 1.0]])  # §4.6.3: <0, 0, 2.5, 0, 1>, target 0, 100 copies per action

    def __init__(self, params: MSLParams | None = None, seed: int = 0):
        self.params = params or MSLParams()
        self.rng = np.random.default_rng(seed)
        self.world = make_world(1, self.params)
        self.cycles = 0  # robot cycles simulated so far (interaction time)
        self.target = 0.0  # the target direction of movement (world angle, rad)
        self.error = 0.0  # signed orientation error to it (rad)
        self.out_cycles = 0  # cycles in a row the ball has been out of the grabber
        self.needs_reset = True  # the next episode starts from a reset (at first, and after a loss)
        self._command = np.zeros((1, 3))

    # ---- the scenario
    def reset(self, heading: float | None = None) -> None:
        """Robot at the centre at rest, the ball held; heading ``target + U(-pi, pi]`` unless given (relative to the target)."""
        w = self.world
        rel = self.rng.uniform(-math.pi, math.pi) if heading is None else float(heading)
        w.robot[0] = 0.0
        w.robot[0, HEADING] = _wrap(self.target + rel)
        h, d = w.robot[0, HEADING], self.params.hold_distance
        w.ball[0] = [d * math.cos(h), d * math.sin(h), 0.0, 0.0]
        w.engaged[0] = 1
        self.needs_reset = False

    def _observe(self) -> np.ndarray:
        robot = self.world.robot
        e = self.error
        sign = 1.0 if e >= 0.0 else -1.0
        lost = self.out_cycles >= self.params.lost_after_cycles
        obs = np.array([abs(e), robot[0, VX] * sign, robot[0, VY], robot[0, OMEGA] * sign, 0.0 if lost else 1.0])
        if self.params.observation_noise > 0.0:
            obs[:4] += self.rng.normal(0.0, self.params.observation_noise, 4)
        return obs

    def begin(self) -> np.ndarray:
        """Start an episode (a reset after a loss, else the chained start with the target flipped); s_0."""
        if self.needs_reset:
            self.reset()
        else:
            self.target = _wrap(self.target + math.pi)  # §4.6.3: the next episode at once, the target turned 180 degrees
        self.out_cycles = 0
        self.error = _wrap(self.target - self.world.robot[0, HEADING])
        return self._observe()

    def command(self, action: int) -> np.ndarray:
        """The robot-frame command an action index sends: the tuple mirrored by sign(e)."""
        sign = 1.0 if self.error >= 0.0 else -1.0
        return self.action_values[action] * np.where(MIRROR > 0, sign, 1.0)

    def advance(self, command):
        """One cycle under ``command = (v_x, v_y, omega)`` (robot frame): ``(s_{t+1}, cost, terminal)``."""
        self._command[0] = command
        self.world.step(self._command)
        self.cycles += 1
        self.out_cycles = 0 if self.world.engaged[0] else self.out_cycles + 1
        self.error = _wrap(self.target - self.world.robot[0, HEADING])
        lost = self.out_cycles >= self.params.lost_after_cycles
        if lost:
            self.needs_reset = True  # §4.6.3: the agent raises the reset signal
        return self._observe(), (1.0 if lost else float(tanh2_cost(self.error))), lost

    def outcome(self, terminal: bool) -> str:
        # a kept ball means the next episode chains on (needs_reset stays False; gather keeps §4.6.3's chaining)
        return "ball lost" if terminal else "time limit"


class DribbleHand:
    """Hand-coded dribble, a STAND-IN: the thesis does not describe its baseline (§4.6.4 only calls it "softer").

    Turn toward the target while moving forward slowly with the ball, and
    speed up as the heading comes round: ``omega = clip(p e, -2, 2)`` rad/s
    with p = 3 /s (the CAMBADA rotate PID's proportional gain, research note
    §1.2), and ``v_y = 0.5 + 1.7 max(0, 1 - |e| / 0.5)`` m/s, i.e. 0.5 m/s
    while more than 0.5 rad off and up to 2.2 m/s (CAMBADA's
    ``dribble_max_linear_vel``) when on target; no sideways motion.  Fixed
    before any dribble result was measured and not tuned after.  Its command
    is continuous, not one of the six actions.
    """

    p, max_turn = 3.0, 2.0  # 1/s, rad/s
    slow, fast, aligned = 0.5, 2.2, 0.5  # m/s, m/s, rad

    def __call__(self, state, e):
        omega = min(max(self.p * e, -self.max_turn), self.max_turn)
        vy = self.slow + (self.fast - self.slow) * max(0.0, 1.0 - abs(e) / self.aligned)
        return -1, np.array([0.0, vy, omega])


def run_hand(task: DribbleTask, n_episodes: int, chain: bool = True) -> list[Episode]:
    """``n_episodes`` of the stand-in; ``chain=False`` resets the world before each (a test trial)."""
    out = []
    hand = DribbleHand()
    for _ in range(n_episodes):
        if not chain:
            task.needs_reset = True
        out.append(task.episode(hand))
    return out
