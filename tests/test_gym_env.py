"""The Gymnasium view of Keepaway: registration, the API checker, parity with the native interface, errors."""

import subprocess
import sys
import warnings

import numpy as np
import pytest

gym = pytest.importorskip("gymnasium")

import intertask.envs  # noqa: E402,F401  (registers the ids)
from gymnasium.error import ResetNeeded  # noqa: E402
from gymnasium.utils.env_checker import check_env  # noqa: E402
from gymnasium.vector import AutoresetMode  # noqa: E402

from intertask.envs import GYMNASIUM_ID  # noqa: E402
from intertask.envs.keepaway.env import Keepaway  # noqa: E402
from intertask.envs.keepaway.gym_env import KeepawayEnv, KeepawayVectorEnv  # noqa: E402
from intertask.envs.keepaway.policies import hand_coded_action  # noqa: E402

SIZES = [(3, 2), (4, 3), (5, 4)]


def test_registration_on_import_is_cheap():
    code = (
        "import sys, intertask.envs, gymnasium; "
        "assert 'intertask/Keepaway-v0' in gymnasium.registry; "
        "spec = gymnasium.spec('intertask/Keepaway-v0'); "
        "assert spec.vector_entry_point.endswith('KeepawayVectorEnv'); "
        "assert not [m for m in sys.modules if m.startswith('intertask.envs.keepaway')], 'registration must not import the env'"
    )
    subprocess.run([sys.executable, "-c", code], check=True)


@pytest.mark.parametrize("n,m", SIZES)
def test_gymnasium_env_checker_passes(n, m):
    env = gym.make(GYMNASIUM_ID, keepers=n, takers=m, field=20 + 5 * (n - 3))
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        check_env(env.unwrapped)  # includes the rgb_array render check
    assert [str(w.message) for w in caught] == []
    assert env.observation_space.shape == (4 * n + 2 * m - 3,)
    assert env.action_space.n == n
    env.close()


def _hand_episodes(env, n_episodes, seed):
    """Play the hand-coded keepers through step(); durations, returns and info per episode."""
    n, m = env.unwrapped.keepers, env.unwrapped.takers
    obs, info = env.reset(seed=seed)
    durations, returns, ret = [], [], 0.0
    while len(durations) < n_episodes:
        obs, r, term, trunc, info = env.step(int(hand_coded_action(obs, n, m)))
        assert r == info["cycles"] >= 0 and info["elapsed_s"] == r / 10
        ret += r
        if term or trunc:
            assert info["keeper"] == -1 and info["ended"] in ("out", "taken", "limit") and trunc == (info["ended"] == "limit")
            durations.append(info["duration"])
            returns.append(ret)
            ret = 0.0
            obs, info = env.reset()
            assert info["lead_in"] == info["episode_cycles"] > 0
    return durations, returns


@pytest.mark.parametrize("n,m", SIZES)
def test_hand_coded_policy_through_step_matches_the_native_hold_times(n, m):
    field = 20 + 5 * (n - 3)
    env = gym.make(GYMNASIUM_ID, keepers=n, takers=m, field=field)
    durations, returns = _hand_episodes(env, 12, seed=11)
    native, _ = Keepaway(n, m, field=field, policy="hand", seed=11).run_episodes(12)
    assert durations == native[0].tolist()
    assert returns == durations, "the undiscounted return of an episode is its duration in cycles"


def test_rewards_and_info_describe_the_decisions():
    env = KeepawayEnv(3, 2)
    obs, info = env.reset(seed=3)
    assert info["keeper"] in (0, 1, 2) and info["smdp_reward"] == -1 and info["world_seed"] == 3
    task = env.unwrapped.task
    assert np.array_equal(obs, task.state.obs[0]) and obs is not task.state.obs[0]
    last_action_cycle = {}
    lead = info["lead_in"]
    assert lead == info["cycle"] == info["episode_cycles"] > 0
    for step in range(200):
        k, cycle = info["keeper"], int(task.state.cycle[0])
        obs, r, term, trunc, info = env.step(0)
        last_action_cycle[k] = cycle
        if term or trunc:
            break
        # cycles since the previous decision of any keeper; the first step also counts the lead-in
        assert r == info["cycle"] - cycle + (lead if step == 0 else 0)
        assert info["acted"] == k
        k2 = info["keeper"]
        # the native per-keeper SMDP reward counts from that keeper's own previous ball action
        if k2 in last_action_cycle:
            assert info["smdp_reward"] == info["cycle"] - last_action_cycle[k2]
        else:
            assert info["smdp_reward"] == -1


