"""Observation spaces and the values in them."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest
from gymnasium import spaces

import qnav


def rollout_obs(env, steps=120, seed=0):
    obs, _ = env.reset(seed=seed)
    out = [obs]
    rng = np.random.default_rng(seed)
    for _ in range(steps):
        obs, _, term, trunc, _ = env.step(int(rng.integers(3)))
        out.append(obs)
        if term or trunc:
            out.append(env.reset()[0])
    return out


@pytest.mark.parametrize("repr", qnav.REPRESENTATIONS)
def test_every_observation_lies_in_its_space(repr):
    env = gym.make("qnav/Office-v0", repr=repr)
    for o in rollout_obs(env):
        assert o in env.observation_space


def test_spaces_fit_the_representations():
    sp = gym.make("qnav/Office-v0", repr="color-rlpr").observation_space
    assert isinstance(sp, spaces.Dict) and set(sp.keys()) == {"landmarks", "rlpr"}
    assert sp["landmarks"].shape == (7,) and sp["rlpr"].n == 11
    # office: landmarks 0..21, so colours none + 22 + one unused id gap + unknown = 24
    assert (sp["landmarks"].nvec == 24).all()
    assert gym.make("qnav/Office-v0", repr="coordinates").observation_space["pose"].shape == (3,)
    assert gym.make("qnav/Office-v0", repr="near-rlpr").observation_space["near_rlpr"].n == 5
    lidar = gym.make("qnav/Office-v0", obs="lidar").observation_space
    assert lidar.shape == (72,) and lidar.dtype == np.float32
    assert gym.make("qnav/Office-v0").action_space == spaces.Discrete(3)


def test_flat_key_and_dict_describe_the_same_observation():
    kw = dict(dynamics="noisy")
    d = rollout_obs(gym.make("qnav/Office-v0", obs="dict", **kw))
    f = rollout_obs(gym.make("qnav/Office-v0", obs="flat", **kw))
    k = rollout_obs(gym.make("qnav/Office-v0", obs="key", **kw))
    n = 24
    for od, of, ok in zip(d, f, k, strict=True):
        assert np.array_equal(of, np.concatenate([od["landmarks"], od["rlpr"].astype(np.int64)]))
        key = 0
        for c in od["landmarks"]:
            key = key * n + int(c)
        bits = sum(int(b) << i for i, b in enumerate(od["rlpr"]))
        assert ok == (key << 11) | bits


def test_near_bits_are_the_last_five_rlpr_bits_and_lidar_lies_in_range():
    env = gym.make("qnav/Office-v0", obs=["rlpr", "near_rlpr", "lidar", "distances"], repr="color-only")
    seen_bits = 0
    for o in rollout_obs(env):
        assert np.array_equal(o["near_rlpr"], o["rlpr"][6:])
        assert o["lidar"].min() > 0.0 and o["lidar"].max() <= 4.0
        seen_bits |= int(o["rlpr"].any())
    # color-only reads no lidar itself; the observation asked for it, so the scan was taken.
    assert seen_bits


def test_landmarks_off_reads_the_unknown_colour_everywhere():
    env = gym.make("qnav/Office-v0", landmarks=False)
    obs, _ = env.reset(seed=0)
    assert (obs["landmarks"] == 23).all()
