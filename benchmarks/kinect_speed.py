"""Head-Kinect frames per second: the full sensor model beside the raw renderer, same run.

Run: python benchmarks/kinect_speed.py [--frames N] [--width W --height H] [--raytraced]
Prints a markdown table. "raw renderer" is what a user gets from mujoco.Renderer for an
rgb image and a depth image of the same camera; "TransGrasp Kinect" is rgb + depth + ground
truth (geom and object ids, ideal depth, depth behind glass) through the full depth model.
Targets (issue 3): >= 25 frames/s at 640x480, and the sensor model's own cost <= 30 % of
the rendering cost. `--raytraced` adds the ray-traced Kinect (`model="raytraced"`: IR image
traced, depth matched and registered, colour path-traced, ground truth), timed after three
warm-up frames, best of two runs of three (the JIT compiles kernels for the first few frames);
target (issue 40): <= 4 s a 640x480 frame.
"""

from __future__ import annotations

import argparse
import time

import transgrasp_env  # noqa: F401  (sets MUJOCO_GL before mujoco is imported)
import mujoco
import numpy as np

from transgrasp_env import build_scene
from transgrasp_env.pr2.names import HEAD_CAMERA
from transgrasp_env.sensors import KinectSensor


def best_rate(call, frames: int, repeats: int, warm_up: int = 1) -> float:
    """Frames per second, best of `repeats` runs of `frames` calls (after `warm_up` calls)."""
    for _ in range(warm_up):
        call()
    best = 0.0
    for _ in range(repeats):
        start = time.perf_counter()
        for _ in range(frames):
            call()
        best = max(best, frames / (time.perf_counter() - start))
    return best


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--frames", type=int, default=20)
    parser.add_argument("--repeats", type=int, default=5)
    parser.add_argument("--width", type=int, default=640)
    parser.add_argument("--height", type=int, default=480)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--raytraced", action="store_true",
                        help="time the ray-traced sensor too (pip install 'transgrasp[raytrace]')")
    args = parser.parse_args()

    scene = build_scene(args.seed)
    data = mujoco.MjData(scene.model)
    scene.reset(data)
    renderer = mujoco.Renderer(scene.model, args.height, args.width)

    def raw_rgb_and_depth() -> None:
        renderer.disable_depth_rendering()
        renderer.update_scene(data, HEAD_CAMERA)
        renderer.render()
        renderer.enable_depth_rendering()
        renderer.update_scene(data, HEAD_CAMERA)
        renderer.render()

    sensor = KinectSensor(scene, args.width, args.height)
    rng = np.random.default_rng(0)
    render_s, model_s = [], []

    def kinect_frame() -> None:
        sensor.capture(data, rng)
        render_s.append(sensor.last_timing["render_s"])
        model_s.append(sensor.last_timing["model_s"])

    rows = [("raw renderer: rgb + depth (mujoco.Renderer)", raw_rgb_and_depth),
            ("TransGrasp Kinect: rgb + depth + ground truth, full model", kinect_frame)]
    rates = [(label, best_rate(call, args.frames, args.repeats)) for label, call in rows]
    renderer.close()
    sensor.close()
    if args.raytraced:
        with KinectSensor(scene, args.width, args.height, model="raytraced") as traced:
            rate = best_rate(lambda: traced.capture(data, rng), min(args.frames, 3), 2,
                             warm_up=3)
            rates.append((f"ray-traced Kinect ({traced.variant}): IR traced + matched, colour "
                          "path-traced, ground truth", rate))

    print(f"mujoco {mujoco.__version__}, {args.width}x{args.height}, best of {args.repeats} x "
          f"{args.frames} frames\n")
    print("| pipeline | frames/s | ms/frame | vs raw renderer |")
    print("| --- | ---: | ---: | ---: |")
    for label, rate in rates:
        print(f"| {label} | {rate:.2f} | {1e3 / rate:.0f} | {rate / rates[0][1]:.3f} |")
    render_ms, model_ms = 1e3 * np.median(render_s), 1e3 * np.median(model_s)
    print(f"\nKinect frame, median: rendering (2 passes, ids read off) {render_ms:.1f} ms, sensor model "
          f"{model_ms:.1f} ms = {100 * model_ms / render_ms:.0f} % of the rendering (target <= 30 %)")
    print(f"target >= 25 frames/s: {'met' if rates[1][1] >= 25 else 'MISSED'}")
    if args.raytraced:
        seconds = 1 / rates[2][1]
        print(f"ray-traced: {seconds:.2f} s a frame, target <= 4 s: "
              f"{'met' if seconds <= 4 else 'MISSED'}")


if __name__ == "__main__":
    main()
