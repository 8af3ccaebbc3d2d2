"""Baselines for filling the depth a Kinect could not read, behind `DepthCompleter`: the raw
depth (holes left), each hole pixel from its nearest reading, and OpenCV's inpainting
(Navier–Stokes: OpenCV's Telea method overshoots by metres on float depth)."""

from __future__ import annotations

import cv2
import numpy as np
from scipy import ndimage

INPAINT_RADIUS_PX = 5  # px round a hole pixel that the inpainting draws on


def raw_depth(rgb: np.ndarray, depth: np.ndarray, K: np.ndarray) -> np.ndarray:
    """The sensor's depth as it is: holes stay NaN (scored where it reads, with coverage)."""
    return np.asarray(depth, np.float32).copy()


def nearest_fill(rgb: np.ndarray, depth: np.ndarray, K: np.ndarray) -> np.ndarray:
    """Each hole pixel takes the depth of the nearest pixel with a reading."""
    depth = np.asarray(depth, np.float32)
    holes = ~np.isfinite(depth) | (depth <= 0)
    if holes.all():
        return np.full(depth.shape, np.nan, np.float32)
    _, (rows, cols) = ndimage.distance_transform_edt(holes, return_indices=True)
    return depth[rows, cols]


def inpaint_fill(rgb: np.ndarray, depth: np.ndarray, K: np.ndarray) -> np.ndarray:
    """Holes filled by OpenCV's Navier–Stokes inpainting of the depth image (float32
    metres), kept within the range of the readings."""
    depth = np.asarray(depth, np.float32)
    holes = ~np.isfinite(depth) | (depth <= 0)
    if holes.all():
        return np.full(depth.shape, np.nan, np.float32)
    filled = cv2.inpaint(np.where(holes, 0.0, depth).astype(np.float32),
                         holes.astype(np.uint8), INPAINT_RADIUS_PX, cv2.INPAINT_NS)
    filled = np.clip(filled, depth[~holes].min(), depth[~holes].max())
    return np.where(holes, filled, depth).astype(np.float32)


COMPLETERS = {"raw": raw_depth, "nearest": nearest_fill, "inpaint": inpaint_fill}
