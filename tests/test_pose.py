"""Recognition and pose estimation: models from meshes, exact silhouettes, our estimator on
synthetic frames and on the simulated Kinect, and the API's errors."""

from __future__ import annotations

import numpy as np
import pytest
import trimesh

from perception import ObjectEstimate, PoseModel, estimate_poses
from perception.detection import Detection, TablePlane
from perception.detection.detector import make_candidate
from perception.pose_model import silhouette, upright_pose
from tests.synthetic import tilted_table

K = np.array([[525.0, 0, 159.5], [0, 525.0, 119.5], [0, 0, 1]])
SHAPE = (240, 320)
BEAKER = PoseModel.from_profile("beaker", np.array([[0.035, 0.0], [0.035, 0.095]]))
TUBE = PoseModel.from_profile("tube", np.array([[0.015, 0.0], [0.008, 0.01], [0.008, 0.15]]))
GOBLET = PoseModel.from_profile("goblet", np.array(
    [[0.035, 0.0], [0.035, 0.003], [0.006, 0.01], [0.005, 0.085], [0.018, 0.1], [0.031, 0.125],
     [0.031, 0.2]]))


def _table_depth(plane: TablePlane) -> np.ndarray:
    vv, uu = np.mgrid[:SHAPE[0], :SHAPE[1]]
    rays = np.stack([(uu - K[0, 2]) / K[0, 0], (vv - K[1, 2]) / K[1, 1], np.ones(SHAPE)], -1)
    return (-plane.offset / (rays @ plane.normal) * rays[..., 2]).astype(np.float32)


def _on_table(plane: TablePlane, u: float, v: float, yaw: float = 0.0) -> np.ndarray:
    """Pose of an object whose bottom centre stands on the table where pixel (u, v) looks."""
    ray = np.array([(u - K[0, 2]) / K[0, 0], (v - K[1, 2]) / K[1, 1], 1.0])
    foot = (-plane.offset / (plane.normal @ ray)) * ray
    return upright_pose(foot, plane.frame, yaw)


def _mask(model: PoseModel, pose: np.ndarray) -> np.ndarray:
    shape, (row, col) = silhouette(model, pose, K)
    out = np.zeros(SHAPE, bool)
    out[row:row + shape.shape[0], col:col + shape.shape[1]] = shape
    return out


def _frame(objects: list[tuple[PoseModel, np.ndarray]], plane: TablePlane):
    """rgb, depth (the table, holes where the glass is) and a detection of each object."""
    depth = _table_depth(plane)
    rgb = np.full(SHAPE + (3,), 180, np.uint8)
    candidates = []
    for model, pose in objects:
        mask = _mask(model, pose)
        depth[mask] = np.nan
        rgb[mask] = 200
        candidates.append(make_candidate(mask, {}))
    return rgb, depth, Detection(tuple(candidates), (), {}, table=plane)


def _errors(estimate: ObjectEstimate, truth: np.ndarray) -> tuple[float, float]:
    position = np.linalg.norm(estimate.camera_from_object[:3, 3] - truth[:3, 3])
    tilt = np.degrees(np.arccos(np.clip(estimate.camera_from_object[:3, 2] @ truth[:3, 2], -1, 1)))
    return float(position), float(tilt)


def test_a_mesh_of_revolution_keeps_its_profile_and_a_box_its_mesh() -> None:
    cylinder = trimesh.creation.cylinder(radius=0.03, height=0.1, sections=64)
    cylinder.apply_translation([0, 0, 0.05])
    round_model = PoseModel.from_mesh("cylinder", cylinder)
    assert round_model.symmetric and abs(round_model.max_radius - 0.03) < 1e-3
    assert abs(round_model.height - 0.1) < 1e-3 and len(round_model.points) == 1000
    box = trimesh.creation.box(extents=(0.08, 0.03, 0.1))
    box.apply_translation([0, 0, 0.05])
    square = PoseModel.from_mesh("box", box)
    assert not square.symmetric and square.mesh_faces is not None


