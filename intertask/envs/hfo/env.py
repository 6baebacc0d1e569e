"""Half Field Offense, the native batched interface (one striker; no goalie, a stationary one or the agent2d-like one).

::

    task = HalfFieldOffense(phase=2, goalie="none", n_worlds=16, seed=0)
    obs = task.reset()                        # (16, 59) float32, every value in [-1, 1]
    obs, reward, status = task.step(kinds, params)   # kinds (16,) in 0..3, params (16, 6)
    task.reset(status != IN_GAME)             # start new episodes where one ended

Actions (:data:`ACTION_SET`): ``Dash(power, direction)``, ``Turn(direction)``,
``Tackle(direction)``, ``Kick(power, direction)`` with HFO's ranges
(``src/common.hpp`` and the manual): dash power [-100, 100] (a negative power
dashes backwards on server 15), kick power [0, 100], every direction
[-180, 180] degrees relative to the body.  ``params`` is the flat vector of
all six parameters in action order: ``[dash power, dash direction, turn
direction, tackle direction, kick power, kick direction]``; only the chosen
action's slice is read.  :meth:`step` clips the parameters to these ranges
(the server clips what it is sent); the Gymnasium face refuses values outside.

The reward is seed 004's sparse one (5 for a goal, nothing else) or, with
``reward="shaped"``, dqn-hfo's 3 x the decrease of the ball-goal distance
(normalised feature units) while the striker had the ball last, plus 5 per goal.
"""

from __future__ import annotations

import numpy as np

from intertask.envs.hfo import core
from intertask.envs.hfo.phases import start_region
from intertask.envs.spaces import ActionSet, Parameter
from intertask.sim.rcss.params import ServerParams, server_params

ACTION_SET = ActionSet(
    ("Dash", "Turn", "Tackle", "Kick"),
    {
        "Dash": (Parameter("power", -100.0, 100.0), Parameter("direction", -180.0, 180.0)),
        "Turn": (Parameter("direction", -180.0, 180.0),),
        "Tackle": (Parameter("direction", -180.0, 180.0),),
        "Kick": (Parameter("power", 0.0, 100.0), Parameter("direction", -180.0, 180.0)),
    },
)
PARAM_LOW, PARAM_HIGH = (b.astype(np.float64) for b in ACTION_SET.bounds)
REWARDS = ("sparse", "shaped")
OBSERVATIONS = ("full", "partial")  # HFO --fullstate, or the striker's world model (seed 004 Phase 6; .perception)
DEFAULT_SERVER = 15  # HFO's fork of rcssserver reports 15.2.2


class HalfFieldOffense:
    """A batch of ``n_worlds`` independent HFO fields of one phase (see the module docstring)."""

    action_set = ACTION_SET

    def __init__(
        self, phase: int = 1, goalie: str = "none", n_worlds: int = 1, seed: int = 0, server: int | ServerParams = DEFAULT_SERVER,
        y_reading: str = "table", max_cycles: int = 500, untouched_time: int = 0, reward: str = "sparse",
        observation: str = "full", capacity: float | None = None,
    ):
        if goalie not in core.GOALIES:
            raise ValueError(f"unknown goalie {goalie!r}; choose one of: {', '.join(core.GOALIES)}")
        if reward not in REWARDS:
            raise ValueError(f"unknown reward {reward!r}; choose one of: {', '.join(REWARDS)}")
        if observation not in OBSERVATIONS:
            raise ValueError(f"unknown observation {observation!r}; choose one of: {', '.join(OBSERVATIONS)}")
        if capacity is not None:
            # 0 would be the stationary goalie, which is its own choice (it sends no command at all)
            if isinstance(capacity, bool) or not isinstance(capacity, (int, float, np.floating)) or not 0.0 < capacity <= 1.0:
                raise ValueError(f"capacity must be a number in (0, 1], got {capacity!r}")
            if goalie != "agent2d":
                raise ValueError(f"a goalie capacity needs goalie='agent2d', got goalie={goalie!r}")
        if isinstance(max_cycles, bool) or not isinstance(max_cycles, int) or max_cycles < 1:
            raise ValueError(f"max_cycles must be a positive integer, got {max_cycles!r}")
        if isinstance(untouched_time, bool) or not isinstance(untouched_time, int) or untouched_time < 0:
            raise ValueError(f"untouched_time must be a non-negative integer (0 = off), got {untouched_time!r}")
        if isinstance(n_worlds, bool) or not isinstance(n_worlds, (int, np.integer)) or n_worlds < 1:
            raise ValueError(f"n_worlds must be a positive integer, got {n_worlds!r}")
        self.params = server if isinstance(server, ServerParams) else server_params(server)
        self.phase = phase
        self.region = start_region(phase, y_reading)
        self.goalie = goalie
        self.options = {
            "phase": phase, "goalie": goalie, "server": self.params.version, "y_reading": y_reading, "max_cycles": max_cycles,
            "untouched_time": untouched_time, "reward": reward, "observation": observation, "capacity": capacity,  # as given: None unless set
        }
        self.cfg = core.HFOConfig(
            goalie=core.GOALIES[goalie], ball_x_lo=self.region.ball_x_lo, ball_x_hi=self.region.ball_x_hi,
            ball_y_lo=self.region.ball_y_lo, ball_y_hi=self.region.ball_y_hi, striker_dist=float(self.region.striker_dist),
            max_cycles=int(max_cycles), untouched_time=int(untouched_time), shaped=reward == "shaped", shaping_scale=3.0,
            goalie_capacity=1.0 if capacity is None else float(capacity), partial=observation == "partial",
        )
        self.n_worlds = int(n_worlds)
        self.seed = int(seed)
        self.state = core.new_state(self.params, self.cfg.goalie, self.n_worlds, self.seed)
        self.view = core.striker_view(self.state, self.cfg.partial)
        self._par = np.zeros((self.n_worlds, core.N_PARAMS))

    @property
    def n_features(self) -> int:
        return core.n_features(self.cfg.goalie)

    def feature_names(self) -> tuple[str, ...]:
        return feature_names(self.cfg.goalie != core.GOALIE_NONE)

    def reset(self, which=None) -> np.ndarray:
        """Start new episodes in every world (or where the boolean mask ``which`` is true); returns all features."""
        worlds = range(self.n_worlds) if which is None else np.flatnonzero(np.asarray(which, dtype=bool))
        for b in worlds:
            core.reset_world(self.params, self.cfg, self.state, int(b))
        return self.state.obs.astype(np.float32)

    def step(self, kinds, params):
        """One cycle in every world still in play: ``(features, reward, status)`` of all worlds."""
        kinds = np.asarray(kinds, dtype=np.int64).reshape(self.n_worlds)
        params = np.asarray(params, dtype=np.float64).reshape(self.n_worlds, core.N_PARAMS)
        if kinds.min() < 0 or kinds.max() > 3:
            raise ValueError(f"actions must lie in 0..3 (Dash, Turn, Tackle, Kick), got {kinds.min()}..{kinds.max()}")
        np.clip(params, PARAM_LOW, PARAM_HIGH, out=self._par)
        S = self.state
        for b in range(self.n_worlds):
            core.step_world(self.params, self.cfg, S, b, int(kinds[b]), self._par[b])
        return S.obs.astype(np.float32), S.reward.copy(), S.status.copy()

    def describe(self) -> str:
        o = self.options
        return (
            f"HFO phase {o['phase']}, goalie {o['goalie']}{f' at capacity {self.cfg.goalie_capacity:g}' if self.goalie == 'agent2d' else ''}, server {o['server']}, "
            f"{'full state' if o['observation'] == 'full' else 'partial observation'}, "
            f"{o['reward']} reward, y {o['y_reading']}, {o['max_cycles']} cycles"
        )


