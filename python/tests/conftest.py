"""Shared helpers for the qnav Gymnasium tests."""

from __future__ import annotations

import numpy as np
import pytest

import qnav  # noqa: F401  (registers the ids)


def pose_bits(info: dict) -> bytes:
    """The pose of an info, bit for bit."""
    return np.asarray(info["pose"], dtype=np.float64).tobytes()


def run(env, seed: int, actions, *, reset_between: bool = True):
    """Resets with `seed`, takes `actions` (resetting after each episode end) and returns every
    (reward, terminated, truncated, outcome, basic actions, pose bits)."""
    env.reset(seed=seed)
    out = []
    for a in actions:
        _, r, term, trunc, info = env.step(int(a))
        out.append((r, term, trunc, info["outcome"], info["basic_actions"], pose_bits(info)))
        if term or trunc:
            if not reset_between:
                break
            env.reset()
    return out


@pytest.fixture
def actions():
    """A fixed random action sequence."""
    return np.random.default_rng(7).integers(0, 3, size=400)
