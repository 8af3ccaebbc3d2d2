"""Head pointing: the pan/tilt angles that centre a world point in the Kinect's image."""

from __future__ import annotations

import math

import mujoco
import numpy as np

from transgrasp_env.camera import camera_pose_optical
from transgrasp_env.pr2.names import HEAD_CAMERA


def look_at(model: mujoco.MjModel, data: mujoco.MjData, target: np.ndarray,
            iterations: int = 6, scratch: mujoco.MjData | None = None) -> tuple[float, float]:
    """Head (pan, tilt) that puts `target` (world, m) at the head camera's image centre.

    `data` gives the rest of the robot's configuration and is left as it was. The camera
    sits off the pan and tilt axes, so the angles are refined a few times through the
    robot's own kinematics; each refinement shrinks the error by an order of magnitude.
    `scratch` (an MjData of `model`, not `data`) saves allocating one.
    """
    target = np.asarray(target, dtype=float)
    if target.shape != (3,) or not np.all(np.isfinite(target)):
        raise ValueError(f"look-at target must be a finite 3-vector, got {target!r}")
    scratch = mujoco.MjData(model) if scratch is None else scratch
    scratch.qpos[:] = data.qpos
    pan_adr = model.joint("head_pan_joint").qposadr[0]
    tilt_adr = model.joint("head_tilt_joint").qposadr[0]
    pan_range = model.joint("head_pan_joint").range
    tilt_range = model.joint("head_tilt_joint").range
    for _ in range(iterations):
        mujoco.mj_kinematics(model, scratch)
        mujoco.mj_camlight(model, scratch)
        pose = camera_pose_optical(model, scratch, HEAD_CAMERA)
        x, y, z = pose[:3, :3].T @ (target - pose[:3, 3])
        scratch.qpos[pan_adr] = np.clip(scratch.qpos[pan_adr] - math.atan2(x, z), *pan_range)
        scratch.qpos[tilt_adr] = np.clip(scratch.qpos[tilt_adr] + math.atan2(y, math.hypot(x, z)),
                                         *tilt_range)
    return float(scratch.qpos[pan_adr]), float(scratch.qpos[tilt_adr])
