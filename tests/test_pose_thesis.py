"""The thesis's pose estimator (perception/pose/thesis/) on synthetic frames: a Kinect-like
camera (640 × 480) looking down 35° at a table, glass drawn as its exact silhouette,
slightly brighter than a textured background."""

from __future__ import annotations

import cv2
import numpy as np
import pytest
import trimesh

from perception.pose.config import PoseConfig
from perception.pose.thesis import estimate_thesis
from perception.pose.thesis.geometry import (normalise_contour, outer_contour, project_pixels,
                                             resample_contour, rot_z, rotation_from_vector)
from perception.pose.thesis.templates import templates_for
from perception.pose.thesis.view import make_view
from perception.pose.thesis.matching import icp_rotations, initial_poses, template_chamfers
from perception.pose.thesis.refine import FreePose, TablePose, final_chamfer, lm_level
from perception.pose_model import PoseModel, silhouette, upright_pose
from tests.synthetic import tilted_table

K = np.array([[589.0, 0, 319.5], [0, 609.0, 239.5], [0, 0, 1]])
H, W = 480, 640
CONFIG = PoseConfig()

BEAKER = PoseModel.from_profile("beaker", [[0.035, 0.0], [0.035, 0.095]])
TUBE = PoseModel.from_profile("tube", [[0.015, 0.0], [0.008, 0.01], [0.008, 0.15]])
GOBLET = PoseModel.from_profile("goblet", [[0.03, 0.0], [0.03, 0.005], [0.006, 0.012],
                                           [0.006, 0.07], [0.03, 0.09], [0.04, 0.13]])
_box = trimesh.creation.box([0.08, 0.03, 0.1])
_box.apply_translation([0.0, 0.0, 0.05])
BOX = PoseModel.from_mesh("box", _box)
MODELS = (BEAKER, TUBE, GOBLET, BOX)


PLANE = tilted_table()


def _paint(model: PoseModel, pose: np.ndarray, seed: int = 0) -> tuple[np.ndarray, np.ndarray]:
    """Full-frame mask of the model's exact silhouette and a grey image: a smooth texture
    with the glass 60 grey levels brighter."""
    crop, (row, col) = silhouette(model, pose, K)
    mask = np.zeros((H, W), bool)
    mask[row:row + crop.shape[0], col:col + crop.shape[1]] = crop
    rng = np.random.default_rng(seed)
    texture = cv2.GaussianBlur(rng.normal(0, 1, (H, W)).astype(np.float32), (0, 0), 4)
    grey = 110 + 12 * texture / texture.std() + rng.normal(0, 2, (H, W)) + 60 * mask
    return mask, np.clip(grey, 0, 255).astype(np.uint8)


def _standing(model: PoseModel, u: float, v: float, yaw: float = 0.0) -> np.ndarray:
    """camera_from_object of the model standing on PLANE with its foot seen at (u, v)."""
    ray = np.linalg.solve(K, [u, v, 1.0])
    foot = -PLANE.offset / (PLANE.normal @ ray) * ray
    return upright_pose(foot, PLANE.frame, yaw)


def _tilt_deg(pose: np.ndarray) -> float:
    return float(np.degrees(np.arccos(np.clip(pose[:3, 2] @ PLANE.frame.up, -1.0, 1.0))))


# --- the whole estimator --------------------------------------------------------------------

@pytest.mark.parametrize("truth, u, v", [(BEAKER, 300, 400), (TUBE, 380, 420),
                                         (GOBLET, 420, 330)])
def test_true_model_ranks_first_and_stands_where_it_is(truth, u, v):
    pose = _standing(truth, u, v, yaw=0.7)
    mask, grey = _paint(truth, pose)
    results = estimate_thesis(mask, grey, K, PLANE, MODELS, CONFIG)
    assert {m.name for m, _, _ in results} == {m.name for m in MODELS}
    scores = [s for _, _, s in results]
    assert scores == sorted(scores, reverse=True) and all(0 <= s <= 1 for s in scores)
    symmetric = [m for m, _, _ in results if m.symmetric]
    assert symmetric[0] is truth, [(m.name, round(s, 3)) for m, _, s in results]
    estimate = next(p for m, p, _ in results if m is truth)
    assert np.linalg.norm(estimate[:3, 3] - pose[:3, 3]) < 0.02
    assert _tilt_deg(estimate) < 3.0


