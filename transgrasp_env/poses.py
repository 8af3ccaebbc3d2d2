"""4×4 homogeneous poses: built from MuJoCo's position + rotation matrix, compared, blended.

World-frame poses of bodies and sites come out of `mujoco.MjData` as a position and a
row-major 3×3 matrix; everything TransGrasp hands around is a 4×4 matrix.
"""

from __future__ import annotations

import mujoco
import numpy as np
from scipy.spatial.transform import Rotation, Slerp


def pose_matrix(position: np.ndarray, rotation: np.ndarray) -> np.ndarray:
    """4×4 pose from a position (3,) and a rotation matrix (3, 3) or MuJoCo's flat (9,)."""
    pose = np.eye(4)
    pose[:3, :3] = np.reshape(rotation, (3, 3))
    pose[:3, 3] = position
    return pose


def body_pose(data: mujoco.MjData, body: int | str) -> np.ndarray:
    """World pose of a body at the kinematics in `data`."""
    element = data.body(body)
    return pose_matrix(element.xpos, element.xmat)


def site_pose(data: mujoco.MjData, site: int | str) -> np.ndarray:
    """World pose of a site at the kinematics in `data`."""
    element = data.site(site)
    return pose_matrix(element.xpos, element.xmat)


def invert_pose(pose: np.ndarray) -> np.ndarray:
    """The inverse of a rigid 4×4 pose."""
    out = np.eye(4)
    out[:3, :3] = pose[:3, :3].T
    out[:3, 3] = -pose[:3, :3].T @ pose[:3, 3]
    return out


def pose_error(current: np.ndarray, target: np.ndarray) -> tuple[float, float]:
    """Position (m) and orientation (rad) distance between two 4×4 poses."""
    rotation = current[:3, :3].T @ target[:3, :3]
    angle = np.arccos(np.clip((np.trace(rotation) - 1) / 2, -1.0, 1.0))
    return float(np.linalg.norm(current[:3, 3] - target[:3, 3])), float(angle)


def interpolate_poses(a: np.ndarray, b: np.ndarray, fractions: np.ndarray) -> np.ndarray:
    """The poses (N, 4, 4) the given fractions of the way from `a` to `b` (straight line,
    slerp), from one `Slerp`: making one costs more than evaluating it at many fractions."""
    fractions = np.asarray(fractions, dtype=float)
    slerp = Slerp([0.0, 1.0], Rotation.from_matrix(np.stack([a[:3, :3], b[:3, :3]])))
    poses = np.zeros((len(fractions), 4, 4))
    poses[:, :3, :3] = slerp(fractions).as_matrix()
    poses[:, :3, 3] = (1 - fractions)[:, None] * a[:3, 3] + fractions[:, None] * b[:3, 3]
    poses[:, 3, 3] = 1.0
    return poses

