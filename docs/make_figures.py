"""Regenerates the README's pictures: one object of each optical class as the head Kinect
sees it (colour | ideal depth | sensor depth, holes in red), both detection methods on one
held-out scene of the Table 6.1 experiment, and a grasp seen from outside.

Run: python docs/make_figures.py
(writes docs/kinect_<class>.png, docs/kinect_frame.png, docs/detection.png and
docs/grasp.gif)
"""

from __future__ import annotations

from pathlib import Path

import transgrasp_env  # noqa: F401  (sets MUJOCO_GL before mujoco is imported)
import imageio.v3 as iio
import mujoco
import numpy as np

from perception import detect, estimate_poses, overlay_picture, pose_picture
from transgrasp_env import build_scene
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


def main() -> None:
    scene = build_scene(7, objects=["goblet_b"],
                        distractors=["black_mug", "steel_can", "white_mug"],
                        distance_range=(0.6, 0.9))
    data = mujoco.MjData(scene.model)
    scene.reset(data)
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


if __name__ == "__main__":
    main()
