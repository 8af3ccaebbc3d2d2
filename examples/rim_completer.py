"""A plug-in depth completer, for
`transgrasp eval depth --methods examples/rim_completer.py:make_completer`:
each hole in the depth image is filled with the median depth of the readings round its rim
(glass stands on the table, so its rim's readings are mostly the table and what is behind)."""

import cv2
import numpy as np

RIM_PX = 3  # px round a hole whose readings give its depth


class RimCompleter:
    def __call__(self, rgb: np.ndarray, depth: np.ndarray, K: np.ndarray) -> np.ndarray:
        holes = ~np.isfinite(depth)
        count, labels = cv2.connectedComponents(holes.astype(np.uint8), connectivity=8)
        out = depth.astype(np.float32).copy()
        kernel = np.ones((2 * RIM_PX + 1, 2 * RIM_PX + 1), np.uint8)
        for i in range(1, count):
            hole = labels == i
            rim = (cv2.dilate(hole.astype(np.uint8), kernel) > 0) & ~holes
            if rim.any():
                out[hole] = np.median(depth[rim])
        return out


def make_completer() -> RimCompleter:
    return RimCompleter()
