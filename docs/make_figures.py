"""Regenerates the README's pictures: one object of each optical class as the head Kinect
sees it (colour | ideal depth | sensor depth, holes in red), both detection methods on one
held-out scene of the Table 6.1 experiment, a grasp seen from outside, and one scene of a
`transgrasp dataset` set read back from its files.

Run: python docs/make_figures.py [--raytraced]
(writes docs/kinect_<class>.png, docs/kinect_frame.png, docs/detection.png,
docs/grasp.gif, docs/dataset.png and docs/kinect_raytraced.png; with --raytraced only the
last: the fast and the ray-traced sensor on one scene)
"""

from __future__ import annotations

import sys
import tempfile
from pathlib import Path

import transgrasp_env  # noqa: F401  (sets MUJOCO_GL before mujoco is imported)
import cv2
import imageio.v3 as iio
import mujoco
import numpy as np

from perception import detect, estimate_poses, overlay_picture, pose_picture
from transgrasp_env import build_scene
from transgrasp.dataset import DatasetConfig, write_dataset
from transgrasp.experiments.detection_eval import DetectionEvalConfig, eval_frame, run_method
from transgrasp_env.objects import glass_pose_models
from transgrasp_env.sensors import KinectSensor
from transgrasp_env.control import run_grasp
from transgrasp_env.sensors.preview import frame_picture, object_picture

DOCS = Path(__file__).resolve().parent
EXAMPLES = {"glass": "goblet_b", "absorber": "black_mug", "specular": "steel_can",
            "diffuse": "white_mug"}


def grasp_video(path: Path, seed: int = 1, target: str = "goblet_a") -> None:
    """A grasp with ground-truth poses, seen from the front right of the target, as a GIF."""
    scene = build_scene(seed)
    data = mujoco.MjData(scene.model)
    scene.reset(data)
    frames = []
    camera = mujoco.MjvCamera()
    camera.lookat[:] = scene.object(target).position + [0.0, 0.0, 0.12]
    camera.distance, camera.azimuth, camera.elevation = 1.3, -135.0, -22.0
    with mujoco.Renderer(scene.model, 180, 240) as renderer:
        def record(data: mujoco.MjData) -> None:
            if len(frames) == 0 or run_grasp.steps % 3 == 0:
                renderer.update_scene(data, camera)
                frames.append(renderer.render())
            run_grasp.steps += 1
        run_grasp.steps = 0
        outcome = run_grasp(scene, data, target, on_control_step=record)
    iio.imwrite(path, np.stack(frames), duration=120, loop=0)
    print(f"wrote {path}: {len(frames)} frames, grasp {'succeeded' if outcome.success else outcome.reason}")


def detection_picture(path: Path, seed: int = 1002) -> None:
    """Sensor depth (holes red) | thesis method | with the glass models | Lysenkov baseline
    on one held-out scene: accepted silhouettes green, rejected ones thin red (the thesis's
    Fig. 6.3 style)."""
    frame, _ = eval_frame(seed, DetectionEvalConfig())
    holes = frame.rgb.copy()
    holes[np.isnan(frame.depth)] = (220, 40, 40)
    panels = [holes] + [overlay_picture(frame.rgb, run_method(m, frame.rgb, frame.depth, frame.K))
                        for m in ("thesis", "thesis_models", "lysenkov")]
    iio.imwrite(path, np.hstack(panels)[::2, ::2])
    print(f"wrote {path}")


def pose_figure(path: Path, seed: int = 1002) -> None:
    """Our estimator | the thesis's, on one held-out scene: each detected glass object's
    recognised model outlined where it was placed, with its name and score."""
    frame, _ = eval_frame(seed, DetectionEvalConfig())
    models = glass_pose_models("all")
    detection = detect(frame.rgb, frame.depth, frame.K, models=models)
    panels = [pose_picture(frame.rgb, estimate_poses(frame.rgb, frame.depth, frame.K, models,
                                                     method=method, detection=detection),
                           models, frame.K) for method in ("ours", "thesis")]
    iio.imwrite(path, np.hstack(panels))
    print(f"wrote {path}")


