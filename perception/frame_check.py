"""One check of an RGB-D input (colour, depth, intrinsics, camera pose) for every entry point.

Inputs that pass for other inputs are refused here, naming what is wrong: depth in
millimetres where metres are meant, a K that is not a pinhole camera's or whose principal
point lies far outside the image (the model fit would search for minutes), an image too
small to hold an object, a pose that is not rigid.
"""

from __future__ import annotations

import numpy as np

MIN_SIDE = 16  # px: the smallest image side perception works on
MAX_MEDIAN_DEPTH = 20.0  # m: above this the depth is not in metres (a Kinect reads to ~4 m)
PRINCIPAL_MARGIN = 0.25  # of the image size: how far outside it the principal point may lie


def check_rgbd(rgb: np.ndarray, depth: np.ndarray, K: np.ndarray) -> None:
    """Raises TypeError/ValueError naming what is wrong with an RGB-D input: rgb (H, W, 3)
    uint8, depth (H, W) float metres (NaN or 0 = no reading), K a camera matrix for it."""
    if not isinstance(rgb, np.ndarray) or rgb.dtype != np.uint8:
        raise TypeError(f"rgb must be a uint8 array, got {getattr(rgb, 'dtype', type(rgb))}")
    if rgb.ndim != 3 or rgb.shape[2] != 3:
        raise ValueError(f"rgb must have shape (H, W, 3), got {rgb.shape}")
    if min(rgb.shape[:2]) < MIN_SIDE:
        raise ValueError(f"rgb must be at least {MIN_SIDE}x{MIN_SIDE} px, got "
                         f"{rgb.shape[1]}x{rgb.shape[0]}")
    if not isinstance(depth, np.ndarray) or depth.dtype not in (np.float32, np.float64):
        raise TypeError(f"depth must be a float32 array in metres, got "
                        f"{getattr(depth, 'dtype', type(depth))}")
    if depth.shape != rgb.shape[:2]:
        raise ValueError(f"depth must have the colour image's shape {rgb.shape[:2]}, "
                         f"got {depth.shape}")
    check_depth_metres(depth)
    check_intrinsics(K, rgb.shape[1], rgb.shape[0])


def check_depth_metres(depth: np.ndarray) -> None:
    """Raises ValueError where valid depth is negative or its median is above
    `MAX_DEPTH_MEDIAN` (millimetres passed as metres)."""
    valid = depth[np.isfinite(depth) & (depth != 0)]
    if not valid.size:
        return
    if valid.min() < 0:
        raise ValueError(f"depth must be non-negative metres, got values down to "
                         f"{float(valid.min()):.3g}")
    median = float(np.median(valid))
    if median > MAX_MEDIAN_DEPTH:
        raise ValueError(f"depth must be in metres: its median valid value is {median:.4g}, "
                         f"above {MAX_MEDIAN_DEPTH:g} m (millimetres? divide by 1000)")


def check_intrinsics(K: np.ndarray, width: int, height: int) -> None:
    """Raises ValueError unless K is finite, upper-triangular with K[2, 2] = 1 and positive
    focal lengths, its principal point inside the width×height image (or within
    `PRINCIPAL_MARGIN` of its size outside)."""
    K = np.asarray(K, dtype=float) if np.ndim(K) == 2 else np.asarray(K)
    if K.shape != (3, 3) or not np.all(np.isfinite(K)):
        raise ValueError(f"K must be a finite 3x3 intrinsic matrix, got {np.asarray(K).tolist()}")
    if K[0, 0] <= 0 or K[1, 1] <= 0:
        raise ValueError(f"K must have positive focal lengths K[0,0], K[1,1], got "
                         f"{K[0, 0]}, {K[1, 1]}")
    if K[1, 0] != 0 or K[2, 0] != 0 or K[2, 1] != 0 or not np.isclose(K[2, 2], 1.0):
        raise ValueError(f"K must be upper-triangular with K[2,2] = 1 "
                         f"([[fx, s, cx], [0, fy, cy], [0, 0, 1]]), got {K.tolist()}")
    cx, cy = K[0, 2], K[1, 2]
    if not (-PRINCIPAL_MARGIN * width <= cx <= (1 + PRINCIPAL_MARGIN) * width
            and -PRINCIPAL_MARGIN * height <= cy <= (1 + PRINCIPAL_MARGIN) * height):
        raise ValueError(f"K's principal point ({cx:g}, {cy:g}) lies far outside the "
                         f"{width}x{height} image: is K for this image size?")


def check_pose(pose: np.ndarray, name: str = "world_from_camera") -> np.ndarray:
    """`pose` as a 4x4 float array; ValueError unless it is a finite rigid transform."""
    pose = np.asarray(pose, dtype=float)
    if pose.shape != (4, 4) or not np.all(np.isfinite(pose)):
        raise ValueError(f"{name} must be a finite 4x4 pose, got shape {pose.shape}")
    rotation = pose[:3, :3]
    if (not np.allclose(pose[3], [0, 0, 0, 1]) or not np.allclose(rotation.T @ rotation,
                                                                    np.eye(3), atol=1e-4)
            or np.linalg.det(rotation) <= 0):
        raise ValueError(f"{name} must be a rigid transform (a rotation, a translation, last "
                         f"row 0 0 0 1), got {pose.tolist()}")
    return pose
