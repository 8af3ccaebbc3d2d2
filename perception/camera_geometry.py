"""Pixels and camera-frame points (OpenCV / ROS optical frame: x right, y down, z ahead)."""

from __future__ import annotations

import numpy as np


def back_project(u: np.ndarray, v: np.ndarray, z: np.ndarray, K: np.ndarray) -> np.ndarray:
    """(N, 3) camera-frame points of pixels (u, v) (columns, rows) at depths z (m), computed
    in z's floating-point type."""
    z = np.asarray(z)
    fx, fy, cx, cy = (z.dtype.type(value) for value in (K[0, 0], K[1, 1], K[0, 2], K[1, 2]))
    return np.stack([(u - cx) * z / fx, (v - cy) * z / fy, z], axis=-1)
