"""Transparent-object detection: each stage on small synthetic arrays, one rendered scene."""

from __future__ import annotations

import dataclasses
import json

import cv2
import numpy as np
import pytest

from perception import (METHODS, Detection, DetectionConfig, detect, detection_to_json,
                        overlay_picture)
from perception.detection.candidates import depth_holes
from perception.detection.grabcut import grabcut_region
from perception.detection.highlights import highlight_mask, perimeter_curve
from perception.detection.hole_split import split_holes
from perception.detection import look_for
from perception.detection.detector import make_candidate
from perception.detection.model_fit import (explain_silhouette, explain_with, feet_behind_pixel,
                                              rank_models)
from perception.detection.table_plane import TablePlane, fit_table_plane
from perception.pose_model import PoseModel, silhouette, upright_pose
from perception.detection.transparency import (darkening, see_through_fraction,
                                               transparency_scores)
from tests.synthetic import tilted_table

CONFIG = DetectionConfig()
K = np.array([[525.0, 0, 160], [0, 525.0, 120], [0, 0, 1]])


def textured_background(h: int = 240, w: int = 320, seed: int = 0) -> np.ndarray:
    rng = np.random.default_rng(seed)
    base = np.full((h, w, 3), (200, 190, 185), np.float64)
    return np.clip(base + rng.normal(0, 3, (h, w, 1)), 0, 255).astype(np.uint8)


def disc(h: int, w: int, cx: int, cy: int, r: int) -> np.ndarray:
    yy, xx = np.mgrid[:h, :w]
    return (xx - cx) ** 2 + (yy - cy) ** 2 <= r * r


# --- highlights -------------------------------------------------------------------------

def test_perimeter_curve_counts_boundary_pixels():
    grey = np.zeros((50, 50), np.uint8)
    grey[10:20, 10:20] = 200
    curve = perimeter_curve(grey)
    assert curve[0] == 36 and curve[199] == 36 and curve[200] == 0


def test_bright_spot_is_found_and_flat_image_has_none():
    grey = cv2.cvtColor(textured_background(), cv2.COLOR_RGB2GRAY)
    spot = disc(*grey.shape, 100, 80, 4)
    lit = grey.copy()
    lit[spot] = 255
    mask, threshold = highlight_mask(lit, CONFIG)
    assert threshold < 255 and mask[spot].all() and mask[~spot].mean() < 0.001
    flat = np.full((240, 320), 180, np.uint8)
    mask, threshold = highlight_mask(flat, CONFIG)
    assert threshold == 255 and not mask.any()


# --- candidates -------------------------------------------------------------------------

def test_nan_blob_is_one_candidate_and_tiny_blobs_are_dropped():
    depth = np.full((240, 320), 1.0, np.float32)
    blob = disc(240, 320, 150, 120, 20)
    depth[blob] = np.nan
    depth[10, 10] = np.nan
    depth[200:203, 30:33] = np.nan
    holes = depth_holes(depth, CONFIG, CONFIG.min_area, CONFIG.min_contour_points)
    assert len(holes) == 1
    assert abs(holes[0].area - blob.sum()) <= 0.05 * blob.sum()


# --- transparency score -----------------------------------------------------------------

def test_glass_like_region_scores_high_and_opaque_like_region_low():
    rgb = textured_background()
    grey = cv2.cvtColor(rgb, cv2.COLOR_RGB2GRAY)
    hsv = cv2.cvtColor(rgb, cv2.COLOR_RGB2HSV)
    region = disc(240, 320, 100, 120, 25)
    glass = rgb.copy()
    glass[region] = np.clip(glass[region].astype(int) + 4, 0, 255).astype(np.uint8)
    spot = disc(240, 320, 95, 110, 2)
    glass[spot] = 255
    g_grey = cv2.cvtColor(glass, cv2.COLOR_RGB2GRAY)
    highlights, _ = highlight_mask(g_grey, CONFIG)
    scores = transparency_scores(g_grey, cv2.cvtColor(glass, cv2.COLOR_RGB2HSV), highlights,
                                 region, CONFIG)
    assert scores["transparency"] > CONFIG.transparency_threshold
    opaque = rgb.copy()
    opaque[region] = (20, 30, 90)
    o_grey = cv2.cvtColor(opaque, cv2.COLOR_RGB2GRAY)
    highlights, _ = highlight_mask(o_grey, CONFIG)
    scores = transparency_scores(o_grey, cv2.cvtColor(opaque, cv2.COLOR_RGB2HSV), highlights,
                                 region, CONFIG)
    assert scores["highlight"] == 0.0
    assert scores["transparency"] <= CONFIG.transparency_threshold
    del grey, hsv


def _check_ring(mask: np.ndarray, ring: np.ndarray) -> None:
    """The surrounding ring's properties: outside the mask, inside the window round it, as
    large as the mask where the window allows, and made of the outside pixels nearest to it."""
    from perception.detection.transparency import ring_window

    assert not (ring & mask).any()
    rows, cols, _, _ = ring_window(mask)
    assert not ring[~_in(rows, cols)].any()
    mask, ring = mask[rows, cols], ring[rows, cols]
    outside = ~mask
    distance = cv2.distanceTransform(outside.astype(np.uint8), cv2.DIST_L2, 3)
    area = int(mask.sum())
    assert ring.sum() >= min(area, int(outside.sum()))
    if ring.any() and (outside & ~ring).any():
        # every ring pixel is at least as near as any outside pixel left out of it
        assert distance[ring].max() <= distance[outside & ~ring].min()
        assert ring.sum() < area + 8 * np.sqrt(area) + 50  # ties at the edge only


