"""The constants of the Middle Size League robot world, each with its source.

Seed 003 (Serra 2013, the CAMBADA thesis) gives the control cycle and
nothing else about the robot or the ball; the rest comes from the public
CAMBADA code (``CAMBADA/cambada-pub`` at 0903ee6, read for
``../shared/research/seed_003_nfq_msl.md`` §1.2) or, where no source gives
a value, is fixed here once, with its reason, before any result was
measured.  Tags: ``[seed §x]`` the thesis, ``[SRC file]`` the CAMBADA code,
``[FIXED]`` our choice and why.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, fields


@dataclass(frozen=True)
class MSLParams:
    # ---- timing
    cycle_s: float = 0.033  # [seed §4.5.3] "a new control cycle is started every 0.033 seconds"
    substeps: int = 3  # [FIXED] 0.011 s integration steps, near the CAMBADA simulator's 0.01 s physics step [SRC config/sim.conf.yaml]
    # ---- the holonomic robot (three omniwheels at 120 degrees)
    robot_radius: float = 0.19  # m, wheel-to-centre distance in the setpoint formula [SRC holonome3sw/HolonomicMotion.h]
    wheel_angles: tuple = (math.pi, -math.pi / 3, math.pi / 3)  # rad, the wheels' drive directions [SRC HolonomicMotion.h]
    setpoint_gain: float = 416.65  # setpoint units per (m/s) of 2 v + r omega [SRC HolonomicMotion.h]
    setpoint_limit: float = 1800.0  # a wheel overflows above this; the command is then scaled down whole [SRC HolonomicMotion.h]
    linear_accel: float = 4.0  # m/s^2, V_HARD_ACELERATION, a clip on the change of the velocity vector [SRC HolonomicMotion.h]
    angular_accel: float = 0.421 / 0.020  # rad/s^2: the 0.421 rad/s slope per 20 ms MOTION_TICK [SRC HolonomicMotion.h, common.h]
    # ---- the ball
    ball_radius: float = 0.11  # m [SRC config/sim.conf.yaml]
    ball_damping: float = 0.002  # fraction of speed lost per 0.01 s ODE step, dampingFactor [SRC csim-0.1.0/worlds/CAMBADA.world]
    # ---- the grabber
    grab_distance: float = 0.35  # m, centre to centre, within which the grabber acts [SRC sim Grabber.cc]
    grab_angle: float = math.radians(25.0)  # rad, half-width of the grabber's cone [SRC config/worlds/cambada.model]
    grab_speed: float = 0.5  # m/s, largest ball speed relative to the robot that engages: maxVelEngageBall [SRC config/cambada.conf.xml:58]
    hold_distance: float = 0.30  # m, centre to centre, where a held ball rides [FIXED: robot radius + ball radius; the front cut-out's depth is not published]
    grip_accel: float = 25.0  # m/s^2, what the grabber can pull: its 1 N force on the 0.04 kg ball [SRC sim Grabber.cc, sim.conf.yaml]
    # ---- the robot's body
    body_restitution: float = 0.9  # a free ball meeting the body keeps this share of its approach speed: the ball's ODE contact `bounce` [SRC config/sim.conf.yaml; INF: that the simulator's ball-robot contacts use it]
    # ---- the skill scenarios (dribble, receive)
    lost_after_cycles: int = 5  # a dribbled ball counts as lost after this many cycles in a row out of the grabber [seed §4.6.2]
    slow_ball: float = 0.3  # m/s, below it receive's axis points from the ball to the robot [seed §4.7.2, printed "0.3m/s^2"]
    pass_speed: float = 2.5  # m/s, receive's pass [FIXED, the thesis gives none]: the fastest pass the action set can still take, see below
    receive_warmup_cycles: int = 5  # cycles the pass rolls before the episode starts [FIXED: the thesis's "some control cycles", §4.7.3]
    # ---- observation
    observation_noise: float = 0.0  # std of Gaussian noise on observed angles (rad) and speeds; 0: the thesis's noise-free mode [seed §4.3]

    def __post_init__(self):
        for f in fields(self):
            v = getattr(self, f.name)
            if f.name == "wheel_angles":
                if len(v) != 3:
                    raise ValueError(f"wheel_angles must give 3 angles, got {v!r}")
            elif f.name == "observation_noise":
                if not v >= 0:
                    raise ValueError(f"observation_noise must be >= 0, got {v!r}")
            elif f.name == "body_restitution":
                if not 0 <= v <= 1:
                    raise ValueError(f"body_restitution must be in [0, 1], got {v!r}")
            elif not v > 0:
                raise ValueError(f"{f.name} must be > 0, got {v!r}")

    @property
    def dt(self) -> float:
        """The integration step (s)."""
        return self.cycle_s / self.substeps

    @property
    def ball_decay(self) -> float:
        """Ball speed factor per integration step: (1 - damping) per 0.01 s, compounded."""
        return (1.0 - self.ball_damping) ** (self.dt / 0.01)


# Why pass_speed = 2.5 m/s.  A ball is engaged only when it moves at most grab_speed (0.5 m/s) relative
# to the robot, and receive's fastest action backs away along the ball's path at 1 m/s, so a ball can be
# received only if it arrives at no more than 1.5 m/s.  A free ball loses speed at the rate k = -ln(1 -
# ball_damping) / 0.01 s = 0.2002 /s, i.e. k m/s per metre rolled (dv/ds = -k), so a pass from the middle of
# the 4-6 m start range (5 m) arrives at 1.5 m/s when it leaves at 1.5 + 5 k = 2.50 m/s: the fastest pass
# from there the robot can receive, and one that needs the backing-off the thesis describes (§4.7.2).  Fixed
# before any receive result was measured, and the same in every episode.

DEFAULT = MSLParams()
