"""Our estimator: known objects standing on the table, placed to overlap the silhouette best.

Glass stands on the table, and the Kinect does give the table: the readings around the
glass, and those seen through it, fit its plane. So an object's pose has two unknowns
(three for a model that is not a solid of revolution): where its foot stands on that
plane, and its yaw. The detector's model fit (`rank_models`, template matching at a
reduced size) gives each model its first place; the best `refine_models` are refined at
full resolution by Nelder–Mead on the overlap (IoU) of the model's exact silhouette with
the observed one, the silhouette drawn at 2× so that the overlap varies nearly smoothly
with the pose. Pixels that cannot show the object are left out of the overlap (`unseen`):
other detected glass, holes that are not the silhouette's own, readings on other objects'
surfaces — an object behind another is judged on what shows of it; of two that explain
what shows, the one that needs less of itself hidden is preferred (`unseen_penalty`). The model that overlaps best is the
object; its IoU is the score.
"""

from __future__ import annotations

from collections.abc import Sequence

import cv2
import numpy as np
from scipy.optimize import minimize

from perception.detection.config import DetectionConfig
from perception.detection.model_fit import Placement, rank_models
from perception.detection.table_plane import TablePlane
from perception.pose.config import PoseConfig
from perception.pose_model import PoseModel, draw_polygons, silhouette_polygons, upright_pose

SUPERSAMPLE = 2  # the silhouette is drawn at this many times the image's resolution


class _Overlap:
    """IoU of a model's silhouette, drawn at `SUPERSAMPLE`× (quarter-pixel area steps, so
    that the overlap varies nearly smoothly with the pose), with an observed mask, in a
    window round it; pixels flagged `unseen` count for neither side."""

    def __init__(self, mask: np.ndarray, unseen: np.ndarray, K: np.ndarray,
                 unseen_penalty: float = 0.0) -> None:
        rows, cols = np.nonzero(mask)
        height, width = mask.shape
        margin = int(0.5 * max(np.ptp(rows), np.ptp(cols))) + 10  # room to move and be wrong
        r0, c0 = max(rows.min() - margin, 0), max(cols.min() - margin, 0)
        r1, c1 = min(rows.max() + margin + 1, height), min(cols.max() + margin + 1, width)
        n = SUPERSAMPLE

        def fine(image: np.ndarray) -> np.ndarray:
            return np.repeat(np.repeat(image[r0:r1, c0:c1], n, 0), n, 1).view(np.uint8)

        self.counted = fine(~unseen | mask)
        self.observed = fine(mask)
        self.observed_area = int(np.count_nonzero(self.observed))
        self.buffer = np.zeros(self.observed.shape, np.uint8)
        self.offset = np.array([c0 * n, r0 * n])
        self.K = K
        self.unseen_penalty = unseen_penalty

    def iou(self, model: PoseModel, pose: np.ndarray) -> float:
        polygons = silhouette_polygons(model, pose, self.K, SUPERSAMPLE)
        corners = np.concatenate(polygons) - self.offset
        height, width = self.buffer.shape
        x0, y0 = np.maximum(corners.min(axis=0), 0)
        x1, y1 = np.minimum(corners.max(axis=0) + 1, (width, height))
        if x1 <= x0 or y1 <= y0:
            return 0.0
        drawn = self.buffer[y0:y1, x0:x1]  # only where the silhouette can be
        drawn[:] = 0
        draw_polygons(drawn, polygons, tuple(self.offset + (x0, y0)))
        area = cv2.countNonZero(cv2.bitwise_and(drawn, self.counted[y0:y1, x0:x1]))
        inter = cv2.countNonZero(cv2.bitwise_and(drawn, self.observed[y0:y1, x0:x1]))
        union = area + self.observed_area - inter
        if not union:
            return 0.0
        hidden = 1.0 - area / max(cv2.countNonZero(drawn), 1)  # of the silhouette, unseen
        return inter / union - self.unseen_penalty * hidden


def refine_on_table(model: PoseModel, start: np.ndarray, plane: TablePlane, overlap: _Overlap,
                    config: PoseConfig) -> tuple[np.ndarray, float]:
    """(pose, IoU): `start` (upright on the table) moved along the table (and turned about
    its axis, for a model that is not a solid of revolution) to overlap best."""
    frame = plane.frame
    foot = start[:3, 3]
    yaw0 = float(np.arctan2(start[:3, 0] @ frame.along, start[:3, 0] @ frame.across))

    def pose(x: np.ndarray) -> np.ndarray:
        yaw = yaw0 + (x[2] if len(x) > 2 else 0.0)
        return upright_pose(foot + x[0] * frame.across + x[1] * frame.along, frame, yaw)

    step = config.refine_step
    simplex = [[0.0, 0.0], [step, 0.0], [0.0, step]]
    if not model.symmetric:
        simplex = [[*v, 0.0] for v in simplex] + [[0.0, 0.0, config.yaw_step]]
    result = minimize(lambda x: -overlap.iou(model, pose(x)), np.zeros(len(simplex[0])),
                      method="Nelder-Mead",
                      options={"initial_simplex": np.array(simplex),
                               "maxfev": config.refine_evaluations, "xatol": 2e-4,
                               "fatol": 1e-4})
    return pose(result.x), float(-result.fun)


def unseen(mask: np.ndarray, depth: np.ndarray, others: np.ndarray,
           surfaces: np.ndarray) -> np.ndarray:
    """Pixels that tell nothing about whether a glass object covers them: other detected
    glass, holes that are not this silhouette's (another object's, or the sensor's), and
    readings on an object's surface (what stands in front hides the glass, what stands
    behind may show through it)."""
    with np.errstate(invalid="ignore"):
        holes = ~(depth > 0)  # NaN or 0: no reading
    return (others | holes | surfaces) & ~mask


def estimate_upright(mask: np.ndarray, bbox: tuple[int, int, int, int], unseen_: np.ndarray,
                     plane: TablePlane, K: np.ndarray, models: Sequence[PoseModel],
                     config: PoseConfig, detection_config: DetectionConfig,
                     hint: Placement | None = None) -> list[tuple[PoseModel, np.ndarray, float]]:
    """Each refined model's pose for one silhouette, best first: (model, camera_from_object,
    IoU). `unseen_`: pixels that cannot show the object (see `unseen`). `hint`, the
    detector's own placement for this silhouette (it split it from an overlapping
    neighbour), is refined first."""
    ranked = rank_models(mask, bbox, plane, K, models, detection_config)
    if hint is not None:
        ranked = [hint] + [p for p in ranked if p.model.name != hint.model.name]
    overlap = _Overlap(mask, unseen_, K, config.unseen_penalty)
    refined = []
    for placement in ranked[:config.refine_models]:
        if placement.iou < config.refine_min_fit and placement is not hint:
            continue
        pose, iou = refine_on_table(placement.model, placement.camera_from_object, plane,
                                    overlap, config)
        refined.append((placement.model, pose, iou))
    refined.sort(key=lambda item: -item[2])
    # models not refined keep their coarse fit, behind every refined one
    floor = refined[-1][2] if refined else 1.0
    done = {model.name for model, _, _ in refined}
    return refined + [(p.model, p.camera_from_object, min(p.iou, floor)) for p in ranked
                      if p.model.name not in done]
