"""What a network is fed: a frame brought to the networks' 320×240 and stacked into channels
(colour; the Kinect's depth and where it reads; or that depth inpainted), the same in
training and at inference. Numpy and OpenCV only."""

from __future__ import annotations

import cv2
import numpy as np

from perception.depth_completion import inpaint_fill

NET_SIZE = (320, 240)  # (width, height) every learned model sees
DEPTH_CENTRE = 1.0  # m subtracted from depths fed to a network (the table is 0.5–2 m away)
INPUTS = {"rgb": 3, "rgbd": 5, "completion": 5}  # channels of each input kind


def downsampled(rgb: np.ndarray, depth: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Colour (area-averaged) and depth (nearest reading, NaN kept) at `NET_SIZE`."""
    if rgb.shape[1::-1] == NET_SIZE:
        return np.asarray(rgb, np.uint8), np.asarray(depth, np.float32)
    small_rgb = cv2.resize(np.asarray(rgb, np.uint8), NET_SIZE, interpolation=cv2.INTER_AREA)
    small_depth = cv2.resize(np.asarray(depth, np.float32), NET_SIZE,
                             interpolation=cv2.INTER_NEAREST)
    return small_rgb, small_depth


def channels(rgb: np.ndarray, depth: np.ndarray, kind: str) -> np.ndarray:
    """(C, H, W) float32 input of `kind` ("rgb", "rgbd", "completion") from a frame already
    at `NET_SIZE` (depth in m, NaN or ≤ 0 = no reading)."""
    if kind not in INPUTS:
        raise ValueError(f"input kind must be one of {tuple(INPUTS)}, got {kind!r}")
    colour = np.asarray(rgb, np.float32).transpose(2, 0, 1) / 255.0 - 0.5
    if kind == "rgb":
        return np.ascontiguousarray(colour)
    depth = np.asarray(depth, np.float32)
    valid = np.isfinite(depth) & (depth > 0)
    if kind == "completion":
        seen = inpaint_fill(rgb, np.where(valid, depth, np.nan), np.eye(3)) if valid.any() \
            else np.full(depth.shape, DEPTH_CENTRE, np.float32)
    else:
        seen = np.where(valid, depth, DEPTH_CENTRE)
    return np.concatenate([colour, (seen - DEPTH_CENTRE)[None], valid[None].astype(np.float32)]
                          ).astype(np.float32)
