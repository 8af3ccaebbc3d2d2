"""Transparent-object detection from an RGB-D frame (thesis §3.1 and Lysenkov's baseline)."""

from perception.detection.config import DetectionConfig
from perception.detection.detector import METHODS, Candidate, Detection, detect
from perception.detection.model_fit import ModelFit, Placement, explain_silhouette, rank_models
from perception.detection.table_plane import TablePlane, fit_table_plane

__all__ = ["METHODS", "Candidate", "Detection", "DetectionConfig", "ModelFit", "Placement",
           "TablePlane", "detect", "explain_silhouette", "fit_table_plane", "rank_models"]
