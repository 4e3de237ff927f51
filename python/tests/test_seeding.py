"""Seeding as Gymnasium defines it, and qnav's episode seeds: same seed, same trajectory, bit for bit."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest

from conftest import pose_bits, run


@pytest.mark.parametrize("backend", ["planar", "reference", "full"])
def test_same_seed_gives_the_same_trajectory_bit_for_bit(backend, actions):
    a = run(gym.make("qnav/Office-v0", backend=backend, dynamics="noisy"), 3, actions[:150])
    b = run(gym.make("qnav/Office-v0", backend=backend, dynamics="noisy"), 3, actions[:150])
    assert a == b


def test_a_seeded_reset_replays_even_after_other_episodes(actions):
    # A seeded reset starts the run again: nothing of the episodes before it may show.
    env = gym.make("qnav/Office-v0", max_basic_actions=200)
    first = run(env, 5, actions)
    run(env, 9, actions[:97])
    assert run(env, 5, actions) == first


def test_different_seeds_give_different_episodes(actions):
    a = run(gym.make("qnav/Office-v0", dynamics="noisy"), 1, actions[:50])
    b = run(gym.make("qnav/Office-v0", dynamics="noisy"), 2, actions[:50])
    assert a != b


def test_unseeded_resets_continue_the_seeded_run():
    env = gym.make("qnav/Office-v0")
    _, info0 = env.reset(seed=11)
    _, info1 = env.reset()
    _, info2 = env.reset()
    assert (info0["episode_index"], info1["episode_index"], info2["episode_index"]) == (0, 1, 2)
    env2 = gym.make("qnav/Office-v0")
    env2.reset(seed=11)
    assert pose_bits(env2.reset()[1]) == pose_bits(info1)


def test_reset_seeds_np_random_and_an_unseeded_env_draws_its_own_seed():
    env = gym.make("qnav/Office-v0").unwrapped
    env.reset(seed=42)
    state = env.np_random.bit_generator.state
    env.reset(seed=42)
    assert env.np_random.bit_generator.state == state
    fresh = [gym.make("qnav/Office-v0", random_starts=True).reset()[1]["pose"] for _ in range(4)]
    assert len({p.tobytes() for p in fresh}) > 1, "unseeded environments all started alike"


def test_starts_are_drawn_as_qnav_train_draws_them():
    env = gym.make("qnav/Office-v0")
    starts = np.array(env.unwrapped.settings.starts)
    seen = set()
    env.reset(seed=0)
    for _ in range(40):
        _, info = env.reset()
        x, y, _ = info["pose"]
        i = int(np.argmin(np.hypot(starts[:, 0] - x, starts[:, 1] - y)))
        assert np.hypot(*(starts[i, :2] - (x, y))) < 1e-5
        seen.add(i)
    assert len(seen) > 10, seen


def test_options_choose_the_start():
    env = gym.make("qnav/Office-v0")
    starts = env.unwrapped.settings.starts
    _, info = env.reset(seed=0, options={"start": 4})
    assert np.allclose(info["pose"][:2], starts[4][:2], atol=1e-5)
    _, info = env.reset(options={"pose": (2.0, 0.6, 0.0)})
    assert np.allclose(info["pose"], (2.0, 0.6, 0.0), atol=1e-5)


def test_observations_are_fresh_arrays():
    env = gym.make("qnav/Office-v0", obs=["landmarks", "rlpr", "lidar", "pose"])
    o1, i1 = env.reset(seed=0)
    o2, _, _, _, i2 = env.step(0)
    for k in o1:
        assert not np.shares_memory(o1[k], o2[k])
    assert not np.shares_memory(i1["pose"], i2["pose"])
    before = {k: v.copy() for k, v in o1.items()}
    env.step(1)
    for k in o1:
        assert np.array_equal(o1[k], before[k]), k
