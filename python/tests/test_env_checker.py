"""Gymnasium's own env checker on every registered id and representation, warnings as errors."""

from __future__ import annotations

import warnings

import gymnasium as gym
import pytest
from gymnasium.utils.env_checker import check_env

import qnav

IDS = sorted(set(qnav.ENV_IDS.values()) | {"qnav/Nav-v0"})


@pytest.mark.parametrize("env_id", IDS)
@pytest.mark.parametrize("repr", qnav.REPRESENTATIONS)
def test_check_env_passes_without_warnings(env_id, repr):
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        env = gym.make(env_id, repr=repr)
        check_env(env.unwrapped)
        # Through gym.make's own wrappers (the passive checker) as well.
        env.reset(seed=0)
        env.step(env.action_space.sample())
        env.close()


@pytest.mark.parametrize(
    "obs", ["flat", "key", "lidar", "pose", "landmarks", ["lidar", "pose", "landmarks", "rlpr", "distances"]]
)
def test_check_env_passes_for_every_observation_form(obs):
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        check_env(gym.make("qnav/Office-v0", obs=obs).unwrapped)


@pytest.mark.parametrize("kwargs", [{"qualitative": False}, {"backend": "reference"}, {"backend": "full"},
                                    {"random_starts": True}, {"landmarks": False, "goal": False},
                                    {"dynamics": "noisy"}, {"robot": "widebot"}])
def test_check_env_passes_for_other_settings(kwargs):
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        check_env(gym.make("qnav/Office-v0", **kwargs).unwrapped)
