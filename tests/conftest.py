"""Test-wide set-up and shared fixtures. Headless rendering must be chosen before anything
imports mujoco."""

import copy
import os

os.environ.setdefault("MUJOCO_GL", "egl")

import gymnasium as gym  # noqa: E402
import numpy as np  # noqa: E402
import pytest  # noqa: E402


def _first_observation(**kwargs) -> dict:
    from transgrasp_env import PR2_GLASS_GRASP_ID

    env = gym.make(PR2_GLASS_GRASP_ID, obs_mode="state", control_mode="grasp_pose", **kwargs)
    observation, _ = env.reset(seed=0)
    env.close()
    return observation


@pytest.fixture(scope="session")
def _start_observations() -> dict:
    return {False: _first_observation(), True: _first_observation(base_motion=True)}


@pytest.fixture
def start_observation(_start_observations) -> dict:
    """The state observation of seed 0's start, base fixed (the base at its start pose)."""
    return copy.deepcopy(_start_observations[False])


@pytest.fixture
def start_with_base_motion(_start_observations) -> dict:
    """The first observation of seed 0 with base motion (state mode: planning needs only the
    base pose and joints; tests hand the policy its views)."""
    return copy.deepcopy(_start_observations[True])
