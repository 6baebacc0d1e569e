"""Rotate to face an absolute point: seed 003 §4.5, in the MSL world (:mod:`intertask.sim.msl`).

Observation (2 values, the order of the thesis's hint pattern)
    ``(omega_toward, |e|)``: the robot's angular velocity (rad/s), signed so
    that positive turns it **toward** the target and negative away
    (``omega * sign(e)``), and the absolute orientation error ``|e|`` in
    [0, pi] rad, ``e`` the target's bearing less the heading (seed 003
    §4.5.2).  Gaussian noise of ``observation_noise`` on both when asked.
Action (3, discrete)
    a target angular speed in {0, pi/2, pi} rad/s; the command sent is
    ``(0, 0, a * sign(e))`` (the sign symmetry of §4.5.2: an action means
    "turn toward the target at a"; ``sign(0) = +1``).
Cost (lower is better)
    eq 4.2 on the error after the cycle: ``C tanh^2(|e_{t+1}| w)`` with
    C = 0.01 and delta = 0.1 rad.  As printed, ``w = atanh(sqrt(0.95)/delta)``
    is undefined for delta = 0.1 (its argument is 9.75); we read it as
    ``w = atanh(sqrt(0.95)) / delta = 21.78``, the only reading that gives
    the stated "95 % of C at |e| = delta" (cost 0.0095 at 0.1 rad, 0.00635 at
    0.05 rad).
Termination
    none: "the behavior is supposed to run until explicitly stopped"
    (§4.5.2), so every episode ends by its time limit, 70 cycles (2.31 s), and
    its last tuple is a time-limit tuple (learners bootstrap through it).
Start
    each episode draws a new target on a circle around the robot, its
    bearing relative to the heading uniform in (-pi, pi] (§4.5.3); the robot
    itself is carried over from the previous episode (the thesis does not
    reset it between episodes; its first episode starts at rest).

Ten episodes make one learning iteration (700 tuples, 23.1 s of robot time;
the thesis's "33 seconds" is an arithmetic slip, research note §2.1).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from intertask.sim.msl.params import MSLParams
from intertask.sim.msl.physics import HEADING, OMEGA
from intertask.sim.msl.world import make_world

COST_C = 0.01  # eq 4.2: the largest cost of a cycle
COST_DELTA = 0.1  # eq 4.2: rad, the error at which the cost has reached 95 % of C
COST_W = math.atanh(math.sqrt(0.95)) / COST_DELTA  # 21.78: the reading of eq 4.2 stated in the docstring


def tanh2_cost(error, c: float = COST_C, delta: float = COST_DELTA):
    """Seed 003's cost form (eq 4.2-4.4): ``c tanh^2(|error| atanh(sqrt(0.95)) / delta)``."""
    return c * np.tanh(np.abs(error) * (math.atanh(math.sqrt(0.95)) / delta)) ** 2


@dataclass
class Episode:
    """One recorded episode: ``states (T+1, d)`` (s_0 .. s_T), ``actions (T,)``, ``costs (T,)`` (cost of s_{t+1})."""

    states: np.ndarray
    actions: np.ndarray
    costs: np.ndarray
    terminal: bool = False  # True when s_T is a terminal state (no bootstrap through it); rotate has none
    errors: np.ndarray | None = None  # signed orientation error e_0 .. e_T (rad), for plots (receive: the signed lateral offset)
    outcome: str = "time limit"  # how it ended: "time limit", or a skill's "ball lost" / "success" / "ball passed"

    def __len__(self) -> int:
        return int(self.actions.size)


class SkillTask:
    """What the three skills share: the sizes, the episode loop and the gathering protocol.

    A skill defines ``begin() -> s_0``, ``advance(command) -> (s_{t+1}, cost, terminal)``,
    ``command(action) -> command`` (its sign symmetry), ``error`` (the signed error its
    state mirrors by), ``max_cycles``, ``episodes_per_iteration`` and :meth:`outcome`.
    """

    variable_names: tuple = ()
    action_values: np.ndarray
    max_cycles: int
    episodes_per_iteration: int

    @property
    def state_dim(self) -> int:
        return len(self.variable_names)

    @property
    def n_actions(self) -> int:
        return len(self.action_values)

    def outcome(self, terminal: bool) -> str:
        """How an episode ended (rotate: always by its time limit)."""
        return "time limit"

    def episode(self, decide) -> Episode:
        """Run one episode; ``decide(state, error)`` returns ``(action index, command)`` each cycle."""
        T = self.max_cycles
        states, actions, costs, errors = np.empty((T + 1, self.state_dim)), np.empty(T, dtype=np.int64), np.empty(T), np.empty(T + 1)
        states[0] = self.begin()
        errors[0] = self.error
        terminal, n = False, T
        for t in range(T):
            actions[t], command = decide(states[t], self.error)
            states[t + 1], costs[t], terminal = self.advance(command)
            errors[t + 1] = self.error
            if terminal:
                n = t + 1
                break
        return Episode(states[: n + 1], actions[:n], costs[:n], terminal, errors[: n + 1], self.outcome(terminal))

    def gather(self, choose, n_episodes: int | None = None) -> list[Episode]:
        """Episodes driven by ``choose(state) -> action index`` (a learner's policy), by the skill's own protocol."""

        def decide(state, error):
            a = int(choose(state))
            return a, self.command(a)

        return [self.episode(decide) for _ in range(n_episodes or self.episodes_per_iteration)]


