"""Qualitative actions against qnav's own NavEnv and against their definition."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest

import qnav
from qnav import _native


def test_episode_zero_matches_a_native_navenv_rollout(actions):
    # `rollout` drives qnav's NavEnv directly, started as `qnav train` starts episode 0.
    env = gym.make("qnav/Office-v0", dynamics="noisy")
    env.reset(seed=21)
    native = _native.rollout(env.unwrapped.settings, 21, 0, [int(a) for a in actions])
    for (outcome, reward, term, trunc, basic, pose), a in zip(native, actions):
        _, r, t, tr, info = env.step(int(a))
        assert (info["outcome"], r, t, tr, info["basic_actions"]) == (outcome, reward, term, trunc, basic)
        assert info["pose"].tobytes() == np.array(pose).tobytes()


def test_later_episodes_match_native_rollouts_on_the_analytic_backend(actions):
    # On `reference` a backend carries nothing across a reset, so episode k of a long-lived
    # environment is a fresh NavEnv's episode k.
    env = gym.make("qnav/Office-v0", backend="reference", max_basic_actions=120)
    env.reset(seed=4)
    settings = env.unwrapped.settings
    for episode in range(3):
        if episode:
            env.reset()
        native = _native.rollout(settings, 4, episode, [int(a) for a in actions])
        got = []
        for a in actions[: len(native)]:
            _, r, t, tr, info = env.step(int(a))
            got.append((info["outcome"], r, t, tr, info["basic_actions"], tuple(info["pose"])))
        assert got == [tuple(n) for n in native]


def view(obs):
    return (obs["landmarks"].tobytes(), obs["rlpr"].tobytes())


@pytest.mark.parametrize("dynamics", ["paper", "noisy"])
def test_a_qualitative_action_repeats_a_basic_action_until_the_observation_changes(dynamics, actions):
    # The same episode with qualitative=False, one basic action per step, repeated here until the
    # color-RLPR observation changes (or 50 repeats, or the end): the same poses, bit for bit.
    q = gym.make("qnav/Office-v0", dynamics=dynamics)
    b = gym.make("qnav/Office-v0", dynamics=dynamics, qualitative=False)
    q.reset(seed=8)
    obs_b, _ = b.reset(seed=8)
    for a in actions[:120]:
        before = view(obs_b)
        for taken in range(1, 51):
            obs_b, rb, tb, trb, info_b = b.step(int(a))
            if tb or trb or view(obs_b) != before:
                break
        _, rq, tq, trq, info_q = q.step(int(a))
        assert info_q["basic_actions"] == taken
        assert (rq, tq, trq, info_q["outcome"]) == (rb, tb, trb, info_b["outcome"])
        assert info_q["pose"].tobytes() == info_b["pose"].tobytes()
        if tq or trq:
            break


def test_non_qualitative_steps_take_one_basic_action():
    env = gym.make("qnav/Office-v0", qualitative=False)
    env.reset(seed=0)
    for _ in range(20):
        assert env.step(1)[4]["basic_actions"] == 1


def test_the_repeat_cap_applies(actions):
    env = gym.make("qnav/Office-v0", max_repeats=3)
    env.reset(seed=0)
    for a in actions[:60]:
        _, _, term, trunc, info = env.step(int(a))
        assert 1 <= info["basic_actions"] <= 3
        if term or trunc:
            env.reset()
    assert env.unwrapped.settings.max_repeats == 3
    assert qnav.ACTIONS == ["forward", "left", "right"]
