"""Refinement: robust LM-ICP on the silhouette and edges, the table constraint, the final
chamfer."""

from __future__ import annotations

import cv2
import numpy as np

from perception.detection.table_plane import TablePlane
from perception.pose.config import PoseConfig
from perception.pose.thesis.geometry import (closed_points, compose_pose, outer_contour,
                                             project_pixels, rotation_from_vector)
from perception.pose.thesis.view import Level, View, sample_bilinear
from perception.pose_model import PoseModel

_LM_MAX_TRIES = 8  # damping increases per LM iteration before it gives up
_INNER_STEPS = 5  # LM steps on one pick of silhouette points (Lysenkov's 5-iteration LM)
_CONVERGED_PX = 0.25  # an LM step that moves no contour point further than this converged


def silhouette_points(model: PoseModel, pose: np.ndarray, K: np.ndarray, config: PoseConfig
                       ) -> tuple[np.ndarray, np.ndarray] | None:
    """The indices of the model points on the projected silhouette's contour (the nearest
    point to each contour pixel of the closed projection) and the contour pixels (frame
    px); None if the pose puts points behind the camera or spreads them implausibly."""
    cam = model.points @ pose[:3, :3].T + pose[:3, 3]
    if np.any(cam[:, 2] <= 1e-3):
        return None
    uv = project_pixels(cam, K)
    drawn = closed_points(uv, config.point_closing_px)
    if drawn is None:
        return None
    closed, low = drawn
    contour = outer_contour(closed)
    if contour is None:
        return None
    # nearest projected point to each contour pixel: a label distance transform of the
    # points' pixels (each pixel keeps the last point drawn on it)
    ij = np.rint(uv).astype(int) - low
    free = np.full(closed.shape, 255, np.uint8)
    free[ij[:, 1], ij[:, 0]] = 0
    owner = np.zeros(closed.shape, np.int32)
    owner[ij[:, 1], ij[:, 0]] = np.arange(len(uv), dtype=np.int32)
    _, labels = cv2.distanceTransformWithLabels(free, cv2.DIST_L2, 3,
                                                labelType=cv2.DIST_LABEL_PIXEL)
    label_owner = np.zeros(labels.max() + 1, np.int32)
    label_owner[labels[ij[:, 1], ij[:, 0]]] = owner[ij[:, 1], ij[:, 0]]
    c = contour.astype(int)
    return np.unique(label_owner[labels[c[:, 1], c[:, 0]]]), contour + low


