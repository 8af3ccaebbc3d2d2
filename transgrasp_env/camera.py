"""Camera intrinsics and poses in the conventions perception expects (OpenCV / ROS optical).

MuJoCo cameras look down −z with y up; ROS optical frames look down +z with y down.
This module is the one place that converts between the two.
"""

from __future__ import annotations

import math

import mujoco
import numpy as np

MUJOCO_TO_OPTICAL = np.diag([1.0, -1.0, -1.0])
OPTICAL_AXIS_SIGNS = np.diag(MUJOCO_TO_OPTICAL).copy()  # R @ MUJOCO_TO_OPTICAL, per column


def _camera_id(model: mujoco.MjModel, camera: str | int) -> int:
    if isinstance(camera, (int, np.integer)):
        if not 0 <= camera < model.ncam:
            raise ValueError(f"camera index {camera} out of range: the model has {model.ncam}")
        return int(camera)
    cam_id = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_CAMERA, camera)
    if cam_id < 0:
        names = [model.camera(i).name for i in range(model.ncam)]
        raise ValueError(f"camera {camera!r} does not exist; the model has {names}")
    return cam_id


def camera_intrinsics(model: mujoco.MjModel, camera: str | int, width: int, height: int
                      ) -> np.ndarray:
    """K (3×3) of `camera` rendered at width×height; pixel centres at integer coordinates."""
    if width <= 0 or height <= 0:
        raise ValueError(f"image size must be positive, got width={width}, height={height}")
    cam = _camera_id(model, camera)
    sensor_w, sensor_h = model.cam_sensorsize[cam]
    if sensor_w > 0 and sensor_h > 0:
        focal_x, focal_y, offset_x, offset_y = model.cam_intrinsic[cam]
        native_w, native_h = model.cam_resolution[cam]
        if abs(width * native_h - height * native_w) > max(native_w, native_h) * 1e-6 * width:
            raise ValueError(
                f"camera {model.camera(cam).name!r} has a {native_w}x{native_h} sensor: render it "
                f"at the same aspect ratio, not {width}x{height}")
        fx, fy = focal_x / sensor_w * width, focal_y / sensor_h * height
        cx = width / 2 + offset_x / sensor_w * width
        cy = height / 2 + offset_y / sensor_h * height
    else:
        fy = height / 2 / math.tan(math.radians(model.cam_fovy[cam]) / 2)
        fx, cx, cy = fy, width / 2, height / 2
    return np.array([[fx, 0.0, cx - 0.5], [0.0, fy, cy - 0.5], [0.0, 0.0, 1.0]])


def camera_pose_optical(model: mujoco.MjModel, data: mujoco.MjData, camera: str | int
                        ) -> np.ndarray:
    """World-from-camera 4×4 pose of `camera` in the optical convention (x right, y down, z ahead)."""
    cam = _camera_id(model, camera)
    pose = np.eye(4)
    pose[:3, :3] = data.cam_xmat[cam].reshape(3, 3) * OPTICAL_AXIS_SIGNS
    pose[:3, 3] = data.cam_xpos[cam]
    return pose


def project_points(points_world: np.ndarray, K: np.ndarray, world_from_camera: np.ndarray
                   ) -> tuple[np.ndarray, np.ndarray]:
    """Pixel coordinates (N×2) and optical-frame depth (N,) of world points."""
    points = np.asarray(points_world, dtype=float).reshape(-1, 3)
    rotation, origin = world_from_camera[:3, :3], world_from_camera[:3, 3]
    in_camera = (points - origin) @ rotation
    depth = in_camera[:, 2]
    pixels = (in_camera @ K.T)[:, :2] / depth[:, None]
    return pixels, depth
