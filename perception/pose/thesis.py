"""The thesis's pose estimator (ch. 4), as written: templates, Procrustes, chamfer, weak
perspective, robust LM-ICP and Lysenkov's table constraint.

Training renders, per model and camera matrix, the model's ~1000 points over a grid of
rotations (R = Rx(a)·Ry(b), a 10 × 10 grid over 0…2π, or Rx alone for a solid of
revolution) with the centroid on the optical axis at `template_distance`, closes them into
a region and keeps its outer contour, normalised. A test silhouette's contour is matched to
every template by Procrustes (centre, RMS-radius scale, 2-D ICP rotation); the chamfer
distance keeps the best few; weak perspective turns each similarity into a 6-D pose;
LM-ICP refines it against the distance transforms of the silhouette's contour and of Canny
edges; the table constraint stands it on the table. The lowest final chamfer ranks first.

Where the thesis is silent, Lysenkov's transparent_objects code decides:
- closing: `point_closing_px` iterations of a 3 × 3 closing (his `closingIterationsCount`).
- a contour's centre and scale are the mean and sqrt(σx² + σy²) of its points, after
  resampling by arc length (his `getNormalizationTransform` on the edgels). Contours are in
  pixels (fx ≠ fy is not undone).
- 2-D ICP rotates only, from 0 (the thesis: centre, scale, then ICP for the rotation; his
  code re-fits a whole similarity each iteration). A template point's partner is the
  nearest test-contour pixel (a label distance transform: a k-d tree's answer, faster).
- chamfer: a point off the crop costs the distance at its edge plus the way there (his).
- hypotheses: within `keep_within` of the best chamfer AND no worse than either neighbour in
  template order (his `suppressNonMinimum`), then at most `max_hypotheses`.
- weak perspective exactly as §4.2.2; his code polishes it with solvePnP, the thesis not.
- LM-ICP: his parametrisation (a small rotation about the model's centroid in the object
  frame, and a translation), analytic Jacobians from 3 × 3 derivatives of the distance
  transforms, bilinear look-ups, each residual set trimmed at every evaluation (his
  inlier mask), points off the crop cost its diagonal with zero gradient; the edge image is
  Canny inside the dilated mask plus the mask's contour (his `computeCentralEdges`). The
  silhouette's model points (the nearest point to each contour pixel of the closed
  projection) are re-picked every `_INNER_STEPS` LM iterations or sooner; a level ends
  when an LM step moves no point `_CONVERGED_PX`, after `refine_iterations`, or when no
  damping lowers the cost. His surface edges (`stableEdgels`) are not modelled: both
  residual sets use the silhouette points.
- schedule (his `refinePosesBySupportPlane`): every hypothesis is refined at half
  resolution (6-D; with a table only `_STEPS_BEFORE_TABLE` = 5 iterations, his
  `lmJacobianCriteria`, then stood on the table and refined on it), the lowest chamfer
  wins, and only it is refined again at full resolution (on the table if there is one).
  Left to run, the one-sided chamfer lets a thin model slide away in depth and shrink
  onto part of the contour; his 5 iterations keep that short.
- table: the smallest rotation, about the model's centroid, that takes the model's z to
  the table's up; the lowest model point then onto the plane; then in-plane translation
  (+ yaw about the model's axis if it is not a solid of revolution), same LM-ICP.
- final chamfer: mean distance to the test contour over the contour pixels of the model's
  closed point projection (full resolution, untrimmed); score = 1 / (1 + chamfer px).
Everything after training works in the silhouette's bounding box (plus half its size).
"""

from __future__ import annotations

from collections import OrderedDict
from collections.abc import Sequence
from dataclasses import dataclass

import cv2
import numpy as np

from perception.detection.table_plane import TablePlane
from perception.pose.config import PoseConfig
from perception.pose_model import PoseModel

_CACHE_SIZE = 64  # (model, K, settings) template sets kept
_LM_MAX_TRIES = 8  # damping increases per LM iteration before it gives up
_INNER_STEPS = 5  # LM steps on one pick of silhouette points (Lysenkov's 5-iteration LM)
_CONVERGED_PX = 0.25  # an LM step that moves no contour point further than this converged
_STEPS_BEFORE_TABLE = 5  # 6-D LM iterations before the table constraint (Lysenkov's 5)
_MAX_PROJECTION_PX = 4000  # a pose whose points spread wider than this is a failed pose