def test_a_mesh_silhouette_is_the_union_of_its_triangles() -> None:
    """A closed box projects front and back faces over each other: the silhouette must be
    their union (OpenCV's many-polygon fill would cut the overlaps out)."""
    box = trimesh.creation.box(extents=(0.06, 0.06, 0.06))
    box.apply_translation([0, 0, 0.03])
    model = PoseModel.from_mesh("cube", box)
    pose = np.eye(4)
    pose[:3, 3] = [0.0, 0.0, 0.5]
    shape, _ = silhouette(model, pose, K)
    rows, cols = np.nonzero(shape)
    assert shape.mean() > 0.95  # the front face, seen head-on, fills its own box
    expected = 525 * 0.06 / 0.5  # the nearer face's side in pixels
    assert abs((cols.max() - cols.min() + 1) - expected) < 3


def test_ours_recognises_and_places_objects_standing_on_the_table() -> None:
    plane = tilted_table()
    truth = [(BEAKER, _on_table(plane, 100, 170)), (TUBE, _on_table(plane, 200, 150)),
             (GOBLET, _on_table(plane, 260, 200))]
    rgb, depth, detection = _frame(truth, plane)
    estimates = estimate_poses(rgb, depth, K, (TUBE, GOBLET, BEAKER), detection=detection)
    assert len(estimates) == 3
    for estimate, (model, pose) in zip(estimates, truth):
        assert estimate.model == model.name, (estimate.model, estimate.alternatives)
        position, tilt = _errors(estimate, pose)
        assert position < 0.005 and tilt < 0.5, (model.name, position, tilt)
        assert 0.9 < estimate.score <= 1.0 and len(estimate.alternatives) == 2
        assert all(score <= estimate.score for _, score in estimate.alternatives)


def test_ours_estimates_the_yaw_of_a_model_that_is_not_round() -> None:
    box = trimesh.creation.box(extents=(0.09, 0.03, 0.1))
    box.apply_translation([0, 0, 0.05])
    model = PoseModel.from_mesh("box", box)
    plane = tilted_table()
    for yaw in (0.4, 1.2):
        truth = _on_table(plane, 160, 170, yaw)
        rgb, depth, detection = _frame([(model, truth)], plane)
        (estimate,) = estimate_poses(rgb, depth, K, (model, BEAKER), detection=detection)
        assert estimate.model == "box"
        error = np.arctan2(*(np.cross(estimate.camera_from_object[:3, 0], truth[:3, 0])
                             @ truth[:3, 2], estimate.camera_from_object[:3, 0] @ truth[:3, 0]))
        error = abs((error + np.pi / 2) % np.pi - np.pi / 2)  # a box looks the same turned 180°
        assert np.degrees(error) < 8, np.degrees(error)
        assert _errors(estimate, truth)[0] < 0.01


def test_an_object_partly_hidden_behind_another_is_judged_on_what_shows() -> None:
    """A goblet whose stem and foot stand behind an opaque object shows only its bowl,
    which a beaker standing farther back explains just as well in outline; the readings of
    the object in front say the rest is hidden, not missing."""
    plane = tilted_table()
    pose = _on_table(plane, 160, 190)
    goblet = _mask(GOBLET, pose)
    hidden_below = np.nonzero(_mask(GOBLET, pose).any(axis=1))[0].max() - 22
    depth = _table_depth(plane)
    rgb = np.full(SHAPE + (3,), 180, np.uint8)
    occluder = np.zeros(SHAPE, bool)
    occluder[hidden_below:, 120:200] = True  # a box standing in front, read by the Kinect
    visible = goblet & ~occluder
    depth[visible] = np.nan
    depth[occluder] = 0.55  # nearer than the goblet
    rgb[visible] = 200
    detection = Detection((make_candidate(visible, {}),), (), {}, table=plane)
    (estimate,) = estimate_poses(rgb, depth, K, (BEAKER, GOBLET), detection=detection)
    assert estimate.model == "goblet", estimate.alternatives
    assert _errors(estimate, pose)[0] < 0.01


