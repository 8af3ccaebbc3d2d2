"""The ray-traced Kinect: depth from traced dots and block matching, on tiny renders."""

from __future__ import annotations

import sys

import mujoco
import numpy as np
import pytest

from transgrasp_env.scene import build_scene
from transgrasp_env.sensors import KinectConfig, KinectSensor
from transgrasp_env.sensors.raytrace import RaytraceConfig, RaytraceUnavailable, mitsuba
from transgrasp_env.sensors.raytrace.infrared_camera import InfraredCamera
from transgrasp_env.sensors.raytrace.stereo_matching import depth_from_ir

WIDTH, HEIGHT = 160, 120
FX = 150.0
K = np.array([[FX, 0, WIDTH / 2 - 0.5], [0, FX, HEIGHT / 2 - 0.5], [0, 0, 1]])
CONFIG = RaytraceConfig()


def _diffuse(albedo: float) -> dict:
    return {"type": "twosided", "bsdf": {"type": "diffuse",
                                         "reflectance": {"type": "rgb", "value": [albedo] * 3}}}


def _wall(mi, distance: float, albedo: float, half: float = 5.0, x: float = 0.0) -> dict:
    return {"type": "rectangle", "bsdf": _diffuse(albedo),
            "to_world": mi.ScalarTransform4f().translate([x, 0.0, distance]).scale([half, half, 1])}


def _depth(shapes: dict) -> np.ndarray:
    """Depth the IR camera (at the origin, looking along +z) makes of `shapes`."""
    mi = mitsuba()
    camera = InfraredCamera(K, WIDTH, HEIGHT, 0.075, 0.5, CONFIG)
    scene = mi.load_dict({"type": "scene", **shapes})
    rng = np.random.default_rng(0)
    ir = camera.exposed(camera.radiance(mi, scene, np.eye(4), rng), rng)
    return depth_from_ir(ir, camera.reference(mi), FX, 0.075, CONFIG.reference_distance, 0.5,
                         4.0, CONFIG.window_px, CONFIG.min_score, CONFIG.uniqueness)


def test_a_diffuse_wall_reads_its_distance_within_a_centimetre():
    depth = _depth({"wall": _wall(mitsuba(), 1.3, 0.7)})
    inner = depth[10:-10, 30:-10]  # the left edge is the projector's shadow side
    assert np.isfinite(inner).mean() > 0.95
    assert abs(np.nanmedian(inner) - 1.3) < 0.01
    step = 1.3 ** 2 / (8 * FX * 0.075)  # one 1/8-px disparity step at this focal length
    assert np.nanpercentile(np.abs(inner - 1.3), 90) < 2 * step  # sub-pixel fits lean to whole px


def test_a_dark_wall_gives_no_reading():
    depth = _depth({"wall": _wall(mitsuba(), 1.3, 0.02)})
    assert np.isfinite(depth).mean() < 0.05


def test_a_glass_slab_before_a_wall_reads_the_wall_or_nothing():
    mi = mitsuba()
    slab = {"type": "cube", "bsdf": {"type": "dielectric", "int_ior": 1.5},
            "to_world": mi.ScalarTransform4f().translate([0.0, 0.0, 0.9]).scale([0.15, 0.15, 0.004])}
    depth = _depth({"wall": _wall(mi, 1.4, 0.7), "slab": slab})
    behind = depth[30:90, 55:105]  # the slab's middle, as the IR camera sees it
    readings = behind[np.isfinite(behind)]
    assert readings.size > 0.3 * behind.size
    assert np.mean(np.abs(readings - 1.4) < 0.05) > 0.9  # the wall's depth ...
    assert not np.any(np.abs(readings - 0.9) < 0.1)  # ... never the slab's


