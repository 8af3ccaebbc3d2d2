"""Per-stage latency of transparent-object detection on rendered 640×480 Kinect frames.

Usage: python benchmarks/detection_latency.py [--frames N] [--repeats R]
Prints a markdown table: milliseconds per stage (median over frames of each frame's fastest
run), per method (the thesis method also
with the five glass objects' models), and the total against the 100 ms target (one core).
"""

from __future__ import annotations

import argparse
import os

os.environ.setdefault("MUJOCO_GL", "egl")

import cv2  # noqa: E402
import numpy as np  # noqa: E402

import transgrasp_env  # noqa: E402,F401  (before mujoco)
import mujoco  # noqa: E402
from transgrasp_env import build_scene  # noqa: E402
from transgrasp.experiments.detection_eval import EVAL_METHODS, run_method  # noqa: E402
from transgrasp_env.sensors import KinectSensor  # noqa: E402

TARGET_MS = 100.0
STAGES = ("candidates", "plane", "split", "highlights", "grabcut", "classification", "models",
          "total")


def render(seed: int):
    scene = build_scene(seed, distractors=["black_mug", "steel_can", "black_bottle"],
                        distance_range=(0.45, 1.2))
    data = mujoco.MjData(scene.model)
    scene.reset(data)
    with KinectSensor(scene, 640, 480) as kinect:
        return kinect.capture(data, np.random.default_rng(seed))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--frames", type=int, default=5)
    parser.add_argument("--repeats", type=int, default=3)
    args = parser.parse_args()
    cv2.setNumThreads(1)  # one core
    frames = [render(seed) for seed in range(args.frames)]
    timings = {method: {stage: [] for stage in STAGES} for method in EVAL_METHODS}
    for frame in frames:
        runs: dict[str, list[dict]] = {method: [] for method in EVAL_METHODS}
        for _ in range(args.repeats):  # methods interleaved: each meets the same machine
            for method in EVAL_METHODS:
                runs[method].append(run_method(method, frame.rgb, frame.depth, frame.K).timings)
        for method, method_runs in runs.items():
            # the fastest of the repeats: what the code costs, not what this shared
            # machine's neighbours cost at that moment
            fastest = min(method_runs, key=lambda t: t["total"])
            for stage in STAGES:
                if stage in fastest:
                    timings[method][stage].append(fastest[stage] * 1000.0)
    rows = [(method, {s: float(np.median(v)) for s, v in stages.items() if v})
            for method, stages in timings.items()]
    print(f"Detection latency, 640×480, {args.frames} frames, fastest of {args.repeats} runs "
          "each, one core (median over frames, ms)\n")
    print("| method | " + " | ".join(STAGES) + f" | vs {TARGET_MS:.0f} ms |")
    print("| --- " * (len(STAGES) + 2) + "|")
    for method, medians in rows:
        cells = [f"{medians[s]:.1f}" if s in medians else "—" for s in STAGES]
        verdict = "ok" if medians["total"] <= TARGET_MS else "over"
        print(f"| {method} | " + " | ".join(cells) + f" | {verdict} |")


if __name__ == "__main__":
    main()
