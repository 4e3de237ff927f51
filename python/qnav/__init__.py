"""qnav as a Gymnasium environment: qualitative spatial navigation with RLPR (Frommberger 2008).

``import qnav`` registers one id per bundled world, ``qnav/Office-v0``, ``qnav/Corridors-v0``, ...
(see ``ENV_IDS``), and ``qnav/Nav-v0``, which takes any world by ``world=`` (a name or a file)::

    import gymnasium as gym
    import qnav

    env = gym.make("qnav/Office-v0", repr="color-rlpr", backend="planar", dynamics="paper")
    vec = gym.make_vec("qnav/Office-v0", num_envs=8)   # stepped together in Rust
"""

from __future__ import annotations

import gymnasium as gym

from . import _native
from ._native import ACTIONS, BUNDLED_ROBOTS, BUNDLED_WORLDS, DYNAMICS_PROFILES, REPRESENTATIONS, RLPR_BIT_NAMES
from .env import QnavEnv
from .vector import QnavVectorEnv

__version__ = _native.VERSION

__all__ = [
    "ACTIONS",
    "BUNDLED_ROBOTS",
    "BUNDLED_WORLDS",
    "DYNAMICS_PROFILES",
    "ENV_IDS",
    "QnavEnv",
    "QnavVectorEnv",
    "REPRESENTATIONS",
    "RLPR_BIT_NAMES",
    "env_id",
]


def env_id(world: str) -> str:
    """The registered id of a bundled world: ``office-transfer`` -> ``qnav/OfficeTransfer-v0``."""
    return "qnav/" + "".join(part.capitalize() for part in world.split("-")) + "-v0"


#: Registered ids by bundled world name.
ENV_IDS = {w: env_id(w) for w in BUNDLED_WORLDS}


def _register() -> None:
    # The environment truncates itself after max_basic_actions basic actions (qnav's own episode
    # cap, counted in basic actions), so Gymnasium adds no TimeLimit of its own.
    for world, id_ in [*ENV_IDS.items(), ("office", "qnav/Nav-v0")]:
        if id_ in gym.registry:
            continue
        gym.register(
            id=id_,
            entry_point="qnav.env:QnavEnv",
            vector_entry_point="qnav.vector:QnavVectorEnv",
            kwargs={"world": world},
            max_episode_steps=None,
            disable_env_checker=False,
        )


_register()