class FitProblem:
    """Trimmed LM-ICP residuals of fixed model points at one level."""

    def __init__(self, points: np.ndarray, K: np.ndarray, view: View, level: Level,
                 trim: float):
        self.points, self.level = points, level
        self.keep = max(1, int(round(trim * len(points))))
        s = level.scale
        # level px = s (frame px - crop origin + 0.5) - 0.5
        self.fx, self.fy = s * K[0, 0], s * K[1, 1]
        self.cx = s * (K[0, 2] - view.origin[0] + 0.5) - 0.5
        self.cy = s * (K[1, 2] - view.origin[1] + 0.5) - 0.5
        h, w = level.distances.shape[:2]
        self.high = (w - 1, h - 1)

    def evaluate(self, cam: np.ndarray, jacobian: bool = False
                 ) -> tuple[np.ndarray, np.ndarray, np.ndarray | None]:
        """Residuals (2N,) (silhouette set, then edge set; trimmed ones 0) of camera-frame
        points `cam` (N, 3), their level pixels (N, 2), and, if asked, d residual / d
        camera-frame point (2N, 3)."""
        n = len(cam)
        iz = 1.0 / cam[:, 2]
        where = np.empty((1, n, 2), np.float32)
        where[0, :, 0] = u = self.fx * cam[:, 0] * iz + self.cx
        where[0, :, 1] = v = self.fy * cam[:, 1] * iz + self.cy
        inside = (u >= 0) & (v >= 0) & (u <= self.high[0]) & (v <= self.high[1])
        residual = cv2.remap(self.level.distances, where, None, cv2.INTER_LINEAR,
                             borderMode=cv2.BORDER_REPLICATE)[0].T.astype(np.float64)
        residual[:, ~inside] = self.level.outlier
        # trim each set: only its `keep` smallest residuals count
        trimmed = np.argpartition(residual, self.keep - 1, axis=1)[:, self.keep:]
        np.put_along_axis(residual, trimmed, 0.0, axis=1)
        if not jacobian:
            return residual.ravel(), where[0], None
        gradients = cv2.remap(self.level.gradients, where, None, cv2.INTER_LINEAR,
                              borderMode=cv2.BORDER_REPLICATE)[0].astype(np.float64)
        gu = gradients[:, 0::2].T * (self.fx * iz)  # (2, N): silhouette set, edge set
        gv = gradients[:, 1::2].T * (self.fy * iz)
        gu[:, ~inside] = 0.0
        gv[:, ~inside] = 0.0
        np.put_along_axis(gu, trimmed, 0.0, axis=1)
        np.put_along_axis(gv, trimmed, 0.0, axis=1)
        gz = -(gu * cam[:, 0] + gv * cam[:, 1]) * iz
        return (residual.ravel(), where[0],
                np.column_stack([gu.ravel(), gv.ravel(), gz.ravel()]))


class FreePose:
    """6-D pose updates: a rotation vector about the model's centroid in the object frame,
    and a translation in the object frame (Lysenkov's parametrisation)."""

    size = 6

    def __init__(self, centroid: np.ndarray):
        self.centroid = centroid

    def jacobian(self, pose: np.ndarray, points: np.ndarray, w: np.ndarray) -> np.ndarray:
        """d residual / d step from w = d residual / d camera point, (M, 3) rows for the
        object points `points` (M, 3)."""
        a = w @ pose[:3, :3]  # d residual / d object-frame point
        v = points - self.centroid
        out = np.empty((len(points), 6))
        out[:, 0] = v[:, 1] * a[:, 2] - v[:, 2] * a[:, 1]  # v x a
        out[:, 1] = v[:, 2] * a[:, 0] - v[:, 0] * a[:, 2]
        out[:, 2] = v[:, 0] * a[:, 1] - v[:, 1] * a[:, 0]
        out[:, 3:] = a
        return out

    def apply(self, pose: np.ndarray, step: np.ndarray) -> np.ndarray:
        R, t = pose[:3, :3], pose[:3, 3]
        rotation = rotation_from_vector(step[:3])
        new_t = R @ (self.centroid - rotation @ self.centroid + step[3:]) + t
        return compose_pose(R @ rotation, new_t)


class TablePose:
    """Updates on the table: translation along it (+ yaw about the model's axis)."""

    def __init__(self, plane: TablePlane, yaw: bool):
        frame = plane.frame
        self.up, self.across, self.along = frame.up, frame.across, frame.along
        self.yaw = yaw
        self.size = 3 if yaw else 2

    def jacobian(self, pose: np.ndarray, points: np.ndarray, w: np.ndarray) -> np.ndarray:
        columns = [w @ self.across, w @ self.along]
        if self.yaw:  # d(R_up(psi) R p)/d psi = up x (R p)
            columns.insert(0, np.cross(points @ pose[:3, :3].T, w) @ self.up)
        return np.column_stack(columns)

    def apply(self, pose: np.ndarray, step: np.ndarray) -> np.ndarray:
        R, t = pose[:3, :3], pose[:3, 3]
        if self.yaw:
            R = rotation_from_vector(step[0] * self.up) @ R
        return compose_pose(R, t + step[-2] * self.across + step[-1] * self.along)


