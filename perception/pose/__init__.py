"""Recognition and pose estimation of known glass objects from their silhouettes (thesis ch. 4)."""

from perception.pose.config import PoseConfig
from perception.pose.estimate import METHODS, ObjectEstimate, estimate_poses

__all__ = ["METHODS", "ObjectEstimate", "PoseConfig", "estimate_poses"]
