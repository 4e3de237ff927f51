"""The vector environment: Gymnasium's vector API and checks, next-step autoreset, and the same
batches as Gymnasium's SyncVectorEnv over single environments."""

from __future__ import annotations

import warnings

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_returned_data_not_reused, data_equivalence
from gymnasium.utils.passive_env_checker import data_shares_objects
from gymnasium.utils.performance import benchmark_vector_step
from gymnasium.vector import AutoresetMode

import qnav

KW = dict(max_basic_actions=60, dynamics="noisy")


def make_pair(n, **kw):
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # make_vec warns about missing or wrong autoreset metadata
        ours = gym.make_vec("qnav/Office-v0", num_envs=n, **kw)
    sync = gym.vector.SyncVectorEnv([lambda: gym.make("qnav/Office-v0", **kw) for _ in range(n)])
    return ours, sync


def test_make_vec_builds_the_rust_vector_env_with_next_step_autoreset():
    ours, _ = make_pair(3, **KW)
    assert isinstance(ours.unwrapped, qnav.QnavVectorEnv)
    assert ours.metadata["autoreset_mode"] is AutoresetMode.NEXT_STEP
    assert ours.single_action_space == gym.spaces.Discrete(3)
    assert ours.observation_space == gym.vector.utils.batch_space(ours.single_observation_space, 3)


@pytest.mark.parametrize("obs", ["dict", "key", "flat", ["lidar", "pose"]])
def test_batches_equal_sync_vector_env_step_for_step(obs):
    n = 4
    ours, sync = make_pair(n, obs=obs, **KW)
    ours.action_space.seed(3)
    o1, i1 = ours.reset(seed=10)
    o2, i2 = sync.reset(seed=10)
    assert data_equivalence(o1, o2, exact=True) and data_equivalence(i1, i2, exact=True)
    ends = 0
    for _ in range(150):
        a = ours.action_space.sample()
        r1, r2 = ours.step(a), sync.step(a)
        for x, y in zip(r1, r2):
            assert data_equivalence(x, y, exact=True)
        assert r1[0] in ours.observation_space
        ends += int(np.logical_or(r1[2], r1[3]).sum())
    assert ends > 5, "no autoreset was exercised"


def test_autoreset_resets_the_step_after_an_end_and_ignores_its_action():
    env = gym.make_vec("qnav/Office-v0", num_envs=2, max_basic_actions=20, goal=False)
    env.reset(seed=0)
    for _ in range(100):
        _, _, term, trunc, _ = env.step(np.array([1, 1]))
        if trunc[0]:
            break
    assert trunc[0] and not term[0]
    _, rew, term, trunc, info = env.step(np.array([0, 0]))
    assert rew[0] == 0.0 and not term[0] and not trunc[0]
    assert info["outcome"][0] == "running" and info["episode_basic_actions"][0] == 0
    assert info["episode_index"][0] == 1


def test_reset_mask_resets_only_the_selected_environments():
    env = gym.make_vec("qnav/Office-v0", num_envs=3, obs="pose")
    obs0, _ = env.reset(seed=1)
    moved, _, _, _, _ = env.step(np.array([0, 0, 0]))
    obs, info = env.reset(options={"reset_mask": np.array([True, False, False])})
    assert np.array_equal(obs[1:], moved[1:])
    assert list(info["_episode_index"]) == [True, False, False] and info["episode_index"][0] == 1


def test_gymnasium_vector_checks_pass():
    # Gymnasium's data-reuse check reads `terminated` as one bool: one environment.
    check_returned_data_not_reused(gym.make_vec("qnav/Office-v0", num_envs=1))
    env = gym.make_vec("qnav/Office-v0", num_envs=3)
    calls = [env.reset(seed=0)] + [env.step(env.action_space.sample()) for _ in range(3)]
    for i, a in enumerate(calls):
        for b in calls[i + 1 :]:
            assert not data_shares_objects(a[0], b[0]) and not data_shares_objects(a[-1], b[-1])
    assert benchmark_vector_step(env, target_duration=0.2, seed=0) > 0
    env.close()
    env.close()


def test_threads_do_not_change_the_batches():
    a = gym.make_vec("qnav/Office-v0", num_envs=5, num_threads=1, **KW)
    b = gym.make_vec("qnav/Office-v0", num_envs=5, num_threads=2, **KW)
    assert data_equivalence(a.reset(seed=2), b.reset(seed=2), exact=True)
    rng = np.random.default_rng(0)
    for _ in range(60):
        act = rng.integers(0, 3, size=5)
        assert data_equivalence(a.step(act), b.step(act), exact=True)


def test_bad_actions_raise_naming_them():
    env = gym.make_vec("qnav/Office-v0", num_envs=2)
    env.reset(seed=0)
    with pytest.raises(ValueError, match="actions: 3 actions for 2"):
        env.step(np.array([0, 1, 2]))
    with pytest.raises(ValueError, match="action: 7"):
        env.step(np.array([0, 7]))
    with pytest.raises(ValueError, match="num_envs"):
        qnav.QnavVectorEnv(num_envs=0)
