"""The fast Kinect model checked against the ray-traced one: same scenes, same poses.

For each scene (the detection experiment's: the thesis's glass with dark and shiny
distractors) both sensors capture the start frame; per optical class the share of pixels
without depth, by distance too; on glass the share that reads the surface behind it; on
diffuse surfaces the depth error's σ against Z. Writes a JSON of the figures and a plot.

    python benchmarks/sensor_agreement.py --scenes 12 --seed-start 10000 --width 320 --height 240
"""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

import transgrasp_env  # noqa: F401  (chooses the GL backend before mujoco is imported)
import mujoco
import numpy as np
from tqdm import tqdm

from transgrasp.experiments.detection_eval import DetectionEvalConfig, _scene_for
from transgrasp.machine import machine
from transgrasp_env.errors import PlacementError
from transgrasp_env.objects import OPTICAL_CLASSES
from transgrasp_env.sensors import KinectSensor

SENSORS = ("fast", "raytraced")
DISTANCE_BINS = (0.5, 1.0, 1.25, 1.5, 2.0, 4.0)  # m, first-surface depth
THROUGH_TOLERANCE = 0.02  # m: a glass pixel reading within this of the surface behind


def _tally(frame) -> dict:
    truth = frame.ground_truth
    depth, ideal = frame.depth, truth.ideal_depth
    counts: dict = {}
    for code, name in enumerate(OPTICAL_CLASSES):
        pixels = truth.optical_class == code
        hole = np.isnan(depth) & pixels
        bins = np.digitize(ideal, DISTANCE_BINS)
        counts[name] = {"pixels": int(pixels.sum()), "holes": int(hole.sum()),
                        "by_distance": [[int((pixels & (bins == b)).sum()),
                                         int((hole & (bins == b)).sum())]
                                        for b in range(1, len(DISTANCE_BINS))]}
    glass = truth.optical_class == OPTICAL_CLASSES.index("glass")
    behind = np.abs(depth - truth.depth_behind_glass) < THROUGH_TOLERANCE
    counts["glass"]["see_through"] = int((glass & behind & (truth.depth_behind_glass
                                                            > ideal + 0.01)).sum())
    diffuse = (truth.optical_class == OPTICAL_CLASSES.index("diffuse")) & np.isfinite(depth)
    counts["diffuse_errors"] = np.stack([ideal[diffuse], depth[diffuse] - ideal[diffuse]])
    return counts


def _summary(tallies: list[dict]) -> dict:
    out: dict = {}
    for name in OPTICAL_CLASSES:
        pixels = sum(t[name]["pixels"] for t in tallies)
        holes = sum(t[name]["holes"] for t in tallies)
        by = np.sum([t[name]["by_distance"] for t in tallies], axis=0)
        out[name] = {"pixels": pixels, "no_depth": round(holes / max(pixels, 1), 4),
                     "no_depth_by_distance": [round(h / p, 4) if p else None for p, h in by]}
    glass = sum(t["glass"]["pixels"] for t in tallies)
    out["glass"]["see_through"] = round(sum(t["glass"]["see_through"] for t in tallies)
                                        / max(glass, 1), 4)
    z, error = np.concatenate([t["diffuse_errors"] for t in tallies], axis=1)
    sigma = []
    for low, high in zip(DISTANCE_BINS[:-1], DISTANCE_BINS[1:]):
        inside = (z >= low) & (z < high) & (np.abs(error) < 0.1)  # σ of the readings, not
        # of the few wrong matches (their share is below)
        if inside.sum() > 100:
            mid = float(np.median(z[inside]))
            sigma.append({"z": round(mid, 3), "sigma_mm": round(float(np.std(error[inside])) * 1e3, 2),
                          "khoshelham_mm": round(1.4 * mid ** 2, 2)})
    out["diffuse"]["depth_sigma"] = sigma
    out["diffuse"]["wrong_over_10cm"] = round(float(np.mean(np.abs(error) >= 0.1)), 4)
    return out


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--scenes", type=int, default=12)
    parser.add_argument("--seed-start", type=int, default=10000)
    parser.add_argument("--width", type=int, default=320)
    parser.add_argument("--height", type=int, default=240)
    parser.add_argument("--out", type=Path, default=Path("docs/results/sensor_agreement.json"))
    args = parser.parse_args()
    config = DetectionEvalConfig(scenes=args.scenes, seed_start=args.seed_start,
                                 width=args.width, height=args.height)
    tallies: dict = {s: [] for s in SENSORS}
    seconds = {s: 0.0 for s in SENSORS}
    skipped: list[int] = []
    for seed in tqdm(range(args.seed_start, args.seed_start + args.scenes), unit="scene"):
        try:
            scene, _ = _scene_for(seed, config)
        except PlacementError:  # as the detection experiment does: the seed has no scene
            skipped.append(seed)
            continue
        data = mujoco.MjData(scene.model)
        scene.reset(data)
        for sensor in SENSORS:
            with KinectSensor(scene, args.width, args.height, model=sensor) as kinect:
                start = time.perf_counter()
                frame = kinect.capture(data, np.random.default_rng(seed))
                seconds[sensor] += time.perf_counter() - start
            tallies[sensor].append(_tally(frame))
    result = {"seeds": [args.seed_start, args.seed_start + args.scenes - 1],
              "size": [args.width, args.height], "machine": machine(),
              "distance_bins_m": list(DISTANCE_BINS),
              **{s: {**_summary(tallies[s]), "s_per_frame": round(seconds[s] / max(len(tallies[s]), 1), 2)}
                 for s in SENSORS}, "skipped_seeds": skipped}
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text(json.dumps(result, indent=1) + "\n")
    print("| class | no depth, fast | no depth, ray-traced |\n| --- | --- | --- |")
    for name in OPTICAL_CLASSES:
        print(f"| {name} | {result['fast'][name]['no_depth']:.1%} | "
              f"{result['raytraced'][name]['no_depth']:.1%} |")
    print(f"glass see-through: fast {result['fast']['glass']['see_through']:.1%}, "
          f"ray-traced {result['raytraced']['glass']['see_through']:.1%}")
    for s in SENSORS:
        print(s, result[s]["diffuse"]["depth_sigma"])
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
