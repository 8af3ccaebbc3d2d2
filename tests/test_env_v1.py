"""`PR2GlassGrasp-v1`: v0 with knocking an object over a failure of the dense reward."""

from __future__ import annotations

import gymnasium as gym
import mujoco
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import transgrasp_env  # noqa: F401  (registers the envs)
from transgrasp_env.envs import PR2_GLASS_GRASP_ID, PR2_GLASS_GRASP_V1_ID
from transgrasp_env.control.grasp_sequence import knocked
from transgrasp_env.envs.pr2_glass_grasp_v1 import FAILURE_REWARD

HOLD = np.array([0, 0, 0, 0, 0, 0, 1.0], np.float32)  # ee_delta: stay, gripper open


def _tip_over(env: gym.Env, name: str) -> None:
    """Lays the object `name` on its side where it stands."""
    base = env.unwrapped
    model, data = base.scene.model, base.data
    address = model.jnt_qposadr[model.body(name).jntadr[0]]
    data.qpos[address + 3:address + 7] = [np.cos(np.pi / 4), np.sin(np.pi / 4), 0.0, 0.0]
    mujoco.mj_forward(model, data)


def test_v1_keeps_the_env_contract() -> None:
    env = gym.make(PR2_GLASS_GRASP_V1_ID, obs_mode="state", reward_type="dense")
    check_env(env.unwrapped, skip_render_check=True)
    env.close()


@pytest.mark.parametrize("reward_type", ["dense", "sparse"])
def test_v1_ends_an_episode_that_knocks_an_object_over_and_v0_does_not(reward_type) -> None:
    v1 = gym.make(PR2_GLASS_GRASP_V1_ID, obs_mode="state", reward_type=reward_type)
    _, info = v1.reset(seed=3)
    assert info["knocked_over"] == ()
    _, reward, terminated, _, info = v1.step(HOLD)
    assert not terminated and info["knocked_over"] == ()
    if reward_type == "dense":
        assert -1.0 <= reward <= 0.0
    other = next(n for n in info["object_names"] if n != info["target"])
    _tip_over(v1, other)
    _, reward, terminated, _, info = v1.step(HOLD)
    assert terminated and other in info["knocked_over"]
    assert reward == (FAILURE_REWARD if reward_type == "dense" else 0.0)

    v0 = gym.make(PR2_GLASS_GRASP_ID, obs_mode="state", reward_type=reward_type)
    v0.reset(seed=3)
    _tip_over(v0, other)
    _, reward, terminated, _, info = v0.step(HOLD)
    assert not terminated and "knocked_over" not in info
    if reward_type == "dense":
        assert reward < 0.0  # v0's −d, no penalty
    v0.close()
    v1.close()


def test_v1_counts_the_target_tipped_over_as_knocked() -> None:
    env = gym.make(PR2_GLASS_GRASP_V1_ID, obs_mode="state", reward_type="dense")
    _, info = env.reset(seed=4)
    _tip_over(env, info["target"])
    _, reward, terminated, _, info = env.step(HOLD)
    assert terminated and info["knocked_over"] == (info["target"],)
    assert reward == FAILURE_REWARD
    env.close()


def test_knocked_takes_the_executors_tilt_and_shift() -> None:
    start = np.zeros((4, 2))
    xy = np.array([[0.0, 0.0], [0.031, 0.0], [0.0, 0.029], [0.0, 0.0]])
    cos_tilt = np.cos(np.radians([16.0, 0.0, 14.0, 0.0]))
    assert knocked(start, xy, cos_tilt).tolist() == [True, True, False, False]
