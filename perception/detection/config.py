"""Every threshold of transparent-object detection, in one frozen object."""

from __future__ import annotations

from dataclasses import dataclass, replace


@dataclass(frozen=True)
class DetectionConfig:
    """Thresholds of both detection methods; defaults follow the thesis (§3.1) and its code.

    Where the thesis text and its code differ, the code's value is used (minimum contour
    points and baseline area, the highlight residual jump, the transparency score as the
    mean of three terms kept above its threshold, the GrabCut seeds). CHANGED marks a value
    that departs from the thesis recipe, ADDED a step the thesis does not have; each says
    why in one line. How each was tuned, and what it measured: docs/detection.md.
    """

    # --- candidates: invalid depth -> morphology -> connected components -------------
    opening_iterations: int = 1  # 3x3 opening: removes isolated dropout speckle
    closing_iterations: int = 2  # 3x3 closing: joins a glass hole broken by stray readings
    fill_holes: bool = True  # ADDED: valid islands inside a glass hole belong to the glass
    min_contour_points: int = 50  # thesis code: contours under 50 points are dropped
    baseline_min_area: int = 40  # Lysenkov: components under 40 px are dropped
    min_area: int = 150  # CHANGED: also drop areas under 150 px (objects of interest >= 200 px)
    blind_band_share: float = 0.0  # ADDED: side columns with this share of rows unread are
    # the band registration leaves, no candidate (0: off)
    blind_min_share: float = 0.0  # ADDED: a hole this share of the image is a region the
    # sensor does not see (a far floor); its broad core is no candidate (0: off)
    blind_core_fraction: float = 0.06  # ADDED: ... "broad" is this share of the image width

    # --- highlights --------------------------------------------------------------------
    highlight_residual_jump: float = 500.0  # thesis code: residual jump > 500
    highlight_min_threshold: int = 200  # CHANGED: never darker: a flat curve spares the table
    local_highlight_contrast: float = 10.0  # CHANGED: HL also if brightest px >= ring median +
    # this (a lamp's glint on glass that does not saturate)
    local_highlight_pixels: int = 5  # how many brightest pixels that takes (their mean)
    highlight_dilation: int = 3  # px: highlights on a glass rim lie just outside the hole

    # --- hole splitting (ADDED: a glass hole shared with a dark or steel neighbour) -----
    split_lightness: float = 80.0  # ADDED: Lab lightness off the table's by more: opaque
    split_median_px: int = 5  # ADDED: median filter (odd px) on that difference
    split_surface_height: float = 0.04  # ADDED: m above the table: a reading on an object
    split_min_fraction: float = 0.1  # ADDED: split only when this much of a hole is opaque
    split_surface_opening: int = 0  # ADDED: 3x3 openings of those readings before they
    # count (scattered wrong readings on refracting glass are no surface)

    # --- glass in front of glass, with known models (ADDED, `model_fit.py`) -------------
    overlap_fit_size: int = 64  # ADDED: px of a silhouette's longer side in the model fit
    overlap_min_gain: float = 0.1  # ADDED: two objects must explain the silhouette this much
    # better (IoU) than one, ...
    overlap_min_exclusive: float = 0.4  # ADDED: ... the second adding this much of its own
    overlap_min_residual: float = 0.85  # ADDED: or the second covering this much of what the
    overlap_residual_exclusive: float = 0.33  # others leave, with this much of its own (a
    # thin test tube mostly hidden behind a goblet adds little IoU)
    overlap_front_min_fit: float = 0.8  # ADDED: where what is left lies below the placed
    overlap_front_min_gain: float = 0.05  # objects (a tube in front, its foot lower), the
    # objects together must explain this much IoU, and this much more (else it was more
    # often the placed object's own foot or a neighbour's strip that the fit missed)
    look_for_min_gain: float = 0.05  # ADDED: where a task names an object none was found
    look_for_min_fit: float = 0.7  # as, a silhouette is split to show it where it explains
    # this much more IoU, and the objects this much in all (`look_for.py`)
    look_for_join_min_fit: float = 0.65  # ADDED: where none hides it, pieces of silhouettes
    # (accepted or rejected) standing one above another are joined where the named object,
    # fitting them best, fits them this well (`look_for.py`)
    overlap_other_first: float = 0.6  # ADDED: where the best single fit leaves much, the fit
    # is tried again from each other model fitting at least this share as well
    overlap_other_gain: float = 0.13  # ADDED: ... and wins explaining this much more IoU per
    # object it uses beyond the first try's (a beaker and a tube a wide goblet fits best)
    overlap_min_fit: float = 0.5  # ADDED: reject a silhouette no known object fits this well
    unlit_min_fit: float = 0.6  # ADDED: with models, a hole without highlight goes on (and is
    # kept) when not dark, seen through, and a known object fits it this well
    overlap_max_objects: int = 3  # ADDED: at most this many objects explain one silhouette
    overlap_min_separation: float = 0.8  # ADDED: their feet at least this much of the sum of
    # their widest radii apart (solid objects do not stand inside each other)
    join_unseen: bool = True  # ADDED: a piece rejected only for want of a reading inside
    # may join a stacked one that no model fits alone (a test tube broken in two)
    unseen_min_fit: float = 0.7  # ADDED: with models, a silhouette rejected only for want of
    # a reading inside (a thin test tube, all hole) is kept when a known object fits it this well
    join_parts: bool = True  # ADDED: a silhouette no model fits joins the one above or below
    # it when one model explains both (a goblet's bowl and foot, its thin stem unseen)
    join_weak_fit: float = 0.6  # ADDED: one fitted less well joins too, where one model
    # explains the two better than either alone (a tall cylinder's hole broken in two)

    # --- GrabCut -------------------------------------------------------------------------
    grabcut_iterations: int = 2  # thesis code
    grabcut_margin: int = 20  # px around the region's box (crop, not full frame)
    grabcut_max_pixels: int = 5000  # CHANGED (speed): larger crops are cut at lower resolution
    thesis_seeding: str = "lysenkov"  # CHANGED: GrabCut seed of the thesis method ("thesis"
    # or "lysenkov"): the baseline's trimap can shrink a hole, the thesis's seed cannot
    baseline_erosion_iterations: int = 6
    baseline_dilation_iterations: int = 12
    grabcut_grows_only: bool = True  # CHANGED: the silhouette is the cut united with its hole
    # (GrabCut adds the glass rims, never eats into the hole)
    join_touching: bool = True  # ADDED: accepted pieces within 3 px become one (a hole the
    # sensor broke in two)
    base_on_table: bool = True  # ADDED: the baseline's over-the-table test at the foot

    # --- transparency score ------------------------------------------------------------
    hue_bins: int = 36
    sd_cap: float = 20.0  # s capped at 20; SD = (cap - s) / cap
    sd_window_fraction: float = 0.001  # window side ~ sqrt(0.001 * area), odd, >= 3
    transparency_threshold: float = 0.4  # CHANGED (code: 0.6): keep if score > 0.4; the
    # see-through test does the rejecting, and SD is low on bright glass rims

    # --- see-through evidence (ADDED: glass readings lie on the table behind it) -------
    see_through: bool = True  # ADDED: require the depth readings inside to lie on the table
    see_through_tolerance: float = 0.015  # ADDED: m from the table plane that counts as "on"
    min_see_through: float = 0.5  # ADDED: fraction of readings inside on the table plane
    min_see_through_readings: int = 3  # ADDED: fewer valid readings inside -> no evidence
    max_darkening: float = 50.0  # ADDED: reject if mean grey inside < ring mean - this

    # --- table plane (Lysenkov baseline) ---------------------------------------------
    plane_ransac_iterations: int = 200
    plane_inlier_distance: float = 0.01  # m
    plane_sample_points: int = 5000  # valid pixels sampled for RANSAC
    plane_seed: int = 0  # RANSAC's generator seed: same frame, same plane

    @classmethod
    def for_sensor(cls, sensor: str) -> "DetectionConfig":
        """The thresholds as tuned on one sensor's frames: "fast" (the simulator's rules;
        the defaults) or "raytraced" (the ray-traced Kinect, seeds 9000–9019, where
        refracting glass gives scattered wrong readings and darker, noisier colour)."""
        if sensor not in SENSOR_PRESETS:
            raise ValueError(f"no detection thresholds tuned for sensor {sensor!r}; "
                             f"choose one of {tuple(SENSOR_PRESETS)}")
        return replace(cls(), **SENSOR_PRESETS[sensor])

    @classmethod
    def as_written(cls) -> "DetectionConfig":
        """The thesis's recipe as its text and code have it: its GrabCut seed, its 0.6
        score threshold, and none of the steps marked ADDED or CHANGED here (no hole
        splitting, see-through, darkening or base tests, no local highlights, no minimum
        highlight threshold or area, no hole filling, GrabCut free to shrink a hole)."""
        return replace(cls(), fill_holes=False, min_area=0, highlight_min_threshold=0,
                       local_highlight_contrast=0.0, highlight_dilation=0, split_lightness=0.0,
                       split_surface_height=0.0, thesis_seeding="thesis",
                       transparency_threshold=0.6, see_through=False,
                       grabcut_grows_only=False, join_touching=False, base_on_table=False)

    def __post_init__(self) -> None:
        for name in ("opening_iterations", "closing_iterations", "min_contour_points",
                     "baseline_min_area", "min_area", "highlight_dilation",
                     "split_surface_opening",
                     "baseline_erosion_iterations", "baseline_dilation_iterations",
                     "min_see_through_readings"):
            if getattr(self, name) < 0:
                raise ValueError(f"DetectionConfig.{name} must be >= 0, got {getattr(self, name)}")
        for name in ("grabcut_iterations", "hue_bins", "plane_ransac_iterations",
                     "plane_sample_points"):
            if getattr(self, name) < 1:
                raise ValueError(f"DetectionConfig.{name} must be >= 1, got {getattr(self, name)}")
        if self.thesis_seeding not in ("thesis", "lysenkov"):
            raise ValueError("DetectionConfig.thesis_seeding must be 'thesis' or 'lysenkov', "
                             f"got {self.thesis_seeding!r}")
        if self.split_median_px < 1 or self.split_median_px % 2 == 0:
            raise ValueError("DetectionConfig.split_median_px must be an odd number >= 1, "
                             f"got {self.split_median_px}")
        if not 0 <= self.split_min_fraction <= 1:
            raise ValueError("DetectionConfig.split_min_fraction must be in 0..1")
        if self.overlap_max_objects < 1:
            raise ValueError(f"DetectionConfig.overlap_max_objects must be >= 1, got "
                             f"{self.overlap_max_objects}")
        if self.overlap_fit_size < 8:
            raise ValueError(f"DetectionConfig.overlap_fit_size must be >= 8 px, got "
                             f"{self.overlap_fit_size}")
        for name in ("blind_band_share", "blind_min_share", "blind_core_fraction",
                     "overlap_min_exclusive", "overlap_min_residual", "overlap_front_min_fit",
                     "overlap_front_min_gain", "look_for_min_gain", "look_for_min_fit",
                     "look_for_join_min_fit",
                     "overlap_residual_exclusive", "overlap_other_first", "overlap_other_gain",
                     "overlap_min_fit", "join_weak_fit",
                     "unlit_min_fit",
                     "unseen_min_fit"):
            if not 0 <= getattr(self, name) <= 1:
                raise ValueError(f"DetectionConfig.{name} must be in 0..1, got "
                                 f"{getattr(self, name)}")
        if not 0 <= self.min_see_through <= 1:
            raise ValueError("DetectionConfig.min_see_through must be in 0..1")
        if self.see_through_tolerance <= 0:
            raise ValueError("DetectionConfig.see_through_tolerance must be > 0")
        if not 0 <= self.highlight_min_threshold <= 254:
            raise ValueError("DetectionConfig.highlight_min_threshold must be in 0..254")


# DetectionConfig.for_sensor: what each sensor's tuning changed from the defaults
SENSOR_PRESETS: dict[str, dict] = {
    "fast": {},
    "raytraced": {"blind_band_share": 0.8, "blind_min_share": 0.06, "split_surface_opening": 1,
                  "split_lightness": 120.0, "closing_iterations": 0, "overlap_min_fit": 0.55,
                  "min_see_through": 0.1},
}