# --- small geometry -------------------------------------------------------------------------

def _rot_x(a: float) -> np.ndarray:
    c, s = np.cos(a), np.sin(a)
    return np.array([[1.0, 0, 0], [0, c, -s], [0, s, c]])


def _rot_y(a: float) -> np.ndarray:
    c, s = np.cos(a), np.sin(a)
    return np.array([[c, 0, s], [0, 1.0, 0], [-s, 0, c]])


def _rot_z(a: float) -> np.ndarray:
    c, s = np.cos(a), np.sin(a)
    return np.array([[c, -s, 0], [s, c, 0], [0, 0, 1.0]])


def _rotation(w: np.ndarray) -> np.ndarray:
    """exp of the rotation vector w (Rodrigues)."""
    return cv2.Rodrigues(np.asarray(w, dtype=np.float64).reshape(3, 1))[0]


def _pose(R: np.ndarray, t: np.ndarray) -> np.ndarray:
    out = np.eye(4)
    out[:3, :3], out[:3, 3] = R, t
    return out


def _pixels(points_cam: np.ndarray, K: np.ndarray) -> np.ndarray:
    return np.column_stack([K[0, 0] * points_cam[:, 0] / points_cam[:, 2] + K[0, 2],
                            K[1, 1] * points_cam[:, 1] / points_cam[:, 2] + K[1, 2]])


# --- contours -------------------------------------------------------------------------------

def _outer_contour(mask: np.ndarray) -> np.ndarray | None:
    """(M, 2) float (x, y) pixels of the largest outer contour of a uint8 mask, or None."""
    contours, _ = cv2.findContours(mask, cv2.RETR_EXTERNAL, cv2.CHAIN_APPROX_NONE)
    if not contours:
        return None
    best = max(contours, key=len)
    if len(best) < 3:
        return None
    return best[:, 0, :].astype(np.float64)


def _resample(contour: np.ndarray, n: int) -> np.ndarray:
    """n points evenly spaced by arc length along a closed contour."""
    closed = np.vstack([contour, contour[:1]])
    step = np.linalg.norm(np.diff(closed, axis=0), axis=1)
    length = np.concatenate([[0.0], np.cumsum(step)])
    at = np.linspace(0.0, length[-1], n, endpoint=False)
    return np.column_stack([np.interp(at, length, closed[:, 0]),
                            np.interp(at, length, closed[:, 1])])


def _normalise(points: np.ndarray) -> tuple[np.ndarray, np.ndarray, float]:
    """Points centred and scaled to unit RMS radius, their mean and RMS radius."""
    centre = points.mean(axis=0)
    radius = float(np.sqrt(((points - centre) ** 2).sum(axis=1).mean()))
    return (points - centre) / max(radius, 1e-9), centre, radius


def _closed_points(uv: np.ndarray, closing: int) -> tuple[np.ndarray, np.ndarray] | None:
    """Projected points drawn and closed into a region: (uint8 mask, (x, y) of its (0, 0)),
    or None if the points spread implausibly wide."""
    pad = closing + 2
    low = np.floor(uv.min(axis=0)).astype(int) - pad
    high = np.ceil(uv.max(axis=0)).astype(int) + pad
    size = high - low + 1
    if np.any(size > _MAX_PROJECTION_PX):
        return None
    image = np.zeros((size[1], size[0]), np.uint8)
    ij = np.rint(uv).astype(int) - low
    image[ij[:, 1], ij[:, 0]] = 1
    closed = cv2.morphologyEx(image, cv2.MORPH_CLOSE, None, iterations=closing)
    return closed, low


# --- training -------------------------------------------------------------------------------

@dataclass(frozen=True)
class _Templates:
    """A model's training silhouettes for one camera matrix."""

    rotations: np.ndarray  # (T, 3, 3) camera_from_object rotation of each view
    contours: np.ndarray  # (T, N, 2) outer contours, centred, unit RMS radius
    radii: np.ndarray  # (T,) RMS radius of each contour, px
    offsets: np.ndarray  # (T, 2) contour centroid minus the 3-D centroid's projection, px
    centroid: np.ndarray  # (3,) the model points' centroid, object frame


_templates_cache: OrderedDict[tuple, _Templates] = OrderedDict()