@pytest.mark.parametrize("centre, r", [((100, 120), 25), ((3, 4), 12), ((316, 236), 30),
                                       ((160, 120), 2), ((160, 120), 200)])
def test_windowed_ring_and_scores_equal_the_full_frame_ones(centre, r):
    from perception.detection.detector import window_scores
    from perception.detection.transparency import darkening, surrounding_ring

    rng = np.random.default_rng(r)
    rgb = rng.integers(0, 256, (240, 320, 3), dtype=np.uint8)
    grey = cv2.cvtColor(rgb, cv2.COLOR_RGB2GRAY)
    hsv = cv2.cvtColor(rgb, cv2.COLOR_RGB2HSV)
    highlights = grey > 250
    region = disc(240, 320, centre[0], centre[1], r)
    region[rng.random(region.shape) < 0.05] = False  # ragged, holed
    ring = surrounding_ring(region)
    _check_ring(region, ring)
    # the big window fraction forces the full-frame fallback
    for config in (CONFIG, DetectionConfig(sd_window_fraction=1.0)):
        full = transparency_scores(grey, hsv, highlights, region, config, ring)
        windowed, ring_c, rows, cols = window_scores(grey, hsv, highlights, region, config)
        assert windowed == full
        assert np.array_equal(ring_c, ring[rows, cols]) and not ring[~_in(rows, cols)].any()
        assert darkening(grey[rows, cols], region[rows, cols], ring_c) == darkening(grey, region,
                                                                                    ring)
    from perception.detection.detector import window_local_highlight
    from perception.detection.transparency import local_highlight
    everywhere = np.ones(region.shape, bool)
    left_half = np.indices(region.shape)[1] < centre[0]
    for contrast in (20.0, 0.0, -1.0, 120.0):
        config = DetectionConfig(local_highlight_contrast=contrast)
        assert (window_local_highlight(grey, region, everywhere, config)
                == local_highlight(grey, region, config))
        # only the ring's pixels with a depth reading set the reference (if enough of them)
        read = ring & left_half
        expected = local_highlight(grey, region, config, read if read.sum() >= 20 else ring)
        assert window_local_highlight(grey, region, left_half, config) == expected


def _in(rows: slice, cols: slice) -> np.ndarray:
    inside = np.zeros((240, 320), bool)
    inside[rows, cols] = True
    return inside

# --- table plane ------------------------------------------------------------------------

def test_tilted_plane_normal_within_two_degrees():
    h, w = 240, 320
    normal = np.array([0.0, -np.cos(np.radians(35)), -np.sin(np.radians(35))])
    offset = 0.8
    vv, uu = np.mgrid[:h, :w]
    rays = np.stack([(uu - K[0, 2]) / K[0, 0], (vv - K[1, 2]) / K[1, 1], np.ones((h, w))], -1)
    t = -offset / (rays @ normal)
    depth = (t * rays[..., 2]).astype(np.float32)
    depth += np.random.default_rng(0).normal(0, 0.003, depth.shape).astype(np.float32)
    depth[(t <= 0) | (depth > 5)] = np.nan
    plane = fit_table_plane(depth, K, CONFIG)
    assert plane is not None
    angle = np.degrees(np.arccos(min(1.0, abs(float(plane.normal @ normal)))))
    assert angle < 2.0


# --- see-through evidence (ADDED) -------------------------------------------------------

def _plane_depth(h: int = 240, w: int = 320) -> tuple[np.ndarray, np.ndarray, float]:
    """Depth of a table plane tilted 35 deg, its normal (towards the camera) and offset."""
    normal = np.array([0.0, -np.cos(np.radians(35)), -np.sin(np.radians(35))])
    offset = 0.8
    vv, uu = np.mgrid[:h, :w]
    rays = np.stack([(uu - K[0, 2]) / K[0, 0], (vv - K[1, 2]) / K[1, 1], np.ones((h, w))], -1)
    depth = (-offset / (rays @ normal) * rays[..., 2]).astype(np.float32)
    return depth, -normal, -offset


def test_see_through_counts_readings_on_the_plane():
    depth, normal, offset = _plane_depth()
    mask = disc(240, 320, 160, 120, 20)
    islands = mask & (np.indices(mask.shape).sum(0) % 7 == 0)
    glass = np.where(islands, depth, np.nan).astype(np.float32)
    fraction, count = see_through_fraction(glass, K, normal, offset, mask, CONFIG)
    assert count == islands.sum() and fraction == 1.0
    steel = np.where(islands, depth - 0.08, np.nan).astype(np.float32)  # 8 cm nearer
    assert see_through_fraction(steel, K, normal, offset, mask, CONFIG)[0] == 0.0
    few = np.full_like(depth, np.nan)  # no readings: no evidence
    assert see_through_fraction(few, K, normal, offset, mask, CONFIG) == (0.0, 0)


def test_darkening_is_large_for_a_black_region_only():
    grey = np.full((100, 100), 180, np.uint8)
    mask = disc(100, 100, 50, 50, 15)
    assert abs(darkening(grey, mask)) < 1e-6
    grey[mask] = 30
    assert darkening(grey, mask) > CONFIG.max_darkening


@pytest.mark.parametrize("above_table, accepted", [(0.0, 1), (0.08, 0)])
def test_hole_is_accepted_only_when_its_readings_lie_on_the_table(above_table, accepted):
    depth, normal, _ = _plane_depth()
    rgb = textured_background()
    region = disc(240, 320, 160, 120, 25)
    rgb[disc(240, 320, 155, 112, 2)] = 255  # a glint
    islands = region & (np.indices(region.shape).sum(0) % 9 == 0)
    observed = depth.copy()
    observed[region] = np.nan
    observed[islands] = depth[islands] - above_table
    # hole splitting off: it would cut the raised readings' surroundings away before the
    # see-through test sees them (tested below)
    no_split = dataclasses.replace(CONFIG, split_surface_height=0.0)
    result = detect(rgb, observed, K, config=no_split)
    assert len(result.candidates) == accepted
    scores = (result.candidates or [c for c, _ in result.rejected])[0].scores
    assert "see_through" in scores and "darkening" in scores


