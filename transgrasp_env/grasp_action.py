"""The `grasp_pose` action: a tool-frame pose in the robot's base frame and a gripper opening.

Seven numbers: position (x, y, z in m), orientation as a rotation vector (axis × angle, rad)
of the tool frame (x = approach, y = across the fingers), and the opening (m) the gripper
takes before it closes. Rotation vectors need no normalisation, so every point of the
action Box is a valid pose.
"""

from __future__ import annotations

import numpy as np
from scipy.spatial.transform import Rotation


def grasp_pose_action(base_from_tool: np.ndarray, opening: float) -> np.ndarray:
    """The `grasp_pose` action (float32, 7) for a 4×4 tool pose in the base frame."""
    pose = np.asarray(base_from_tool, dtype=float)
    if pose.shape != (4, 4):
        raise ValueError(f"grasp pose must be a 4x4 matrix, got shape {pose.shape}")
    rotvec = Rotation.from_matrix(pose[:3, :3]).as_rotvec()
    return np.array([*pose[:3, 3], *rotvec, opening], dtype=np.float32)


def commanded_pose(world_from_tool: np.ndarray, world_from_base: np.ndarray) -> np.ndarray:
    """The world tool pose the env executes when `world_from_tool` is commanded from a base
    at `world_from_base`: the action's float32 rounding included (a planner checks the pose
    that will be executed: near the arm's reach, a hair decides whether the IK gets there)."""
    base_from_tool = np.linalg.inv(world_from_base) @ np.asarray(world_from_tool, dtype=float)
    pose, _ = grasp_pose_from_action(grasp_pose_action(base_from_tool, 0.0))
    return world_from_base @ pose


def grasp_pose_from_action(action: np.ndarray) -> tuple[np.ndarray, float]:
    """The 4×4 base-frame tool pose and the opening (m) a `grasp_pose` action stands for."""
    action = np.asarray(action, dtype=float)
    pose = np.eye(4)
    pose[:3, :3] = Rotation.from_rotvec(action[3:6]).as_matrix()
    pose[:3, 3] = action[:3]
    return pose, float(action[6])
