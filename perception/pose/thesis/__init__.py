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
  projection) are re-picked every `refine._INNER_STEPS` LM iterations or sooner; a level ends
  when an LM step moves no point `refine._CONVERGED_PX`, after `refine_iterations`, or when no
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

Stages, one module each: `geometry`, `templates` (training), `view` (the test silhouette),
`matching` (Procrustes, ICP, chamfer, weak perspective), `refine` (LM-ICP, table).
"""

from __future__ import annotations

import numpy as np

from collections.abc import Sequence

from perception.detection.table_plane import TablePlane
from perception.pose.config import PoseConfig
from perception.pose.thesis.matching import initial_poses
from perception.pose.thesis.refine import (FreePose, TablePose, final_chamfer, lm_level,
                                           stand_on_table)
from perception.pose.thesis.view import make_view
from perception.pose_model import PoseModel

_STEPS_BEFORE_TABLE = 5  # 6-D LM iterations before the table constraint (Lysenkov's 5)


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
    view = make_view(mask.astype(bool), grey, config)
    if view is None:
        return []
    on_table = plane is not None and config.table_constraint
    half, full = view.levels
    results = []
    for model in models:
        if not isinstance(model, PoseModel):
            raise TypeError(f"models must be PoseModel instances, got {type(model).__name__}")
        space = FreePose(model.points.mean(axis=0))
        table = TablePose(plane, not model.symmetric) if on_table else None
        best_pose, best_chamfer = None, np.inf
        for pose, _ in initial_poses(model, K, view, config):
            pose = lm_level(model, pose, K, view, half, space, config,
                             _STEPS_BEFORE_TABLE if on_table else None)
            if on_table:
                pose = stand_on_table(model, pose, plane)
                pose = lm_level(model, pose, K, view, half, table, config)
            chamfer = final_chamfer(model, pose, K, view, config)
            if chamfer < best_chamfer:
                best_pose, best_chamfer = pose, chamfer
        if best_pose is None:
            continue
        # the best hypothesis, at full resolution (Lysenkov refines only the best finally)
        best_pose = lm_level(model, best_pose, K, view, full, table or space, config)
        chamfer = final_chamfer(model, best_pose, K, view, config)
        results.append((model, best_pose, 1.0 / (1.0 + chamfer)))
    results.sort(key=lambda item: -item[2])
    return results


__all__ = ["estimate_thesis"]
