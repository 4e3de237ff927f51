"""Bad input is a Python exception that names the parameter and what was expected."""

from __future__ import annotations

import gymnasium as gym
import pytest

import qnav


@pytest.mark.parametrize(
    "kwargs, error, match",
    [
        ({"repr": "colour-rlpr"}, ValueError, r"repr: unknown representation .*color-rlpr"),
        ({"backend": "box2d"}, ValueError, r"backend: \"box2d\"; expected one of \"planar\""),
        ({"dynamics": "bouncy"}, ValueError, r"dynamics: unknown profile"),
        ({"dynamics_set": ["physics.mass_scale=abc"]}, ValueError, r"dynamics_set: "),
        ({"world": "no/such/world.toml"}, ValueError, r"world: .*neither a file nor a bundled name"),
        ({"robot": "r2d2"}, ValueError, r"robot: .*diffbot"),
        ({"obs": "pixels"}, ValueError, r"obs: \"pixels\"; expected \"dict\""),
        ({"obs": ["lidar", "lidar"]}, ValueError, r"obs: \"lidar\" is given twice"),
        ({"obs": "flat", "repr": "coordinates"}, ValueError, r"obs: \"flat\" needs a discrete"),
        ({"max_repeats": 0}, ValueError, r"max_repeats: 0; expected an integer of at least 1"),
        ({"max_basic_actions": -5}, ValueError, r"max_basic_actions: -5"),
        ({"max_basic_actions": 2.5}, TypeError, r"max_basic_actions: expected an integer"),
        ({"segments": "magic"}, ValueError, r"segments: \"magic\"; expected one of"),
        ({"render_mode": "human"}, ValueError, r"render_mode: 'human'"),
    ],
)
def test_bad_settings(kwargs, error, match):
    with pytest.raises(error, match=match):
        qnav.QnavEnv(**kwargs)


def test_a_broken_world_file_names_the_file_and_field(tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_text("name = 'x'\n[[walls]]\na = [0.0, 0.0]\nb = [0.0, 0.0]\n")
    with pytest.raises(ValueError, match=r"world: .*bad.toml: "):
        qnav.QnavEnv(bad)


def test_a_world_file_by_path_works(tmp_path):
    import pathlib

    office = pathlib.Path(__file__).resolve().parents[2] / "worlds" / "corridors.toml"
    env = gym.make("qnav/Nav-v0", world=office)
    assert env.unwrapped.settings.world_name == "corridors"
    env.reset(seed=0)


@pytest.mark.parametrize(
    "action, error, match",
    [(3, ValueError, r"action: 3; expected 0"), (-1, ValueError, "action: -1"), (0.5, TypeError, "action: expected an integer")],
)
def test_bad_actions(action, error, match):
    env = qnav.QnavEnv()
    env.reset(seed=0)
    with pytest.raises(error, match=match):
        env.step(action)


def test_bad_seeds_and_options():
    env = qnav.QnavEnv()
    with pytest.raises(ValueError, match="seed: -1"):
        env.reset(seed=-1)
    with pytest.raises(ValueError, match=r"options\[\"start\"\]: 99; expected 0 to 19"):
        env.reset(seed=0, options={"start": 99})
    with pytest.raises(ValueError, match=r"options\[\"pose\"\]"):
        env.reset(seed=0, options={"pose": (1.0, "a", 0.0)})