def test_a_glass_like_hole_beyond_the_table_is_rejected():
    """A hole whose base is not over the table (here: on a wall behind it) is no glass on it."""
    depth, _, _ = _plane_depth()
    rgb = textured_background()
    wall = np.indices(depth.shape)[0] < 90
    depth[wall] = 3.0  # far behind the table's top rows
    rgb[disc(240, 320, 155, 52, 2)] = 255
    beyond, on_table = disc(240, 320, 160, 55, 22), disc(240, 320, 160, 170, 22)
    for hole in (beyond, on_table):
        depth[hole] = np.nan
        rgb[hole] = (rgb[hole] * 0.85).astype(np.uint8)
    rgb[disc(240, 320, 155, 165, 2)] = 255
    # the see-through test would reject it too (no readings on the table inside): left out
    result = detect(rgb, depth, K, config=dataclasses.replace(CONFIG, see_through=False))
    assert [_iou(c.mask, on_table) > 0.8 for c in result.candidates] == [True]
    assert any(reason == "base off the table" and _iou(c.mask, beyond) > 0.8
               for c, reason in result.rejected)


def _glass_beside(neighbour: str) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """A glass disc touching a dark or a metal one, both without depth: rgb, depth, masks.

    The glass shows the table through it (slightly dimmed) with a glint; the dark disc is
    black; the metal one is bright, with readings 8 cm above the table around a no-reading
    stripe where it mirrors the projector.
    """
    depth, _, _ = _plane_depth()
    rgb = textured_background()
    glass, other = disc(240, 320, 140, 120, 22), disc(240, 320, 183, 120, 22)
    rgb[glass] = (rgb[glass] * 0.85).astype(np.uint8)
    rgb[disc(240, 320, 135, 112, 2)] = 255
    observed = depth.copy()
    observed[glass] = np.nan
    if neighbour == "dark":
        rgb[other] = 25
        observed[other] = np.nan
    else:
        rgb[other & ~glass] = 245
        observed[other] = depth[other] - 0.08
        observed[other & (np.abs(np.indices(other.shape)[1] - 175) < 10)] = np.nan
    return rgb, observed, glass & ~other, other & ~glass


def _iou(a: np.ndarray, b: np.ndarray) -> float:
    return np.count_nonzero(a & b) / np.count_nonzero(a | b)


@pytest.mark.parametrize("neighbour", ["dark", "metal"])
def test_a_shared_hole_is_cut_where_the_glass_ends(neighbour: str) -> None:
    rgb, depth, glass, other = _glass_beside(neighbour)
    holes = depth_holes(depth, CONFIG, CONFIG.min_area, CONFIG.min_contour_points)
    assert len(holes) == 1 and _iou(holes[0].mask, glass) < 0.7  # one hole for both
    plane = fit_table_plane(depth, K, CONFIG)
    pieces = split_holes(holes, rgb, plane.height_map(depth, K), CONFIG)
    best = max(pieces, key=lambda piece: _iou(piece.mask, glass))
    assert _iou(best.mask, glass) > 0.8
    assert all(np.count_nonzero(p.mask & other) < 0.1 * np.count_nonzero(other) for p in pieces)
    # and the whole method now finds the glass, which it misses without the split
    assert any(_iou(c.mask, glass) >= 0.5 for c in detect(rgb, depth, K).candidates)
    unsplit = dataclasses.replace(CONFIG, split_lightness=0.0, split_surface_height=0.0)
    assert not any(_iou(c.mask, glass) >= 0.5
                   for c in detect(rgb, depth, K, config=unsplit).candidates)


def test_a_glass_hole_alone_is_not_split() -> None:
    depth, _, _ = _plane_depth()
    rgb = textured_background()
    glass = disc(240, 320, 160, 120, 25)
    rgb[glass] = (rgb[glass] * 0.85).astype(np.uint8)
    depth[glass] = np.nan
    holes = depth_holes(depth, CONFIG, CONFIG.min_area)
    plane = fit_table_plane(depth, K, CONFIG)
    assert split_holes(holes, rgb, plane.height_map(depth, K), CONFIG) == holes


def test_scattered_wrong_readings_on_glass_do_not_split_it_once_opened() -> None:
    """Refracting glass gives a few readings far off the table inside its hole (the
    ray-traced Kinect's): as single pixels they are no surface, so with
    `split_surface_opening` the hole stays whole; without it they cut it up."""
    depth, _, _ = _plane_depth()
    rgb = textured_background()
    glass = disc(240, 320, 160, 120, 25)
    rgb[glass] = (rgb[glass] * 0.85).astype(np.uint8)
    observed = depth.copy()
    observed[glass] = np.nan
    rows, cols = np.nonzero(glass)
    stray = np.random.default_rng(0).choice(len(rows), 40, replace=False)
    observed[rows[stray], cols[stray]] = depth[rows[stray], cols[stray]] - 0.1  # 10 cm up
    plane = fit_table_plane(depth, K, CONFIG)
    height = plane.height_map(observed, K)
    holes = depth_holes(observed, CONFIG, CONFIG.min_area)
    assert len(holes) == 1 and _iou(holes[0].mask, glass) > 0.9
    opened = dataclasses.replace(CONFIG, split_surface_opening=1)
    assert split_holes(holes, rgb, height, opened) == holes
    pieces = split_holes(holes, rgb, height, CONFIG)
    assert all(_iou(p.mask, glass) < 0.8 for p in pieces)  # cut up, or all taken for opaque


