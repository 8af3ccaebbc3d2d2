"""Regenerates the README's sensor pictures: one object of each optical class, as the head
Kinect sees it (colour | ideal depth | sensor depth, holes in red).

Run: python docs/make_figures.py   (writes docs/kinect_<class>.png and docs/kinect_frame.png)
"""

from __future__ import annotations

from pathlib import Path

import transgrasp_env  # noqa: F401  (sets MUJOCO_GL before mujoco is imported)
import imageio.v3 as iio
import mujoco
import numpy as np

from transgrasp_env import build_scene
from transgrasp_env.sensors import KinectSensor
from transgrasp_env.sensors.preview import frame_picture, object_picture

DOCS = Path(__file__).resolve().parent
EXAMPLES = {"glass": "goblet_b", "absorber": "black_mug", "specular": "steel_can",
            "diffuse": "white_mug"}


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


if __name__ == "__main__":
    main()