def _templates(model: PoseModel, K: np.ndarray, config: PoseConfig) -> _Templates:
    key = (model.name, hash(model.points.tobytes()), model.symmetric, K.tobytes(),
           config.template_grid, config.symmetric_views, config.template_distance,
           config.point_closing_px, config.contour_points)
    cached = _templates_cache.get(key)
    if cached is not None:
        _templates_cache.move_to_end(key)
        return cached
    if model.symmetric:  # only the axis's tilt shows: one rotation axis
        views = config.symmetric_views
        rotations = [_rot_x(2 * np.pi * i / views) for i in range(views)]
    else:
        grid = config.template_grid
        rotations = [_rot_x(2 * np.pi * i / grid) @ _rot_y(2 * np.pi * j / grid)
                     for i in range(grid) for j in range(grid)]
    centroid = model.points.mean(axis=0)
    principal = K[:2, 2]
    kept_rotations, contours, radii, offsets = [], [], [], []
    for R in rotations:
        t = np.array([0.0, 0.0, config.template_distance]) - R @ centroid
        uv = _pixels(model.points @ R.T + t, K)
        drawn = _closed_points(uv, config.point_closing_px)
        if drawn is None:
            continue
        contour = _outer_contour(drawn[0])
        if contour is None:
            continue
        normalised, centre, radius = _normalise(_resample(contour + drawn[1],
                                                          config.contour_points))
        kept_rotations.append(R)
        contours.append(normalised)
        radii.append(radius)
        offsets.append(centre - principal)
    if not kept_rotations:
        raise ValueError(f"PoseModel {model.name!r}: no training silhouette could be drawn "
                         f"at template_distance={config.template_distance} m")
    templates = _Templates(np.array(kept_rotations), np.array(contours), np.array(radii),
                           np.array(offsets), centroid)
    _templates_cache[key] = templates
    if len(_templates_cache) > _CACHE_SIZE:
        _templates_cache.popitem(last=False)
    return templates


# --- the test silhouette, prepared once -----------------------------------------------------

@dataclass(frozen=True)
class _Level:
    """Distance transforms for LM-ICP at one resolution, in a crop of the frame."""

    scale: float  # level pixels per frame pixel
    distances: np.ndarray  # (h, w, 2) float32: DT of the silhouette's contour, of the edges
    gradients: np.ndarray  # (h, w, 4) float32: their d/dx, d/dy (silhouette, then edges)
    outlier: float  # residual of a point off the crop: its diagonal


@dataclass(frozen=True)
class _View:
    """The test silhouette: its crop, normalised contour and distance transforms."""

    origin: np.ndarray  # (x, y) of the crop's (0, 0) in the frame
    size: tuple[int, int]  # crop (h, w)
    centre: np.ndarray  # (2,) contour centroid, frame px
    radius: float  # contour RMS radius, px
    contour_dt: np.ndarray  # (h, w) float32 distance to the test contour, full resolution
    nearest: np.ndarray  # (h, w, 2) float (x, y) crop px of the nearest test contour pixel
    levels: tuple[_Level, ...]  # half resolution, then full