def _depth_colours(depth_units: np.ndarray, far_units: float = 30000) -> np.ndarray:
    """A 16-bit depth image in colour, no reading (0) in red."""
    grey = (255 * np.clip(1 - depth_units / far_units, 0, 1)).astype(np.uint8)
    picture = np.repeat(grey[..., None], 3, axis=2)
    picture[depth_units == 0] = (220, 40, 40)
    return picture


def dataset_picture(path: Path, seed: int = 42, views: int = 4) -> None:
    """One scene of a data set, read back from its files: per view, the colour image with
    each annotated object's visible mask tinted and its whole mask outlined | the Kinect's
    depth | the ideal depth (no reading in red)."""
    with tempfile.TemporaryDirectory() as tmp:
        write_dataset(DatasetConfig(scenes=1, views=views, seed_start=seed), Path(tmp))
        scene = Path(tmp) / "train" / f"{seed:06d}"
        rows = []
        for image in range(views):
            name = f"{image:06d}.png"
            rgb = iio.imread(scene / "rgb" / name).copy()
            for mask_path in sorted((scene / "mask").glob(f"{image:06d}_*.png")):
                whole = iio.imread(mask_path)
                visible = iio.imread(scene / "mask_visib" / mask_path.name) > 0
                rgb[visible] = (0.6 * rgb[visible] + [0, 0.4 * 255, 0]).astype(np.uint8)
                outline, _ = cv2.findContours(whole, cv2.RETR_EXTERNAL, cv2.CHAIN_APPROX_NONE)
                cv2.drawContours(rgb, outline, -1, (255, 255, 0), 1)
            rows.append(np.hstack([rgb, _depth_colours(iio.imread(scene / "depth" / name)),
                                   _depth_colours(iio.imread(scene / "depth_ideal" / name))]))
    iio.imwrite(path, np.vstack(rows)[::2, ::2])
    print(f"wrote {path}")


def _example_scene():
    scene = build_scene(7, objects=["goblet_b"],
                        distractors=["black_mug", "steel_can", "white_mug"],
                        distance_range=(0.6, 0.9))
    data = mujoco.MjData(scene.model)
    scene.reset(data)
    return scene, data


def raytraced_picture(path: Path) -> None:
    """The example scene from both sensors: fast row, ray-traced row (colour | ideal depth |
    depth), and the ray-traced IR image of the dot pattern beside its depth."""
    scene, data = _example_scene()
    frames = {}
    for model in ("fast", "raytraced"):
        with KinectSensor(scene, model=model) as sensor:
            frames[model] = sensor.capture(data, np.random.default_rng(0))
    ir = np.repeat(frames["raytraced"].ir[..., None], 3, axis=2)
    rows = [frame_picture(frames["fast"]), frame_picture(frames["raytraced"])]
    rows.append(np.concatenate([ir, np.zeros_like(ir), np.zeros_like(ir)], axis=1))
    rows[2][:, 640:1280] = rows[1][:, 1280:]  # the IR image beside the depth made from it
    rows[2][:, 1280:] = 255
    iio.imwrite(path, np.vstack(rows)[::2, ::2])
    print(f"wrote {path}")


def main() -> None:
    if "--raytraced" in sys.argv:  # the ray-traced sensor's figure only (needs the extra)
        raytraced_picture(DOCS / "kinect_raytraced.png")
        return
    scene, data = _example_scene()
    with KinectSensor(scene) as sensor:
        frame = sensor.capture(data, np.random.default_rng(0))
    iio.imwrite(DOCS / "kinect_frame.png", frame_picture(frame)[::2, ::2])
    names = [o.name for o in scene.objects]
    for optical_class, name in EXAMPLES.items():
        path = DOCS / f"kinect_{optical_class}.png"
        iio.imwrite(path, object_picture(frame, names.index(name)))
        print(f"wrote {path}")
    detection_picture(DOCS / "detection.png")
    pose_figure(DOCS / "pose.png")
    grasp_video(DOCS / "grasp.gif")
    dataset_picture(DOCS / "dataset.png")
    raytraced_picture(DOCS / "kinect_raytraced.png")


if __name__ == "__main__":
    main()
