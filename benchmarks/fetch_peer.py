"""FetchPickAndPlace-v4 (gymnasium-robotics) on mujoco 4, for speed comparisons.

gymnasium-robotics compares `model.jnt_type[j]` (a numpy integer) with `mujoco.mjtJoint`
members, which mujoco ≥ 3.12 no longer equates: its joint helpers get a view of `mujoco`
whose joint types are plain ints (NUMBERS.md). Nothing else of it is touched.
"""

from __future__ import annotations

import types

import gymnasium as gym
import mujoco

FETCH_ID = "FetchPickAndPlace-v4"


class _IntJointTypes:
    mjJNT_FREE = int(mujoco.mjtJoint.mjJNT_FREE)
    mjJNT_BALL = int(mujoco.mjtJoint.mjJNT_BALL)
    mjJNT_SLIDE = int(mujoco.mjtJoint.mjJNT_SLIDE)
    mjJNT_HINGE = int(mujoco.mjtJoint.mjJNT_HINGE)


class _MujocoWithIntJoints(types.ModuleType):
    mjtJoint = _IntJointTypes

    def __getattr__(self, name: str):
        return getattr(mujoco, name)


def make_fetch() -> gym.Env:
    """FetchPickAndPlace-v4, its joint-type comparisons fixed for mujoco 4."""
    import gymnasium_robotics
    from gymnasium_robotics.utils import mujoco_utils

    mujoco_utils.mujoco = _MujocoWithIntJoints("mujoco")
    gym.register_envs(gymnasium_robotics)
    return gym.make(FETCH_ID)
