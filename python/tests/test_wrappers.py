"""Gymnasium's standard wrappers and its subprocess vector environment around qnav: no key of
qnav's info is one they reserve, the environment runs under each of them as it does bare, and it
crosses into subprocesses (forked, and spawned, which pickles the factories)."""

from __future__ import annotations

import functools

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import data_equivalence

import qnav

# Short episodes (truncated after 40 basic actions) with noise, so that a few steps end several.
KW = dict(max_basic_actions=40, dynamics="noisy")

#: Keys Gymnasium 1.x's wrappers and vector environments write into info themselves.
RESERVED = {
    "episode",  # RecordEpisodeStatistics
    "_episode",
    "final_obs",  # same-step autoreset
    "final_info",
    "_final_obs",
    "_final_info",
    "TimeLimit.truncated",  # the old step API's conversion
}


def actions(n, seed=7):
    return [int(a) for a in np.random.default_rng(seed).integers(0, 3, size=n)]


def test_no_info_key_is_one_gymnasium_reserves():
    env = qnav.QnavEnv(**KW)
    _, info = env.reset(seed=0)
    assert not RESERVED & set(info), sorted(info)
    _, _, _, _, info = env.step(0)
    assert not RESERVED & set(info), sorted(info)
    assert info["episode_index"] == 0
    vec = gym.make_vec("qnav/Office-v0", num_envs=2, **KW)
    _, info = vec.reset(seed=0)
    assert not RESERVED & set(info), sorted(info)
    vec.close()


def test_record_episode_statistics_reports_every_episode():
    env = gym.wrappers.RecordEpisodeStatistics(qnav.QnavEnv(**KW))
    env.reset(seed=3)
    ended, ret, length = 0, 0.0, 0
    for a in actions(400):
        _, r, term, trunc, info = env.step(a)
        ret, length = ret + r, length + 1
        if term or trunc:
            assert info["episode"]["r"] == pytest.approx(ret)
            assert info["episode"]["l"] == length
            assert info["episode_index"] == ended
            ended, ret, length = ended + 1, 0.0, 0
            env.reset()
            if ended == 3:
                break
        else:
            assert "episode" not in info
    assert ended == 3


def test_time_limit_truncates_at_its_step_count():
    # Turning on the spot for five qualitative actions neither collides nor reaches the goal.
    for env in (
        gym.wrappers.TimeLimit(qnav.QnavEnv(), max_episode_steps=5),
        gym.make("qnav/Office-v0", max_episode_steps=5),
    ):
        env.reset(seed=0)
        for step in range(1, 6):
            _, _, term, trunc, info = env.step(1)
            assert not term and trunc == (step == 5), (step, info)
        assert info["outcome"] == "running"
        env.close()


def test_flatten_observation_flattens_what_the_bare_env_sees():
    bare = qnav.QnavEnv(obs="dict", **KW)
    flat = gym.wrappers.FlattenObservation(qnav.QnavEnv(obs="dict", **KW))
    o, _ = bare.reset(seed=5)
    f, _ = flat.reset(seed=5)
    for a in actions(20):
        assert flat.observation_space.contains(f) and f.ndim == 1
        assert np.array_equal(gym.spaces.flatten(bare.observation_space, o), f)
        o, _, term, trunc, _ = bare.step(a)
        f, _, term2, trunc2, _ = flat.step(a)
        assert (term, trunc) == (term2, trunc2)
        if term or trunc:
            o, _ = bare.reset()
            f, _ = flat.reset()


@pytest.mark.parametrize("context", [None, "spawn"])
def test_async_vector_env_in_subprocesses_gives_the_sync_batches(context):
    # A spawned process starts afresh: its factory must import qnav, which registers the ids
    # (`qnav:` before an id makes gym.make import the module; the class itself imports it).
    fns = [
        lambda: gym.make("qnav:qnav/Office-v0", **KW),
        functools.partial(qnav.QnavEnv, **KW),
    ]
    sync = gym.vector.SyncVectorEnv(fns)
    procs = gym.vector.AsyncVectorEnv(fns, context=context)
    try:
        a, _ = sync.reset(seed=11)
        b, _ = procs.reset(seed=11)
        ends = 0
        for i in range(30):
            step = np.array(actions(2, seed=i))
            sa = sync.step(step)
            sb = procs.step(step)
            for x, y in zip(sa[:4], sb[:4]):
                assert data_equivalence(x, y), (i, x, y)
            assert list(sa[4]["outcome"]) == list(sb[4]["outcome"])
            assert list(sa[4]["episode_index"]) == list(sb[4]["episode_index"])
            ends += int(np.sum(sa[2] | sa[3]))
        assert ends > 0, "an episode ended, so the subprocesses autoreset too"
    finally:
        sync.close()
        procs.close()


def test_vector_record_episode_statistics_on_the_rust_and_the_subprocess_vector_envs():
    for vec in (
        gym.make_vec("qnav/Office-v0", num_envs=3, **KW),
        gym.vector.AsyncVectorEnv([lambda: gym.make("qnav/Office-v0", **KW) for _ in range(2)]),
    ):
        env = gym.wrappers.vector.RecordEpisodeStatistics(vec)
        env.reset(seed=0)
        seen = 0
        for i in range(200):
            _, _, term, trunc, info = env.step(np.array(actions(env.num_envs, seed=i)))
            if "episode" in info:
                done = info["_episode"]
                assert list(done) == list(term | trunc)
                assert (info["episode"]["l"][done] > 0).all()
                seen += int(done.sum())
            if seen >= 3:
                break
        assert seen >= 3
        env.close()
