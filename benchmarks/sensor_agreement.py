"""The fast Kinect model checked against the ray-traced one: same scenes, same poses.

For each scene (the detection experiment's: the thesis's glass with dark and shiny
distractors) both sensors capture the start frame; per optical class the share of pixels
without depth, by distance too; on glass the share that reads the surface behind it; on
diffuse surfaces the depth error's σ against Z. Writes a JSON of the figures and a plot.

    python benchmarks/sensor_agreement.py --scenes 12 --seed-start 11000
"""

from __future__ import annotations

import argparse
import json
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


def _shadow_widths(frame, table: np.ndarray) -> list[int]:
    """Per row of each opaque object, the run of table pixels without depth just left of its
    silhouette (the projector, on the camera's right, casts its shadow there)."""
    truth = frame.ground_truth
    widths = []
    for index, placed in enumerate(truth.objects):
        if placed.optical_class == "glass":
            continue
        rows, cols = np.nonzero(truth.object_ids == index)
        for row in np.unique(rows):
            left = cols[rows == row].min()
            run = 0
            while left - run - 1 >= 0 and table[row, left - run - 1] and np.isnan(
                    frame.depth[row, left - run - 1]):
                run += 1
            if left - run - 1 >= 0 and table[row, left - run - 1]:  # the run ends on the table
                widths.append(run)
    return widths


def _tally(frame, table: np.ndarray) -> dict:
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
    counts["shadow_widths"] = _shadow_widths(frame, table)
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
    widths = np.concatenate([t["shadow_widths"] for t in tallies])
    out["shadow_width_px"] = {"mean": round(float(widths.mean()), 2),
                              "median": float(np.median(widths)), "rows": int(len(widths))}
    return out


def plot(result: dict, path: Path) -> None:
    """No-depth share per optical class and by distance, and diffuse σ against Z."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    figure, (by_class, by_distance, noise) = plt.subplots(1, 3, figsize=(13, 3.6))
    x = np.arange(len(OPTICAL_CLASSES))
    for offset, sensor in ((-0.2, "fast"), (0.2, "raytraced")):
        by_class.bar(x + offset, [100 * result[sensor][c]["no_depth"] for c in OPTICAL_CLASSES],
                     0.4, label=sensor)
        mids = [(a + b) / 2 for a, b in zip(DISTANCE_BINS[:-1], DISTANCE_BINS[1:])]
        for name, style in (("glass", "-"), ("diffuse", "--")):
            shares = result[sensor][name]["no_depth_by_distance"]
            by_distance.plot(mids, [np.nan if v is None else 100 * v for v in shares], style,
                             marker="o", label=f"{name}, {sensor}",
                             color="C0" if sensor == "fast" else "C1")
        sigma = result[sensor]["diffuse"]["depth_sigma"]
        noise.plot([p["z"] for p in sigma], [p["sigma_mm"] for p in sigma], marker="o",
                   label=sensor)
    z = np.linspace(0.5, 4.0, 50)
    noise.plot(z, 1.4 * z ** 2, ":", color="grey", label="Khoshelham 1.4 mm·Z²")
    by_class.set_xticks(x, OPTICAL_CLASSES)
    by_class.set_ylabel("no depth (% of pixels)")
    by_distance.set_xlabel("first-surface depth (m)")
    by_distance.set_ylabel("no depth (%)")
    noise.set_xlabel("Z (m)")
    noise.set_ylabel("σ of diffuse depth (mm)")
    for axes in (by_class, by_distance, noise):
        axes.legend(fontsize=7)
    figure.tight_layout()
    figure.savefig(path, dpi=90)
    plt.close(figure)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--scenes", type=int, default=12)
    parser.add_argument("--seed-start", type=int, default=10000)
    parser.add_argument("--width", type=int, default=640)
    parser.add_argument("--height", type=int, default=480)
    parser.add_argument("--out", type=Path, default=None,
                        help="default docs/results/sensor_agreement_seeds_<S>.json (and .png)")
    args = parser.parse_args()
    config = DetectionEvalConfig(scenes=args.scenes, seed_start=args.seed_start,
                                 width=args.width, height=args.height)
    tallies: dict = {s: [] for s in SENSORS}
    skipped: list[int] = []
    for seed in tqdm(range(args.seed_start, args.seed_start + args.scenes), unit="scene"):
        try:
            scene, _ = _scene_for(seed, config)
        except PlacementError:  # as the detection experiment does: the seed has no scene
            skipped.append(seed)
            continue
        data = mujoco.MjData(scene.model)
        scene.reset(data)
        table = scene.model.geom("table_top").id
        for sensor in SENSORS:
            with KinectSensor(scene, args.width, args.height, model=sensor) as kinect:
                frame = kinect.capture(data, np.random.default_rng(seed))
            tallies[sensor].append(_tally(frame, frame.ground_truth.geom_ids == table))
    result = {"seeds": [args.seed_start, args.seed_start + args.scenes - 1],
              "size": [args.width, args.height], "machine": machine(),
              "distance_bins_m": list(DISTANCE_BINS),
              **{s: _summary(tallies[s]) for s in SENSORS}, "skipped_seeds": skipped}
    out = args.out or Path(f"docs/results/sensor_agreement_seeds_{args.seed_start}.json")
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(json.dumps(result, indent=1) + "\n")
    plot(result, out.with_suffix(".png"))
    print("| class | no depth, fast | no depth, ray-traced |\n| --- | --- | --- |")
    for name in OPTICAL_CLASSES:
        print(f"| {name} | {result['fast'][name]['no_depth']:.1%} | "
              f"{result['raytraced'][name]['no_depth']:.1%} |")
    print(f"glass see-through: fast {result['fast']['glass']['see_through']:.1%}, "
          f"ray-traced {result['raytraced']['glass']['see_through']:.1%}")
    for s in SENSORS:
        print(s, result[s]["diffuse"]["depth_sigma"], "shadow", result[s]["shadow_width_px"])
    print(f"wrote {out} and {out.with_suffix('.png')}")


if __name__ == "__main__":
    main()
