"""Transparent-object perception on RGB-D frames (numpy + OpenCV; never imports MuJoCo)."""

from perception.detection import (METHODS, Candidate, Detection, DetectionConfig, detect,
                                  make_candidate)
from perception.frame_check import check_intrinsics, check_pose, check_rgbd
from perception.occupancy import Cylinder, occupied_cylinders
from perception.overlay import detection_to_json, estimates_to_json, overlay_picture, pose_picture
from perception.pose import ObjectEstimate, PoseConfig, estimate_poses
from perception.pose_model import PoseModel
from perception.rgbd_io import (RGBDFrame, depth_from_millimetres,
                                depth_to_millimetres, read_intrinsics, read_rgbd, write_rgbd)
from perception.methods import DepthCompleter, Detector, MethodError, PoseEstimator
from perception.depth_metrics import depth_errors

__all__ = ["METHODS", "Candidate", "Cylinder", "DepthCompleter", "Detection", "DetectionConfig",
           "Detector", "MethodError", "ObjectEstimate", "PoseEstimator", "depth_errors",
           "PoseConfig", "occupied_cylinders",
           "PoseModel", "detect", "make_candidate", "detection_to_json", "estimate_poses",
           "estimates_to_json",
           "overlay_picture", "pose_picture",
           "RGBDFrame", "check_intrinsics", "check_pose", "check_rgbd", "depth_from_millimetres",
           "depth_to_millimetres", "read_intrinsics", "read_rgbd", "write_rgbd"]
