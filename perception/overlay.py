"""Pictures and JSON of a detection (green silhouettes on the colour image, thesis Fig. 6.3)
and of pose estimates (the fitted models outlined and named)."""

from __future__ import annotations

from collections.abc import Sequence

import cv2
import numpy as np

from perception.detection import Detection
from perception.pose import ObjectEstimate
from perception.pose_model import PoseModel, silhouette

REJECTED_RGB = (255, 0, 0)
ACCEPTED_RGB = (0, 255, 0)


def overlay_picture(rgb: np.ndarray, detection: Detection, show_rejected: bool = True,
                    fill_alpha: float = 0.25) -> np.ndarray:
    """uint8 RGB copy of `rgb`: accepted silhouettes lightly filled and outlined in green,
    rejected ones (optionally) outlined thinly in red."""
    if not isinstance(rgb, np.ndarray) or rgb.dtype != np.uint8 or rgb.ndim != 3:
        raise TypeError(f"rgb must be an (H, W, 3) uint8 array, got {getattr(rgb, 'dtype', rgb)}")
    picture = rgb.copy()
    if show_rejected:
        for candidate, _ in detection.rejected:
            if len(candidate.contour):
                cv2.polylines(picture, [candidate.contour.reshape(-1, 1, 2)], True,
                              REJECTED_RGB, 1, cv2.LINE_AA)
    if detection.candidates and fill_alpha > 0:
        fill = np.zeros(rgb.shape[:2], bool)
        for candidate in detection.candidates:
            fill |= candidate.mask
        tint = np.array(ACCEPTED_RGB, np.float32)
        picture[fill] = ((1 - fill_alpha) * picture[fill] + fill_alpha * tint).astype(np.uint8)
    for candidate in detection.candidates:
        if len(candidate.contour):
            cv2.polylines(picture, [candidate.contour.reshape(-1, 1, 2)], True,
                          ACCEPTED_RGB, 2, cv2.LINE_AA)
    return picture


def _candidate_json(candidate) -> dict:
    return {"bbox": [int(v) for v in candidate.bbox],
            "area": int(candidate.area),
            "contour": candidate.contour.astype(int).tolist(),
            "scores": {k: float(v) for k, v in candidate.scores.items()}}


def detection_to_json(detection: Detection) -> dict:
    """Plain-JSON view: accepted candidates, rejected ones with reasons, stage timings (s)."""
    return {"candidates": [_candidate_json(c) for c in detection.candidates],
            "rejected": [dict(_candidate_json(c), reason=reason)
                         for c, reason in detection.rejected],
            "timings": {k: float(v) for k, v in detection.timings.items()}}


ESTIMATE_RGB = (255, 200, 0)


def pose_picture(rgb: np.ndarray, estimates: Sequence[ObjectEstimate],
                 models: Sequence[PoseModel], K: np.ndarray) -> np.ndarray:
    """uint8 RGB copy of `rgb` with each estimate's model outlined where it was placed, and
    its name and score beside it."""
    picture = rgb.copy()
    by_name = {model.name: model for model in models}
    for estimate in estimates:
        model = by_name.get(estimate.model)
        if model is None:
            raise ValueError(f"estimate of {estimate.model!r}, which is not among the models")
        shape, (row, col) = silhouette(model, estimate.camera_from_object, K)
        contours, _ = cv2.findContours(shape.astype(np.uint8), cv2.RETR_EXTERNAL,
                                       cv2.CHAIN_APPROX_SIMPLE, offset=(col, row))
        cv2.polylines(picture, contours, True, ESTIMATE_RGB, 1, cv2.LINE_AA)
        label = f"{estimate.model} {estimate.score:.2f}"
        origin = (max(col, 0), max(row - 4, 10))
        cv2.putText(picture, label, origin, cv2.FONT_HERSHEY_SIMPLEX, 0.35, (0, 0, 0), 2,
                    cv2.LINE_AA)
        cv2.putText(picture, label, origin, cv2.FONT_HERSHEY_SIMPLEX, 0.35, ESTIMATE_RGB, 1,
                    cv2.LINE_AA)
    return picture


def estimates_to_json(estimates: Sequence[ObjectEstimate]) -> list[dict]:
    """Plain-JSON view of pose estimates: model, score, 4×4 camera_from_object, runners-up."""
    return [{"model": e.model, "score": float(e.score), "method": e.method,
             "camera_from_object": np.round(e.camera_from_object, 6).tolist(),
             "alternatives": [{"model": name, "score": float(score)}
                              for name, score in e.alternatives]} for e in estimates]
