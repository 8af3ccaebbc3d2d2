"""The env's contract, for every obs_mode × control_mode × base_motion (dm_control's
suite_test manner): spaces hold what reset and step return, Gymnasium's `check_env`
passes, equal seeds give equal episodes, and `close()` may be called twice."""

from __future__ import annotations

import warnings

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import transgrasp_env  # noqa: F401  (registers the env)
from transgrasp_env import PR2_GLASS_GRASP_ID

OBS_MODES = ("state", "rgbd")
CONTROL_MODES = ("ee_delta", "base_ee_delta", "joint_pos", "grasp_pose")
SETTINGS = [pytest.param(obs, control, moving, id=f"{obs}-{control}{'-base_motion' * moving}",
                         marks=[pytest.mark.slow] if control == "grasp_pose" and moving else [])
            for obs in OBS_MODES for control in CONTROL_MODES
            for moving in ((False, True) if control in ("grasp_pose", "base_ee_delta")
                           else (False,))]


def _make(obs_mode: str, control_mode: str, base_motion: bool) -> gym.Env:
    return gym.make(PR2_GLASS_GRASP_ID, obs_mode=obs_mode, control_mode=control_mode,
                    base_motion=base_motion, width=48, height=36)


def _action(env: gym.Env) -> np.ndarray:
    """A seeded action; for grasp_pose one far beyond the table (it ends at once)."""
    space = env.action_space
    space.seed(0)
    action = space.sample()
    if env.unwrapped.control_mode == "grasp_pose":
        action[:3] = space.high[:3]
    return action


def _equal(a: dict, b: dict) -> bool:
    return a.keys() == b.keys() and all(np.array_equal(a[k], b[k]) for k in a)


@pytest.mark.parametrize("obs_mode, control_mode, base_motion", SETTINGS)
def test_the_env_keeps_its_contract(obs_mode, control_mode, base_motion) -> None:
    env = _make(obs_mode, control_mode, base_motion)
    observation, info = env.reset(seed=5)
    assert env.observation_space.contains(observation)
    action = _action(env)
    assert env.action_space.contains(action)
    stepped, reward, terminated, truncated, info = env.step(action)
    assert env.observation_space.contains(stepped) and np.isfinite(reward)
    assert isinstance(terminated, bool) and isinstance(truncated, bool)
    twin = _make(obs_mode, control_mode, base_motion)
    again, _ = twin.reset(seed=5)
    assert _equal(observation, again)
    assert _equal(stepped, twin.step(action)[0])
    other, _ = twin.reset(seed=6)
    assert not _equal(observation, other)
    with warnings.catch_warnings():
        warnings.filterwarnings("ignore", message=".*infinity.*")  # unbounded poses
        check_env(twin.unwrapped, skip_render_check=True)
    for _ in range(2):
        env.close()
        twin.close()