def lm_step(problem: FitProblem, pose: np.ndarray, space, damping: float
             ) -> tuple[np.ndarray, float, float] | None:
    """One Levenberg–Marquardt iteration on the problem's fixed points: the new pose, the
    damping to go on with, and how far (level px) the points moved; None if no damping
    lowered the trimmed cost."""
    points = problem.points
    cam = points @ pose[:3, :3].T + pose[:3, 3]
    r, before, w = problem.evaluate(cam, jacobian=True)
    J = space.jacobian(pose, np.vstack([points, points]), w)
    cost = float(r @ r)
    A, g = J.T @ J, J.T @ r
    diagonal = np.diag(np.diag(A)) + 1e-9 * np.eye(len(g))
    for _ in range(_LM_MAX_TRIES):
        candidate = space.apply(pose, np.linalg.solve(A + damping * diagonal, -g))
        cam_new = points @ candidate[:3, :3].T + candidate[:3, 3]
        if cam_new[:, 2].min() > 1e-3:
            r_new, after, _ = problem.evaluate(cam_new)
            if float(r_new @ r_new) < cost:
                moved = float(np.abs(after - before).max())
                return candidate, max(damping / 10, 1e-7), moved
        damping *= 10
    return None


def lm_level(model: PoseModel, pose: np.ndarray, K: np.ndarray, view: View, level: Level,
              space, config: PoseConfig, iterations: int | None = None) -> np.ndarray:
    """At most `iterations` (default `refine_iterations`) LM iterations at one level. Each
    outer iteration re-picks the model points on the projected silhouette's contour, then
    takes up to `_INNER_STEPS` LM steps on them; a level ends when its first step hardly
    moves."""
    iterations = config.refine_iterations if iterations is None else iterations
    damping, used = 1e-3, 0
    while used < iterations:
        picked = silhouette_points(model, pose, K, config)
        if picked is None:
            break
        problem = FitProblem(model.points[picked[0]], K, view, level, config.trim_fraction)
        first_moved = None
        for _ in range(min(_INNER_STEPS, iterations - used)):
            used += 1
            stepped = lm_step(problem, pose, space, damping)
            if stepped is None:
                return pose
            pose, damping, moved = stepped
            first_moved = moved if first_moved is None else first_moved
            if moved < _CONVERGED_PX:
                break
        if first_moved < _CONVERGED_PX:
            break
    return pose


def stand_on_table(model: PoseModel, pose: np.ndarray, plane: TablePlane) -> np.ndarray:
    """Lysenkov's table constraint: turn the model about its centroid so that its z is the
    table's up, then move it along up until its lowest point is on the plane."""
    up = plane.frame.up
    R, t = pose[:3, :3], pose[:3, 3]
    axis = R[:, 2]
    angle = np.arccos(np.clip(axis @ up, -1.0, 1.0))
    turn = np.cross(axis, up)
    if np.linalg.norm(turn) < 1e-9:  # parallel or antiparallel: any perpendicular axis
        turn = np.cross(axis, [1.0, 0, 0] if abs(axis[0]) < 0.9 else [0, 1.0, 0])
    rotation = rotation_from_vector(turn / np.linalg.norm(turn) * angle)
    centre = R @ model.points.mean(axis=0) + t
    R_new = rotation @ R
    t_new = centre - R_new @ model.points.mean(axis=0)
    heights = (model.points @ R_new.T + t_new) @ up + abs(plane.offset)
    return compose_pose(R_new, t_new - heights.min() * up)


def final_chamfer(model: PoseModel, pose: np.ndarray, K: np.ndarray, view: View,
                   config: PoseConfig) -> float:
    """Mean distance (px) of the model's projected contour to the test contour."""
    picked = silhouette_points(model, pose, K, config)
    if picked is None:
        return np.inf
    values, inside = sample_bilinear(view.contour_dt, picked[1] - view.origin)
    h, w = view.size
    return float(np.where(inside, values, np.hypot(h, w)).mean())
