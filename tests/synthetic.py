"""Synthetic inputs that several test files share (no simulator)."""

from __future__ import annotations

import numpy as np

from perception.detection import TablePlane


def tilted_table() -> TablePlane:
    """A table plane seen by a head camera tilted 35° down, 0.8 m away, its hull covering
    the whole view."""
    normal = np.array([0.0, -np.cos(np.radians(35)), -np.sin(np.radians(35))])
    basis = np.array([[1.0, 0.0, 0.0], np.cross(normal, [1.0, 0.0, 0.0])])
    hull = np.array([[-9, -9], [9, -9], [9, 9], [-9, 9]], np.float32)
    return TablePlane(normal=normal, offset=0.8, hull=hull, basis=basis, inlier_count=1000)
