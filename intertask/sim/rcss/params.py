"""Server parameters of the soccer world, with rcssserver's own names.

Three named sets are provided:

* :data:`SERVER_9` -- the 9.4.5-era values that the Keepaway papers ran on
  (rcssserver 9.x-11.x ``param.h``): ball speed max 2.7, player speed max 1.2,
  no kick noise, per-axis (box) movement noise, backward dashes allowed.
* :data:`SERVER_15` -- rcssserver 15.2.2, HFO's fork: 19's values but the
  v15 dash (backward power, 45-degree dash directions, back dash rate 0.6).
* :data:`SERVER_19` -- rcssserver 19.0 (``serverparam.cpp`` at HEAD): ball
  speed max 3.0, player speed max 1.05, kick noise 0.1, polar movement noise,
  no backward dash power (``min_dash_power`` 0, a dash direction instead).

The object is a frozen ``NamedTuple`` so that the same value is both the
user-facing record and the argument the compiled kernels read (numba passes a
namedtuple of scalars by value).  Derive variants with ``_replace``::

    from intertask.sim.rcss import SERVER_9
    windless = SERVER_9._replace(player_rand=0.0)

Facts and sources are in ``shared/research/keepaway.md`` section 3.
"""

from __future__ import annotations

import math
from typing import NamedTuple

# Movement / kick noise models.
NOISE_BOX = 0  # v9-v11: each axis uniform in [-r|v|, r|v|]
NOISE_POLAR = 1  # v12+: radius U[0, r|v|], angle U[-pi, pi]


class ServerParams(NamedTuple):
    """rcssserver parameters used by the physics (``server::<name>``).

    Distances are metres, speeds metres per cycle, angles degrees, one cycle
    is ``simulator_step`` milliseconds.
    """

    version: int = 9
    simulator_step: float = 100.0  # ms per cycle
    # ball
    ball_size: float = 0.085
    ball_decay: float = 0.94
    ball_rand: float = 0.05
    ball_speed_max: float = 2.7
    ball_accel_max: float = 2.7
    # player (the default heterogeneous type 0; keepaway never assigns others)
    player_size: float = 0.3
    player_decay: float = 0.4
    player_rand: float = 0.1
    player_speed_max: float = 1.2
    player_accel_max: float = 1.0
    player_weight: float = 60.0
    inertia_moment: float = 5.0
    kickable_margin: float = 0.7
    # command ranges and rates
    dash_power_rate: float = 0.006
    kick_power_rate: float = 0.027
    maxpower: float = 100.0
    minpower: float = -100.0
    min_dash_power: float = -100.0  # 0 since 17.0: no backward dash power
    max_dash_power: float = 100.0
    maxmoment: float = 180.0
    minmoment: float = -180.0
    kick_rand: float = 0.0
    # omni-directional dash (v14+); the v9 model dashes along the body only
    omni_dash: bool = False
    dash_angle_step: float = 90.0
    min_dash_angle: float = -180.0
    max_dash_angle: float = 180.0
    side_dash_rate: float = 0.4
    back_dash_rate: float = 0.5
    # stamina
    stamina_max: float = 4000.0
    stamina_inc_max: float = 45.0
    extra_stamina: float = 0.0
    stamina_capacity: float = -1.0  # < 0: no capacity limit (pre-13.0)
    recover_dec_thr: float = 0.3
    recover_dec: float = 0.002
    recover_min: float = 0.5
    effort_dec_thr: float = 0.3
    effort_dec: float = 0.005
    effort_min: float = 0.6
    effort_init: float = 1.0
    effort_inc_thr: float = 0.6
    effort_inc: float = 0.01
    # noise models
    noise_model: int = NOISE_BOX
    # vision
    visible_angle: float = 90.0
    visible_distance: float = 3.0
    quantize_step: float = 0.1
    quantize_step_l: float = 0.01
    # collisions: separate overlapping objects, then multiply their velocity by this
    collision_vel_factor: float = -0.1

    @property
    def kickable_area(self) -> float:
        """Distance from a player's centre within which it may kick: 1.085 m."""
        return self.kickable_margin + self.player_size + self.ball_size

    @property
    def cycles_per_second(self) -> float:
        return 1000.0 / self.simulator_step

    def describe(self) -> str:
        return (
            f"rcssserver {self.version} parameters: ball_speed_max {self.ball_speed_max}, "
            f"player_speed_max {self.player_speed_max}, kick_rand {self.kick_rand}, "
            f"{'polar' if self.noise_model == NOISE_POLAR else 'per-axis'} movement noise, "
            f"min_dash_power {self.min_dash_power}"
        )


SERVER_9 = ServerParams()
"""The 9.4.5-era parameter set the Keepaway papers used."""

SERVER_19 = ServerParams(
    version=19,
    ball_speed_max=3.0,
    player_speed_max=1.05,
    kick_rand=0.1,
    min_dash_power=0.0,
    omni_dash=True,
    dash_angle_step=1.0,
    back_dash_rate=0.7,
    stamina_max=8000.0,
    extra_stamina=50.0,
    stamina_capacity=130600.0,
    noise_model=NOISE_POLAR,
)
"""rcssserver 19.0 defaults (the modern set)."""

SERVER_15 = SERVER_19._replace(version=15, min_dash_power=-100.0, dash_angle_step=45.0, back_dash_rate=0.6)
"""rcssserver 15.2.2, the version HFO's fork (mhauskn/rcssserver) reports.

It differs from 19 where a striker's dash is concerned: backward dash power is
still allowed (``min_dash_power`` -100, 0 since 17.0), dash directions are
rounded to 45 degrees (1 degree since 16.0) and a backward dash keeps 0.6 of
its power (0.7 since 17.0); kick noise, speeds, stamina and its capacity are
19's (HFO notes A.4: dash angle step 45, side 0.4, back 0.6)."""

PARAMETER_SETS = {9: SERVER_9, 15: SERVER_15, 19: SERVER_19}


def server_params(version: int | str) -> ServerParams:
    """The named parameter set for ``--server {9,15,19}``."""
    try:
        return PARAMETER_SETS[int(version)]
    except (KeyError, ValueError):
        allowed = ", ".join(str(v) for v in PARAMETER_SETS)
        raise ValueError(f"unknown server parameter set {version!r}; choose one of: {allowed}") from None


def deg(rad: float) -> float:
    return rad * 180.0 / math.pi