@pytest.mark.parametrize("blind", ["side band", "far region"])
def test_a_glass_hole_joined_to_where_the_sensor_sees_nothing_stands_apart(blind: str) -> None:
    """The band registration leaves at the image's side, and a region far larger than any
    object (a floor too far to read), are no candidates; a glass's hole joined to one is
    cut from it (the ray-traced sensor's thresholds)."""
    depth, _, _ = _plane_depth()
    glass = np.zeros(depth.shape, bool)  # a glass by the right band, or a tube 14 px wide
    if blind == "side band":
        glass |= disc(240, 320, 290, 150, 22)
    else:
        glass[70:140, 150:164] = True
    unseen = np.zeros(depth.shape, bool)
    if blind == "side band":
        unseen[:, 306:] = True
    else:
        unseen[:80] = True
    depth[glass | unseen] = np.nan
    config = DetectionConfig.for_sensor("raytraced")
    joined = depth_holes(depth, CONFIG, CONFIG.min_area)
    assert max(_iou(h.mask, glass) for h in joined) < 0.5  # one hole with the unseen region
    holes = depth_holes(depth, config, config.min_area, exclude_blind=True)
    assert max(_iou(h.mask, glass) for h in holes) > 0.75
    assert all(np.count_nonzero(h.mask & unseen) < 0.2 * np.count_nonzero(glass) for h in holes)


def test_detection_thresholds_are_tuned_per_sensor() -> None:
    assert DetectionConfig.for_sensor("fast") == DetectionConfig()
    raytraced = DetectionConfig.for_sensor("raytraced")
    assert raytraced != DetectionConfig() and raytraced.split_surface_opening > 0
    with pytest.raises(ValueError, match="no detection thresholds tuned for sensor 'kinect2'"):
        DetectionConfig.for_sensor("kinect2")
    with pytest.raises(ValueError, match="split_surface_opening"):
        DetectionConfig(split_surface_opening=-1)


# --- known models: overlapping glass (ADDED) ---------------------------------------------

BEAKER = PoseModel.from_profile("beaker", np.array([[0.035, 0.0], [0.035, 0.095]]))
TUBE = PoseModel.from_profile("tube", np.array([[0.015, 0.0], [0.008, 0.01], [0.008, 0.15]]))


def _foot(model: PoseModel, u: float, v: float, plane: TablePlane) -> np.ndarray:
    (foot,) = feet_behind_pixel(u, v, plane, K, np.array([model.foot_radius]), plane.frame)
    return foot


def _standing(model: PoseModel, u: float, v: float, plane: TablePlane) -> np.ndarray:
    """Full-frame (240 x 320) silhouette of `model` whose foot's front is seen at (u, v)."""
    foot = _foot(model, u, v, plane)
    template, (row, col) = silhouette(model, upright_pose(foot, plane.frame), K)
    out = np.zeros((240, 320), bool)
    out[row:row + template.shape[0], col:col + template.shape[1]] = template
    return out


def _box(mask: np.ndarray) -> tuple[int, int, int, int]:
    rows, cols = np.nonzero(mask)
    return (int(cols.min()), int(rows.min()), int(cols.max() - cols.min() + 1),
            int(rows.max() - rows.min() + 1))


def test_two_overlapping_glass_silhouettes_are_split_between_the_objects() -> None:
    plane = tilted_table()
    beaker = _standing(BEAKER, 150, 200, plane)
    tube = _standing(TUBE, 168, 178, plane)  # behind, to the right, overlapping in the image
    merged = beaker | tube
    assert np.count_nonzero(beaker & tube) > 50
    fit = explain_silhouette(merged, _box(merged), plane, K, (BEAKER, TUBE), CONFIG)
    assert len(fit.pieces) == 2
    front, back = fit.pieces
    assert _iou(front, beaker) > 0.85  # the nearer beaker keeps the shared pixels
    assert _iou(back, tube & ~beaker) > 0.7
    assert np.array_equal(front | back, merged)
    # each piece comes with the object fitted to it, standing where it stands
    assert [p.model.name for p in fit.placements] == ["beaker", "tube"]
    for placement, model, (u, v) in zip(fit.placements, (BEAKER, TUBE), ((150, 200), (168, 178))):
        error = np.linalg.norm(placement.camera_from_object[:3, 3] - _foot(model, u, v, plane))
        assert error < 0.015, (model.name, error)


def test_a_tube_mostly_hidden_behind_a_beaker_is_split_off_by_what_it_leaves() -> None:
    """A tube standing behind a beaker shows little more than its top above the beaker: it
    adds too little IoU to count, but it explains nearly all the beaker leaves."""
    plane = tilted_table()
    beaker = _standing(BEAKER, 150, 200, plane)
    tube = _standing(TUBE, 154, 170, plane)
    merged = beaker | tube
    assert 0.4 < np.count_nonzero(tube & ~beaker) / np.count_nonzero(tube) < 0.6
    fit = explain_silhouette(merged, _box(merged), plane, K, (BEAKER, TUBE), CONFIG)
    assert [p.model.name for p in fit.placements] == ["beaker", "tube"]
    error = np.linalg.norm(fit.placements[1].camera_from_object[:3, 3]
                           - _foot(TUBE, 154, 170, plane))
    assert error < 0.02
    by_gain_alone = dataclasses.replace(CONFIG, overlap_residual_exclusive=1.0)
    assert len(explain_silhouette(merged, _box(merged), plane, K, (BEAKER, TUBE),
                                  by_gain_alone).pieces) == 1


