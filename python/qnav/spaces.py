"""The Gymnasium spaces of a qnav observation, built from the checked settings.

The parts (see ``qnav.QnavEnv``): ``landmarks`` MultiDiscrete, ``rlpr`` / ``near_rlpr``
MultiBinary, ``distances`` / ``lidar`` / ``pose`` float32 Box.
"""

from __future__ import annotations

import numpy as np
from gymnasium import spaces

from . import _native


def part_space(settings: _native.Settings, part: str) -> spaces.Space:
    """The space of one observation part."""
    if part == "landmarks":
        return spaces.MultiDiscrete(np.full(settings.landmark_rays, settings.colors, dtype=np.int64))
    if part == "rlpr":
        return spaces.MultiBinary(11)
    if part == "near_rlpr":
        return spaces.MultiBinary(5)
    if part == "distances":
        high = np.float32(settings.landmark_range_m)
        return spaces.Box(0.0, high, shape=(settings.landmark_rays,), dtype=np.float32)
    if part == "lidar":
        high = np.float32(settings.lidar_range_m)
        return spaces.Box(0.0, high, shape=(settings.lidar_rays,), dtype=np.float32)
    if part == "pose":
        return spaces.Box(
            np.array(settings.pose_low, dtype=np.float32),
            np.array(settings.pose_high, dtype=np.float32),
            dtype=np.float32,
        )
    raise AssertionError(f"unknown observation part {part!r}")  # the extension lists only these


def observation_space(settings: _native.Settings) -> spaces.Space:
    """The observation space the settings describe."""
    form, parts = settings.form, settings.parts
    if form == "dict":
        return spaces.Dict({p: part_space(settings, p) for p in parts})
    if form == "single":
        return part_space(settings, parts[0])
    if form == "flat":
        nvec = []
        for p in parts:
            sub = part_space(settings, p)
            nvec.extend(sub.nvec if isinstance(sub, spaces.MultiDiscrete) else [2] * sub.n)
        return spaces.MultiDiscrete(np.array(nvec, dtype=np.int64))
    if form == "key":
        return spaces.Discrete(settings.key_size)
    raise AssertionError(f"unknown observation form {form!r}")
