"""Known glass objects as the detector can use them: upright surfaces of revolution.

A model is the outer profile r(z) of an object standing on its foot. On a frame, with the
table plane and K, its silhouette at any place on the table is the union of the projected
frustums between consecutive profile rings — what `silhouette` draws. Models come from
the caller (for the simulator's objects: `transgrasp_env.objects.upright_model`), so
that the detector itself stays model-free unless it is given some.
"""

from __future__ import annotations

from dataclasses import dataclass

import cv2
import numpy as np

from perception.detection.table_plane import TableFrame, TablePlane

RING_POINTS = 16  # points around each profile ring: a 16-gon is within 2 % of the circle


@dataclass(frozen=True)
class UprightModel:
    """An object standing upright: outer radius r (m) at height z (m), from the foot (z = 0)
    to the top, as (N, 2) points [r, z] with z increasing."""

    name: str
    profile: np.ndarray

    def __post_init__(self) -> None:
        profile = np.asarray(self.profile, dtype=float)
        if profile.ndim != 2 or profile.shape[1] != 2 or len(profile) < 2:
            raise ValueError(f"UprightModel {self.name!r}: profile must be (N >= 2, 2) [r, z] "
                             f"points, got shape {profile.shape}")
        if np.any(profile[:, 0] < 0) or np.any(np.diff(profile[:, 1]) < 0):
            raise ValueError(f"UprightModel {self.name!r}: radii must be >= 0 and heights "
                             "non-decreasing")
        object.__setattr__(self, "profile", profile)

    @property
    def foot_radius(self) -> float:
        return float(self.profile[0, 0])


def feet_behind_pixel(u: float, v: float, plane: TablePlane, K: np.ndarray,
                      radii: np.ndarray, frame: TableFrame) -> np.ndarray | None:
    """(N, 3) centres (camera frame) of feet of `radii` whose nearest point is seen at pixel
    (u, v) — the lowest pixel of an upright object's silhouette is the front of its foot —
    or None when that pixel does not look at the table."""
    ray = np.array([(u - K[0, 2] - K[0, 1] * (v - K[1, 2]) / K[1, 1]) / K[0, 0],
                    (v - K[1, 2]) / K[1, 1], 1.0])
    denom = float(plane.normal @ ray)
    if abs(denom) < 1e-9:
        return None
    point = (-plane.offset / denom) * ray
    if point[2] <= 0:
        return None
    away = point - (point @ frame.up) * frame.up  # from the camera, along the table
    return point + np.asarray(radii, dtype=float)[:, None] * (away / np.linalg.norm(away))


def silhouette(model: UprightModel, foot: np.ndarray, frame: TableFrame, K: np.ndarray,
               scale: float = 1.0) -> tuple[np.ndarray, tuple[int, int]]:
    """Silhouette of `model` standing with its foot centre at `foot`, in an image whose pixels
    are the frame's times `scale`: a bool mask cropped to its box, and the box's top-left
    (row, col) in that image."""
    angles = np.linspace(0.0, 2 * np.pi, RING_POINTS, endpoint=False)
    ring = np.cos(angles)[:, None] * frame.across + np.sin(angles)[:, None] * frame.along
    radius, height = model.profile[:, 0], model.profile[:, 1]
    points = (foot + height[:, None, None] * frame.up
              + radius[:, None, None] * ring[None])  # (N, RING_POINTS, 3)
    projected = points @ np.asarray(K, dtype=float).T
    pixels = np.round(scale * projected[..., :2] / projected[..., 2:3]).astype(np.int32)
    low = pixels.reshape(-1, 2).min(axis=0)
    pixels -= low
    high = pixels.reshape(-1, 2).max(axis=0)
    out = np.zeros((high[1] + 1, high[0] + 1), np.uint8)
    for i in range(len(height) - 1):
        cv2.fillConvexPoly(out, cv2.convexHull(pixels[i:i + 2].reshape(-1, 2)), 1)
    return out.astype(bool), (int(low[1]), int(low[0]))
