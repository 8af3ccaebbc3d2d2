"""The head Kinect's sensor model: holes where a real Kinect has them, and nowhere else."""

from __future__ import annotations

import dataclasses

import mujoco
import numpy as np
import pytest

from perception import read_rgbd, write_rgbd
from tests.kinect_fixtures import wall_scene
from transgrasp_env import build_scene
from transgrasp_env.pr2.names import HEAD_CAMERA
from transgrasp_env.errors import RenderingError
from transgrasp_env.sensors import KinectConfig, KinectSensor
from transgrasp_env.sensors.render_passes import PassRenderer

SMALL = (320, 240)
DARK_AND_SHINY = ["black_mug", "black_bottle", "steel_can"]


def _capture(scene, config=None, size=SMALL, seed=0, data=None):
    if data is None:
        data = mujoco.MjData(scene.model)
        scene.reset(data)
    with KinectSensor(scene, *size, config=config) as sensor:
        return sensor.capture(data, np.random.default_rng(seed))


@pytest.fixture(scope="module")
def far_scenes():
    return [build_scene(seed, distractors=DARK_AND_SHINY, distance_range=(0.6, 1.2))
            for seed in (101, 102, 103)]


def test_glass_and_dark_objects_leave_holes_or_show_what_is_behind(far_scenes) -> None:
    glass, dark = [], []
    for scene in far_scenes:
        frame = _capture(scene)
        truth = frame.ground_truth
        for index, obj in enumerate(truth.objects):
            pixels = truth.object_ids == index
            if pixels.sum() < 30:
                continue
            depth = frame.depth[pixels]
            behind = truth.depth_behind_glass[pixels]
            lost = np.isnan(depth) | (np.abs(depth - behind) < 0.03) & (behind > truth.ideal_depth[pixels] + 0.01)
            if obj.optical_class == "glass":
                glass.append(lost.mean())
            elif obj.optical_class == "absorber":
                dark.append(np.isnan(depth).mean())
    assert len(glass) >= 12 and len(dark) >= 5
    assert np.median(glass) >= 0.7
    assert np.median(dark) >= 0.9


@pytest.mark.parametrize("noise_seed", [0, 1, 2])
def test_diffuse_table_reads_true_within_noise(far_scenes, noise_seed: int) -> None:
    config = KinectConfig()
    for scene in far_scenes:
        frame = _capture(scene, config, seed=noise_seed)
        truth = frame.ground_truth
        table = truth.geom_ids == scene.model.geom("table_top").id
        ideal = truth.ideal_depth[table]
        in_range = (ideal > config.min_range) & (ideal < config.max_range)
        measured, ideal = frame.depth[table][in_range], ideal[in_range]
        sigma = np.sqrt((ideal ** 2 / (config.ir_focal_px * config.baseline)
                         * config.disparity_noise_px) ** 2 + config.depth_step(ideal) ** 2 / 12)
        good = np.isfinite(measured) & (np.abs(measured - ideal) <= 3 * sigma)
        assert good.mean() >= 0.97


@pytest.mark.parametrize("distance", [0.8, 1.5, 3.0])
def test_depth_steps_on_a_flat_wall_grow_as_z_squared(distance: float) -> None:
    scene, data = wall_scene(distance, tilt_deg=30)
    config = KinectConfig()
    frame = _capture(scene, config, size=(640, 480), data=data)
    near = np.isfinite(frame.depth) & (np.abs(frame.ground_truth.ideal_depth - distance)
                                       < 0.05 * distance)
    steps = np.diff(np.unique(frame.depth[near]))
    assert np.median(steps) == pytest.approx(config.depth_step(distance), rel=0.10)


def test_projector_shadow_falls_left_of_an_edge_and_widens_with_the_gap() -> None:
    config = KinectConfig(edge_dropout=0.0, diffuse_dropout=0.0)
    widths = []
    for wall in (1.0, 1.5):
        scene, data = wall_scene(wall, box_distance=0.7)
        frame = _capture(scene, config, size=(640, 480), data=data)
        row = frame.height // 2
        box = np.flatnonzero(np.abs(frame.ground_truth.ideal_depth[row] - 0.7) < 0.01)
        holes = np.isnan(frame.depth[row])
        left = holes[:box[0]][::-1]
        width = int(np.argmin(left)) if not left.all() else len(left)
        assert not holes[box[-1] + 1:box[-1] + 4].any(), "no shadow on the projector's side"
        expected = frame.K[0, 0] * config.baseline * (1 / 0.7 - 1 / wall)
        assert abs(width - expected) <= 2.0
        widths.append(width)
    assert widths[1] > widths[0] + 10


