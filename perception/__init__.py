"""Transparent-object perception on RGB-D frames (numpy + OpenCV; never imports MuJoCo)."""

from perception.detection import (METHODS, Candidate, Detection, DetectionConfig, UprightModel,
                                  detect)
from perception.overlay import detection_to_json, overlay_picture
from perception.rgbd_io import (RGBDFrame, check_rgbd, depth_from_millimetres,
                                depth_to_millimetres, read_intrinsics, read_rgbd, write_rgbd)

__all__ = ["METHODS", "Candidate", "Detection", "DetectionConfig", "UprightModel", "detect",
           "detection_to_json", "overlay_picture",
           "RGBDFrame", "check_rgbd", "depth_from_millimetres", "depth_to_millimetres",
           "read_intrinsics", "read_rgbd", "write_rgbd"]
