"""Small geometry of the thesis's estimator: rotations, poses, projection, contours."""

from __future__ import annotations

import cv2
import numpy as np

MAX_PROJECTION_PX = 4000  # a pose whose points spread wider than this is a failed pose

def rot_x(a: float) -> np.ndarray:
    c, s = np.cos(a), np.sin(a)
    return np.array([[1.0, 0, 0], [0, c, -s], [0, s, c]])


def rot_y(a: float) -> np.ndarray:
    c, s = np.cos(a), np.sin(a)
    return np.array([[c, 0, s], [0, 1.0, 0], [-s, 0, c]])


def rot_z(a: float) -> np.ndarray:
    c, s = np.cos(a), np.sin(a)
    return np.array([[c, -s, 0], [s, c, 0], [0, 0, 1.0]])


def rotation_from_vector(w: np.ndarray) -> np.ndarray:
    """exp of the rotation vector w (Rodrigues)."""
    return cv2.Rodrigues(np.asarray(w, dtype=np.float64).reshape(3, 1))[0]


def compose_pose(R: np.ndarray, t: np.ndarray) -> np.ndarray:
    out = np.eye(4)
    out[:3, :3], out[:3, 3] = R, t
    return out


def project_pixels(points_cam: np.ndarray, K: np.ndarray) -> np.ndarray:
    return np.column_stack([K[0, 0] * points_cam[:, 0] / points_cam[:, 2] + K[0, 2],
                            K[1, 1] * points_cam[:, 1] / points_cam[:, 2] + K[1, 2]])


def outer_contour(mask: np.ndarray) -> np.ndarray | None:
    """(M, 2) float (x, y) pixels of the largest outer contour of a uint8 mask, or None."""
    contours, _ = cv2.findContours(mask, cv2.RETR_EXTERNAL, cv2.CHAIN_APPROX_NONE)
    if not contours:
        return None
    best = max(contours, key=len)
    if len(best) < 3:
        return None
    return best[:, 0, :].astype(np.float64)


def resample_contour(contour: np.ndarray, n: int) -> np.ndarray:
    """n points evenly spaced by arc length along a closed contour."""
    closed = np.vstack([contour, contour[:1]])
    step = np.linalg.norm(np.diff(closed, axis=0), axis=1)
    length = np.concatenate([[0.0], np.cumsum(step)])
    at = np.linspace(0.0, length[-1], n, endpoint=False)
    return np.column_stack([np.interp(at, length, closed[:, 0]),
                            np.interp(at, length, closed[:, 1])])


def normalise_contour(points: np.ndarray) -> tuple[np.ndarray, np.ndarray, float]:
    """Points centred and scaled to unit RMS radius, their mean and RMS radius."""
    centre = points.mean(axis=0)
    radius = float(np.sqrt(((points - centre) ** 2).sum(axis=1).mean()))
    return (points - centre) / max(radius, 1e-9), centre, radius


def closed_points(uv: np.ndarray, closing: int) -> tuple[np.ndarray, np.ndarray] | None:
    """Projected points drawn and closed into a region: (uint8 mask, (x, y) of its (0, 0)),
    or None if the points spread implausibly wide."""
    pad = closing + 2
    low = np.floor(uv.min(axis=0)).astype(int) - pad
    high = np.ceil(uv.max(axis=0)).astype(int) + pad
    size = high - low + 1
    if np.any(size > MAX_PROJECTION_PX):
        return None
    image = np.zeros((size[1], size[0]), np.uint8)
    ij = np.rint(uv).astype(int) - low
    image[ij[:, 1], ij[:, 0]] = 1
    closed = cv2.morphologyEx(image, cv2.MORPH_CLOSE, None, iterations=closing)
    return closed, low
