"""Object silhouettes, occlusion ignored: each model's triangles projected and filled.

BOP's `mask` is the whole projection of an object, as if nothing stood in front of it. The
renderer's segmentation gives only what is visible, so the full silhouette is drawn from
the same mesh the renderer draws (`render_mesh`), with OpenCV's polygon fill at 1/16 px.
"""

from __future__ import annotations

import cv2
import numpy as np

SUBPIXEL_BITS = 4  # cv2.fillPoly's `shift`: vertices at 1/16 px
NEAREST_Z = 1e-3  # m: triangles with a corner this close to (or behind) the camera are left out


def project(points_camera: np.ndarray, K: np.ndarray) -> np.ndarray:
    """Pixel coordinates (N×2) of camera-frame points (pixel centres at integers)."""
    uvw = points_camera @ K.T
    return uvw[:, :2] / uvw[:, 2:3]


def silhouette(vertices_camera: np.ndarray, faces: np.ndarray, K: np.ndarray,
               width: int, height: int) -> np.ndarray:
    """(H, W) bool: the pixels the mesh (`vertices_camera` in the camera frame, m) covers."""
    mask = np.zeros((height, width), np.uint8)
    keep = (vertices_camera[faces, 2] > NEAREST_Z).all(axis=1)
    if not keep.any():
        return mask.astype(bool)
    pixels = project(vertices_camera, K)
    triangles = np.rint(pixels[faces[keep]] * (1 << SUBPIXEL_BITS)).astype(np.int64)
    # far outside the image a triangle's corners would overflow OpenCV's int32 maths
    limit = (1 << SUBPIXEL_BITS) * 4 * max(width, height)
    triangles = np.clip(triangles, -limit, limit).astype(np.int32)
    # one at a time: cv2.fillPoly given many polygons leaves where they overlap unfilled
    for triangle in triangles:
        cv2.fillConvexPoly(mask, triangle, 1, cv2.LINE_8, SUBPIXEL_BITS)
    return mask.astype(bool)


def trim_to_render(mask: np.ndarray, owner: np.ndarray, rendered_depth: np.ndarray,
                   nearest: float) -> np.ndarray:
    """`mask` without the pixels of its outline ring the renderer shows are not the object:
    the fill takes in every pixel an edge touches, the renderer those whose centre the
    object covers. A ring pixel stays where the object owns it (`owner`), or where
    something nearer than the object's `nearest` point (m) hides it."""
    ring = mask & ~cv2.erode(mask.astype(np.uint8), np.ones((3, 3), np.uint8)).astype(bool)
    hidden = rendered_depth < nearest  # NaN (nothing there) compares False
    return mask & ~(ring & ~owner & ~hidden)


def bbox(mask: np.ndarray) -> list[int]:
    """[x, y, width, height] of a mask's pixels, or [-1, -1, -1, -1] if it has none (BOP's)."""
    rows, cols = np.flatnonzero(mask.any(axis=1)), np.flatnonzero(mask.any(axis=0))
    if rows.size == 0:
        return [-1, -1, -1, -1]
    return [int(cols[0]), int(rows[0]), int(cols[-1] - cols[0] + 1), int(rows[-1] - rows[0] + 1)]