GOBLET = PoseModel.from_profile("goblet", np.array(
    [[0.035, 0.0], [0.035, 0.004], [0.005, 0.008], [0.005, 0.07], [0.035, 0.09], [0.04, 0.17]]))


def test_a_tube_in_front_of_a_goblet_is_split_off_by_its_foot_below_the_goblets() -> None:
    """A thin tube in front of a goblet, half hidden in its silhouette, adds too little IoU
    to count; what the goblet leaves is mostly below its foot, the tube's foot: split off
    where the pair explains the silhouette well, left whole where that is not asked."""
    plane = tilted_table()
    goblet, tube = _standing(GOBLET, 150, 190, plane), _standing(TUBE, 154, 210, plane)
    merged = goblet | tube
    assert 0.4 < np.count_nonzero(tube & ~goblet) / np.count_nonzero(tube) < 0.5
    models = (GOBLET, BEAKER, TUBE)
    fit = explain_silhouette(merged, _box(merged), plane, K, models, CONFIG)
    assert [p.model.name for p in fit.placements] == ["tube", "goblet"]  # nearest first
    assert fit.iou > CONFIG.overlap_front_min_fit
    assert _iou(fit.pieces[0], tube) > 0.65 and _iou(fit.pieces[1], goblet & ~tube) > 0.85
    for placement, model, (u, v) in zip(fit.placements, (TUBE, GOBLET), ((154, 210), (150, 190))):
        assert np.linalg.norm(placement.camera_from_object[:3, 3] - _foot(model, u, v, plane)) < 0.015
    demanding = dataclasses.replace(CONFIG, overlap_front_min_fit=min(fit.iou + 0.01, 1.0))
    assert len(explain_silhouette(merged, _box(merged), plane, K, models, demanding).pieces) == 1


def test_an_object_the_task_names_is_split_off_a_silhouette_for_a_smaller_gain() -> None:
    """A tube behind a goblet, a third of it hidden, adds less IoU than glass nothing named
    must: detection keeps the silhouette whole. Looked for by name, it is split off and
    placed where it stands; a name already found, or too small a gain, changes nothing."""
    plane = tilted_table()
    goblet, tube = _standing(GOBLET, 150, 190, plane), _standing(TUBE, 132, 162, plane)
    merged = goblet | tube
    models = (GOBLET, BEAKER, TUBE)
    free = explain_silhouette(merged, _box(merged), plane, K, models, CONFIG)
    assert [p.model.name for p in free.placements] == ["goblet"]
    fit = explain_with(merged, _box(merged), plane, K, models, TUBE, CONFIG)
    assert [p.model.name for p in fit.placements] == ["goblet", "tube"]
    assert fit.iou - free.iou >= CONFIG.look_for_min_gain
    assert np.linalg.norm(fit.placements[1].camera_from_object[:3, 3]
                          - _foot(TUBE, 132, 162, plane)) < 0.015
    assert _iou(fit.pieces[1], tube & ~goblet) > 0.8
    assert explain_with(merged, _box(merged), plane, K, models, GOBLET, CONFIG) is None
    demanding = dataclasses.replace(CONFIG, look_for_min_gain=fit.iou - free.iou + 0.01)
    assert explain_with(merged, _box(merged), plane, K, models, TUBE, demanding) is None

    seen = Detection(candidates=(make_candidate(merged, {"model_fit": free.iou},
                                                free.placements[0]),),
                     rejected=(), timings={}, table=plane)
    looked = look_for(seen, K, models, "tube")
    assert [c.placement.model.name for c in looked.candidates] == ["goblet", "tube"]
    assert all(c.scores["looked_for"] == 1.0 for c in looked.candidates)
    assert look_for(seen, K, models, "goblet") is seen  # found already
    lone = Detection(candidates=(make_candidate(goblet, {"model_fit": 1.0},
                                                free.placements[0]),),
                     rejected=(), timings={}, table=plane)
    assert look_for(lone, K, models, "tube") is lone  # no silhouette hides one
    with pytest.raises(ValueError, match="flask"):
        look_for(seen, K, models, "flask")


def test_an_object_the_task_names_is_joined_from_the_pieces_it_is_seen_broken_into() -> None:
    """A tube whose hole the Kinect breaks in three (each piece rejected): looked for by
    name, the pieces standing one above another are joined and placed as the tube where it
    stands; pieces side by side, or a union another model fits best, stay as they were."""
    plane = tilted_table()
    tube = _standing(TUBE, 150, 200, plane)
    rows = np.nonzero(tube.any(axis=1))[0]
    cuts = rows.min() + (rows.max() - rows.min()) * np.array([0.35, 0.65])
    band = np.arange(240)[:, None]
    pieces = [tube & (band < cuts[0] - 2), tube & (band > cuts[0] + 2) & (band < cuts[1] - 2),
              tube & (band > cuts[1] + 2)]
    models = (GOBLET, BEAKER, TUBE)
    assert all(_iou(p, tube) < 0.5 for p in pieces)
    seen = Detection(candidates=(), rejected=tuple((make_candidate(p, {}), "no highlight")
                                                   for p in pieces), timings={}, table=plane)
    looked = look_for(seen, K, models, "tube")
    (joined,) = looked.candidates
    assert joined.placement.model.name == "tube" and joined.scores["pieces"] == 3.0
    assert joined.placement.iou >= CONFIG.look_for_join_min_fit and not looked.rejected
    assert np.linalg.norm(joined.placement.camera_from_object[:3, 3]
                          - _foot(TUBE, 150, 200, plane)) < 0.015
    assert look_for(seen, K, models, "beaker") is seen  # the tube fits the union best
    apart = Detection(candidates=(), rejected=((make_candidate(pieces[0], {}), "no highlight"),
                                              (make_candidate(np.roll(pieces[2], 60, axis=1),
                                                              {}), "no highlight")),
                      timings={}, table=plane)
    assert look_for(apart, K, models, "tube") is apart


