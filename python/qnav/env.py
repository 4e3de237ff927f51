"""``QnavEnv``: qnav's navigation task as a Gymnasium environment."""

from __future__ import annotations

import os
from typing import Any, Sequence

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from . import _native
from .spaces import observation_space

#: Largest seed accepted (qnav's seeds are unsigned 64-bit).
MAX_SEED = 2**64 - 1


def settings_from(
    world: str | os.PathLike = "office",
    *,
    repr: str = "color-rlpr",
    backend: str = "planar",
    dynamics: str = "paper",
    dynamics_set: Sequence[str] = (),
    robot: str | os.PathLike = "diffbot",
    obs: str | Sequence[str] = "dict",
    qualitative: bool = True,
    max_basic_actions: int = 1500,
    max_repeats: int = 50,
    landmarks: bool = True,
    goal: bool = True,
    segments: str = "extracted",
    random_starts: bool = False,
) -> _native.Settings:
    """Checked settings (``ValueError`` naming the parameter on bad input)."""
    if isinstance(dynamics_set, str):
        raise TypeError("dynamics_set: expected a list of 'FIELD=VALUE' strings, got one string")
    for name, value in (("max_basic_actions", max_basic_actions), ("max_repeats", max_repeats)):
        if isinstance(value, bool) or not isinstance(value, (int, np.integer)):
            raise TypeError(f"{name}: expected an integer, got {value!r}")
    return _native.Settings(
        world=os.fspath(world),
        robot=os.fspath(robot),
        repr=repr,
        backend=backend,
        dynamics=os.fspath(dynamics),
        dynamics_set=list(dynamics_set),
        obs=obs,
        qualitative=qualitative,
        max_basic_actions=int(max_basic_actions),
        max_repeats=int(max_repeats),
        landmarks=landmarks,
        goal=goal,
        segments=segments,
        random_starts=random_starts,
    )


def check_seed(seed: Any, name: str = "seed") -> int | None:
    """``seed`` as qnav takes it: None or an integer in [0, 2**64)."""
    if seed is None:
        return None
    if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)):
        raise TypeError(f"{name}: expected None or a non-negative integer, got {seed!r}")
    if not 0 <= int(seed) <= MAX_SEED:
        raise ValueError(f"{name}: {seed}; expected 0 to 2**64 - 1")
    return int(seed)


class RebuiltWhenUnpickled:
    """Pickles as the arguments it was made with and is made afresh from them when unpickled (the
    native simulator cannot be copied; the same arguments and seeds give the same episodes).
    Subclasses keep their constructor's arguments, ``world`` among them, in ``self._kwargs``."""

    _kwargs: dict[str, Any]

    def __getstate__(self) -> dict[str, Any]:
        return {"kwargs": self._kwargs}

    def __setstate__(self, state: dict[str, Any]) -> None:
        kwargs = dict(state["kwargs"])
        world = kwargs.pop("world")
        self.__init__(world, **kwargs)  # type: ignore[misc]


class _Closed:
    """What a closed environment holds instead of its simulator: every use raises."""

    seeded = False

    def __getattr__(self, name: str) -> Any:
        raise gym.error.ClosedEnvironmentError("the environment is closed")


