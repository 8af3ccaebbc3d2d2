"""Recognition and pose estimation latency per object, beside detection's, on one core.

Usage: python benchmarks/pose_latency.py [--frames N] [--repeats R] [--objects all-glass|thesis]
Rendered 640×480 Kinect frames of Table 6.1-like scenes; per frame the fastest of R runs of
each step, the steps interleaved: detection with the glass models, then each estimator on
that detection. Prints milliseconds per frame and per detected object (median over frames)
against the 200 ms per object target for "ours".
"""

from __future__ import annotations

import argparse
import time

import transgrasp  # noqa: F401  (headless rendering before mujoco is imported)
import cv2
import numpy as np

from perception import detect, estimate_poses
from transgrasp.experiments.detection_eval import DetectionEvalConfig, eval_frame
from transgrasp.experiments.pose_eval import MODEL_SETS
from transgrasp_env.objects import glass_pose_models

TARGET_MS_PER_OBJECT = 200.0


def fastest(call, repeats: int) -> tuple[float, object]:
    best, result = np.inf, None
    for _ in range(repeats):
        start = time.perf_counter()
        result = call()
        best = min(best, time.perf_counter() - start)
    return 1e3 * best, result


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--frames", type=int, default=5)
    parser.add_argument("--repeats", type=int, default=2)
    parser.add_argument("--seed-start", type=int, default=0)
    parser.add_argument("--objects", default="all-glass", choices=sorted(MODEL_SETS))
    parser.add_argument("--methods", nargs="+", default=["ours", "thesis"])
    args = parser.parse_args()
    cv2.setNumThreads(1)  # one core
    models = glass_pose_models(MODEL_SETS[args.objects])
    config = DetectionEvalConfig()
    rows = {name: [] for name in ["detection", *args.methods]}
    per_object = {method: [] for method in args.methods}
    objects = []
    for seed in range(args.seed_start, args.seed_start + args.frames):
        frame, _ = eval_frame(seed, config)
        ms, detection = fastest(lambda: detect(frame.rgb, frame.depth, frame.K, models=models),
                                args.repeats)
        rows["detection"].append(ms)
        count = len(detection.candidates)
        objects.append(count)
        for method in args.methods:
            ms, _ = fastest(lambda: estimate_poses(frame.rgb, frame.depth, frame.K, models,
                                                   method=method, detection=detection),
                            args.repeats)
            rows[method].append(ms)
            if count:
                per_object[method].append(ms / count)
    print(f"Pose latency, 640×480, {args.frames} frames (seeds {args.seed_start}–"
          f"{args.seed_start + args.frames - 1}), {len(models)} models, fastest of "
          f"{args.repeats} runs, one core; median over frames\n")
    print("| step | ms a frame | ms per detected object | target |")
    print("| --- | ---: | ---: | --- |")
    print(f"| detection with the models | {np.median(rows['detection']):.0f} | "
          f"{np.median(np.array(rows['detection']) / np.maximum(objects, 1)):.0f} | — |")
    for method in args.methods:
        target = (f"<= {TARGET_MS_PER_OBJECT:.0f} ms "
                  f"({'met' if np.median(per_object[method]) <= TARGET_MS_PER_OBJECT else 'MISSED'})"
                  if method == "ours" else "—")
        print(f"| estimate_poses, {method} | {np.median(rows[method]):.0f} | "
              f"{np.median(per_object[method]):.0f} | {target} |")
    print(f"\n{int(np.median(objects))} objects detected a frame (median).")


if __name__ == "__main__":
    main()