def _distance_maps(*features: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(h, w, F) float32 distances to the nonzero pixels of each feature image, and
    (h, w, 2F) their x and y derivatives (3 × 3 Sobel, normalised), feature by feature."""
    distances, gradients = [], []
    for feature in features:
        dt = cv2.distanceTransform(np.where(feature > 0, 0, 255).astype(np.uint8),
                                   cv2.DIST_L2, cv2.DIST_MASK_PRECISE)
        distances.append(dt)
        gradients += [cv2.Sobel(dt, cv2.CV_32F, 1, 0, ksize=3, scale=0.125),
                      cv2.Sobel(dt, cv2.CV_32F, 0, 1, ksize=3, scale=0.125)]
    return (np.ascontiguousarray(np.stack(distances, axis=-1), np.float32),
            np.ascontiguousarray(np.stack(gradients, axis=-1), np.float32))


def _level(mask: np.ndarray, grey: np.ndarray, config: PoseConfig, scale: float) -> _Level:
    if scale != 1.0:
        size = (mask.shape[1] // 2, mask.shape[0] // 2)
        mask = (cv2.resize(mask.astype(np.float32), size, interpolation=cv2.INTER_AREA)
                >= 0.5).astype(np.uint8)
        grey = cv2.resize(grey, size, interpolation=cv2.INTER_AREA)
    contours, _ = cv2.findContours(mask, cv2.RETR_LIST, cv2.CHAIN_APPROX_NONE)
    contour_image = np.zeros_like(mask)
    cv2.drawContours(contour_image, contours, -1, 1)
    edges = cv2.Canny(grey, config.canny_low, config.canny_high)
    dilation = max(1, int(round(config.edge_mask_dilation * scale)))
    edges[cv2.dilate(mask, None, iterations=dilation) == 0] = 0
    edges[contour_image > 0] = 255  # the glass contour is an edge too (Lysenkov)
    h, w = mask.shape
    return _Level(scale, *_distance_maps(contour_image, edges), float(np.hypot(h, w)))


def _view(mask: np.ndarray, grey: np.ndarray, config: PoseConfig) -> _View | None:
    rows, cols = np.nonzero(mask)
    if len(rows) < 3:
        return None
    r0, r1, c0, c1 = rows.min(), rows.max() + 1, cols.min(), cols.max() + 1
    margin = max(16, int(0.5 * max(r1 - r0, c1 - c0)))
    r0, c0 = max(0, r0 - margin), max(0, c0 - margin)
    r1, c1 = min(mask.shape[0], r1 + margin), min(mask.shape[1], c1 + margin)
    r1 -= (r1 - r0) % 2  # even sizes: the half level is exactly half
    c1 -= (c1 - c0) % 2
    crop = mask[r0:r1, c0:c1].astype(np.uint8)
    grey_crop = np.ascontiguousarray(grey[r0:r1, c0:c1])
    contour = _outer_contour(crop)
    if contour is None:
        return None
    origin = np.array([c0, r0], float)
    _, centre, radius = _normalise(_resample(contour, config.contour_points))
    contour_image = np.full(crop.shape, 255, np.uint8)
    contour_image[contour[:, 1].astype(int), contour[:, 0].astype(int)] = 0
    _, labels = cv2.distanceTransformWithLabels(
        contour_image, cv2.DIST_L2, 5, labelType=cv2.DIST_LABEL_PIXEL)
    zr, zc = np.nonzero(contour_image == 0)
    coordinates = np.zeros((labels.max() + 1, 2))
    coordinates[labels[zr, zc]] = np.column_stack([zc, zr])
    precise_dt = cv2.distanceTransform(contour_image, cv2.DIST_L2, cv2.DIST_MASK_PRECISE)
    levels = (_level(crop, grey_crop, config, 0.5), _level(crop, grey_crop, config, 1.0))
    return _View(origin, crop.shape, centre + origin, radius, precise_dt,
                 coordinates[labels], levels)


def _sample(image: np.ndarray, xy: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Bilinear samples of a float32 (h, w[, c <= 4]) image at (x, y) points (edge values
    outside), and which points lay inside."""
    h, w = image.shape[:2]
    inside = (xy[:, 0] >= 0) & (xy[:, 1] >= 0) & (xy[:, 0] <= w - 1) & (xy[:, 1] <= h - 1)
    where = xy.astype(np.float32).reshape(1, -1, 2)
    values = cv2.remap(image, where, None, cv2.INTER_LINEAR, borderMode=cv2.BORDER_REPLICATE)
    return values.reshape(len(xy), -1) if image.ndim == 3 else values.ravel(), inside


# --- initial poses (§4.2.2) ----------------------------------------------------------------

def _icp_rotations(contours: np.ndarray, view: _View, iterations: int) -> np.ndarray:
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


def _template_chamfers(contours: np.ndarray, theta: np.ndarray, view: _View) -> np.ndarray:
    """Mean distance to the test contour (px) of each template contour laid by its
    similarity; a point off the crop counts the distance at the crop's edge plus its way
    there (Lysenkov)."""
    c, s = np.cos(theta)[:, None], np.sin(theta)[:, None]
    rotated = np.stack([c * contours[..., 0] - s * contours[..., 1],
                        s * contours[..., 0] + c * contours[..., 1]], axis=-1)
    pixels = ((view.centre - view.origin) + view.radius * rotated).reshape(-1, 2)
    h, w = view.size
    clamped = np.clip(pixels, 0, [w - 1, h - 1])
    values, _ = _sample(view.contour_dt, clamped)
    values = values + np.linalg.norm(pixels - clamped, axis=1)
    return values.reshape(len(contours), -1).mean(axis=1)


def _initial_poses(model: PoseModel, K: np.ndarray, view: _View, config: PoseConfig
                   ) -> list[tuple[np.ndarray, float]]:
    """The weak-perspective poses of the templates whose chamfer is within `keep_within`
    of the best and no worse than either neighbour in template order (Lysenkov's
    `suppressNonMinimum`), at most `max_hypotheses`, best first, with their chamfers
    (px)."""
    templates = _templates(model, K, config)
    theta = _icp_rotations(templates.contours, view, config.icp_iterations)
    chamfers = _template_chamfers(templates.contours, theta, view)
    local_minimum = (chamfers <= np.roll(chamfers, 1)) & (chamfers <= np.roll(chamfers, -1))
    good = local_minimum & (chamfers <= config.keep_within * chamfers.min())
    kept = [i for i in np.argsort(chamfers, kind="stable") if good[i]]
    return [(_weak_perspective(templates, i, theta[i], view, K, config), float(chamfers[i]))
            for i in kept[:config.max_hypotheses]]


def _weak_perspective(templates: _Templates, index: int, theta: float, view: _View,
                      K: np.ndarray, config: PoseConfig) -> np.ndarray:
    """§4.2.2: the similarity (scale, in-plane rotation theta, translation) of template
    `index` onto the test contour as a camera_from_object pose."""
    scale = view.radius / templates.radii[index]
    depth = config.template_distance / scale
    c, s = np.cos(theta), np.sin(theta)
    offset = scale * np.array([[c, -s], [s, c]]) @ templates.offsets[index]
    u, v = view.centre - offset  # where the 3-D centroid projects
    centroid_cam = depth * np.array([(u - K[0, 2]) / K[0, 0], (v - K[1, 2]) / K[1, 1], 1.0])
    R = _rot_z(theta) @ templates.rotations[index]
    return _pose(R, centroid_cam - R @ templates.centroid)


# --- refinement (§4.2.3, Lysenkov's LM-ICP) ------------------------------------------------

def _silhouette_points(model: PoseModel, pose: np.ndarray, K: np.ndarray, config: PoseConfig
                       ) -> tuple[np.ndarray, np.ndarray] | None:
    """The indices of the model points on the projected silhouette's contour (the nearest
    point to each contour pixel of the closed projection) and the contour pixels (frame
    px); None if the pose puts points behind the camera or spreads them implausibly."""
    cam = model.points @ pose[:3, :3].T + pose[:3, 3]
    if np.any(cam[:, 2] <= 1e-3):
        return None
    uv = _pixels(cam, K)
    drawn = _closed_points(uv, config.point_closing_px)
    if drawn is None:
        return None
    closed, low = drawn
    contour = _outer_contour(closed)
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


class _Problem:
    """Trimmed LM-ICP residuals of fixed model points at one level."""

    def __init__(self, points: np.ndarray, K: np.ndarray, view: _View, level: _Level,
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


class _FreePose:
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
        rotation = _rotation(step[:3])
        new_t = R @ (self.centroid - rotation @ self.centroid + step[3:]) + t
        return _pose(R @ rotation, new_t)


class _TablePose:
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
            R = _rotation(step[0] * self.up) @ R
        return _pose(R, t + step[-2] * self.across + step[-1] * self.along)


def _lm_step(problem: _Problem, pose: np.ndarray, space, damping: float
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


def _lm_level(model: PoseModel, pose: np.ndarray, K: np.ndarray, view: _View, level: _Level,
              space, config: PoseConfig, iterations: int | None = None) -> np.ndarray:
    """At most `iterations` (default `refine_iterations`) LM iterations at one level. Each
    outer iteration re-picks the model points on the projected silhouette's contour, then
    takes up to `_INNER_STEPS` LM steps on them; a level ends when its first step hardly
    moves."""
    iterations = config.refine_iterations if iterations is None else iterations
    damping, used = 1e-3, 0
    while used < iterations:
        picked = _silhouette_points(model, pose, K, config)
        if picked is None:
            break
        problem = _Problem(model.points[picked[0]], K, view, level, config.trim_fraction)
        first_moved = None
        for _ in range(min(_INNER_STEPS, iterations - used)):
            used += 1
            stepped = _lm_step(problem, pose, space, damping)
            if stepped is None:
                return pose
            pose, damping, moved = stepped
            first_moved = moved if first_moved is None else first_moved
            if moved < _CONVERGED_PX:
                break
        if first_moved < _CONVERGED_PX:
            break
    return pose


def _stand_on_table(model: PoseModel, pose: np.ndarray, plane: TablePlane) -> np.ndarray:
    """Lysenkov's table constraint: turn the model about its centroid so that its z is the
    table's up, then move it along up until its lowest point is on the plane."""
    up = plane.frame.up
    R, t = pose[:3, :3], pose[:3, 3]
    axis = R[:, 2]
    angle = np.arccos(np.clip(axis @ up, -1.0, 1.0))
    turn = np.cross(axis, up)
    if np.linalg.norm(turn) < 1e-9:  # parallel or antiparallel: any perpendicular axis
        turn = np.cross(axis, [1.0, 0, 0] if abs(axis[0]) < 0.9 else [0, 1.0, 0])
    rotation = _rotation(turn / np.linalg.norm(turn) * angle)
    centre = R @ model.points.mean(axis=0) + t
    R_new = rotation @ R
    t_new = centre - R_new @ model.points.mean(axis=0)
    heights = (model.points @ R_new.T + t_new) @ up + abs(plane.offset)
    return _pose(R_new, t_new - heights.min() * up)


def _final_chamfer(model: PoseModel, pose: np.ndarray, K: np.ndarray, view: _View,
                   config: PoseConfig) -> float:
    """Mean distance (px) of the model's projected contour to the test contour."""
    picked = _silhouette_points(model, pose, K, config)
    if picked is None:
        return np.inf
    values, inside = _sample(view.contour_dt, picked[1] - view.origin)
    h, w = view.size
    return float(np.where(inside, values, np.hypot(h, w)).mean())


# --- the estimator --------------------------------------------------------------------------

def estimate_thesis(mask: np.ndarray, grey: np.ndarray, K: np.ndarray, plane: TablePlane | None,
                    models: Sequence[PoseModel], config: PoseConfig
                    ) -> list[tuple[PoseModel, np.ndarray, float]]:
    """The thesis's estimator on one test silhouette `mask` (H, W bool, full frame) of the
    grey image `grey` (H, W uint8): for each model its best pose, ranked best first, as
    (model, camera_from_object 4×4, score in [0, 1], higher better).

    `grey` gives the Canny edges; `plane` (with `config.table_constraint`) stands every
    pose on the table. score = 1 / (1 + final chamfer in px). A model for which no pose
    survives (every hypothesis put it behind the camera) is left out; an empty mask
    gives [].
    """
    mask = np.asarray(mask)
    grey = np.asarray(grey)
    if mask.ndim != 2:
        raise ValueError(f"mask must be (H, W), got shape {mask.shape}")
    if grey.shape != mask.shape or grey.dtype != np.uint8:
        raise ValueError(f"grey must be (H, W) uint8 like mask {mask.shape}, got shape "
                         f"{grey.shape} dtype {grey.dtype}")
    K = np.asarray(K, dtype=np.float64)
    if K.shape != (3, 3):
        raise ValueError(f"K must be 3×3, got shape {K.shape}")
    if not isinstance(config, PoseConfig):
        raise TypeError(f"config must be a PoseConfig, got {type(config).__name__}")
    if plane is not None and not isinstance(plane, TablePlane):
        raise TypeError(f"plane must be a TablePlane or None, got {type(plane).__name__}")
    view = _view(mask.astype(bool), grey, config)
    if view is None:
        return []
    on_table = plane is not None and config.table_constraint
    half, full = view.levels
    results = []
    for model in models:
        if not isinstance(model, PoseModel):
            raise TypeError(f"models must be PoseModel instances, got {type(model).__name__}")
        space = _FreePose(model.points.mean(axis=0))
        table = _TablePose(plane, not model.symmetric) if on_table else None
        best_pose, best_chamfer = None, np.inf
        for pose, _ in _initial_poses(model, K, view, config):
            pose = _lm_level(model, pose, K, view, half, space, config,
                             _STEPS_BEFORE_TABLE if on_table else None)
            if on_table:
                pose = _stand_on_table(model, pose, plane)
                pose = _lm_level(model, pose, K, view, half, table, config)
            chamfer = _final_chamfer(model, pose, K, view, config)
            if chamfer < best_chamfer:
                best_pose, best_chamfer = pose, chamfer
        if best_pose is None:
            continue
        # the best hypothesis, at full resolution (Lysenkov refines only the best finally)
        best_pose = _lm_level(model, best_pose, K, view, full, table or space, config)
        chamfer = _final_chamfer(model, best_pose, K, view, config)
        results.append((model, best_pose, 1.0 / (1.0 + chamfer)))
    results.sort(key=lambda item: -item[2])
    return results
