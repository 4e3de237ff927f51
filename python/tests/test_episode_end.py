"""terminated (goal, collision: the task ended) against truncated (the basic-action cap)."""

from __future__ import annotations

import gymnasium as gym
import pytest


def drive(env, action, limit=2000):
    for _ in range(limit):
        obs, r, term, trunc, info = env.step(action)
        if term or trunc:
            return r, term, trunc, info
    raise AssertionError("the episode never ended")


def test_wall_contact_terminates_with_minus_one():
    env = gym.make("qnav/Office-v0")
    env.reset(seed=0, options={"start": 0})
    r, term, trunc, info = drive(env, 0)
    assert (r, term, trunc, info["outcome"]) == (-1.0, True, False, "collision")


def test_the_goal_terminates_with_plus_one():
    env = gym.make("qnav/Office-v0")
    x, y = env.unwrapped.settings.goal_center
    env.reset(seed=0, options={"pose": (x, y, 0.0)})
    r, term, trunc, info = drive(env, 1)
    assert (r, term, trunc, info["outcome"]) == (1.0, True, False, "goal")


def test_the_basic_action_cap_truncates_and_counts_basic_actions():
    env = gym.make("qnav/Office-v0", max_basic_actions=30, goal=False)
    env.reset(seed=0, options={"start": 0})
    r, term, trunc, info = drive(env, 1)  # turning on the spot never touches a wall
    assert (r, term, trunc, info["outcome"]) == (0.0, False, True, "truncated")
    assert info["episode_basic_actions"] == 30


def test_no_goal_runs_past_the_goal():
    env = gym.make("qnav/Office-v0", goal=False, max_basic_actions=40)
    x, y = env.unwrapped.settings.goal_center
    env.reset(seed=0, options={"pose": (x, y, 0.0)})
    _, _, _, info = drive(env, 1)
    assert info["outcome"] == "truncated"


def test_stepping_an_ended_or_unreset_episode_raises_reset_needed():
    env = gym.make("qnav/Office-v0").unwrapped
    with pytest.raises(gym.error.ResetNeeded, match="reset"):
        env.step(0)
    env.reset(seed=0, options={"start": 0})
    drive(env, 0)
    with pytest.raises(gym.error.ResetNeeded, match="ended"):
        env.step(0)
    env.reset()
    env.step(0)