def test_box_yaw_is_estimated_modulo_its_half_turn():
    yaw = 0.5
    pose = _standing(BOX, 330, 390, yaw=yaw)
    mask, grey = _paint(BOX, pose, seed=3)
    results = estimate_thesis(mask, grey, K, PLANE, MODELS, CONFIG)
    assert results[0][0] is BOX
    estimate = results[0][1]
    assert np.linalg.norm(estimate[:3, 3] - pose[:3, 3]) < 0.02
    assert _tilt_deg(estimate) < 3.0
    turn = estimate[:3, :3].T @ pose[:3, :3]  # about z when both stand on the table
    error = np.degrees(np.arctan2(turn[1, 0], turn[0, 0]))
    assert abs((error + 90) % 180 - 90) < 10.0


def test_empty_mask_gives_nothing_and_bad_shapes_are_refused():
    grey = np.zeros((H, W), np.uint8)
    assert estimate_thesis(np.zeros((H, W), bool), grey, K, PLANE, MODELS, CONFIG) == []
    with pytest.raises(ValueError, match="grey"):
        estimate_thesis(np.zeros((H, W), bool), grey[:, :10], K, PLANE, MODELS, CONFIG)
    with pytest.raises(ValueError, match="K"):
        estimate_thesis(np.zeros((H, W), bool), grey, K[:2], PLANE, MODELS, CONFIG)


# --- its parts ------------------------------------------------------------------------------

def _polygon_mask(angle_deg: float) -> np.ndarray:
    """An irregular (no symmetry) polygon turned by `angle_deg` about (320, 240)."""
    corners = np.array([[-60, -40], [10, -55], [70, -20], [40, 10], [55, 45], [-20, 35],
                        [-45, 55], [-70, 5]], float)
    a = np.radians(angle_deg)
    turned = corners @ np.array([[np.cos(a), np.sin(a)], [-np.sin(a), np.cos(a)]])
    mask = np.zeros((H, W), np.uint8)
    cv2.fillPoly(mask, [np.rint(turned + [320, 240]).astype(np.int32)], 1)
    return mask.astype(bool)


@pytest.mark.parametrize("angle", [25.0, -35.0])
def test_2d_icp_recovers_a_known_rotation(angle):
    template = outer_contour(_polygon_mask(0.0).astype(np.uint8))
    normalised, _, _ = normalise_contour(resample_contour(template, CONFIG.contour_points))
    view = make_view(_polygon_mask(angle), np.zeros((H, W), np.uint8), CONFIG)
    (theta,) = icp_rotations(normalised[None], view, CONFIG.icp_iterations)
    assert abs(np.degrees(theta) - angle) < 2.0
    # and the chamfer of the laid template is small where the unturned one is not
    laid, unturned = template_chamfers(normalised[None].repeat(2, 0),
                                               np.array([theta, 0.0]), view)
    assert laid < 1.0 < unturned


def _on_axis(model: PoseModel, R: np.ndarray, depth: float) -> np.ndarray:
    """camera_from_object with rotation R and the model's centroid at `depth` on the axis."""
    pose = np.eye(4)
    pose[:3, :3] = R
    pose[:3, 3] = np.array([0.0, 0.0, depth]) - R @ model.points.mean(axis=0)
    return pose


