"""Inference time of the learned methods on rendered 640×480 Kinect frames, one core,
beside the thesis method's detection on the same frames.

Usage: python benchmarks/learned_speed.py [--frames N] [--repeats R]
Prints a markdown table: milliseconds per frame (median over frames of each frame's fastest
run) against the 100 ms target, and each shipped model's training time and frames (from the
card `transgrasp train` wrote beside it).
"""

from __future__ import annotations

import argparse
import json
import os
import time

os.environ.setdefault("MUJOCO_GL", "egl")

import cv2  # noqa: E402
import numpy as np  # noqa: E402
import torch  # noqa: E402

from perception.learned import shipped  # noqa: E402
from perception.learned.weights import SHIPPED, SHIPPED_NAMES, load_model  # noqa: E402
from transgrasp.experiments.depth_eval import completer_with_models  # noqa: E402
from transgrasp.experiments.detection_eval import (DetectionEvalConfig, eval_frame,  # noqa: E402
                                                   run_method, segmenter_rgb_with_models,
                                                   segmenter_rgbd_with_models)

TARGET_MS = 100.0


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--frames", type=int, default=5)
    parser.add_argument("--repeats", type=int, default=3)
    args = parser.parse_args()
    cv2.setNumThreads(1)
    torch.set_num_threads(1)
    config = DetectionEvalConfig(scenes=args.frames, seed_start=9000)
    frames = [eval_frame(9000 + i, config)[0] for i in range(args.frames)]
    methods = {"thesis method + models (classic)": lambda f: run_method(
                   "thesis_models", f.rgb, f.depth, f.K),
               "learned, RGB": shipped.segmenter_rgb(), "learned, RGB-D": shipped.segmenter_rgbd(),
               "learned, RGB + models": segmenter_rgb_with_models(),
               "learned, RGB-D + models": segmenter_rgbd_with_models(),
               "learned depth completion": shipped.completer(),
               "learned depth completion + models": completer_with_models(),
               "LDA (thesis)": shipped.lda()}
    times = {name: [] for name in methods}
    for frame in frames:
        fastest = {name: np.inf for name in methods}
        for _ in range(args.repeats):  # interleaved: each meets the same machine
            for name, method in methods.items():
                start = time.perf_counter()
                if name.startswith("thesis"):
                    method(frame)
                else:
                    method(frame.rgb, frame.depth, frame.K)
                fastest[name] = min(fastest[name], time.perf_counter() - start)
        for name, seconds in fastest.items():
            times[name].append(1e3 * seconds)
    print(f"Inference, 640×480, {args.frames} frames, fastest of {args.repeats} runs each, one "
          f"core (median over frames, ms)\n")
    print(f"| method | ms per frame | vs {TARGET_MS:.0f} ms |\n| --- | ---: | --- |")
    for name, values in times.items():
        median = float(np.median(values))
        print(f"| {name} | {median:.1f} | {'ok' if median <= TARGET_MS else 'over'} |")
    print("\n| shipped model | parameters | MB | training frames | steps | minutes |\n"
          "| --- | ---: | ---: | ---: | ---: | ---: |")
    for name, (kind, _) in SHIPPED_NAMES.items():
        model, _, meta = load_model(name, kind)
        size = (SHIPPED / f"{name}.pt").stat().st_size / 1e6
        print(f"| {name} | {sum(p.numel() for p in model.parameters()):,} | {size:.1f} | "
              f"{meta['frames']['training']} | {meta['step']} | {meta['seconds'] / 60:.1f} |")
    card = json.loads((SHIPPED / "lda.json").read_text())
    print(f"| lda | — | {(SHIPPED / 'lda.npz').stat().st_size / 1e6:.1f} | "
          f"{card['frames']['classifier']} | — | {card['seconds'] / 60:.1f} |")


if __name__ == "__main__":
    main()