def test_same_seed_same_frame_and_ideal_mode_is_the_renderer(far_scenes) -> None:
    scene = far_scenes[0]
    a, b = _capture(scene, seed=5), _capture(scene, seed=5)
    np.testing.assert_array_equal(a.rgb, b.rgb)
    np.testing.assert_array_equal(a.depth, b.depth)
    assert not np.array_equal(a.depth, _capture(scene, seed=6).depth, equal_nan=True)

    ideal = _capture(scene, KinectConfig(ideal=True))
    data = mujoco.MjData(scene.model)
    scene.reset(data)
    with mujoco.Renderer(scene.model, SMALL[1], SMALL[0]) as renderer:
        renderer.enable_depth_rendering()
        renderer.update_scene(data, HEAD_CAMERA)
        reference = renderer.render()
    seen = np.isfinite(ideal.depth)
    np.testing.assert_allclose(ideal.depth[seen], reference[seen], rtol=1e-5)
    assert np.all(reference[~seen] > 0.99 * scene.model.vis.map.zfar * scene.model.stat.extent)


def test_a_frame_written_and_read_back_is_the_same(far_scenes, tmp_path) -> None:
    frame = _capture(far_scenes[1]).as_rgbd()
    paths = write_rgbd(frame, tmp_path, "frame")
    back = read_rgbd(paths["rgb"], paths["depth"], paths["intrinsics"])
    np.testing.assert_array_equal(back.rgb, frame.rgb)
    np.testing.assert_array_equal(np.isnan(back.depth), np.isnan(frame.depth))
    valid = np.isfinite(frame.depth)
    assert np.max(np.abs(back.depth[valid] - frame.depth[valid])) <= 0.0005 + 1e-6
    np.testing.assert_allclose(back.K, frame.K)
    np.testing.assert_allclose(back.world_from_camera, frame.world_from_camera)


def test_ground_truth_names_every_object_and_its_pixels(far_scenes) -> None:
    scene = far_scenes[2]
    frame = _capture(scene)
    truth = frame.ground_truth
    assert [o.name for o in truth.objects] == [o.name for o in scene.objects]
    for index, obj in enumerate(truth.objects):
        assert (truth.object_ids == index).sum() > 30
        np.testing.assert_allclose(obj.pose[:3, 3], scene.objects[index].position, atol=0.005)
    assert truth.ideal_depth.dtype == np.float32 and frame.depth.dtype == np.float32


def test_bad_sensor_settings_are_refused_with_a_clear_error(far_scenes) -> None:
    scene = far_scenes[0]
    with pytest.raises(ValueError, match="aspect ratio"):
        KinectSensor(scene, 640, 640)
    with pytest.raises(ValueError, match="does not exist"):
        KinectSensor(scene, camera="no_such_camera")
    with pytest.raises(ValueError, match="width"):
        KinectSensor(scene, 0, 480)
    with pytest.raises(ValueError, match="min_range"):
        KinectConfig(min_range=-0.5)
    with pytest.raises(ValueError, match="min_range < max_range"):
        KinectConfig(min_range=3.0, max_range=2.0)
    with pytest.raises(ValueError, match="probability"):
        dataclasses.replace(KinectConfig(), glass_hole=1.5)
    with KinectSensor(scene, *SMALL) as sensor, pytest.raises(TypeError, match="Generator"):
        sensor.capture(mujoco.MjData(scene.model), rng=7)


def test_leaving_out_the_skybox_never_changes_the_picture(far_scenes) -> None:
    """The lit pass skips the skybox only when the floor fills the view: from looking down
    at the table up past the horizon, a renderer that may skip it draws what one that never
    does draws."""
    scene = far_scenes[0]
    data = mujoco.MjData(scene.model)
    scene.reset(data)
    camera = scene.model.camera(HEAD_CAMERA).id
    skipping = PassRenderer(scene.model, camera, *SMALL, skip_hidden_sky=True)
    always_sky = PassRenderer(scene.model, camera, *SMALL, skip_hidden_sky=False)
    skipped = []
    try:
        for head_tilt in np.linspace(0.7, -0.4, 12):  # positive: looking down
            data.joint("head_tilt_joint").qpos[0] = head_tilt
            mujoco.mj_forward(scene.model, data)
            skipped.append(not skipping.sky_in_view(data))
            np.testing.assert_array_equal(skipping.render(data).rgb, always_sky.render(data).rgb)
    finally:
        skipping.close()
        always_sky.close()
    assert skipped[0] and not skipped[-1]  # both ways were tried
    assert skipped == sorted(skipped, reverse=True)  # skipped while the view stays low


