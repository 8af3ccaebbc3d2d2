"""Training: each model's silhouette contours over a grid of rotations, cached per model and
camera."""

from __future__ import annotations

from collections import OrderedDict
from dataclasses import dataclass

import numpy as np

from perception.pose.config import PoseConfig
from perception.pose.thesis.geometry import (closed_points, normalise_contour, outer_contour,
                                             project_pixels, resample_contour, rot_x, rot_y)
from perception.pose_model import PoseModel

_CACHE_SIZE = 64  # (model, K, settings) template sets kept


@dataclass(frozen=True)
class Templates:
    """A model's training silhouettes for one camera matrix."""

    rotations: np.ndarray  # (T, 3, 3) camera_from_object rotation of each view
    contours: np.ndarray  # (T, N, 2) outer contours, centred, unit RMS radius
    radii: np.ndarray  # (T,) RMS radius of each contour, px
    offsets: np.ndarray  # (T, 2) contour centroid minus the 3-D centroid's projection, px
    centroid: np.ndarray  # (3,) the model points' centroid, object frame


_templates_cache: OrderedDict[tuple, Templates] = OrderedDict()

def templates_for(model: PoseModel, K: np.ndarray, config: PoseConfig) -> Templates:
    key = (model.name, hash(model.points.tobytes()), model.symmetric, K.tobytes(),
           config.template_grid, config.symmetric_views, config.template_distance,
           config.point_closing_px, config.contour_points)
    cached = _templates_cache.get(key)
    if cached is not None:
        _templates_cache.move_to_end(key)
        return cached
    if model.symmetric:  # only the axis's tilt shows: one rotation axis
        views = config.symmetric_views
        rotations = [rot_x(2 * np.pi * i / views) for i in range(views)]
    else:
        grid = config.template_grid
        rotations = [rot_x(2 * np.pi * i / grid) @ rot_y(2 * np.pi * j / grid)
                     for i in range(grid) for j in range(grid)]
    centroid = model.points.mean(axis=0)
    principal = K[:2, 2]
    kept_rotations, contours, radii, offsets = [], [], [], []
    for R in rotations:
        t = np.array([0.0, 0.0, config.template_distance]) - R @ centroid
        uv = project_pixels(model.points @ R.T + t, K)
        drawn = closed_points(uv, config.point_closing_px)
        if drawn is None:
            continue
        contour = outer_contour(drawn[0])
        if contour is None:
            continue
        normalised, centre, radius = normalise_contour(resample_contour(contour + drawn[1],
                                                          config.contour_points))
        kept_rotations.append(R)
        contours.append(normalised)
        radii.append(radius)
        offsets.append(centre - principal)
    if not kept_rotations:
        raise ValueError(f"PoseModel {model.name!r}: no training silhouette could be drawn "
                         f"at template_distance={config.template_distance} m")
    templates = Templates(np.array(kept_rotations), np.array(contours), np.array(radii),
                           np.array(offsets), centroid)
    _templates_cache[key] = templates
    if len(_templates_cache) > _CACHE_SIZE:
        _templates_cache.popitem(last=False)
    return templates
