"""render_mode="rgb_array": the world, the robot and its rays."""

from __future__ import annotations

import gymnasium as gym
import numpy as np


def test_rgb_array_draws_the_scene_and_follows_the_robot():
    env = gym.make("qnav/Office-v0", render_mode="rgb_array", render_width=320, repr="color-only")
    env.reset(seed=0, options={"start": 0})
    a = env.render()
    assert a.dtype == np.uint8 and a.ndim == 3 and a.shape[1] == 320 and a.shape[2] == 3
    colours = {tuple(c) for c in a.reshape(-1, 3)[::7]}
    assert len(colours) > 10, "expected walls, goal, rays and robot in several colours"
    assert (a == [220, 40, 40]).all(axis=2).any(), "no lidar hit drawn"
    for _ in range(3):
        env.step(0)
    b = env.render()
    assert a.shape == b.shape and not np.array_equal(a, b)


def test_vector_render_gives_one_image_per_environment():
    vec = gym.make_vec("qnav/Office-v0", num_envs=2, render_mode="rgb_array", render_width=100)
    vec.reset(seed=0)
    frames = vec.render()
    assert len(frames) == 2 and frames[0].shape[1] == 100