@pytest.mark.parametrize("observation", ["noisy", "full"])
def test_two_decisions_in_a_late_see_cycle(observation):
    """Asynchronous noisy runs: a keeper decides on its prediction, then again on the late see, in the same cycle."""
    env = KeepawayEnv(3, 2, observation=observation)
    obs, info = env.reset(seed=6)
    pre, same_cycle = 0, 0
    for _ in range(3000):
        was_pre, k, cycle = info["pre_see"], info["keeper"], info["cycle"]
        obs, r, term, trunc, info = env.step(int(hand_coded_action(obs, 3, 2)))
        if term or trunc:
            obs, info = env.reset()
            continue
        if was_pre:
            pre += 1
            same_cycle += r == 0 and info["keeper"] == k and info["cycle"] == cycle
    if observation == "full":
        assert pre == 0
    else:
        assert pre > 20 and same_cycle >= 0.8 * pre, (pre, same_cycle)


def test_seeding_is_reproducible_and_reset_continues_the_world():
    a, b = KeepawayEnv(3, 2), KeepawayEnv(3, 2)
    oa, _ = a.reset(seed=42)
    ob, _ = b.reset(seed=42)
    assert np.array_equal(oa, ob)
    oc, _ = b.reset(seed=43)
    assert not np.array_equal(oa, oc)
    # after an episode's end, reset() goes on with the same world: the task object is kept
    task = a.task
    term = trunc = False
    while not (term or trunc):
        _, _, term, trunc, info = a.step(0)
    a.reset()
    assert a.task is task and task.state.episodes[0] == 1
    # in the middle of an episode, reset() builds a fresh world from np_random
    a.step(0)
    _, info = a.reset()
    assert a.task is not task and isinstance(info["world_seed"], int)


def test_world_argument_and_vector_env_replay_the_native_batch():
    native, _ = Keepaway(3, 2, policy="hand", n_worlds=3, seed=5).run_episodes(4)
    single = KeepawayEnv(3, 2, world=2)
    d, _ = _hand_episodes(single, 4, seed=5)
    assert d == native[2].tolist()
    venv = gym.make_vec(GYMNASIUM_ID, num_envs=3)
    assert isinstance(venv, KeepawayVectorEnv) and venv.metadata["autoreset_mode"] == AutoresetMode.NEXT_STEP
    obs, info = venv.reset(seed=5)
    assert obs.shape == (3, 13) and info["keeper"].shape == (3,)
    durations = [[] for _ in range(3)]
    returns, ret = [[] for _ in range(3)], np.zeros(3)
    was_done = np.zeros(3, dtype=bool)
    for _ in range(5000):
        acts = np.array([hand_coded_action(o, 3, 2) for o in obs])
        obs, r, term, trunc, info = venv.step(acts)
        assert np.all(r[was_done] == 0), "NEXT_STEP: the step after an episode's end resets that world"
        ret += r
        done = term | trunc
        for i in np.flatnonzero(done):
            durations[i].append(int(info["duration"][i]))
            returns[i].append(ret[i])
            ret[i] = 0
        assert np.array_equal(info["_duration"], done) if "duration" in info else not done.any()
        was_done = done
        if min(len(x) for x in durations) >= 4:
            break
    for i in range(3):
        assert durations[i][:4] == native[i].tolist()
        assert returns[i][:4] == durations[i][:4]


