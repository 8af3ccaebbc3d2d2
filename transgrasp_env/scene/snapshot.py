"""A seeded scene written to disk: head-camera and overview pictures and a JSON of its contents."""

from __future__ import annotations

import json
from pathlib import Path

import imageio.v3 as iio
import mujoco
import numpy as np

from transgrasp_env.camera import camera_intrinsics, camera_pose_optical
from transgrasp_env.pr2.names import HEAD_CAMERA
from transgrasp_env.render_fork_guard import check_can_render
from transgrasp_env.scene.builder import Scene

OVERVIEW_CAMERA = "overview"


def scene_summary(scene: Scene, data: mujoco.MjData, width: int, height: int) -> dict:
    """What is in the scene, in plain JSON types: objects, their classes, poses and distances."""
    return {
        "seed": scene.seed,
        "table_height_m": scene.table.height,
        "head_camera": {
            "name": HEAD_CAMERA, "width": width, "height": height,
            "K": camera_intrinsics(scene.model, HEAD_CAMERA, width, height).round(4).tolist(),
            "world_from_camera_optical": camera_pose_optical(scene.model, data,
                                                             HEAD_CAMERA).round(5).tolist(),
        },
        "objects": [{"name": o.name, "kind": o.kind, "optical_class": o.optical_class,
                     "position_m": np.round(o.position, 4).tolist(),
                     "distance_m": round(o.distance, 4)} for o in scene.objects],
    }


def write_snapshot(scene: Scene, out_dir: Path, width: int = 640, height: int = 480) -> dict:
    """Renders the scene's start from the head Kinect and from outside; returns the summary."""
    out_dir.mkdir(parents=True, exist_ok=True)
    data = mujoco.MjData(scene.model)
    scene.reset(data)
    check_can_render()
    with mujoco.Renderer(scene.model, height, width) as renderer:
        for camera, filename in ((HEAD_CAMERA, "head_camera.png"),
                                 (OVERVIEW_CAMERA, "overview.png")):
            renderer.update_scene(data, camera)
            iio.imwrite(out_dir / filename, renderer.render())
    summary = scene_summary(scene, data, width, height)
    (out_dir / "scene.json").write_text(json.dumps(summary, indent=2) + "\n")
    return summary