def test_on_the_simulated_kinect_every_thesis_object_is_recognised_and_placed() -> None:
    """End to end on a rendered frame: detection with the models, then our estimator,
    against the simulator's ground truth."""
    import mujoco

    import transgrasp_env
    from transgrasp_env.objects import THESIS_OBJECTS, glass_pose_models
    from transgrasp_env.poses import invert_pose
    from transgrasp_env.sensors import KinectSensor

    scene = transgrasp_env.build_scene(1003, distractors=["black_mug", "steel_can"])
    data = mujoco.MjData(scene.model)
    scene.reset(data)
    with KinectSensor(scene, 640, 480) as kinect:
        frame = kinect.capture(data, np.random.default_rng(1003))
    models = glass_pose_models(THESIS_OBJECTS)
    estimates = estimate_poses(frame.rgb, frame.depth, frame.K, models)
    truth = frame.ground_truth
    camera_from_world = invert_pose(frame.world_from_camera)
    right = 0
    for estimate in estimates:
        owners = truth.object_ids[estimate.mask]
        owner = truth.objects[np.bincount(owners[owners >= 0]).argmax()]
        position, tilt = _errors(estimate, camera_from_world @ owner.pose)
        right += estimate.model == owner.kind and position < 0.02 and tilt < 2.0
    assert len(estimates) == 5 and right >= 4


def test_bad_input_names_what_was_wrong() -> None:
    plane = tilted_table()
    rgb, depth, detection = _frame([(BEAKER, _on_table(plane, 160, 170))], plane)
    with pytest.raises(ValueError, match="method"):
        estimate_poses(rgb, depth, K, (BEAKER,), method="magic", detection=detection)
    with pytest.raises(ValueError, match="at least one"):
        estimate_poses(rgb, depth, K, (), detection=detection)
    with pytest.raises(TypeError, match="PoseModel"):
        estimate_poses(rgb, depth, K, ("beaker",), detection=detection)
    with pytest.raises(ValueError, match="unique"):
        estimate_poses(rgb, depth, K, (BEAKER, BEAKER), detection=detection)
    with pytest.raises(ValueError, match="points"):
        PoseModel("empty", np.zeros((3, 3)), profile=BEAKER.profile)
    with pytest.raises(ValueError, match="profile .* or a mesh"):
        PoseModel("nothing", BEAKER.points)


def test_occupied_cylinders_bound_what_stands_on_the_table() -> None:
    """A box read by the Kinect and a hole (a dark object) each become the cylinder that
    bounds them; pixels accounted for, and regions off the table, give none."""
    from perception import occupied_cylinders

    plane = tilted_table()
    depth = _table_depth(plane)
    box = _on_table(plane, 90, 170)  # a 6 cm wide, 10 cm tall box standing there
    cube = trimesh.creation.box(extents=(0.06, 0.06, 0.1))
    cube.apply_translation([0, 0, 0.05])
    solid = _mask(PoseModel.from_mesh("box", cube), box)
    depth[solid] = 0.5 * depth[solid]  # readings nearer than the table: on the box
    dark = _on_table(plane, 230, 190)
    hole = _mask(BEAKER, dark)
    depth[hole] = np.nan
    found = occupied_cylinders(depth, K, plane)
    assert len(found) == 2
    for cylinder, pose, (radius, height) in zip(sorted(found, key=lambda c: c.foot[0]),
                                                (box, dark), ((0.03, 0.1), (0.035, 0.095))):
        assert np.linalg.norm(cylinder.foot - pose[:3, 3]) < 0.03
        assert radius * 0.7 < cylinder.radius < radius * 1.6
        assert height * 0.6 < cylinder.height < height * 1.5
    assert len(occupied_cylinders(depth, K, plane, accounted=hole)) == 1


def test_a_tall_object_off_the_images_centre_is_bounded_as_wide_as_it_is() -> None:
    """A 25 cm tall dark bottle near the image's side leans in the image, so its box is far
    wider than the bottle; its cylinder is not, and stands on the bottle's axis."""
    from perception import occupied_cylinders

    plane = tilted_table()
    depth = _table_depth(plane)
    pose = _on_table(plane, 60, 200)
    bottle = PoseModel.from_profile("bottle", np.array([[0.0325, 0.0], [0.0325, 0.25]]))
    hole = _mask(bottle, pose)
    box_width = np.ptp(np.nonzero(hole.any(axis=0))[0]) * np.linalg.norm(pose[:3, 3]) / K[0, 0]
    assert box_width > 1.4 * 2 * 0.0325  # the lean this test is about
    depth[hole] = np.nan
    (found,) = occupied_cylinders(depth, K, plane)
    assert 0.0325 <= found.radius < 0.0325 * 1.15
    assert np.linalg.norm(found.foot - pose[:3, 3]) < 0.006


