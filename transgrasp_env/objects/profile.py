"""Plane geometry of a revolve profile: (r, z) polylines, their inward offset and simplification.

A profile is an (n, 2) array of (radius, height) pairs in metres, height increasing. The
inner wall of a vessel is the outer profile moved inwards by the wall thickness, measured
normal to the surface (a morphological erosion in the r–z half-plane), so that a sloping
wall such as an Erlenmeyer flask's cone keeps its thickness.
"""

from __future__ import annotations

import numpy as np

_SAMPLE_STEP = 2e-4  # m: spacing of the outer-surface samples that the offset is taken from
_Z_STEP = 5e-4  # m: height spacing of the offset curve before simplification
_TOLERANCE = 2e-5  # m: how far the simplified offset curve may stray from the exact one


def radius_at(points: np.ndarray, z: np.ndarray | float) -> np.ndarray:
    """Outer radius of the profile at height(s) z (linear between points)."""
    return np.interp(z, points[:, 1], points[:, 0])


def _densify(points: np.ndarray, step: float) -> np.ndarray:
    """The polyline resampled so that no two neighbours are more than `step` apart."""
    out = [points[:1]]
    for a, b in zip(points[:-1], points[1:]):
        n = max(1, int(np.ceil(np.linalg.norm(b - a) / step)))
        t = np.linspace(0.0, 1.0, n + 1)[1:, None]
        out.append(a + t * (b - a))
    return np.concatenate(out)


def offset_inwards(points: np.ndarray, thickness: float, z_from: float) -> np.ndarray:
    """The outer profile eroded by `thickness`, from height `z_from` to the top.

    Returns (k, 2) (r, z) with z increasing from `z_from` to the profile's top; radii may be
    zero or negative where the wall would close the cavity (the caller decides what that
    means). The top is open: nothing above the last point pushes the curve down.
    """
    points = np.asarray(points, dtype=float)
    z_top = points[-1, 1]
    samples = _densify(points, _SAMPLE_STEP)
    vertex_z = points[:, 1]
    z = np.concatenate(
        [
            np.arange(z_from, z_top, _Z_STEP),
            vertex_z,
            vertex_z - thickness,
            vertex_z + thickness,
            [z_from, z_top],
        ]
    )
    z = np.unique(z[(z >= z_from) & (z <= z_top)])
    dz = z[:, None] - samples[None, :, 1]
    reach = np.sqrt(np.clip(thickness**2 - dz**2, 0.0, None))
    candidate = np.where(np.abs(dz) <= thickness, samples[None, :, 0] - reach, np.inf)
    radius = np.minimum(candidate.min(axis=1), radius_at(points, z) - thickness)
    return simplify(np.column_stack([radius, z]), _TOLERANCE)


def simplify(polyline: np.ndarray, tolerance: float, keep: np.ndarray | None = None) -> np.ndarray:
    """Ramer–Douglas–Peucker: drop points closer than `tolerance` to the simplified line.

    `keep` is an optional boolean mask of points that must survive (band boundaries).
    """
    n = len(polyline)
    keep_mask = np.zeros(n, dtype=bool) if keep is None else np.asarray(keep, dtype=bool).copy()
    keep_mask[[0, -1]] = True
    anchors = np.flatnonzero(keep_mask)
    for start, end in zip(anchors[:-1], anchors[1:]):
        _rdp(polyline, start, end, tolerance, keep_mask)
    return polyline[keep_mask]


def _rdp(polyline: np.ndarray, start: int, end: int, tolerance: float, keep: np.ndarray) -> None:
    stack = [(start, end)]
    while stack:
        i, j = stack.pop()
        if j - i < 2:
            continue
        a, b = polyline[i], polyline[j]
        ab = b - a
        rel = polyline[i + 1 : j] - a
        length = np.linalg.norm(ab)
        if length == 0.0:
            dist = np.linalg.norm(rel, axis=1)
        else:
            dist = np.abs(ab[0] * rel[:, 1] - ab[1] * rel[:, 0]) / length
        k = int(np.argmax(dist))
        if dist[k] > tolerance:
            mid = i + 1 + k
            keep[mid] = True
            stack.extend([(i, mid), (mid, j)])
