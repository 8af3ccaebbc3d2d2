"""Every setting of pose estimation and recognition, in one frozen object."""

from __future__ import annotations

from dataclasses import dataclass, fields


@dataclass(frozen=True)
class PoseConfig:
    """Settings of both estimators; the thesis's follow the thesis (ch. 4) and Lysenkov's code.

    thesis: templates of the model's silhouette over a grid of viewing rotations; Procrustes
    (centre, RMS-radius scale, 2-D ICP rotation) against the test silhouette's contour;
    chamfer distance ranks them; weak perspective gives the pose; LM-ICP refines it on the
    silhouette and Canny edges; the table constraint stands it on the table.
    ours: the detector's fit of upright models on the table plane (`rank_models`), refined
    at full resolution by the overlap of the model's exact silhouette with the observed one.
    """

    # --- both ------------------------------------------------------------------------------
    alternatives: int = 3  # next-best models reported beside each estimate
    # --- thesis: training silhouettes (thesis §4.1.2) --------------------------------------
    template_grid: int = 10  # Rx × Ry steps over 0…2π (10 × 10 = 100 views)
    symmetric_views: int = 10  # views of a solid of revolution (only the axis's tilt shows)
    template_distance: float = 1.0  # m from the camera at which templates are drawn
    point_closing_px: int = 7  # morphological closing that turns projected points into a region
    # --- thesis: initial pose (§4.2.2) ------------------------------------------------------
    contour_points: int = 200  # points a contour is resampled to for 2-D ICP
    icp_iterations: int = 50  # 2-D ICP (rotation) iterations
    keep_within: float = 1.5  # keep templates whose chamfer is within this factor of the best
    max_hypotheses: int = 5  # of those, at most this many are refined per model
    # --- thesis: refinement (§4.2.3, Lysenkov's LM-ICP) -------------------------------------
    refine_iterations: int = 30  # LM-ICP iterations (half resolution first)
    trim_fraction: float = 0.65  # residuals kept (the smallest)
    canny_low: float = 50.0  # Canny thresholds for the test image's edges
    canny_high: float = 150.0
    edge_mask_dilation: int = 5  # px: Canny edges count inside the glass mask grown by this
    table_constraint: bool = True  # stand the refined pose on the fitted table (Lysenkov)
    # --- ours: refinement on the table ------------------------------------------------------
    refine_models: int = 8  # at most this many of the best coarse fits refined at full size
    refine_min_fit: float = 0.5  # ... and only those whose coarse IoU reaches this
    refine_step: float = 0.006  # m: first step of the search along the table
    refine_evaluations: int = 80  # overlap evaluations per model at most
    yaw_step: float = 0.35  # rad: first yaw step for a model that is not a solid of revolution
    surface_height: float = 0.02  # m: a reading this far above the table is an object's
    unseen_penalty: float = 0.1  # score lost per share of a silhouette that lies unseen

    def __post_init__(self) -> None:
        for f in fields(self):
            value = getattr(self, f.name)
            if isinstance(value, bool):
                continue
            if not value > 0:
                raise ValueError(f"PoseConfig.{f.name} must be positive, got {value!r}")
        if not 0 < self.trim_fraction <= 1:
            raise ValueError(f"PoseConfig.trim_fraction must be in (0, 1], got {self.trim_fraction}")
        if self.keep_within < 1:
            raise ValueError(f"PoseConfig.keep_within must be >= 1, got {self.keep_within}")
        for name in ("template_grid", "symmetric_views", "contour_points", "icp_iterations",
                     "max_hypotheses", "refine_iterations", "refine_models",
                     "refine_evaluations", "alternatives", "point_closing_px",
                     "edge_mask_dilation"):
            if int(getattr(self, name)) != getattr(self, name):
                raise ValueError(f"PoseConfig.{name} must be an integer, got {getattr(self, name)!r}")