def test_vector_env_same_step_autoreset():
    venv = KeepawayVectorEnv(2, autoreset_mode=AutoresetMode.SAME_STEP)
    native, _ = Keepaway(3, 2, policy="hand", n_worlds=2, seed=8).run_episodes(3)
    obs, _ = venv.reset(seed=8)
    durations, ret, returns = [[], []], np.zeros(2), [[], []]
    while min(len(d) for d in durations) < 3:
        obs, r, term, trunc, info = venv.step(np.array([hand_coded_action(o, 3, 2) for o in obs]))
        ret += r
        for i in np.flatnonzero(term | trunc):
            assert info["_final_obs"][i] and info["final_obs"][i].shape == (13,)
            assert info["final_info"]["duration"][i] == info["duration"][i]
            durations[i].append(int(info["duration"][i]))
            returns[i].append(ret[i])
            ret[i] = 0
            assert info["lead_in"][i] > 0 and info["keeper"][i] >= 0
    for i in range(2):
        assert durations[i][:3] == native[i].tolist() == returns[i][:3]


def test_bad_input_gives_clear_errors():
    env = KeepawayEnv(3, 2)
    with pytest.raises(ResetNeeded, match="reset"):
        env.step(0)
    env.reset(seed=0)
    for bad in (3, -1, 7):
        with pytest.raises(ValueError, match=r"outside the action space Discrete\(3\)"):
            env.step(bad)
    for bad in (1.0, "0", None, np.array([0, 1]), True):
        with pytest.raises(TypeError, match="integer action"):
            env.step(bad)
    env.step(np.int32(1))
    env.step(np.array(0))
    term = trunc = False
    while not (term or trunc):
        _, _, term, trunc, _ = env.step(0)
    with pytest.raises(ResetNeeded, match="episode has ended"):
        env.step(0)
    with pytest.raises(ValueError, match="seed"):
        env.reset(seed=-1)
    with pytest.raises(ValueError, match="at least 2 keepers"):
        KeepawayEnv(keepers=1)
    with pytest.raises(ValueError, match="render_mode"):
        KeepawayEnv(render_mode="human")
    venv = KeepawayVectorEnv(2)
    with pytest.raises(ResetNeeded):
        venv.step(np.zeros(2, dtype=np.int64))
    venv.reset(seed=0)
    with pytest.raises(ValueError, match="world 1 is outside"):
        venv.step(np.array([0, 5]))
    with pytest.raises(ValueError, match="2 integer actions"):
        venv.step(np.zeros(3, dtype=np.int64))
    with pytest.raises(ValueError, match="one integer seed"):
        venv.reset(seed=[1, 2])
    with pytest.raises(ValueError, match="max_episode_s"):
        gym.make_vec(GYMNASIUM_ID, num_envs=2, max_episode_steps=100)



BAD_ARGUMENTS = [  # (make arguments, what the error must say)
    ({"keepers": 3.5}, "keepers must be an integer"),
    ({"keepers": "3"}, "keepers must be an integer"),
    ({"keepers": True}, "keepers must be an integer"),
    ({"takers": 2.0}, "takers must be an integer"),
    ({"keepers": 1}, "at least 2 keepers"),
    ({"field": float("nan")}, "must be a finite number"),
    ({"field": float("inf")}, "must be a finite number"),
    ({"field": (20.0, float("-inf"))}, "field width must be a finite number"),
    ({"field": "25x"}, "must be a number of metres"),
    ({"field": True}, "must be a number of metres"),
    ({"field": 5.0}, "too small"),
    ({"observation": "full", "synch_mode": True}, "synch_mode is the see schedule of the noisy observation"),
    ({"synch_mode": "yes"}, "synch_mode must be True or False"),
    ({"max_episode_s": "long"}, "max_episode_s"),
]


@pytest.mark.parametrize("kwargs, message", BAD_ARGUMENTS, ids=[repr(k) for k, _ in BAD_ARGUMENTS])
def test_bad_arguments_name_the_problem(kwargs, message):
    from intertask.envs.keepaway.env import make_task_config

    for make in (lambda: gym.make(GYMNASIUM_ID, **kwargs), lambda: gym.make_vec(GYMNASIUM_ID, num_envs=2, **kwargs)):
        with pytest.raises(ValueError, match=message):
            make()
    args = {"keepers": 3, "takers": 2, **kwargs}
    with pytest.raises(ValueError, match=message):
        make_task_config(**args)


