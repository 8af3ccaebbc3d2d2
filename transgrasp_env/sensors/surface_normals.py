"""Camera-frame points and surface normals at chosen pixels of a depth image (optical frame)."""

from __future__ import annotations

import numpy as np


def back_project(depth: np.ndarray, K: np.ndarray, rows: np.ndarray, cols: np.ndarray
                 ) -> np.ndarray:
    """(N, 3) camera-frame points of the pixels (rows, cols); NaN where depth is NaN."""
    z = depth[rows, cols]
    x = (cols.astype(np.float32) - np.float32(K[0, 2])) * (z / np.float32(K[0, 0]))
    y = (rows.astype(np.float32) - np.float32(K[1, 2])) * (z / np.float32(K[1, 1]))
    return np.stack([x, y, z], axis=-1)


def surface_normals(depth: np.ndarray, K: np.ndarray, rows: np.ndarray, cols: np.ndarray
                    ) -> tuple[np.ndarray, np.ndarray]:
    """Points (N, 3) and unit normals (N, 3) facing the camera at pixels (rows, cols).

    For P(u, v) = Z(u, v)·K⁻¹(u, v, 1), the normal ∂P/∂u × ∂P/∂v is proportional to
    (fx·Z_u, fy·Z_v, −(u − cx)·Z_u − (v − cy)·Z_v − Z) — facing the camera — with Z_u, Z_v
    central differences of the depth. Where a neighbour has no depth the normal is NaN.
    """
    height, width = depth.shape
    fx, fy, cx, cy = (np.float32(v) for v in (K[0, 0], K[1, 1], K[0, 2], K[1, 2]))
    z_u = (depth[rows, np.minimum(cols + 1, width - 1)] - depth[rows, np.maximum(cols - 1, 0)])
    z_v = (depth[np.minimum(rows + 1, height - 1), cols] - depth[np.maximum(rows - 1, 0), cols])
    z_u *= np.float32(0.5)
    z_v *= np.float32(0.5)
    z = depth[rows, cols]
    u = cols.astype(np.float32) - cx
    v = rows.astype(np.float32) - cy
    normals = np.stack([fx * z_u, fy * z_v, -(u * z_u + v * z_v + z)], axis=-1)
    with np.errstate(invalid="ignore", divide="ignore"):
        normals /= np.sqrt(np.einsum("ij,ij->i", normals, normals))[:, None]
    points = np.stack([u * (z / fx), v * (z / fy), z], axis=-1)
    return points, normals


def incidence_cosine(points: np.ndarray, normals: np.ndarray) -> np.ndarray:
    """|cos| of the angle between each viewing ray and its surface normal (N,)."""
    with np.errstate(invalid="ignore", divide="ignore"):
        rays = points / np.sqrt(np.einsum("ij,ij->i", points, points))[:, None]
        return np.abs(np.einsum("ij,ij->i", normals, rays))
