"""Every threshold of transparent-object detection, in one frozen object."""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class DetectionConfig:
    """Thresholds of both detection methods; defaults follow the thesis (§3.1) and its code.

    Where the thesis text and its code differ, the code's value is used:

    - Small components: the code drops contours under 50 points, the baseline (Lysenkov)
      areas under 40 px; both are kept (`min_contour_points`, `baseline_min_area`).
    - Highlight threshold: the text says "where the slope of the residual curve increases
      significantly"; the code scans down from 254 and stops at the first residual jump
      above 500 (`highlight_residual_jump`). Perimeter = number of boundary pixels of
      (grey > k), as the code counts Canny edge pixels of the thresholded image; here it is
      computed exactly for all k at once from two histograms (see `highlights.py`).
    - Transparency score: the text averages two terms (colour similarity, SD value) and calls
      a candidate transparent *under* 0.6; the code averages three flipped terms (CS, SD, HL)
      and keeps it *above* 0.6. The code's version is used (`transparency_threshold`).
    - GrabCut seed (thesis code): 2 iterations, bounding box probable foreground, the
      region definite foreground. Baseline: eroded mask (6 it.) definite FG, mask probable
      FG, dilated mask (12 it.) probable BG, 20 px margin.

    Changes against the thesis recipe (and why) are marked "CHANGED" on their field:

    - `local_highlight_contrast`: in the simulated frames ~17 % of glass objects have no
      pixel the global curve threshold calls a highlight (their lamp glint does not
      saturate), so HL is also 1 when the region's 5 brightest pixels outshine the median of
      the surrounding ring's pixels that have depth (the table; not a dark neighbour) by 10
      grey levels (20 before hole splitting). Dark (absorber) regions never do.
    - `highlight_min_threshold`: the curve scan stops at 200 so that a flat-topped curve
      never makes the table itself a highlight.
    - `grabcut_max_pixels`: crops above 5000 px are cut at reduced resolution (speed; same
      recall and precision on the tuning scenes), the definite seeds kept at full resolution.
    - `min_area`: holes under 150 px are dropped before GrabCut (speed; glass of interest
      covers >= 200 px).
    - `fill_holes`: stray valid readings inside a glass hole are filled in.
    - `thesis_seeding = "lysenkov"` (CHANGED): the thesis seed (region definite FG) can
      never shrink a hole; the baseline's trimap (eroded core definite, hole probable FG,
      ring probable BG) can. Tried and dropped: hole probable FG only, each connected
      piece of the cut a candidate (recall 0.43 vs 0.56); cutting holes at necks found by
      erosion (no recall gain, many more fragments).
    - `transparency_threshold` 0.6 -> 0.4 (CHANGED), see its field.
    - hole splitting (ADDED, `split_*`, `hole_split.py`): a glass hole that runs into a
      dark or metal neighbour's hole is cut where the colour stops looking like the table
      or where the nearer readings are another object's surface. Tuning seeds 0-29:
      recall 0.59 -> 0.74 with the same precision.
    - GrabCut may only grow a hole (CHANGED): the thesis method's silhouette is the cut
      united with its (split) hole, so that GrabCut adds the glass rims without eating into
      the hole (on the tuning seeds it shrank 7 of 140 glass silhouettes below IoU 0.5):
      recall 0.74 -> 0.81.
    - touching silhouettes are joined (ADDED): the sensor breaks some glass holes in two
      (a goblet's bowl and base); GrabCut grows both pieces to the same rims, and two
      accepted silhouettes within 3 px of each other become one candidate.
    - base over the table (ADDED): the baseline's "over the table plane" test, applied
      where an upright object meets the table (the middle of the silhouette's lowest rows):
      drops the holes along the table's edge. Tuning seeds 0-59, all changes together:
      recall 0.58 -> 0.81, precision 0.86 -> 0.88 (the step-by-step figures above were
      measured on the frames of the sensor's earlier edge dropout, 0.5 instead of 0.3).
    - known objects (ADDED, `overlap_*`, `overlap_split.py`; only when `detect` is given
      `models`): each accepted silhouette is explained by up to `overlap_max_objects`
      upright models on the table plane; overlapping glass is split between the objects
      and a silhouette that fits with IoU < `overlap_min_fit` is rejected; a hole without
      highlight goes on when it is not dark, sees through to the table and a model fits
      it with IoU >= `unlit_min_fit` (GrabCut, then the tests but the score, whose HL term
      it lacks); placed objects must stand apart (`overlap_min_separation`: single
      graduated cylinders were split into two). Tuning seeds 0-59: recall 0.786 -> 0.900,
      precision 0.860 -> 0.960 (splitting alone: 0.876 / 0.870; with the fit rejection at
      0.4: 0.883 / 0.941; the unlit holes: 0.914 / 0.943 at 0.4, 0.903 / 0.953 at 0.5;
      separation 0.8: 0.900 / 0.960, 1.0: 0.900 / 0.963; fit size 48/64/80 px gave
      0.876/0.883/0.869 recall). Upright objects only: a glass lying on its side fits no
      model and is rejected.
    - see-through test (ADDED, `see_through*`, `max_darkening`): glass is transparent to
      the Kinect's depth as well, so the few valid readings inside a glass silhouette lie
      on the table plane behind it, while readings on steel or dark objects lie on their
      own surface above the table. A candidate is accepted when its thesis score passes
      AND at least `min_see_through` of its readings lie within `see_through_tolerance`
      of the table plane (RANSAC, as the baseline fits it), AND it is not much darker
      than its surroundings (matte black absorbers). On tuning seeds 0-59 the readings
      of 95 % (median) of glass holes lie on the plane vs 1 % for steel, 10 % for black.
    """

    # --- candidates: invalid depth -> morphology -> connected components -------------
    opening_iterations: int = 1  # 3x3 opening: removes isolated dropout speckle
    closing_iterations: int = 2  # 3x3 closing: joins a glass hole broken by stray readings
    fill_holes: bool = True  # valid islands inside a glass hole belong to the glass
    min_contour_points: int = 50  # thesis code: contours under 50 points are dropped
    baseline_min_area: int = 40  # Lysenkov: components under 40 px are dropped
    min_area: int = 150  # CHANGED: also drop areas under 150 px (objects of interest >= 200 px)

    # --- highlights --------------------------------------------------------------------
    highlight_residual_jump: float = 500.0  # thesis code: residual jump > 500
    highlight_min_threshold: int = 200  # CHANGED: a highlight is never darker than this
    local_highlight_contrast: float = 10.0  # CHANGED: or brightest px >= ring median + 10
    local_highlight_pixels: int = 5  # how many brightest pixels that takes (their mean)
    highlight_dilation: int = 3  # px: highlights on a glass rim lie just outside the hole

    # --- hole splitting (ADDED) --------------------------------------------------------
    split_lightness: float = 80.0  # ADDED: Lab lightness off the table's by more: opaque
    split_median_px: int = 5  # ADDED: median filter (odd px) on that difference
    split_surface_height: float = 0.04  # ADDED: m above the table: a reading on an object
    split_min_fraction: float = 0.1  # ADDED: split only when this much of a hole is opaque

    # --- glass in front of glass, with known models (ADDED, `overlap_split.py`) ---------
    overlap_fit_size: int = 64  # ADDED: px of a silhouette's longer side in the model fit
    overlap_min_gain: float = 0.1  # ADDED: two objects must explain the silhouette this much
    # better (IoU) than one, ...
    overlap_min_exclusive: float = 0.4  # ADDED: ... the second adding this much of its own
    overlap_min_fit: float = 0.5  # ADDED: reject a silhouette no known object fits this well
    unlit_min_fit: float = 0.6  # ADDED: with models, a hole without highlight goes on (and is
    # kept) when not dark, seen through, and a known object fits it this well
    overlap_max_objects: int = 3  # ADDED: at most this many objects explain one silhouette
    overlap_min_separation: float = 0.8  # ADDED: their feet at least this much of the sum of
    # their widest radii apart (solid objects do not stand inside each other)

    # --- GrabCut -------------------------------------------------------------------------
    grabcut_iterations: int = 2  # thesis code
    grabcut_margin: int = 20  # px around the region's box (crop, not full frame)
    grabcut_max_pixels: int = 5000  # CHANGED (speed): larger crops are cut at lower resolution
    thesis_seeding: str = "lysenkov"  # CHANGED: GrabCut seed of the thesis method ("thesis"
    # or "lysenkov"): the baseline's trimap can shrink a hole; tuning seeds 0-59 recall
    # 0.56 vs 0.40 (with the see-through test), precision 0.84 vs 0.76
    baseline_erosion_iterations: int = 6
    baseline_dilation_iterations: int = 12

    # --- transparency score ------------------------------------------------------------
    hue_bins: int = 36
    sd_cap: float = 20.0  # s capped at 20; SD = (cap - s) / cap
    sd_window_fraction: float = 0.001  # window side ~ sqrt(0.001 * area), odd, >= 3
    transparency_threshold: float = 0.4  # CHANGED (code: 0.6): keep if score > 0.4; with
    # the see-through test doing the rejecting, 0.6 dropped 1 in 4 glass (SD is low on the
    # now bright glass rims) for no precision gain (tuning seeds 0-59)

    # --- see-through evidence (ADDED; depth, not in the thesis) ------------------------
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

    def __post_init__(self) -> None:
        for name in ("opening_iterations", "closing_iterations", "min_contour_points",
                     "baseline_min_area", "min_area", "highlight_dilation",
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
        for name in ("overlap_min_exclusive", "overlap_min_fit", "unlit_min_fit"):
            if not 0 <= getattr(self, name) <= 1:
                raise ValueError(f"DetectionConfig.{name} must be in 0..1, got "
                                 f"{getattr(self, name)}")
        if not 0 <= self.min_see_through <= 1:
            raise ValueError("DetectionConfig.min_see_through must be in 0..1")
        if self.see_through_tolerance <= 0:
            raise ValueError("DetectionConfig.see_through_tolerance must be > 0")
        if not 0 <= self.highlight_min_threshold <= 254:
            raise ValueError("DetectionConfig.highlight_min_threshold must be in 0..254")