def test_a_shadow_widened_hole_is_not_taken_lower_than_it_stands() -> None:
    """A dark object's hole merged with the Kinect's shadow beside it makes a region three
    times as wide: its cylinder is wider and farther back, but its top still reaches the
    object's (the arm passing over it must clear it)."""
    from perception import occupied_cylinders

    plane = tilted_table()
    depth = _table_depth(plane)
    dark = _on_table(plane, 160, 190)
    hole = _mask(BEAKER, dark)
    shadow = hole.copy()
    for shift in range(1, 2 * int(np.ptp(np.nonzero(hole.any(axis=0))[0])) + 1):
        shadow[:, shift:] |= hole[:, :-shift]
    depth[shadow] = np.nan
    (found,) = occupied_cylinders(depth, K, plane)
    assert found.radius > 2 * 0.035
    assert found.height > 0.095


def test_the_projectors_shadow_left_of_a_dark_bottle_does_not_widen_it() -> None:
    """The Kinect's projector, 7.5 cm along the camera's +x, leaves the table just left of a
    tall dark bottle unlit: one hole with the bottle's. Its cylinder is as wide as the
    bottle and on its axis, not widened and moved left by the shadow."""
    from perception import occupied_cylinders
    from transgrasp_env.sensors.kernels import projector_shadow_rows_reference

    plane = tilted_table()
    depth = _table_depth(plane)
    pose = _on_table(plane, 200, 200)
    bottle = PoseModel.from_profile("bottle", np.array([[0.0325, 0.0], [0.0325, 0.25]]))
    hole = _mask(bottle, pose)
    vv, uu = np.nonzero(hole)  # the bottle's surface, read on the vertical plane of its axis
    rays = np.stack([(uu - K[0, 2]) / K[0, 0], (vv - K[1, 2]) / K[1, 1], np.ones(uu.size)], -1)
    away = pose[:3, 3] - (pose[:3, 3] @ plane.frame.up) * plane.frame.up
    lit = depth.copy()
    lit[vv, uu] = rays[:, 2] * (pose[:3, 3] @ away) / (rays @ away)
    shadow = projector_shadow_rows_reference(lit, np.float32(K[0, 0] * 0.075), np.float32(0.5))
    assert np.count_nonzero(shadow & ~hole) > 0.15 * np.count_nonzero(hole)  # the case at hand
    depth[hole | shadow] = np.nan
    (found,) = occupied_cylinders(depth, K, plane)
    assert 0.0325 <= found.radius < 0.0325 * 1.12
    assert np.linalg.norm(found.foot - pose[:3, 3]) < 0.006


def test_a_necked_bottle_at_a_wide_views_side_is_as_tall_as_it_stands() -> None:
    """Seen at the side of a Kinect-wide view, a necked dark bottle leans: its neck, the top
    pixels, is far off its box's middle. Its top is read through the neck's pixels, not
    the box's middle (there the ray passes the axis 1.5–2 cm lower)."""
    from perception import occupied_cylinders

    plane = tilted_table()
    wide = np.array([[262.5, 0, 159.5], [0, 262.5, 119.5], [0, 0, 1]])  # a Kinect's 63° view
    vv, uu = np.mgrid[:SHAPE[0], :SHAPE[1]]
    rays = np.stack([(uu - 159.5) / 262.5, (vv - 119.5) / 262.5, np.ones(SHAPE)], -1)
    table = (-plane.offset / (rays @ plane.normal) * rays[..., 2]).astype(np.float32)
    bottle = PoseModel.from_profile("bottle", np.array(
        [[0.0325, 0.0], [0.0325, 0.18], [0.012, 0.2], [0.012, 0.25]]))
    for u in (35, 280):
        ray = np.array([(u - 159.5) / 262.5, (225 - 119.5) / 262.5, 1.0])
        pose = upright_pose((-plane.offset / (plane.normal @ ray)) * ray, plane.frame)
        shape, (row, col) = silhouette(bottle, pose, wide)
        hole = np.zeros(SHAPE, bool)
        hole[row:row + shape.shape[0], col:col + shape.shape[1]] = shape
        depth = table.copy()
        depth[hole] = np.nan
        (found,) = occupied_cylinders(depth, wide, plane)
        assert 0.24 < found.height < 0.27, u
