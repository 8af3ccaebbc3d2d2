"""An independent forward-kinematics reading of a URDF (numpy only), to check the MJCF against."""

from __future__ import annotations

import xml.etree.ElementTree as ET
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from scipy.spatial.transform import Rotation


@dataclass(frozen=True)
class UrdfJoint:
    name: str
    kind: str
    parent: str
    child: str
    origin: np.ndarray  # 4x4
    axis: np.ndarray
    lower: float | None
    upper: float | None


def _origin(element: ET.Element | None) -> np.ndarray:
    pose = np.eye(4)
    if element is not None:
        xyz = [float(v) for v in element.get("xyz", "0 0 0").split()]
        rpy = [float(v) for v in element.get("rpy", "0 0 0").split()]
        pose[:3, :3] = Rotation.from_euler("xyz", rpy).as_matrix()
        pose[:3, 3] = xyz
    return pose


class UrdfKinematics:
    """Joint table and link poses of a URDF at a given joint configuration."""

    def __init__(self, path: Path) -> None:
        root = ET.parse(path).getroot()
        self.joints: dict[str, UrdfJoint] = {}
        for j in root.findall("joint"):
            limit = j.find("limit")
            has_range = limit is not None and "lower" in limit.attrib and j.get("type") != "continuous"
            self.joints[j.get("name")] = UrdfJoint(
                name=j.get("name"), kind=j.get("type"), parent=j.find("parent").get("link"),
                child=j.find("child").get("link"), origin=_origin(j.find("origin")),
                axis=np.array([float(v) for v in (j.find("axis").get("xyz") if j.find("axis")
                                                  is not None else "1 0 0").split()]),
                lower=float(limit.get("lower")) if has_range else None,
                upper=float(limit.get("upper")) if has_range else None)
        self._joint_to_child = {j.child: j for j in self.joints.values()}

    def link_pose(self, link: str, q: dict[str, float]) -> np.ndarray:
        """World pose (root link at the origin) of `link` for joint values `q` (missing = 0)."""
        pose = np.eye(4)
        while link in self._joint_to_child:
            joint = self._joint_to_child[link]
            motion = np.eye(4)
            value = q.get(joint.name, 0.0)
            if joint.kind in ("revolute", "continuous"):
                motion[:3, :3] = Rotation.from_rotvec(joint.axis * value).as_matrix()
            elif joint.kind == "prismatic":
                motion[:3, 3] = joint.axis * value
            pose = joint.origin @ motion @ pose
            link = joint.parent
        return pose