def test_closing_the_sensor_ends_its_render_threads(far_scenes) -> None:
    import threading

    def render_threads() -> set[threading.Thread]:
        return {t for t in threading.enumerate() if t.name.startswith("transgrasp-")}

    before = render_threads()
    scene = far_scenes[1]
    data = mujoco.MjData(scene.model)
    scene.reset(data)
    sensor = KinectSensor(scene, *SMALL)
    sensor.capture(data, np.random.default_rng(0))
    assert len(render_threads() - before) == 3  # one per pass, one for the sensor model
    sensor.close()
    assert render_threads() == before
    renderer = PassRenderer(scene.model, scene.model.camera(HEAD_CAMERA).id, *SMALL)
    renderer.close()
    with pytest.raises(RenderingError, match="closed"):
        renderer.render(data)


def test_leaving_out_geoms_outside_the_view_never_changes_the_picture(far_scenes) -> None:
    """Culling by bounding sphere is exact: a culling renderer and one that draws every geom
    give the same ids, colour and depth at random robot poses.

    Each renders twice and the second frame is kept: llvmpipe's first frame after a change
    of what is drawn can differ from the next by float rounding on the floor.
    """
    scene = far_scenes[0]
    model = scene.model
    data = mujoco.MjData(model)
    rng = np.random.default_rng(3)
    camera = model.camera(HEAD_CAMERA).id
    culling = PassRenderer(model, camera, *SMALL, cull_out_of_view=True)
    drawing_all = PassRenderer(model, camera, *SMALL, cull_out_of_view=False)
    culled_counts, robot_pixels = [], 0

    def second_frame(renderer):
        renderer.render(data)
        return renderer.render(data)

    try:
        for _ in range(6):
            scene.reset(data)
            for joint in range(model.njnt):  # head and arms anywhere in their ranges
                if model.jnt_limited[joint] and model.jnt_type[joint] == mujoco.mjtJoint.mjJNT_HINGE:
                    data.qpos[model.jnt_qposadr[joint]] = rng.uniform(*model.jnt_range[joint])
            mujoco.mj_forward(model, data)
            culled_counts.append(int(culling.geoms_out_of_view(data).sum()))
            culled, everything = second_frame(culling), second_frame(drawing_all)
            for name in ("rgb", "depth", "depth_behind_glass", "geom_ids"):
                np.testing.assert_array_equal(getattr(culled, name), getattr(everything, name))
            seen = everything.geom_ids[everything.geom_ids >= 0]
            robot_pixels += int((model.geom_bodyid[seen] > 0).sum()
                                - np.isin(seen, np.flatnonzero(scene.geom_object >= 0)).sum())
    finally:
        culling.close()
        drawing_all.close()
    assert min(culled_counts) > 0 and robot_pixels > 0  # geoms left out, robot arms seen


def test_view_planes_bound_exactly_what_the_image_shows() -> None:
    """A camera-frame point is inside every plane iff it projects inside the pixel grid."""
    from transgrasp_env import load_pr2
    from transgrasp_env.camera import MUJOCO_TO_OPTICAL, camera_intrinsics
    from transgrasp_env.sensors.render_passes import view_planes

    model = load_pr2()
    width, height = 640, 480
    K = camera_intrinsics(model, HEAD_CAMERA, width, height)
    planes = view_planes(K, width, height)
    rng = np.random.default_rng(0)
    points = rng.uniform([-3, -3, -1], [3, 3, 4], (5000, 3))  # optical frame
    inside = np.all((points @ MUJOCO_TO_OPTICAL) @ planes.T <= 0, axis=1)
    with np.errstate(divide="ignore", invalid="ignore"):
        pixels = (points @ K.T)[:, :2] / points[:, 2:]
    shown = ((points[:, 2] > 0) & (pixels[:, 0] >= -0.5) & (pixels[:, 0] <= width - 0.5)
             & (pixels[:, 1] >= -0.5) & (pixels[:, 1] <= height - 0.5))
    assert inside.any() and not inside.all()
    np.testing.assert_array_equal(inside, shown)
