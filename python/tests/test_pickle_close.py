"""Pickling keeps the settings; close() twice is allowed; a closed environment refuses work."""

from __future__ import annotations

import pickle

import gymnasium as gym
import pytest

import qnav
from conftest import run


def test_a_pickled_env_is_the_same_environment(actions):
    env = gym.make("qnav/Office-v0", repr="color-grlpr", dynamics="noisy", max_basic_actions=90)
    copy = pickle.loads(pickle.dumps(env))
    assert copy.observation_space == env.observation_space
    assert run(copy, 6, actions[:100]) == run(env, 6, actions[:100])
    raw = pickle.loads(pickle.dumps(env.unwrapped))
    assert isinstance(raw, qnav.QnavEnv) and run(raw, 6, actions[:100]) == run(env, 6, actions[:100])


def test_a_pickled_vector_env_is_the_same_vector_env():
    vec = gym.make_vec("qnav/Office-v0", num_envs=2).unwrapped
    copy = pickle.loads(pickle.dumps(vec))
    assert copy.num_envs == 2 and copy.observation_space == vec.observation_space
    assert gym.utils.env_checker.data_equivalence(copy.reset(seed=3), vec.reset(seed=3), exact=True)


def test_close_twice_and_use_after_close():
    env = gym.make("qnav/Office-v0").unwrapped
    env.reset(seed=0)
    env.close()
    env.close()
    with pytest.raises(gym.error.ClosedEnvironmentError):
        env.step(0)
    with pytest.raises(gym.error.ClosedEnvironmentError):
        env.reset(seed=0)
    vec = qnav.QnavVectorEnv(num_envs=2)
    vec.close()
    vec.close()
    with pytest.raises(gym.error.ClosedEnvironmentError):
        vec.reset(seed=0)
