"""Transparent-object perception on RGB-D frames (numpy + OpenCV; never imports MuJoCo)."""

from perception.rgbd_io import (RGBDFrame, check_rgbd, depth_from_millimetres,
                                depth_to_millimetres, read_intrinsics, read_rgbd, write_rgbd)

__all__ = ["RGBDFrame", "check_rgbd", "depth_from_millimetres", "depth_to_millimetres",
           "read_intrinsics", "read_rgbd", "write_rgbd"]
