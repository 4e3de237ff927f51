"""``QnavVectorEnv``: N qnav environments stepped together in Rust, in parallel."""

from __future__ import annotations

import os
from typing import Any, Sequence

import gymnasium as gym
import numpy as np
from gymnasium import spaces
from gymnasium.vector import AutoresetMode, VectorEnv
from gymnasium.vector.utils import batch_space

from . import _native
from .env import RebuiltWhenUnpickled, check_seed, settings_from
from .spaces import observation_space


class QnavVectorEnv(RebuiltWhenUnpickled, VectorEnv):
    """``num_envs`` copies of :class:`qnav.QnavEnv` (same keyword arguments), stepped in one call
    on Rust threads with the GIL released.

    Autoreset is Gymnasium 1.x's next-step mode (``metadata["autoreset_mode"]``): the step after an
    environment terminated or truncated resets it, ignoring its action, with reward 0, neither
    flag set and the reset's info. ``reset(seed=s)`` seeds environment i with ``s + i`` (a list
    gives each its own), as Gymnasium's ``SyncVectorEnv`` does, so both give the same batches.
    ``reset(options={"reset_mask": mask})`` resets only the environments the mask selects.

    Args:
        num_envs: number of environments.
        num_threads: Rust threads stepping them (None: one per core).
        render_mode: None or ``"rgb_array"`` (``render()`` returns one image per environment).
        render_width: width of rendered images, pixels.
        **settings: as :class:`qnav.QnavEnv`.
    """

    metadata = {"render_modes": ["rgb_array"], "render_fps": 10, "autoreset_mode": AutoresetMode.NEXT_STEP}

    def __init__(
        self,
        world: str | os.PathLike = "office",
        *,
        num_envs: int = 1,
        num_threads: int | None = None,
        render_mode: str | None = None,
        render_width: int = 600,
        **settings: Any,
    ) -> None:
        if render_mode not in (None, "rgb_array"):
            raise ValueError(f"render_mode: {render_mode!r}; expected None or 'rgb_array'")
        for name, value in (("num_envs", num_envs), ("num_threads", num_threads)):
            if value is not None and (isinstance(value, bool) or not isinstance(value, (int, np.integer))):
                raise TypeError(f"{name}: expected an integer, got {value!r}")
        self._kwargs = dict(
            settings,
            world=world,
            num_envs=num_envs,
            num_threads=num_threads,
            render_mode=render_mode,
            render_width=render_width,
        )
        self._settings = settings_from(world, **settings)
        self._core: _native.VecCore | None = _native.VecCore(
            self._settings, int(num_envs), None if num_threads is None else int(num_threads)
        )
        self.num_envs = int(num_envs)
        self.render_mode = render_mode
        self.render_width = int(render_width)
        self.single_observation_space = observation_space(self._settings)
        self.single_action_space = spaces.Discrete(3)
        self.observation_space = batch_space(self.single_observation_space, self.num_envs)
        self.action_space = batch_space(self.single_action_space, self.num_envs)
        # Environments never seeded draw their run seeds from here (seeded from the OS).
        self._seeding = np.random.default_rng()
        self._seeded = [False] * self.num_envs

    @property
    def settings(self) -> _native.Settings:
        """The checked settings shared by every environment."""
        return self._settings

    def _live_core(self) -> _native.VecCore:
        if self._core is None:
            raise gym.error.ClosedEnvironmentError("the vector environment is closed")
        return self._core

    def reset(
        self,
        *,
        seed: int | Sequence[int | None] | None = None,
        options: dict[str, Any] | None = None,
    ) -> tuple[Any, dict[str, Any]]:
        """Resets every environment (or those of ``options["reset_mask"]``)."""
        core = self._live_core()
        if isinstance(seed, (int, np.integer)) and not isinstance(seed, bool):
            check_seed(seed)
            super().reset(seed=int(seed))
            seeds = [check_seed(int(seed) + i) for i in range(self.num_envs)]
        elif seed is None:
            seeds = [None] * self.num_envs
        else:
            seeds = [check_seed(s, f"seed[{i}]") for i, s in enumerate(seed)]
            if len(seeds) != self.num_envs:
                raise ValueError(f"seed: {len(seeds)} seeds for {self.num_envs} environments")
        options = dict(options or {})
        mask = options.pop("reset_mask", None)
        if mask is not None:
            mask = np.asarray(mask)
            if mask.shape != (self.num_envs,) or mask.dtype != np.bool_:
                raise ValueError(
                    f"options['reset_mask']: expected a bool array of shape ({self.num_envs},), "
                    f"got {mask.dtype} of shape {mask.shape}"
                )
            if not mask.any():
                raise ValueError("options['reset_mask']: selects no environment")
            mask = [bool(m) for m in mask]
        selected = mask or [True] * self.num_envs
        for i in range(self.num_envs):
            if selected[i] and seeds[i] is None and not self._seeded[i]:
                seeds[i] = int(self._seeding.integers(0, 2**63))
            if selected[i]:
                self._seeded[i] = True
        return core.reset(seeds, mask, options or None)

    def step(self, actions: Any) -> tuple[Any, np.ndarray, np.ndarray, np.ndarray, dict[str, Any]]:
        """One action per environment; see the class docstring for autoreset."""
        return self._live_core().step(actions)

    def render(self) -> tuple[np.ndarray, ...] | None:
        """One RGB image per environment."""
        if self.render_mode is None:
            gym.logger.warn("render() without a render_mode; make it with render_mode='rgb_array'")
            return None
        core = self._live_core()
        return tuple(core.render(i, self.render_width) for i in range(self.num_envs))

    def close_extras(self, **kwargs: Any) -> None:
        """Frees the simulators."""
        self._core = None