def test_a_pair_one_wider_object_fits_best_is_still_split_into_the_pair() -> None:
    """A beaker with a tube just behind it makes a silhouette a wider jar fits better than
    either alone, and nothing adds to the jar; starting from the beaker, the tube
    explains the rest: the pair wins."""
    plane = tilted_table()
    jar = PoseModel.from_profile("jar", np.array([[0.042, 0.0], [0.042, 0.1]]))
    beaker, tube = _standing(BEAKER, 150, 200, plane), _standing(TUBE, 168, 190, plane)
    merged = beaker | tube
    models = (BEAKER, TUBE, jar)
    assert rank_models(merged, _box(merged), plane, K, models, CONFIG)[0].model is jar
    fit = explain_silhouette(merged, _box(merged), plane, K, models, CONFIG)
    assert [p.model.name for p in fit.placements] == ["beaker", "tube"] and fit.iou > 0.9
    for placement, model, (u, v) in zip(fit.placements, (BEAKER, TUBE), ((150, 200), (168, 190))):
        assert np.linalg.norm(placement.camera_from_object[:3, 3] - _foot(model, u, v, plane)) < 0.015


def test_the_model_fit_takes_any_valid_setting_and_tiny_silhouettes() -> None:
    plane = tilted_table()
    beaker = _standing(BEAKER, 150, 200, plane)
    strict = dataclasses.replace(CONFIG, overlap_min_exclusive=0.95, overlap_fit_size=8)
    assert len(explain_silhouette(beaker, _box(beaker), plane, K, (BEAKER, TUBE),
                                    strict).pieces) == 1
    speck = np.zeros((240, 320), bool)
    speck[100:102, 100:103] = True
    fit = explain_silhouette(speck, _box(speck), plane, K, (BEAKER, TUBE), CONFIG)
    assert fit.pieces[0] is speck and 0.0 <= fit.iou < CONFIG.overlap_min_fit


def test_two_objects_may_not_stand_inside_each_other() -> None:
    """A tube whose foot would stand inside the beaker is not a second object: the
    silhouette stays whole; the same tube standing clear of it is split off."""
    plane = tilted_table()
    beaker = _standing(BEAKER, 150, 200, plane)
    inside = beaker | _standing(TUBE, 158, 196, plane)  # its foot inside the beaker's
    eager = dataclasses.replace(CONFIG, overlap_min_gain=0.01, overlap_min_exclusive=0.1,
                                min_area=50)
    assert len(explain_silhouette(inside, _box(inside), plane, K, (BEAKER, TUBE),
                                  eager).pieces) == 1
    anywhere = dataclasses.replace(eager, overlap_min_separation=0.0)
    assert len(explain_silhouette(inside, _box(inside), plane, K, (BEAKER, TUBE),
                                  anywhere).pieces) == 2


def test_one_glass_silhouette_stays_whole_and_a_shadow_strip_fits_no_model() -> None:
    plane = tilted_table()
    beaker = _standing(BEAKER, 150, 200, plane)
    fit = explain_silhouette(beaker, _box(beaker), plane, K, (BEAKER, TUBE), CONFIG)
    assert len(fit.pieces) == 1 and fit.iou > 0.9
    ranked = rank_models(beaker, _box(beaker), plane, K, (TUBE, BEAKER), CONFIG)
    assert [p.model.name for p in ranked] == ["beaker", "tube"] and ranked[0].iou > 0.9
    strip = np.zeros((240, 320), bool)
    strip[196:204, 60:200] = True  # a long low strip along the table, like a shadow
    fit = explain_silhouette(strip, _box(strip), plane, K, (BEAKER, TUBE), CONFIG)
    assert fit.pieces[0] is strip and fit.iou < CONFIG.overlap_min_fit


def _ellipse(cx: int, cy: int, a: int, b: int) -> np.ndarray:
    yy, xx = np.mgrid[:240, :320]
    return ((xx - cx) / a) ** 2 + ((yy - cy) / b) ** 2 <= 1


def test_a_glass_hole_without_highlight_is_kept_only_when_a_model_fits_it() -> None:
    depth, _, _ = _plane_depth()
    plane = tilted_table()
    rng = np.random.default_rng(3)
    for shape, model_fits in ((_standing(BEAKER, 160, 200, plane), True),
                              (_ellipse(160, 190, 70, 12), False)):  # a flat puddle
        image = (0.8 * textured_background()).astype(np.uint8)  # no pixel near saturation
        image[shape] = (150, 142, 138)  # flat, a little dimmer than the table: no highlight
        hole_depth = depth.copy()
        hole_depth[shape] = np.nan
        islands = shape & (rng.random(shape.shape) < 0.05)  # the table seen through glass
        hole_depth[islands] = depth[islands]
        assert not detect(image, hole_depth, K).candidates  # no highlight: rejected
        with_models = detect(image, hole_depth, K, models=(BEAKER, TUBE))
        kept = [c for c in with_models.candidates if _iou(c.mask, shape) > 0.7]
        assert bool(kept) == model_fits
        if model_fits:
            assert kept[0].scores["unlit"] == 1.0 and kept[0].scores["model_fit"] >= 0.6


