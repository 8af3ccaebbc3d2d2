"""Head pointing: the pan/tilt angles that centre a world point in the Kinect's image."""

from __future__ import annotations

import math
import weakref

import mujoco
import numpy as np

from transgrasp_env.camera import OPTICAL_AXIS_SIGNS
from transgrasp_env.pr2.names import HEAD_CAMERA


class _HeadJoints:
    """The head's qpos addresses, joint ranges and camera id in one model, looked up once."""

    def __init__(self, model: mujoco.MjModel) -> None:
        pan, tilt = model.joint("head_pan_joint"), model.joint("head_tilt_joint")
        self.pan_adr, self.tilt_adr = int(pan.qposadr[0]), int(tilt.qposadr[0])
        self.pan_range = (float(pan.range[0]), float(pan.range[1]))
        self.tilt_range = (float(tilt.range[0]), float(tilt.range[1]))
        self.camera = model.camera(HEAD_CAMERA).id


_HEADS: weakref.WeakKeyDictionary[mujoco.MjModel, _HeadJoints] = weakref.WeakKeyDictionary()


def _head_joints(model: mujoco.MjModel) -> _HeadJoints:
    head = _HEADS.get(model)
    if head is None:
        head = _HEADS[model] = _HeadJoints(model)
    return head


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
    head = _head_joints(model)
    qpos = scratch.qpos
    position, axes = scratch.cam_xpos[head.camera], scratch.cam_xmat[head.camera].reshape(3, 3)
    for _ in range(iterations):
        mujoco.mj_kinematics(model, scratch)
        mujoco.mj_camlight(model, scratch)
        # the target in the optical frame (x right, y down, z ahead): MuJoCo's y and z flipped
        x, y, z = (axes * OPTICAL_AXIS_SIGNS).T @ (target - position)
        qpos[head.pan_adr] = min(max(qpos[head.pan_adr] - math.atan2(x, z), head.pan_range[0]),
                                 head.pan_range[1])
        qpos[head.tilt_adr] = min(max(qpos[head.tilt_adr] + math.atan2(y, math.hypot(x, z)),
                                      head.tilt_range[0]), head.tilt_range[1])
    return float(qpos[head.pan_adr]), float(qpos[head.tilt_adr])
