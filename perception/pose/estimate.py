"""Pose estimation and recognition of known glass objects in one RGB-D frame (thesis ch. 4)."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field

import cv2
import numpy as np

from perception.detection import Detection, DetectionConfig, detect, fit_table_plane
from perception.pose.config import PoseConfig
from perception.pose.thesis import estimate_thesis
from perception.pose.upright import estimate_upright, unseen
from perception.pose_model import PoseModel, checked_models
from perception.frame_check import check_rgbd

METHODS = ("ours", "thesis")


@dataclass(frozen=True)
class ObjectEstimate:
    """One detected glass object, recognised and placed.

    `camera_from_object`: the object frame (bottom face centre, z up along its axis) in the
    camera's optical frame (x right, y down, z ahead), metres. `score` in [0, 1], higher
    better: for "ours" the IoU of the model's silhouette with the observed one (less a little
    for the share of it that must be hidden to fit), for
    "thesis" 1 / (1 + chamfer distance in px). `alternatives`: the next-best models and
    their scores.
    """

    model: str
    camera_from_object: np.ndarray = field(repr=False)
    score: float
    mask: np.ndarray = field(repr=False)
    alternatives: tuple[tuple[str, float], ...] = ()
    method: str = "ours"


def _in_front(candidate, candidates) -> np.ndarray:
    """The other detected glass that stands in front of `candidate`: on a table seen from
    above, an object whose silhouette reaches lower in the image stands nearer."""
    bottom = candidate.bbox[1] + candidate.bbox[3]
    out = np.zeros(candidate.mask.shape, bool)
    for other in candidates:
        if other is not candidate and other.bbox[1] + other.bbox[3] > bottom:
            out |= other.mask
    return out


def estimate_poses(rgb: np.ndarray, depth: np.ndarray, K: np.ndarray,
                   models: Sequence[PoseModel], method: str = "ours",
                   detection: Detection | None = None, config: PoseConfig | None = None,
                   detection_config: DetectionConfig | None = None) -> list[ObjectEstimate]:
    """Which of `models` each detected glass object is, and where it stands.

    Runs the thesis detection method with the models (which splits overlapping glass
    between them) unless `detection` is given; estimates one pose per accepted candidate
    with `method` ("ours": upright on the fitted table; "thesis": templates, Procrustes,
    weak perspective, LM-ICP and the table constraint). Works on any RGB-D frame: depth
    float32 metres, NaN or 0 = no reading.
    """
    if method not in METHODS:
        raise ValueError(f"method must be one of {METHODS}, got {method!r}")
    if config is not None and not isinstance(config, PoseConfig):
        raise TypeError(f"config must be a PoseConfig, got {type(config).__name__}")
    models = checked_models(models, at_least_one=True)
    check_rgbd(rgb, depth, K)
    K = np.asarray(K, dtype=np.float64)
    config = config or PoseConfig()
    detection_config = detection_config or DetectionConfig()
    if detection is None:
        detection = detect(rgb, depth, K, method="thesis", config=detection_config,
                           models=models)
    plane = detection.table if detection.table is not None else fit_table_plane(
        depth, K, detection_config)
    if plane is None:
        return []
    if method == "ours":
        with np.errstate(invalid="ignore"):
            surfaces = plane.height_map(depth, K) > config.surface_height
    grey = cv2.cvtColor(rgb, cv2.COLOR_RGB2GRAY) if method == "thesis" else None
    estimates = []
    for candidate in detection.candidates:
        if method == "ours":
            in_front = _in_front(candidate, detection.candidates)
            ranked = estimate_upright(candidate.mask, candidate.bbox,
                                      unseen(candidate.mask, depth, in_front, surfaces), plane,
                                      K, models, config, detection_config, candidate.placement)
        else:
            ranked = estimate_thesis(candidate.mask, grey, K, plane, models, config)
        if not ranked:
            continue
        best, pose, score = ranked[0]
        estimates.append(ObjectEstimate(
            model=best.name, camera_from_object=pose, score=float(score), mask=candidate.mask,
            alternatives=tuple((m.name, float(s)) for m, _, s in ranked[1:1 + config.alternatives]),
            method=method))
    return estimates
