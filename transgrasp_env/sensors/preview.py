"""Pictures of Kinect frames for people: depth as grey with its holes in red, side by side."""

from __future__ import annotations

import numpy as np

from transgrasp_env.sensors.frame import KinectFrame

HOLE_COLOUR = (220, 30, 30)


def depth_picture(depth: np.ndarray, near: float, far: float) -> np.ndarray:
    """(H, W, 3) uint8: near is white, far is dark grey, no reading is red."""
    scaled = np.clip((far - np.nan_to_num(depth, nan=far)) / (far - near), 0, 1)
    grey = (40 + 215 * scaled).astype(np.uint8)
    picture = np.repeat(grey[..., None], 3, axis=2)
    picture[np.isnan(depth)] = HOLE_COLOUR
    return picture


def frame_picture(frame: KinectFrame) -> np.ndarray:
    """Colour | ideal depth | sensor depth, one row."""
    ideal = frame.ground_truth.ideal_depth
    near, far = _depth_span(ideal)
    return np.concatenate([frame.rgb, depth_picture(ideal, near, far),
                           depth_picture(frame.depth, near, far)], axis=1)


def object_picture(frame: KinectFrame, index: int, margin: int = 12) -> np.ndarray:
    """`frame_picture` cropped around object `index` of the frame's ground truth."""
    rows, cols = np.nonzero(frame.ground_truth.object_ids == index)
    if len(rows) == 0:
        raise ValueError(f"object {index} is not in view")
    top, bottom = max(rows.min() - margin, 0), min(rows.max() + margin + 1, frame.height)
    left, right = max(cols.min() - margin, 0), min(cols.max() + margin + 1, frame.width)
    ideal = frame.ground_truth.ideal_depth[top:bottom, left:right]
    near, far = _depth_span(ideal)
    return np.concatenate([frame.rgb[top:bottom, left:right], depth_picture(ideal, near, far),
                           depth_picture(frame.depth[top:bottom, left:right], near, far)], axis=1)


def _depth_span(depth: np.ndarray) -> tuple[float, float]:
    valid = depth[np.isfinite(depth)]
    if valid.size == 0:
        return 0.5, 4.0
    near, far = np.percentile(valid, [1, 99])
    return float(near) - 0.02, float(far) + 0.02
