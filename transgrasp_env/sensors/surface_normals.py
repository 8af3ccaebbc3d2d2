"""Camera-frame points and surface normals at chosen pixels of a depth image (optical frame)."""

from __future__ import annotations

import math

import numpy as np
from numba import njit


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
    fx, fy, cx, cy = (np.float32(v) for v in (K[0, 0], K[1, 1], K[0, 2], K[1, 2]))
    return _surface_normals(depth, fx, fy, cx, cy, rows, cols)


@njit(cache=True, nogil=True, error_model="numpy")
def _surface_normals(depth, fx, fy, cx, cy, rows, cols):
    height, width = depth.shape
    n = len(rows)
    points = np.empty((n, 3), np.float32)
    normals = np.empty((n, 3), np.float32)
    half = np.float32(0.5)
    for i in range(n):
        r, c = rows[i], cols[i]
        z_u = (depth[r, min(c + 1, width - 1)] - depth[r, max(c - 1, 0)]) * half
        z_v = (depth[min(r + 1, height - 1), c] - depth[max(r - 1, 0), c]) * half
        z = depth[r, c]
        u = np.float32(c) - cx
        v = np.float32(r) - cy
        nx, ny, nz = fx * z_u, fy * z_v, -(u * z_u + v * z_v + z)
        norm = np.float32(math.sqrt(nx * nx + ny * ny + nz * nz))
        normals[i, 0], normals[i, 1], normals[i, 2] = nx / norm, ny / norm, nz / norm
        points[i, 0], points[i, 1], points[i, 2] = u * (z / fx), v * (z / fy), z
    return points, normals


def incidence_cosine(points: np.ndarray, normals: np.ndarray) -> np.ndarray:
    """|cos| of the angle between each viewing ray and its surface normal (N,)."""
    return _incidence_cosine(points, normals)


@njit(cache=True, nogil=True, error_model="numpy")
def _incidence_cosine(points, normals):
    out = np.empty(len(points), np.float32)
    for i in range(len(points)):
        px, py, pz = points[i, 0], points[i, 1], points[i, 2]
        norm = np.float32(math.sqrt(px * px + py * py + pz * pz))
        out[i] = abs(normals[i, 0] * (px / norm) + normals[i, 1] * (py / norm)
                     + normals[i, 2] * (pz / norm))
    return out
