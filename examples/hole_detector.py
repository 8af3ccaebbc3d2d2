"""A plug-in detector, for
`transgrasp eval detection --methods examples/hole_detector.py:make_detector`:
every large hole in the depth image is taken for a glass object (the Kinect reads no depth
through glass, nor on dark or shiny things: a floor for what a real detector must beat)."""

import cv2
import numpy as np

from perception import Detection, make_candidate

MIN_AREA = 200  # px at 640×480


class HoleDetector:
    """Each connected region of missing depth of at least `MIN_AREA` pixels (scaled to the
    frame's size) is one candidate."""

    def __call__(self, rgb: np.ndarray, depth: np.ndarray, K: np.ndarray) -> Detection:
        holes = (~np.isfinite(depth)).astype(np.uint8)
        count, labels, stats, _ = cv2.connectedComponentsWithStats(holes, connectivity=8)
        min_area = MIN_AREA * depth.size / (640 * 480)
        candidates = tuple(make_candidate(labels == i, {"area": float(stats[i, cv2.CC_STAT_AREA])})
                           for i in range(1, count) if stats[i, cv2.CC_STAT_AREA] >= min_area)
        return Detection(candidates=candidates, rejected=(), timings={})


def make_detector() -> HoleDetector:
    return HoleDetector()