def feature_names(with_goalie: bool) -> tuple[str, ...]:
    """The names of HFO's low-level features in order (2017-18 layout)."""
    lm = ("goal_centre", "goal_post_top", "goal_post_bottom", "penalty_box_centre", "penalty_box_top", "penalty_box_bottom",
          "centre_field", "corner_top_left", "corner_top_right", "corner_bottom_right", "corner_bottom_left")
    names = ["self_pos_valid", "self_vel_valid", "self_vel_angle_sin", "self_vel_angle_cos", "self_speed",
             "self_body_sin", "self_body_cos", "stamina", "frozen", "colliding_ball", "colliding_player", "colliding_post", "kickable"]
    for n in lm:
        names += [f"{n}_sin", f"{n}_cos", f"{n}_proximity"]
    names += ["oob_left", "oob_right", "oob_top", "oob_bottom", "ball_pos_valid", "ball_sin", "ball_cos", "ball_proximity",
              "ball_vel_valid", "ball_speed", "ball_vel_sin", "ball_vel_cos"]
    if with_goalie:
        names += ["goalie_sin", "goalie_cos", "goalie_proximity", "goalie_body_sin", "goalie_body_cos", "goalie_speed",
                  "goalie_vel_sin", "goalie_vel_cos", "goalie_unum"]
    names.append("last_action_ok")
    return tuple(names)


def evaluate_builtin(striker: str, phase: int = 1, goalie: str = "none", episodes: int = 100, seed: int = 0, n_worlds: int = 1, **options) -> dict:
    """Outcomes of a built-in striker (``hand`` or ``random``) over ``episodes`` episodes (compiled loop)."""
    codes = {"hand": core.STRIKER_HAND, "random": core.STRIKER_RANDOM}
    if striker not in codes:
        raise ValueError(f"unknown built-in striker {striker!r}; choose one of: {', '.join(codes)}")
    if isinstance(episodes, bool) or not isinstance(episodes, int) or episodes < 1:
        raise ValueError(f"episodes must be a positive integer, got {episodes!r}")
    n_worlds = max(1, min(int(n_worlds), episodes))
    task = HalfFieldOffense(phase=phase, goalie=goalie, n_worlds=n_worlds, seed=seed, **options)
    per_world = -(-episodes // n_worlds)
    status = np.zeros(per_world * n_worlds, dtype=np.int64)
    cycles = np.zeros(per_world * n_worlds, dtype=np.int64)
    core.run_episodes(task.params, task.cfg, task.state, task.view, codes[striker], per_world, task._par, status, cycles)
    return summarize(status[:episodes], cycles[:episodes])


def summarize(status, cycles) -> dict:
    """``goal_rate``, the fractions ``captured``, ``out``, ``timeout``, and ``mean_cycles`` of finished episodes."""
    status = np.asarray(status)
    n = len(status)
    return {
        "episodes": int(n),
        "goal_rate": float(np.mean(status == core.GOAL)) if n else 0.0,
        "captured": float(np.mean(status == core.CAPTURED)) if n else 0.0,
        "out": float(np.mean(status == core.OUT_OF_BOUNDS)) if n else 0.0,
        "timeout": float(np.mean(status == core.OUT_OF_TIME)) if n else 0.0,
        "mean_cycles": float(np.mean(cycles)) if n else 0.0,
    }
