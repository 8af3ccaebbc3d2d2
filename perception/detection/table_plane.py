"""The table plane, for Lysenkov's baseline filter: glass stands on the table.

The largest plane in the valid depth (RANSAC on points back-projected with K) is taken as
the table; a candidate is kept only if its centroid, cast onto that plane along its viewing
ray, falls inside the convex hull of the plane's inlier points.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import cv2
import numpy as np

from perception.camera_geometry import back_project
from perception.detection.config import DetectionConfig


@dataclass(frozen=True)
class TableFrame:
    """Up (towards the camera's side of the table) and two axes along the table, camera frame."""

    up: np.ndarray
    across: np.ndarray
    along: np.ndarray


@dataclass(frozen=True)
class TablePlane:
    """n·x + d = 0 in the camera frame (|n| = 1), and the inliers' hull in plane coordinates."""

    normal: np.ndarray  # (3,)
    offset: float
    hull: np.ndarray  # (M, 2) float32, convex hull in the plane basis (u, v)
    basis: np.ndarray  # (2, 3): u and v axes spanning the plane
    inlier_count: int

    @cached_property
    def frame(self) -> TableFrame:
        """Axes for objects standing on the table: up is the camera's side of the plane."""
        up = self.normal * (1.0 if self.offset > 0 else -1.0)
        seed = np.array([1.0, 0.0, 0.0]) if abs(up[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
        across = np.cross(up, seed)
        across /= np.linalg.norm(across)
        return TableFrame(up=up, across=across, along=np.cross(up, across))

    def to_plane(self, points: np.ndarray) -> np.ndarray:
        """(N, 3) camera points -> (N, 2) plane coordinates."""
        return points @ self.basis.T

    def height_map(self, depth: np.ndarray, K: np.ndarray) -> np.ndarray:
        """(H, W) float32 height of every reading above the plane (towards the camera), m;
        NaN where there is no reading."""
        rows, cols = np.indices(depth.shape, dtype=np.float32)
        z = np.where(np.isfinite(depth) & (depth > 0), depth, np.nan).astype(np.float32)
        points = back_project(cols, rows, z, K)
        n = self.normal.astype(np.float32)
        return (n[0] * points[..., 0] + n[1] * points[..., 1] + n[2] * points[..., 2]
                + np.float32(self.offset))

    def contains_pixel(self, u: float, v: float, K: np.ndarray) -> bool:
        """Whether the viewing ray through pixel (u, v) meets the plane inside the hull."""
        ray = np.linalg.solve(K, np.array([u, v, 1.0]))
        denom = float(self.normal @ ray)
        if abs(denom) < 1e-9:
            return False
        t = -self.offset / denom
        if t <= 0:
            return False
        uv = self.to_plane((t * ray)[None])[0].astype(np.float32)
        return cv2.pointPolygonTest(self.hull, (float(uv[0]), float(uv[1])), False) >= 0


def valid_points(depth: np.ndarray, K: np.ndarray, step: int = 1) -> tuple[np.ndarray, np.ndarray]:
    """(N, 3) camera points of the valid pixels on a `step` grid, and their (N, 2) pixels."""
    sub = depth[::step, ::step]
    with np.errstate(invalid="ignore"):
        valid = np.isfinite(sub) & (sub > 0)
    vs, us = np.nonzero(valid)
    z = sub[vs, us].astype(np.float64)
    us, vs = us * step, vs * step
    return back_project(us, vs, z, K), np.column_stack([us, vs])


def fit_plane_ransac(points: np.ndarray, config: DetectionConfig) -> tuple[np.ndarray, float] | None:
    """The plane (n, d) with most inliers within `plane_inlier_distance`, refined by SVD."""
    if len(points) < 3:
        return None
    rng = np.random.default_rng(config.plane_seed)
    sample = points[rng.choice(len(points), min(len(points), config.plane_sample_points),
                               replace=False)]
    triples = rng.integers(0, len(sample), size=(config.plane_ransac_iterations, 3))
    a, b, c = sample[triples[:, 0]], sample[triples[:, 1]], sample[triples[:, 2]]
    normals = np.cross(b - a, c - a)
    norms = np.linalg.norm(normals, axis=1)
    good = norms > 1e-12
    if not good.any():
        return None
    normals = normals[good] / norms[good, None]
    offsets = -np.einsum("ij,ij->i", normals, a[good])
    # |sample @ normals.T + offsets| < tol, counted per hypothesis: in place (one full-size
    # buffer instead of four temporaries); the same matmul call, so bit-identical distances
    distances = np.matmul(sample, normals.T)
    np.add(distances, offsets, out=distances)
    np.abs(distances, out=distances)
    counts = np.count_nonzero(distances < config.plane_inlier_distance, axis=0)
    best = int(np.argmax(counts))
    normal, offset = normals[best], offsets[best]
    inliers = sample[np.abs(sample @ normal + offset) < config.plane_inlier_distance]
    if len(inliers) >= 3:  # least-squares refinement on the inliers
        centre = inliers.mean(axis=0)
        normal = np.linalg.svd(inliers - centre, full_matrices=False)[2][2]
        offset = -float(normal @ centre)
    if offset < 0:  # orient the normal towards the camera (origin on the positive side)
        normal, offset = -normal, -offset
    return normal, float(offset)


def fit_table_plane(depth: np.ndarray, K: np.ndarray, config: DetectionConfig,
                    step: int = 4) -> TablePlane | None:
    """The largest plane in the valid depth with the convex hull of its inliers; None if none."""
    points, _ = valid_points(depth, K, step)
    fitted = fit_plane_ransac(points, config)
    if fitted is None:
        return None
    normal, offset = fitted
    inliers = points[np.abs(points @ normal + offset) < config.plane_inlier_distance]
    if len(inliers) < 3:
        return None
    u = np.cross(normal, [1.0, 0.0, 0.0])
    if np.linalg.norm(u) < 1e-6:
        u = np.cross(normal, [0.0, 1.0, 0.0])
    u /= np.linalg.norm(u)
    basis = np.stack([u, np.cross(normal, u)])
    hull = cv2.convexHull((inliers @ basis.T).astype(np.float32))
    return TablePlane(normal=normal, offset=offset, hull=hull, basis=basis,
                      inlier_count=len(inliers))