def test_the_colour_camera_sees_stripes_bent_through_a_glass_cylinder():
    mi = mitsuba()
    stripes = np.tile((np.arange(64) // 4 % 2).astype(np.float32)[None, :, None], (8, 1, 3))
    wall = {"type": "rectangle", "to_world": mi.ScalarTransform4f().translate([0, 0, 1.2]).scale(
                [0.6, 0.6, 1]),
            "bsdf": {"type": "twosided", "bsdf": {"type": "diffuse", "reflectance": {
                "type": "bitmap", "bitmap": mi.Bitmap(0.1 + 0.8 * stripes), "raw": True,
                "filter_type": "nearest"}}}}
    cylinder = {"type": "cylinder", "p0": [0, -0.3, 0.8], "p1": [0, 0.3, 0.8], "radius": 0.08,
                "bsdf": {"type": "dielectric", "int_ior": 1.47}}
    camera = {"type": "perspective", "fov": 40, "to_world": mi.ScalarTransform4f().look_at(
        origin=[0, 0, 0], target=[0, 0, 1], up=[0, -1, 0]),
        "film": {"type": "hdrfilm", "width": 80, "height": 60, "rfilter": {"type": "box"}}}
    light = {"type": "constant", "radiance": {"type": "rgb", "value": [1.0] * 3}}

    def row(with_glass: bool) -> np.ndarray:
        shapes = {"wall": wall, "cylinder": cylinder} if with_glass else {"wall": wall}
        scene = mi.load_dict({"type": "scene", "integrator": {"type": "path"}, "camera": camera,
                              "light": light, **shapes})
        return np.asarray(mi.render(scene, spp=16).numpy())[30, :, 0]

    plain, through = row(False), row(True)
    outside, inside = slice(0, 20), slice(32, 48)  # beside and behind the cylinder
    assert np.corrcoef(plain[outside], through[outside])[0, 1] > 0.95
    assert np.corrcoef(plain[inside], through[inside])[0, 1] < 0.5
    assert through[inside].max() - through[inside].min() > 0.3  # stripes, not a blur


def test_a_raytraced_frame_of_a_scene_has_holes_on_glass_and_reads_the_table():
    scene = build_scene(3)
    data = mujoco.MjData(scene.model)
    scene.reset(data)
    with KinectSensor(scene, 160, 120, model="raytraced") as sensor:
        assert sensor.variant.startswith("llvm")
        frame = sensor.capture(data, np.random.default_rng(0))
    assert frame.rgb.shape == (120, 160, 3) and frame.ir.shape == (120, 160)
    assert frame.ir.dtype == np.uint8 and frame.ir.max() > 100
    truth = frame.ground_truth
    glass = truth.optical_class == 0
    table = truth.geom_ids == scene.model.geom("table_top").id
    assert np.isnan(frame.depth[glass]).mean() > 0.4
    assert np.isfinite(frame.depth[table]).mean() > 0.8
    error = np.abs(frame.depth - truth.ideal_depth)[table]
    assert np.nanmedian(error) < 0.01
    # lamps with a size light the table through glass: what a glass shows is not much
    # darker than the table beside it (under point and directional lights, about 0.6)
    grey = frame.rgb.mean(axis=-1)
    assert grey[glass].mean() > 0.72 * grey[table].mean()


def test_the_sensor_setting_is_checked_and_a_missing_extra_is_named(monkeypatch):
    with pytest.raises(ValueError, match="model must be one of fast, raytraced"):
        KinectConfig(model="raytrace")
    mitsuba.cache_clear()
    monkeypatch.setitem(sys.modules, "mitsuba", None)  # import mitsuba now fails
    try:
        with pytest.raises(RaytraceUnavailable, match=r"transgrasp\[raytrace\]"):
            KinectSensor(build_scene(3), 80, 60, model="raytraced")
    finally:
        mitsuba.cache_clear()


def test_frames_are_a_function_of_the_seed_and_the_env_takes_the_setting():
    import gymnasium as gym

    from transgrasp_env import PR2_GLASS_GRASP_ID

    scene = build_scene(5)
    data = mujoco.MjData(scene.model)
    scene.reset(data)
    frames = []
    for _ in range(2):
        with KinectSensor(scene, 80, 60, model="raytraced") as sensor:
            frames.append(sensor.capture(data, np.random.default_rng(7)))
    for name in ("rgb", "depth", "ir"):
        np.testing.assert_array_equal(getattr(frames[0], name), getattr(frames[1], name))

    env = gym.make(PR2_GLASS_GRASP_ID, obs_mode="rgbd", width=80, height=60,
                   kinect_config={"model": "raytraced"})
    try:
        observation, _ = env.reset(seed=5)
        assert env.unwrapped.kinect_config.model == "raytraced"
        assert observation["depth"].shape == (60, 80) and (observation["depth"] > 0).mean() > 0.3
        assert env.observation_space.contains(observation)
    finally:
        env.close()


def test_a_raytraced_data_set_saves_the_ir_images_the_same_on_any_workers(tmp_path):
    from transgrasp.dataset import DatasetConfig, kinect_config, write_dataset
    from transgrasp.experiments.workers import Workers

    config = DatasetConfig(scenes=2, views=1, seed_start=340, width=160, height=120,
                           kinect=kinect_config("default", "raytraced"))
    one, two = tmp_path / "one", tmp_path / "two"
    write_dataset(config, one)
    write_dataset(config, two, workers=Workers(processes=2))
    irs = sorted(p.relative_to(one) for p in one.rglob("ir/*.png"))
    assert len(irs) == 2
    for name in sorted(p.relative_to(one) for p in one.rglob("*.png")):
        assert (one / name).read_bytes() == (two / name).read_bytes(), name

    (one / irs[0]).write_bytes(b"")  # a lost IR image: the resume redoes its scene
    with pytest.warns(UserWarning):
        write_dataset(config, one)
    assert (one / irs[0]).read_bytes() == (two / irs[0]).read_bytes()


def test_every_command_that_renders_takes_the_sensor(tmp_path):
    from transgrasp.cli import build_parser

    parser = build_parser()
    for command in (["scene"], ["capture"], ["eval", "detection"], ["eval", "pose"],
                    ["eval", "depth"], ["eval", "grasp"], ["dataset"], ["demo"]):
        assert parser.parse_args(command + ["--sensor", "raytraced"]).sensor == "raytraced"
    from transgrasp.cli import main

    assert main(["capture", "--seed", "3", "--width", "80", "--height", "60", "--sensor",
                 "raytraced", "--out", str(tmp_path)]) == 0
    assert (tmp_path / "seed0003_rgb.png").exists() and (tmp_path / "seed0003_depth.png").exists()


@pytest.mark.parametrize("optics, message", [
    ({"ior": 0.9}, r"optics\.ior: must lie in \(1\.0, 2\.5\]"),
    ({"roughness": 0.1}, r"optics\.roughness: applies to specular objects, not glass"),
    ({"albedo": 0.1}, r"optics"),
])
def test_object_optics_are_checked(optics, message):
    from transgrasp_env.objects import ObjectDefinitionError, parse_definition

    data = {"name": "vial", "optical_class": "glass",
            "profile": {"points": [[0.01, 0.0], [0.01, 0.05]]}, "optics": optics}
    with pytest.raises(ObjectDefinitionError, match=message):
        parse_definition(data)


def test_the_object_files_carry_their_optics():
    from transgrasp_env.objects import load_object

    assert load_object("beaker_250ml").ior == 1.47  # borosilicate
    assert load_object("wine_glass").ior == 1.52  # soda-lime
    assert 0.02 <= load_object("black_mug").infrared_albedo <= 0.05
    assert load_object("white_mug").infrared_albedo > 0.8  # the colour's mean
    assert load_object("steel_can").roughness < load_object("steel_thermos").roughness


def test_ray_batches_come_in_few_sizes():
    from transgrasp_env.sensors.raytrace.light_transport import padded_size

    assert [padded_size(n) for n in (1, 1024, 1025, 4096, 4097, 5121)] == [
        1024, 1024, 1280, 4096, 5120, 6144]
    counts = np.arange(1025, 1 << 21)
    sizes = np.array([padded_size(int(n)) for n in counts[::997]])
    assert np.all(sizes >= counts[::997]) and np.all(sizes < 1.25 * counts[::997])
    assert len(np.unique([padded_size(int(n)) for n in counts])) == 4 * 11  # 4 an octave


def test_a_pooled_scene_switch_gives_the_frame_a_fresh_sensor_gives():
    from transgrasp_env.scene.pool import ScenePool

    pool = ScenePool()
    first = pool.scene(11)
    data = mujoco.MjData(first.model)
    first.reset(data)
    with KinectSensor(first, 80, 60, model="raytraced") as sensor:
        sensor.capture(data, np.random.default_rng(0))
        second = pool.scene(12)
        second.reset(data)
        sensor.set_scene(second, pool.texture_id)
        switched = sensor.capture(data, np.random.default_rng(1))
    with KinectSensor(second, 80, 60, model="raytraced") as fresh:
        expected = fresh.capture(data, np.random.default_rng(1))
    for name in ("rgb", "depth", "ir"):
        np.testing.assert_array_equal(getattr(switched, name), getattr(expected, name))


def test_the_matchers_running_best_is_the_volumes_argmax():
    from transgrasp_env.sensors.raytrace.stereo_matching import MIN_CONTRAST, correlation_volume

    rng = np.random.default_rng(4)
    reference = (rng.random((40, 64)) < 0.12).astype(np.float32) * 240.0
    ir = np.roll(reference, 5, axis=1) * 0.6 + rng.normal(0.0, 3.0, reference.shape)
    ir[:, :12] = 0.0  # a dark patch: no contrast there
    volume, contrast, best = correlation_volume(np.clip(ir, 0, 255), reference, -8, 12, 9)
    lit = contrast > MIN_CONTRAST
    assert lit.mean() > 0.5 and not lit.all()
    assert np.array_equal(best[lit], np.argmax(volume, axis=0)[lit])
    assert np.median(best[lit]) == 5 + 8  # the shift, found as its slot


def test_every_mitsuba_call_of_a_capture_runs_on_the_capturing_thread(monkeypatch):
    # Dr.Jit launches kernels asynchronously per thread: arrays shared across threads race
    import threading

    import drjit

    mi = mitsuba()
    calls: list[tuple[str, str]] = []

    def recorded(function):
        def call(*args, **kwargs):
            calls.append((function.__name__, threading.current_thread().name))
            return function(*args, **kwargs)
        return call

    for module, name in ((mi, "render"), (mi, "load_dict"), (drjit, "eval")):
        monkeypatch.setattr(module, name, recorded(getattr(module, name)))
    scene = build_scene(5)
    data = mujoco.MjData(scene.model)
    scene.reset(data)
    with KinectSensor(scene, 80, 60, model="raytraced") as sensor:
        sensor.capture(data, np.random.default_rng(0))  # the first makes the reference too
    assert {"render", "load_dict", "eval"} <= {name for name, _ in calls}
    assert {thread for _, thread in calls} == {threading.current_thread().name}
