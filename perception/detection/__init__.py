"""Transparent-object detection from an RGB-D frame (thesis §3.1 and Lysenkov's baseline)."""

from perception.detection.config import DetectionConfig
from perception.detection.detector import METHODS, Candidate, Detection, detect, make_candidate
from perception.detection.look_for import look_for
from perception.detection.model_fit import (ModelFit, Placement, explain_silhouette, explain_with,
                                              rank_models)
from perception.detection.table_plane import TablePlane, fit_table_plane

__all__ = ["METHODS", "Candidate", "Detection", "DetectionConfig", "ModelFit", "Placement",
           "TablePlane", "detect", "explain_silhouette", "explain_with", "fit_table_plane",
           "look_for", "make_candidate", "rank_models"]
