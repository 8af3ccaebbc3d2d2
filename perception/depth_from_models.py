"""Glass depth from the known glass objects (a `perception.DepthCompleter`): each glass a
detector finds is recognised and placed on the table (`estimate_poses`), and its model's
outer surface is drawn into the depth where the Kinect saw nothing or saw through it; every
other hole takes a fallback completer's depth. ClearGrasp and DFNet predict the surface;
with the objects known, it can be drawn."""

from __future__ import annotations

from collections.abc import Callable, Sequence

import numpy as np
from scipy import ndimage

from perception.detection import Detection
from perception.pose import estimate_poses
from perception.pose_model import PoseModel, checked_models

MARCH_STEP = 0.001  # m along each pixel's ray
WALL = 0.002  # m: a glass's wall; inside it the glass is hollow and open at the top
OCCLUDER_MARGIN = 0.01  # m: a reading this much nearer than the model is in front of it
EDGE_PX = 2  # holes this close to a drawn model take its nearest depth (its outline's pixels)


def model_depth(model: PoseModel, camera_from_object: np.ndarray, K: np.ndarray,
                shape: tuple[int, int]) -> np.ndarray:
    """(H, W) float32 depth (m) of `model`'s first surface at `camera_from_object`, NaN off
    it: each pixel's ray marched in `MARCH_STEP`s through the solid of revolution r(z),
    hollow (open at the top) inside a `WALL` above its floor, so that a ray into the mouth
    meets the far inner wall. A model without a profile (a mesh) draws nothing."""
    out = np.full(shape, np.nan, np.float32)
    if model.profile is None:
        return out
    radius, heights = model.profile[:, 0], model.profile[:, 1]
    top, widest = float(heights[-1]), float(radius.max())
    floor = _floor(radius, heights)
    rotation, origin = camera_from_object[:3, :3], camera_from_object[:3, 3]
    # the pixels the model's bounding cylinder can cover
    corners = np.array([[x, y, z] for x in (-widest, widest) for y in (-widest, widest)
                        for z in (0.0, top)]) @ rotation.T + origin
    if np.any(corners[:, 2] <= 0):
        return out
    pixels = (K @ corners.T).T
    u, v = pixels[:, 0] / pixels[:, 2], pixels[:, 1] / pixels[:, 2]
    u0, u1 = max(0, int(np.floor(u.min()))), min(shape[1], int(np.ceil(u.max())) + 1)
    v0, v1 = max(0, int(np.floor(v.min()))), min(shape[0], int(np.ceil(v.max())) + 1)
    if u0 >= u1 or v0 >= v1:
        return out
    cols, rows = np.meshgrid(np.arange(u0, u1) + 0.5, np.arange(v0, v1) + 0.5)
    rays = np.linalg.inv(K) @ np.vstack([cols.ravel(), rows.ravel(), np.ones(cols.size)])
    rays /= np.linalg.norm(rays, axis=0)
    centre = rotation @ [0.0, 0.0, top / 2] + origin
    reach = float(np.hypot(widest, top / 2))
    steps = np.arange(np.linalg.norm(centre) - reach, np.linalg.norm(centre) + reach, MARCH_STEP)
    # rays and steps in the object's frame: p(t) = start + t · direction; only the rays
    # that meet the bounding cylinder are marched, each until it meets the glass
    start = -rotation.T @ origin
    direction = rotation.T @ rays  # (3, P)
    first = np.full(rays.shape[1], np.nan)
    pending = np.flatnonzero(_meets_cylinder(start, direction, widest, top))
    for chunk in np.array_split(np.arange(len(steps)), max(1, len(steps) // 32)):
        if len(pending) == 0:
            break
        t = steps[chunk][:, None]  # (S, 1)
        x = start[0] + t * direction[0, pending]
        y = start[1] + t * direction[1, pending]
        z = start[2] + t * direction[2, pending]
        r, outer = np.hypot(x, y), np.interp(z, heights, radius)
        inside = (z >= 0) & (z <= top) & (r <= outer) & ((z <= floor) | (r >= outer - WALL))
        hit = inside.any(axis=0)
        first[pending[hit]] = steps[chunk][np.argmax(inside[:, hit], axis=0)]
        pending = pending[~hit]
    depth = first * rays[2]
    out[v0:v1, u0:u1] = depth.reshape(cols.shape)
    return out


def _meets_cylinder(start: np.ndarray, direction: np.ndarray, radius: float, top: float
                    ) -> np.ndarray:
    """(P,) bool: whether each ray start + t·direction (t > 0) may pass within `radius` of
    the z axis between z = 0 and `top` (the model's bounding cylinder, 0.1 mm larger: a
    filter that keeps every ray the march could find inside)."""
    radius, bottom, top = radius + 1e-4, -1e-4, top + 1e-4
    a = direction[0] ** 2 + direction[1] ** 2
    b = 2 * (start[0] * direction[0] + start[1] * direction[1])
    c = start[0] ** 2 + start[1] ** 2 - radius ** 2
    disc = b * b - 4 * a * c
    root = np.sqrt(np.maximum(disc, 0.0))
    level = np.abs(direction[2]) < 1e-12  # parallel to the base: inside its height or never
    dz = np.where(level, 1.0, direction[2])
    with np.errstate(divide="ignore", invalid="ignore"):
        near, far = (-b - root) / (2 * a), (-b + root) / (2 * a)
        low, high = (bottom - start[2]) / dz, (top - start[2]) / dz
    low, high = np.minimum(low, high), np.maximum(low, high)
    within = bottom <= start[2] <= top
    low = np.where(level, -np.inf if within else np.inf, low)
    high = np.where(level, np.inf if within else -np.inf, high)
    return (disc >= 0) & (a > 0) & (np.maximum(near, low) <= np.minimum(far, high)) & (
        np.minimum(far, high) > 0)


def _floor(radius: np.ndarray, heights: np.ndarray) -> float:
    """Where a glass's hollow begins: above a stem (the narrowest point of the lower half,
    where it is under half the widest radius), else a `WALL` above the base."""
    lower = heights <= heights[-1] / 2
    narrowest = int(np.argmin(np.where(lower, radius, np.inf)))
    if radius[narrowest] < 0.5 * radius.max():
        return float(heights[narrowest])
    return float(heights[0] + WALL)


class ModelDepthCompleter:
    """`detector` finds glass (its candidates split among the known objects), `models` are
    the glass objects it may be, `fallback` fills every hole the models do not cover."""

    def __init__(self, detector: Callable[..., Detection], models: Sequence[PoseModel],
                 fallback: Callable[[np.ndarray, np.ndarray, np.ndarray], np.ndarray]) -> None:
        self.detector, self.fallback = detector, fallback
        self.models = checked_models(models, at_least_one=True)

    def __call__(self, rgb: np.ndarray, depth: np.ndarray, K: np.ndarray) -> np.ndarray:
        depth = np.asarray(depth, np.float32)
        K = np.asarray(K, np.float64)
        completed = np.asarray(self.fallback(rgb, depth, K), np.float32).copy()
        detection = self.detector(rgb, depth, K)
        estimates = estimate_poses(rgb, depth, K, self.models, detection=detection)
        by_name = {m.name: m for m in self.models}
        drawn = np.full(depth.shape, np.inf, np.float32)
        for estimate in estimates:
            surface = model_depth(by_name[estimate.model], estimate.camera_from_object, K,
                                  depth.shape)
            drawn = np.fmin(drawn, np.where(np.isfinite(surface), surface, np.inf))
        on_model = np.isfinite(drawn)
        if not on_model.any():
            return completed
        reads = np.isfinite(depth) & (depth > 0)
        distance, (rows, cols) = ndimage.distance_transform_edt(~on_model, return_indices=True)
        near_edge = ~on_model & ~reads & (distance <= EDGE_PX)
        drawn[near_edge] = drawn[rows[near_edge], cols[near_edge]]
        in_front = reads & (depth < drawn - OCCLUDER_MARGIN)
        take = (on_model | near_edge) & ~in_front
        completed[take] = drawn[take]
        return completed