def test_weak_perspective_depth_scales_as_one_over_size():
    """The goblet drawn exactly at one of its training rotations, centroid on the optical
    axis: the initial pose's depth follows the silhouette's size."""
    templates = templates_for(GOBLET, K, CONFIG)
    depths = []
    for depth in (0.6, 1.2):
        mask, grey = _paint(GOBLET, _on_axis(GOBLET, templates.rotations[3], depth))
        view = make_view(mask, grey, CONFIG)
        best, _ = initial_poses(GOBLET, K, view, CONFIG)[0]
        centroid = best[:3, :3] @ templates.centroid + best[:3, 3]
        assert abs(centroid[2] - depth) < 0.05 * depth
        depths.append(centroid[2])
    assert depths[1] / depths[0] == pytest.approx(2.0, rel=0.03)


def test_weak_perspective_turns_the_template_about_the_optical_axis():
    """A training view turned 0.3 rad in the image: the initial pose is the template's
    rotation turned by that angle about the optical axis (the goblet's axis within 3°)."""
    templates = templates_for(GOBLET, K, CONFIG)
    turn = 0.3
    R = rot_z(turn) @ templates.rotations[3]
    mask, grey = _paint(GOBLET, _on_axis(GOBLET, R, 0.8))
    view = make_view(mask, grey, CONFIG)
    best, _ = initial_poses(GOBLET, K, view, CONFIG)[0]
    assert np.degrees(np.arccos(np.clip(best[:3, 2] @ R[:, 2], -1, 1))) < 3.0
    centre = best[:3, :3] @ templates.centroid + best[:3, 3]
    assert np.linalg.norm(centre[:2]) < 0.005  # still on the optical axis


def test_lm_icp_pulls_a_perturbed_pose_back_onto_the_silhouette():
    pose = _standing(GOBLET, 330, 380)
    mask, grey = _paint(GOBLET, pose)
    view = make_view(mask, grey, CONFIG)
    start = pose.copy()
    start[:3, :3] = rotation_from_vector(np.radians([4.0, 0.0, 3.0])) @ pose[:3, :3]
    start[:3, 3] += [0.008, -0.006, 0.0]  # sideways and up in the image
    space = FreePose(GOBLET.points.mean(axis=0))
    before = final_chamfer(GOBLET, start, K, view, CONFIG)
    refined = start
    for level in view.levels:  # half resolution, then full
        refined = lm_level(GOBLET, refined, K, view, level, space, CONFIG)
    after = final_chamfer(GOBLET, refined, K, view, CONFIG)
    assert before > 3.0 and after < 1.0
    shift = project_pixels(pose[None, :3, 3], K) - project_pixels(refined[None, :3, 3], K)
    assert np.linalg.norm(shift) < 2.0  # the foot's pixel


def test_table_refinement_recovers_a_slide_and_the_yaw():
    pose = _standing(BOX, 330, 390, yaw=0.4)
    mask, grey = _paint(BOX, pose, seed=1)
    view = make_view(mask, grey, CONFIG)
    frame = PLANE.frame
    start = upright_pose(pose[:3, 3] + 0.012 * frame.along - 0.01 * frame.across, frame,
                         0.4 + np.radians(10))
    refined = start
    for level in view.levels:
        refined = lm_level(BOX, refined, K, view, level,
                                   TablePose(PLANE, yaw=True), CONFIG)
    assert np.linalg.norm(refined[:3, 3] - pose[:3, 3]) < 0.004
    turn = refined[:3, :3].T @ pose[:3, :3]
    assert abs(np.degrees(np.arctan2(turn[1, 0], turn[0, 0]))) < 5.0  # from 10
    assert abs((refined[:3, 3] - pose[:3, 3]) @ frame.up) < 1e-9  # it stays on the table


def test_templates_are_cached_per_model_and_camera():
    first = templates_for(BOX, K, CONFIG)
    assert templates_for(BOX, K, CONFIG) is first
    assert len(first.rotations) == CONFIG.template_grid ** 2
    assert len(templates_for(BEAKER, K, CONFIG).rotations) == CONFIG.symmetric_views
    other = templates_for(BOX, K * [[0.5], [0.5], [1]], CONFIG)
    assert other is not first
