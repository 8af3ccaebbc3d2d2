"""Matching: Procrustes and 2-D ICP of the contour to every template, chamfer, weak perspective."""

from __future__ import annotations

import numpy as np

from perception.pose.config import PoseConfig
from perception.pose.thesis.geometry import compose_pose, rot_z
from perception.pose.thesis.templates import Templates, templates_for
from perception.pose.thesis.view import View, sample_bilinear
from perception.pose_model import PoseModel

def icp_rotations(contours: np.ndarray, view: View, iterations: int) -> np.ndarray:
    """In-plane rotation (rad, image x towards y) that best lays each normalised template
    contour (T, N, 2) on the test contour, by rotation-only 2-D ICP from 0: each template
    point's partner is the nearest test-contour pixel, the rotation the 2-D Kabsch one
    about the (shared) centre."""
    theta = np.zeros(len(contours))
    active = np.arange(len(contours))
    h, w = view.size
    cx, cy = (view.centre - view.origin).astype(np.float32)
    radius = np.float32(view.radius)
    # partners in normalised test coordinates, looked up by flat pixel index
    partner_x = ((view.nearest[..., 0] - cx) / radius).astype(np.float32).ravel()
    partner_y = ((view.nearest[..., 1] - cy) / radius).astype(np.float32).ravel()
    xs = contours[..., 0].astype(np.float32)
    ys = contours[..., 1].astype(np.float32)
    for _ in range(iterations):
        if len(active) == 0:
            break
        c = np.cos(theta[active]).astype(np.float32)[:, None]
        s = np.sin(theta[active]).astype(np.float32)[:, None]
        x, y = xs[active], ys[active]
        rx, ry = c * x - s * y, s * x + c * y
        col = np.clip(np.rint(cx + radius * rx), 0, w - 1).astype(np.int32)
        row = np.clip(np.rint(cy + radius * ry), 0, h - 1).astype(np.int32)
        flat = row * w + col
        tx, ty = partner_x[flat], partner_y[flat]
        step = np.arctan2((rx * ty - ry * tx).sum(1), (rx * tx + ry * ty).sum(1))
        theta[active] += step
        active = active[np.abs(step) >= 1e-5]
    return theta


def template_chamfers(contours: np.ndarray, theta: np.ndarray, view: View) -> np.ndarray:
    """Mean distance to the test contour (px) of each template contour laid by its
    similarity; a point off the crop counts the distance at the crop's edge plus its way
    there (Lysenkov)."""
    c, s = np.cos(theta)[:, None], np.sin(theta)[:, None]
    rotated = np.stack([c * contours[..., 0] - s * contours[..., 1],
                        s * contours[..., 0] + c * contours[..., 1]], axis=-1)
    pixels = ((view.centre - view.origin) + view.radius * rotated).reshape(-1, 2)
    h, w = view.size
    clamped = np.clip(pixels, 0, [w - 1, h - 1])
    values, _ = sample_bilinear(view.contour_dt, clamped)
    values = values + np.linalg.norm(pixels - clamped, axis=1)
    return values.reshape(len(contours), -1).mean(axis=1)


def initial_poses(model: PoseModel, K: np.ndarray, view: View, config: PoseConfig
                   ) -> list[tuple[np.ndarray, float]]:
    """The weak-perspective poses of the templates whose chamfer is within `keep_within`
    of the best and no worse than either neighbour in template order (Lysenkov's
    `suppressNonMinimum`), at most `max_hypotheses`, best first, with their chamfers
    (px)."""
    templates = templates_for(model, K, config)
    theta = icp_rotations(templates.contours, view, config.icp_iterations)
    chamfers = template_chamfers(templates.contours, theta, view)
    local_minimum = (chamfers <= np.roll(chamfers, 1)) & (chamfers <= np.roll(chamfers, -1))
    good = local_minimum & (chamfers <= config.keep_within * chamfers.min())
    kept = [i for i in np.argsort(chamfers, kind="stable") if good[i]]
    return [(weak_perspective(templates, i, theta[i], view, K, config), float(chamfers[i]))
            for i in kept[:config.max_hypotheses]]


def weak_perspective(templates: Templates, index: int, theta: float, view: View,
                      K: np.ndarray, config: PoseConfig) -> np.ndarray:
    """§4.2.2: the similarity (scale, in-plane rotation theta, translation) of template
    `index` onto the test contour as a camera_from_object pose."""
    scale = view.radius / templates.radii[index]
    depth = config.template_distance / scale
    c, s = np.cos(theta), np.sin(theta)
    offset = scale * np.array([[c, -s], [s, c]]) @ templates.offsets[index]
    u, v = view.centre - offset  # where the 3-D centroid projects
    centroid_cam = depth * np.array([(u - K[0, 2]) / K[0, 0], (v - K[1, 2]) / K[1, 1], 1.0])
    R = rot_z(theta) @ templates.rotations[index]
    return compose_pose(R, centroid_cam - R @ templates.centroid)