class QnavEnv(RebuiltWhenUnpickled, gym.Env):
    """A differential-drive robot learning to reach the goal of a qnav world (Frommberger 2008).

    Args:
        world: a bundled world (``office``, ``corridors``, ...) or a world file's path.
        repr: the representation (``color-rlpr``, ``color-grlpr``, ``coordinates``, ...). It sets
            the default observation and, with ``qualitative=True``, what counts as the observation
            changing.
        backend: ``planar`` (rapier2d), ``reference`` (analytic) or ``full`` (rapier3d, URDF).
        dynamics: a named dynamics profile (``paper``, ``ideal``, ``noisy``, ...) or a ``.toml`` file.
        dynamics_set: ``FIELD=VALUE`` overrides of the profile, as ``qnav --set`` takes them.
        robot: a bundled robot (``diffbot``, ``widebot``) or a URDF path.
        obs: ``"dict"`` (the representation's parts as a ``Dict``), ``"flat"`` (its discrete parts
            as one ``MultiDiscrete``), ``"key"`` (one ``Discrete`` integer per observation, for
            tabular learning), one part's name, or a list of part names (a ``Dict`` of those).
            Parts: ``landmarks`` (the colour each of the 7 landmark rays sees: 0 none, landmark L
            at L + 1, the unknown colour last), ``rlpr`` (the 11 RLPR bits, ``RLPR_BIT_NAMES``),
            ``near_rlpr`` (bits of R9..R13), ``distances`` (metres along the landmark rays),
            ``lidar`` (the 72 raw lidar ranges, metres), ``pose`` (x_m, y_m, heading_rad).
        qualitative: True: an action is repeated until the observation changes (at most
            ``max_repeats`` times), as in the paper; False: one basic action per step.
        max_basic_actions: basic actions before the episode is truncated.
        max_repeats: basic actions per qualitative action at most.
        landmarks: False turns every landmark reading into the unknown colour.
        goal: False: no goal (episodes end by collision or truncation only).
        segments: where RLPR's segments come from (``extracted``, ``lidar``, ``lidar-hits``,
            ``exact``).
        random_starts: start episodes at random free poses instead of the world's starts.
        render_mode: None or ``"rgb_array"``.
        render_width: width of rendered images, pixels.

    Rewards: +1 at the goal and -1 on wall contact, both terminating; reaching
    ``max_basic_actions`` truncates. ``info``: ``outcome`` (running, goal, collision, truncated),
    ``basic_actions`` (of this step), ``episode_basic_actions``, ``pose`` (x_m, y_m, heading_rad,
    float64), ``episode_index`` (its number since the last seeded reset). No key is one that
    Gymnasium's wrappers reserve (``episode`` and ``_episode`` are ``RecordEpisodeStatistics``'s,
    ``final_obs`` and ``final_info`` the same-step autoreset's).

    Seeding: ``reset(seed=s)`` starts episode 0 of run seed s in a freshly built simulator; each
    later ``reset()`` starts the next episode. Episode k draws its start, dynamics and sensor
    noise from ``episode_seed(s, k)`` exactly as ``qnav train --seed s`` does, so the same seed and
    actions give the same trajectory, bit for bit. ``reset(options={"start": i})`` starts at the
    world's start i, ``{"pose": (x_m, y_m, heading_rad)}`` anywhere.

    Pickling keeps the settings, not the episode (as Gymnasium's ``EzPickle``): reset the copy.
    """

    metadata = {"render_modes": ["rgb_array"], "render_fps": 10}

    def __init__(
        self,
        world: str | os.PathLike = "office",
        *,
        render_mode: str | None = None,
        render_width: int = 600,
        **settings: Any,
    ) -> None:
        if render_mode not in (None, "rgb_array"):
            raise ValueError(f"render_mode: {render_mode!r}; expected None or 'rgb_array'")
        if isinstance(render_width, bool) or not isinstance(render_width, (int, np.integer)):
            raise TypeError(f"render_width: expected an integer, got {render_width!r}")
        self._kwargs = dict(settings, world=world, render_mode=render_mode, render_width=render_width)
        self._settings = settings_from(world, **settings)
        self._core: _native.Core | _Closed = _native.Core(self._settings)
        self.render_mode = render_mode
        self.render_width = int(render_width)
        self.action_space = spaces.Discrete(3)
        self.observation_space = observation_space(self._settings)

    @property
    def settings(self) -> _native.Settings:
        """The checked settings (world name, starts, sensor ranges, observation layout)."""
        return self._settings

    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[Any, dict[str, Any]]:
        """Starts an episode: see the class docstring for how seeds and options choose it."""
        seed = check_seed(seed)
        super().reset(seed=seed)
        core = self._core
        if seed is None and not core.seeded:
            # Never seeded: a run seed from np_random, itself seeded from the OS by Gymnasium.
            seed = int(self.np_random.integers(0, 2**63))
        if options is not None and not isinstance(options, dict):
            raise TypeError(f"options: expected a dict or None, got {options!r}")
        return core.reset(seed, options)

    def step(self, action: Any) -> tuple[Any, float, bool, bool, dict[str, Any]]:
        """One action: 0 forward, 1 turn left, 2 turn right (qualitative unless configured not)."""
        return self._core.step(action)

    def render(self) -> np.ndarray | None:
        """An RGB image (height, width, 3) of the world, the robot and its lidar rays."""
        if self.render_mode is None:
            gym.logger.warn("render() without a render_mode; make the environment with render_mode='rgb_array'")
            return None
        return self._core.render(self.render_width)

    def close(self) -> None:
        """Frees the simulator; closing again does nothing."""
        self._core = _Closed()
        super().close()