def _closed(env):
    env.close()
    return env


BAD_CALLS = [  # (name, the call on a fresh env, the error, what it must say)
    ("reset option", lambda env: env.reset(seed=0, options={"bogus": 1}), ValueError, "unknown option.*'bogus'"),
    ("reset options not a dict", lambda env: env.reset(options=[1]), TypeError, "options as a dict"),
    ("step after close", lambda env: (env.reset(seed=0), _closed(env).step(0)), gym.error.ClosedEnvironmentError, r"step\(\) after close"),
    ("reset after close", lambda env: _closed(env).reset(seed=0), gym.error.ClosedEnvironmentError, r"reset\(\) after close"),
]


@pytest.mark.parametrize("what, call, error, message", BAD_CALLS, ids=[c[0] for c in BAD_CALLS])
def test_bad_calls_are_refused(what, call, error, message):
    with pytest.raises(error, match=message):
        call(gym.make(GYMNASIUM_ID))
    venv = KeepawayVectorEnv(2)
    vcall = (lambda e: (e.reset(seed=0), _closed(e).step(np.zeros(2, dtype=np.int64)))) if what == "step after close" else call
    with pytest.raises(error, match=message):
        vcall(venv)


def test_options_none_or_empty_and_close_twice_are_fine():
    env = KeepawayEnv(3, 2)
    env.reset(seed=0, options=None)
    env.reset(seed=0, options={})
    env.close()
    env.close()

def test_render_rgb_array():
    env = gym.make(GYMNASIUM_ID, render_mode="rgb_array")
    obs, _ = env.reset(seed=1)
    first = env.render()
    assert first.dtype == np.uint8 and first.ndim == 3 and first.shape[2] == 3
    for _ in range(10):
        obs, *_ = env.step(int(hand_coded_action(obs, 3, 2)))
    later = env.render()
    assert later.shape == first.shape and not np.array_equal(first, later), "the players moved"
    env.close()
    with pytest.warns(UserWarning, match="render_mode"):
        assert KeepawayEnv().render() is None  # no render_mode: a warning, no frame


@pytest.mark.slow
def test_short_sb3_dqn_run_beats_the_random_policy():
    torch = pytest.importorskip("torch")
    pytest.importorskip("stable_baselines3")
    from stable_baselines3 import DQN
    from stable_baselines3.common.monitor import Monitor

    torch.set_num_threads(1)
    env = gym.wrappers.TransformReward(Monitor(gym.make(GYMNASIUM_ID, keepers=3, takers=2)), lambda r: 0.1 * r)  # seconds
    model = DQN("MlpPolicy", env, learning_rate=5e-4, buffer_size=50_000, learning_starts=2_000, batch_size=64, gamma=0.99,
                train_freq=4, target_update_interval=1_000, exploration_fraction=0.3, exploration_final_eps=0.02, seed=0, verbose=0)
    model.learn(total_timesteps=40_000)
    test = gym.make(GYMNASIUM_ID, keepers=3, takers=2)
    obs, _ = test.reset(seed=1000)
    learned = []
    ret = 0.0
    while len(learned) < 60:
        action, _ = model.predict(obs, deterministic=True)
        obs, r, term, trunc, _ = test.step(int(action))
        ret += r
        if term or trunc:
            learned.append(ret / 10)  # the test env is unscaled: cycles
            ret = 0.0
            obs, _ = test.reset()
    random_s = Keepaway(3, 2, policy="random", seed=1000).run_episodes(300)[0][0] / 10
    # seen: about 7.8 s greedy after 40k decisions (4 simulated hours), random 5.2 s (SEMs 0.4 and 0.1)
    assert np.mean(learned) > np.mean(random_s) + 0.5, (np.mean(learned), np.mean(random_s))
