"""The turn-based PettingZoo view of Keepaway: the API test, parity with the native interface, SMDP rewards."""

import warnings

import numpy as np
import pytest

pytest.importorskip("pettingzoo")

from pettingzoo.test import api_test  # noqa: E402

from intertask.envs.keepaway.env import Keepaway  # noqa: E402
from intertask.envs.keepaway.pettingzoo_env import KeepawayAECEnv, env  # noqa: E402
from intertask.envs.keepaway.policies import hand_coded_action  # noqa: E402


@pytest.mark.parametrize("n,m", [(3, 2), (4, 3), (5, 4)])
def test_pettingzoo_api_test_passes(n, m):
    e = env(keepers=n, takers=m, field=20 + 5 * (n - 3))
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        api_test(e, num_cycles=300)
    assert [str(w.message) for w in caught] == []
    assert e.unwrapped.possible_agents == [f"keeper_{k}" for k in range(n)]


def _play(e, n_episodes, seed, policy):
    """Episodes of ``policy(obs, n, m) -> action`` through agent_iter: each one's duration and every agent's reward sum."""
    n, m = e.unwrapped.task.keepers, e.unwrapped.task.takers
    e.reset(seed=seed)
    durations, sums = [], []
    while len(durations) < n_episodes:
        total = {a: 0 for a in e.possible_agents}
        for agent in e.agent_iter():
            obs, reward, term, trunc, info = e.last()
            total[agent] += reward
            if term or trunc:
                assert info["ended"] in ("out", "taken", "limit") and trunc == (info["ended"] == "limit")
                duration = info["duration"]
                e.step(None)
            else:
                e.step(int(policy(obs, n, m)))
        durations.append(duration)
        sums.append(total)
        e.reset()  # the same world's next episode
    return durations, sums


@pytest.mark.parametrize("n,m", [(3, 2), (4, 3)])
def test_hand_coded_turns_match_the_native_hold_times(n, m):
    durations, sums = _play(env(keepers=n, takers=m), 10, 21, hand_coded_action)
    native, _ = Keepaway(n, m, policy="hand", seed=21).run_episodes(10)
    assert durations == native[0].tolist()
    for d, s in zip(durations, sums):
        assert set(s.values()) == {d}, "every keeper's rewards add up to the episode's duration"


def test_accumulated_reward_is_the_cycles_since_the_agents_own_decision():
    e = KeepawayAECEnv(3, 2)
    e.reset(seed=4)
    lead = e.infos[e.agent_selection]["lead_in"]
    last = {}
    first_step = True
    checked = 0
    for agent in e.agent_iter(2000):
        obs, reward, term, trunc, info = e.last()
        now = e.task.state.cycle[0]
        if agent in last:
            extra = lead if last[agent][1] else 0  # the episode's first transition also counts the lead-in
            assert reward == now - last[agent][0] + extra
            checked += 1
        if term or trunc:
            e.step(None)
            if not e.agents:
                break
            continue
        assert np.array_equal(obs, e.task.state.obs[0])
        last[agent] = (now, first_step)
        first_step = False
        e.step(int(hand_coded_action(obs, 3, 2)))
    assert checked > 20


def test_bad_actions_and_dead_steps():
    e = KeepawayAECEnv(3, 2)
    with pytest.raises(RuntimeError, match="reset"):
        e.step(0)
    e.reset(seed=0)
    with pytest.raises(ValueError, match=r"outside the action space Discrete\(3\)"):
        e.step(3)
    with pytest.raises(ValueError, match="must act"):
        e.step(None)
    with pytest.raises(TypeError, match="integer action"):
        e.step(0.5)
    for agent in e.agent_iter(5000):
        _, _, term, trunc, _ = e.last()
        if term or trunc:
            with pytest.raises(ValueError, match="only valid action is None"):
                e.step(0)
            e.step(None)
        else:
            e.step(0)
    assert e.agents == []


def test_reset_options_and_calls_after_close():
    from gymnasium.error import ClosedEnvironmentError

    e = KeepawayAECEnv(3, 2)
    with pytest.raises(TypeError, match="options as a dict"):
        e.reset(seed=0, options=[1])
    e.reset(seed=0, options={"options": 1})  # taken, as PettingZoo's api_test requires (the Gymnasium faces refuse it)
    e.close()
    with pytest.raises(ClosedEnvironmentError, match=r"step\(\) after close"):
        e.step(0)
    with pytest.raises(ClosedEnvironmentError, match=r"reset\(\) after close"):
        e.reset(seed=0)