def test_a_test_tube_broken_in_two_is_joined_when_its_upper_part_has_no_reading() -> None:
    """A thin tube whose hole the readings through its middle break in two: the upper part
    has no reading to see through, the lower is too short for any model. With
    `join_unseen` the two are one candidate, fitted as the tube; without, neither passes."""
    depth, _, _ = _plane_depth()
    plane = tilted_table()
    tube = _standing(TUBE, 160, 200, plane)
    rows = np.flatnonzero(tube.any(axis=1))
    gap = (np.arange(240)[:, None] >= rows[0] + 0.45 * len(rows)) & \
          (np.arange(240)[:, None] < rows[0] + 0.55 * len(rows))  # readings across its middle
    lower = tube & (np.arange(240)[:, None] >= rows[0] + 0.55 * len(rows))
    image = textured_background()
    image[tube] = (185, 178, 175)  # the table through glass, a little dimmer
    for part in (tube & ~gap & ~lower, lower):  # a glint on each part
        r, c = np.nonzero(part)
        image[r[len(r) // 2], c[len(c) // 2]] = 255
    observed = depth.copy()
    observed[tube & ~gap] = np.nan
    islands = lower & (np.indices(lower.shape).sum(0) % 7 == 0)  # see-through, low part only
    observed[islands] = depth[islands]
    for join, found in ((True, True), (False, False)):
        config = dataclasses.replace(CONFIG, join_unseen=join)
        result = detect(image, observed, K, config=config, models=(BEAKER, TUBE))
        kept = [c for c in result.candidates if _iou(c.mask, tube) > 0.6]
        assert bool(kept) == found, join
        if found:
            assert kept[0].placement.model.name == "tube" and kept[0].scores["pieces"] == 2.0


def test_a_tall_cylinder_broken_in_two_is_joined_though_each_part_fits_something() -> None:
    """A tall cylinder's hole broken across its middle leaves two parts that each pass for
    a beaker, poorly: with `join_weak_fit` they are one, fitted as the cylinder."""
    from perception.detection.detector import joined_parts, make_candidate

    cylinder = PoseModel.from_profile("cylinder", np.array(
        [[0.0375, 0.0], [0.0375, 0.01], [0.018, 0.012], [0.018, 0.25]]))
    models = (BEAKER, TUBE, cylinder)
    plane = tilted_table()
    whole = _standing(cylinder, 160, 215, plane)
    rows = np.flatnonzero(whole.any(axis=1))
    row = np.arange(240)[:, None]
    cut = rows[0] + int(0.55 * len(rows))
    parts = [make_candidate(whole & (row < cut), {}),
             make_candidate(whole & (row >= cut + int(0.1 * len(rows))), {})]
    fits = [explain_silhouette(c.mask, c.bbox, plane, K, models, CONFIG) for c in parts]
    assert all(CONFIG.overlap_min_fit <= f.iou < CONFIG.join_weak_fit for f in fits)
    joined, joined_fits, _ = joined_parts(parts, fits, plane, K, models, CONFIG)
    assert len(joined) == 1 and joined_fits[0].placements[0].model.name == "cylinder"
    apart, _, _ = joined_parts(parts, fits, plane, K, models,
                                dataclasses.replace(CONFIG, join_weak_fit=0.0))
    assert len(apart) == 2


def test_a_test_tube_all_hole_is_kept_only_when_a_model_fits_it_closely() -> None:
    """A thin tube the sensor reads nowhere has no reading to see through: with models it
    is kept when a known object fits it with IoU >= `unseen_min_fit`, and not when the
    fit is asked to be closer than it is."""
    depth, _, _ = _plane_depth()
    plane = tilted_table()
    tube = _standing(TUBE, 160, 200, plane)
    for shape, config, found in ((tube, CONFIG, True),
                                 (tube, dataclasses.replace(CONFIG, unseen_min_fit=1.0), False)):
        image = textured_background()
        image[shape] = (185, 178, 175)  # the table through glass, a little dimmer
        r, c = np.nonzero(shape)
        image[r[len(r) // 2], c[len(c) // 2]] = 255  # a glint
        observed = depth.copy()
        observed[shape] = np.nan
        result = detect(image, observed, K, config=config, models=(BEAKER, TUBE))
        kept = [c for c in result.candidates if _iou(c.mask, shape) > 0.6]
        assert bool(kept) == found
        if found:
            assert kept[0].placement.model.name == "tube" and kept[0].scores["unseen"] == 1.0
            assert not detect(image, observed, K, config=config).candidates  # no evidence


def test_detection_does_not_depend_on_opencvs_global_random_state() -> None:
    image = textured_background()
    depth = np.full((240, 320), 1.0, np.float32)
    hole = disc(240, 320, 160, 120, 30)
    depth[hole] = np.nan
    image[hole] = (235, 235, 240)
    image[105:135, 150:154] = 255  # a highlight
    first = detect(image, depth, K)
    cv2.randu(np.zeros(100, np.float32), 0, 1)  # anything else drawing from OpenCV's RNG
    again = detect(image, depth, K)
    assert len(first.candidates + first.rejected) >= 1
    assert [c.mask.tobytes() for c in first.candidates] == [c.mask.tobytes()
                                                           for c in again.candidates]
    assert [c.mask.tobytes() for c, _ in first.rejected] == [c.mask.tobytes()
                                                             for c, _ in again.rejected]


def test_models_must_be_pose_models() -> None:
    with pytest.raises(TypeError, match="PoseModel"):
        detect(textured_background(), np.ones((240, 320), np.float32), K, models=["goblet"])
    with pytest.raises(ValueError, match="profile"):
        PoseModel("flat", np.zeros((20, 3)), profile=np.array([0.03, 0.1]))


def test_see_through_config_is_validated():
    with pytest.raises(ValueError, match="min_see_through"):
        DetectionConfig(min_see_through=1.5)
    with pytest.raises(ValueError, match="thesis_seeding"):
        DetectionConfig(thesis_seeding="magic")
    with pytest.raises(ValueError, match="split_median_px"):
        DetectionConfig(split_median_px=4)
    with pytest.raises(ValueError, match="split_min_fraction"):
        DetectionConfig(split_min_fraction=-0.1)


# --- GrabCut ----------------------------------------------------------------------------

@pytest.mark.parametrize("seeding", ["thesis", "lysenkov"])
def test_grabcut_recovers_a_disc(seeding):
    rgb = textured_background()
    truth = disc(240, 320, 160, 120, 30)
    rgb[truth] = (60, 120, 200)
    seed = disc(240, 320, 160, 120, 24)
    ys, xs = np.nonzero(seed)
    bbox = (int(xs.min()), int(ys.min()), int(np.ptp(xs)) + 1, int(np.ptp(ys)) + 1)
    cut = grabcut_region(rgb, seed, bbox, seeding, CONFIG)
    iou = (cut & truth).sum() / (cut | truth).sum()
    # the thesis seed cannot grow past the seed's box (outside it is definite background)
    assert iou > (0.75 if seeding == "thesis" else 0.8)


# --- errors and empty inputs ------------------------------------------------------------

def test_bad_inputs_name_the_field():
    rgb = textured_background()
    depth = np.ones((240, 320), np.float32)
    with pytest.raises(TypeError, match="rgb"):
        detect(rgb.astype(np.float32), depth, K)
    with pytest.raises(TypeError, match="depth"):
        detect(rgb, depth.astype(np.uint16), K)
    with pytest.raises(ValueError, match="depth"):
        detect(rgb, depth[:100], K)
    with pytest.raises(ValueError, match="K"):
        detect(rgb, depth, np.eye(2))
    with pytest.raises(ValueError, match="lysenkov"):
        detect(rgb, depth, K, method="magic")


@pytest.mark.parametrize("method", METHODS)
@pytest.mark.parametrize("fill", [1.0, np.nan])
def test_all_valid_or_all_missing_depth_gives_empty_detection(method, fill):
    rgb = textured_background()
    depth = np.full((240, 320), fill, np.float32)
    result = detect(rgb, depth, K, method)
    assert isinstance(result, Detection)
    assert result.candidates == () and result.rejected == ()
    assert "total" in result.timings


def test_overlay_and_json_of_a_synthetic_detection():
    rgb = textured_background()
    depth = np.full((240, 320), 1.0, np.float32)
    region = disc(240, 320, 160, 120, 25)
    depth[region] = np.nan
    rgb[disc(240, 320, 155, 112, 2)] = 255
    result = detect(rgb, depth, K)
    picture = overlay_picture(rgb, result)
    assert picture.shape == rgb.shape and picture.dtype == np.uint8
    blob = detection_to_json(result)
    json.dumps(blob)
    assert len(blob["candidates"]) + len(blob["rejected"]) == 1


# --- one rendered scene -----------------------------------------------------------------

def test_rendered_scene_finds_glass_and_no_dark_object():
    import transgrasp_env  # noqa: F401  (before mujoco)
    import mujoco
    from transgrasp_env import build_scene
    from transgrasp_env.sensors import KinectSensor

    seed = 3
    scene = build_scene(seed, distractors=["black_mug", "steel_can", "black_bottle"],
                        distance_range=(0.45, 1.2))
    data = mujoco.MjData(scene.model)
    scene.reset(data)
    with KinectSensor(scene, 640, 480) as kinect:
        frame = kinect.capture(data, np.random.default_rng(seed))
    truth = frame.ground_truth
    result = detect(frame.rgb, frame.depth, frame.K, "thesis")
    glass = [i for i, o in enumerate(truth.objects)
             if o.optical_class == "glass" and (truth.object_ids == i).sum() >= 200]
    matched = set()
    for candidate in result.candidates:
        for i, obj in enumerate(truth.objects):
            mask = truth.object_ids == i
            iou = (mask & candidate.mask).sum() / (mask | candidate.mask).sum()
            if iou >= 0.5:
                assert obj.optical_class != "absorber", f"accepted the dark {obj.name}"
                if obj.optical_class == "glass":
                    matched.add(i)
    assert len(matched) >= (len(glass) + 1) // 2


def test_ransac_finds_the_dominant_plane_the_same_way_every_time():
    from perception.detection.table_plane import fit_plane_ransac

    rng = np.random.default_rng(3)
    table = np.column_stack([rng.uniform(-0.5, 0.5, (4000, 2)), np.zeros(4000)])
    table[:, 2] = 0.9 + 0.2 * table[:, 1] + rng.normal(0, 0.003, 4000)
    points = np.concatenate([table, rng.uniform(-0.5, 1.2, (3000, 3))])
    config = DetectionConfig()
    normal, offset = fit_plane_ransac(points, config)
    true_normal = np.array([0.0, -0.2, 1.0]) / np.linalg.norm([0.0, -0.2, 1.0])
    assert offset > 0  # oriented towards the camera at the origin
    assert abs(abs(normal @ true_normal) - 1.0) < 1e-4
    assert np.mean(np.abs(table @ normal + offset) < config.plane_inlier_distance) > 0.99
    again_normal, again_offset = fit_plane_ransac(points, config)
    assert np.array_equal(again_normal, normal) and again_offset == offset
