"""A plug-in pose estimator, for
`transgrasp eval pose --methods ours examples/fit_only_estimator.py:make_estimator`:
the detector's first guess alone — each candidate the model whose upright silhouette fits it
best, standing where its lowest pixel meets the table — without the refinement that `ours`
adds: what the refinement is worth."""

import numpy as np

from perception import ObjectEstimate, detect


class FitOnlyEstimator:
    def __call__(self, rgb: np.ndarray, depth: np.ndarray, K: np.ndarray, models) -> list:
        detection = detect(rgb, depth, K, models=models)
        return [ObjectEstimate(c.placement.model.name, c.placement.camera_from_object,
                               c.placement.iou, c.mask)
                for c in detection.candidates if c.placement is not None]


def make_estimator() -> FitOnlyEstimator:
    return FitOnlyEstimator()
