"""Transparent-object detection from an RGB-D frame (thesis §3.1 and Lysenkov's baseline)."""

from perception.detection.config import DetectionConfig
from perception.detection.detector import METHODS, Candidate, Detection, detect
from perception.detection.upright_models import UprightModel

__all__ = ["METHODS", "Candidate", "Detection", "DetectionConfig", "UprightModel", "detect"]
