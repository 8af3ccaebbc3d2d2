"""One Kinect frame: what the sensor returns, and the privileged ground truth beside it."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from perception.rgbd_io import RGBDFrame
from transgrasp_env.scene import PlacedObject


@dataclass(frozen=True)
class GroundTruth:
    """What no real sensor tells you, for evaluation only."""

    object_ids: np.ndarray  # (H, W) int16: index into `objects`, −1 where no object
    geom_ids: np.ndarray  # (H, W) int32: MuJoCo geom id of the first surface, −1 = nothing
    optical_class: np.ndarray  # (H, W) uint8: index into OPTICAL_CLASSES, 255 = nothing
    ideal_depth: np.ndarray  # (H, W) float32 m, first surface incl. glass, NaN = nothing
    depth_behind_glass: np.ndarray  # (H, W) float32 m, first non-glass surface
    objects: tuple[PlacedObject, ...]  # each as it stands at capture (pose, distance)


@dataclass(frozen=True)
class KinectFrame:
    """Colour, depth (float32 m, NaN = no reading), intrinsics, pose, ground truth."""

    rgb: np.ndarray
    depth: np.ndarray
    K: np.ndarray
    world_from_camera: np.ndarray  # 4×4, ROS optical frame
    ground_truth: GroundTruth = field(repr=False)
    ir: np.ndarray | None = field(default=None, repr=False)  # (H, W) uint8, ray-traced sensor
    def as_rgbd(self) -> RGBDFrame:
        """The frame as a real sensor would record it: colour, depth, K and pose, no truth."""
        return RGBDFrame(rgb=self.rgb, depth=self.depth, K=self.K,
                         world_from_camera=self.world_from_camera)

    @property
    def width(self) -> int:
        return self.rgb.shape[1]

    @property
    def height(self) -> int:
        return self.rgb.shape[0]
