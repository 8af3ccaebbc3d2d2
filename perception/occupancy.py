"""What stands on the table, as upright cylinders: for keeping a grasp clear of it.

Everything on the table shows in a Kinect frame either as readings above the table plane
(a white mug) or as no reading at all (glass, a black bottle, shiny steel). Each connected
region of such pixels, over the table and outside the pixels handed in as already
accounted for, becomes the cylinder that bounds it: its foot's front where the region's
lowest pixel meets the table, as wide as the rays of its rows' end pixels spread across
the vertical plane through its axis (not the region's width in pixels: a tall object off
the image's centre leans in the image, and its box is wider than it), each row's left end
taken past the projector's shadow (the table left of a near object, which the Kinect's
projector, beside its camera, does not light, is a hole joined to it), as tall as the ray
through the middle of its top pixels runs above the table at the axis (or
`TOP_READ_BEHIND` behind the front, where the axis lies farther; a leaning bottle's neck,
its top, lies far off its box's middle). Cylinders are in the camera frame, standing along the
table's up.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import cv2
import numpy as np

from perception.detection.table_plane import TablePlane

SURFACE_HEIGHT = 0.02  # m: a reading this far above the table is on an object
MIN_AREA_VGA = 80  # px at 640×480: smaller regions are noise
OPENING = np.ones((3, 3), np.uint8)
PROJECTOR_BASELINE = 0.075  # m: the Kinect's projector sits this far along the camera's +x
# (its published geometry); the table just left of a near object is in its shadow, no reading
TOP_READ_BEHIND = 0.035  # m: the top pixel's ray is read at most this far behind the front (a
# region the Kinect's shadow widens puts its axis too far back, where the ray runs too low)


@dataclass(frozen=True)
class Cylinder:
    """An upright cylinder standing on the table, camera frame (m)."""

    foot: np.ndarray = field(repr=False)  # (3,) centre of its bottom, on the table
    radius: float
    height: float


def _on_table(u: float, v: float, plane: TablePlane, K: np.ndarray) -> np.ndarray | None:
    """Where the ray through pixel (u, v) meets the table plane inside its hull, or None."""
    if not plane.contains_pixel(u, v, K):
        return None
    ray = np.linalg.solve(K, np.array([u, v, 1.0]))
    return (-plane.offset / float(plane.normal @ ray)) * ray


def occupied_cylinders(depth: np.ndarray, K: np.ndarray, plane: TablePlane,
                       accounted: np.ndarray | None = None) -> list[Cylinder]:
    """Bounding cylinders of everything on the table in a frame (depth float32 m, NaN or 0 =
    no reading) but the pixels `accounted` for (e.g. the glass already recognised)."""
    K = np.asarray(K, dtype=float)
    with np.errstate(invalid="ignore"):
        holes = ~(depth > 0)
        above = plane.height_map(depth, K) > SURFACE_HEIGHT
    occupied = (holes | above).astype(np.uint8)
    if accounted is not None:
        occupied[accounted] = 0
    occupied = cv2.morphologyEx(occupied, cv2.MORPH_OPEN, OPENING)
    count, labels, stats, _ = cv2.connectedComponentsWithStats(occupied, connectivity=8)
    min_area = MIN_AREA_VGA * depth.size / (640 * 480)
    frame = plane.frame
    cylinders = []
    for label in range(1, count):
        x, y, w, h, area = stats[label]
        if area < min_area:
            continue
        rows, cols = np.nonzero(labels[y:y + h, x:x + w] == label)
        bottom = rows.max()
        front = _on_table(float(cols[rows >= bottom - 1].mean() + x), float(bottom + y), plane, K)
        if front is None:  # not standing on the table (the floor, beyond the table's edge)
            continue
        away = front - (front @ frame.up) * frame.up  # from the camera, along the table
        away /= np.linalg.norm(away)
        ends = _row_ends(rows + y, cols + x)
        radius, side = 0.5 * w * front[2] / K[0, 0], 0.0
        for _ in range(2):  # the axis' plane depends on the radius found in it
            axis = front + radius * away
            lit = _out_of_shadow(ends, K, plane, axis, away)
            radius, side = _spread(lit, K, axis, away, np.cross(frame.up, away))
        foot = front + radius * away + side * np.cross(frame.up, away)
        top = cols[rows == 0].mean() + x + 0.5  # its top pixels' middle (a leaning object's
        # top is not above its box's middle)
        top_ray = np.linalg.solve(K, np.array([top, float(y), 1.0]))
        # the top pixel's ray where it passes a vertical line behind the front: the axis,
        # or nearer, where the ray runs higher (closest approach)
        read_at = front + min(radius, TOP_READ_BEHIND) * away
        t = _closest_on_ray(top_ray, read_at, frame.up)
        height = float((t * top_ray - read_at) @ frame.up)
        cylinders.append(Cylinder(foot=foot, radius=float(radius), height=max(height, 0.01)))
    return cylinders


def _row_ends(rows: np.ndarray, cols: np.ndarray) -> np.ndarray:
    """(N, 2) pixel centres (u, v) of the leftmost and rightmost pixel of each row."""
    order = np.lexsort((cols, rows))
    rows, cols = rows[order], cols[order]
    first = np.r_[True, rows[1:] != rows[:-1]]
    last = np.r_[rows[1:] != rows[:-1], True]
    return np.column_stack([np.r_[cols[first], cols[last] + 1.0],
                            np.r_[rows[first], rows[last]] + 0.5]).astype(float)


def _out_of_shadow(ends: np.ndarray, K: np.ndarray, plane: TablePlane, point: np.ndarray,
                   normal: np.ndarray) -> np.ndarray:
    """`ends` (`_row_ends`) with each row's left end moved right past the projector's
    shadow: the table pixels left of an object at depth Z_o, the table at Z_t, that the
    object hides from the projector, f·b·(1/Z_o − 1/Z_t) px wide. Z_o is read where the
    row's rays cross the vertical plane through `point` (normal `normal`); Z_t where the
    left end's ray meets the table."""
    half = len(ends) // 2
    left, right = ends[:half], ends[half:]
    rays = np.linalg.solve(K, np.column_stack([left, np.ones(half)]).T).T
    z_object = rays[:, 2] * (point @ normal) / (rays @ normal)
    with np.errstate(divide="ignore", invalid="ignore"):
        z_table = rays[:, 2] * (-plane.offset / (rays @ plane.normal))
        width = K[0, 0] * PROJECTOR_BASELINE * (1.0 / z_object - 1.0 / z_table)
    width = np.where(np.isfinite(width) & (z_table > 0), np.clip(width, 0.0, None), 0.0)
    moved = left.copy()
    moved[:, 0] = np.minimum(left[:, 0] + width, right[:, 0] - 1.0)
    return np.vstack([moved, right])


def _spread(ends: np.ndarray, K: np.ndarray, point: np.ndarray, normal: np.ndarray,
            across: np.ndarray) -> tuple[float, float]:
    """Half the spread of the rays through pixels `ends` across the vertical plane through
    `point` (normal `normal`, horizontal), and its middle's offset from `point` along `across`."""
    rays = np.linalg.solve(K, np.column_stack([ends, np.ones(len(ends))]).T).T
    hits = rays * ((point @ normal) / (rays @ normal))[:, None]
    offsets = (hits - point) @ across
    low, high = float(offsets.min()), float(offsets.max())
    return 0.5 * (high - low), 0.5 * (high + low)


def _closest_on_ray(ray: np.ndarray, point: np.ndarray, axis: np.ndarray) -> float:
    """Ray parameter t of the ray's point (from the origin) nearest the line point + s·axis."""
    w = -point
    a, b, c = ray @ ray, ray @ axis, axis @ axis
    d, e = ray @ w, axis @ w
    denom = a * c - b * b
    return float((b * e - c * d) / denom) if abs(denom) > 1e-12 else 0.0