class RotateTask(SkillTask):
    """The rotate skill on one robot (see the module docstring)."""

    name = "rotate"
    variable_names = ("omega_toward", "abs_error")
    action_values = np.array([[0.0], [math.pi / 2], [math.pi]])  # rad/s, one row per action (the network's action input)
    action_names = ("stop", "turn pi/2", "turn pi")
    n_agents = 1
    max_cycles = 70  # §4.5.3
    episodes_per_iteration = 10  # §4.5.3
    gamma = 1.0  # §4.5.3
    hidden = (10, 10)  # §4.5.3: a 3-10-10-1 network
    hint_states = np.array([[0.0, 0.0]])  # §4.5.3: <omega 0, error 0>, target 0, 100 copies per action

    def __init__(self, params: MSLParams | None = None, seed: int = 0):
        self.params = params or MSLParams()
        self.rng = np.random.default_rng(seed)
        self.world = make_world(1, self.params)
        self.cycles = 0  # robot cycles simulated so far (interaction time)
        self.target, self.error = 0.0, 0.0  # the current target's world bearing and the signed error to it (rad)
        self._command = np.zeros((1, 3))

    def _observe(self, e: float, omega: float) -> np.ndarray:
        sign = 1.0 if e >= 0.0 else -1.0
        obs = np.array([omega * sign, abs(e)])
        if self.params.observation_noise > 0.0:
            obs = obs + self.rng.normal(0.0, self.params.observation_noise, 2)
        return obs

    def begin(self) -> np.ndarray:
        """Start an episode: draw a new target bearing; the state s_0."""
        robot = self.world.robot
        self.target = robot[0, HEADING] + self.rng.uniform(-math.pi, math.pi)  # a new target bearing (world angle)
        self.error = _wrap(self.target - robot[0, HEADING])
        return self._observe(self.error, robot[0, OMEGA])

    def advance(self, omega: float):
        """One cycle under the angular speed command ``omega``: ``(s_{t+1}, cost, terminal)`` (never terminal)."""
        robot = self.world.robot
        self._command[0, 2] = omega
        self.world.step(self._command)
        self.error = _wrap(self.target - robot[0, HEADING])
        self.cycles += 1
        return self._observe(self.error, robot[0, OMEGA]), float(tanh2_cost(self.error)), False

    def command(self, action: int) -> float:
        """The angular speed an action index sends, by the sign symmetry: ``a * sign(e)``."""
        return self.action_values[action, 0] * (1.0 if self.error >= 0.0 else -1.0)

def _wrap(a: float) -> float:
    return math.pi - (math.pi - a) % (2.0 * math.pi)


class RotatePID:
    """Hand-coded rotate, a STAND-IN for the thesis's unnamed baseline: CAMBADA's ``CRotate``.

    ``omega = p e + d (e - e_prev)`` with p = 3, i = 0, d = 15, the derivative
    taken per cycle (``src/agent/controllers/CRotate.cpp``,
    ``config/cambada.conf.xml:82``, ``src/util/PID.cpp`` in the public CAMBADA
    code; research note §1.2).  That this is the 2013 baseline of Figure 4.6
    is not certain.  Its command is continuous (limited only by the robot's
    acceleration clip and wheel saturation), not one of the three actions.
    """

    p, i, d = 3.0, 0.0, 15.0

    def __init__(self):
        self.e_prev = None

    def __call__(self, state, e):
        de = 0.0 if self.e_prev is None else _wrap(e - self.e_prev)
        self.e_prev = e
        return -1, self.p * e + self.d * de

    def reset(self):
        self.e_prev = None


def run_pid(task: RotateTask, n_episodes: int) -> list[Episode]:
    """``n_episodes`` of the PID stand-in (its derivative memory reset at each new target)."""
    out = []
    for _ in range(n_episodes):
        pid = RotatePID()
        out.append(task.episode(pid))
    return out
