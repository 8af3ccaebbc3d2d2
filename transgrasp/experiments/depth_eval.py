"""Depth completion of glass: the Kinect's depth, or a method's completion of it, against the
ideal depth (every surface, glass included, as if opaque), scored with TransCG's metrics on
the glass pixels and on every pixel with a true depth, by distance band.

The scenes are Table 6.1's (`detection_eval`): the five thesis glass objects among dark and
steel distractors. Built-in methods: `raw` (the sensor's depth; where it has no reading it
is not scored, and its coverage says how much that is), `nearest` (each hole from its
nearest reading), `inpaint` (OpenCV's Navier–Stokes inpainting) and `learned` (the U-Net
trained here, `perception.learned`); anyone's `DepthCompleter` runs
by import path (`FILE.py:factory`, `module:factory`).
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import asdict, dataclass
from pathlib import Path

import numpy as np

from perception.depth_completion import COMPLETERS
from perception.depth_metrics import THRESHOLDS, depth_errors
from perception.methods import checked_depth
from transgrasp.experiments.detection_eval import DetectionEvalConfig, eval_frame, method_stem
from transgrasp.experiments.results_log import run_experiment
from transgrasp.experiments.run_config import RunConfig
from transgrasp.experiments.workers import Workers
from transgrasp.plugins import in_scene, is_plugin, load_method
from transgrasp_env.errors import SceneError

LEARNED_COMPLETERS = {  # pip install 'transgrasp[learn]': trained here, shipped
    "learned": "perception.learned.shipped:completer",  # the U-Net (`transgrasp train completer`)
    # the glass the learned RGB-D detector finds and the five thesis models explain, drawn
    # from its model at its estimated pose; the U-Net's completion elsewhere
    "learned_models": "transgrasp.experiments.depth_eval:completer_with_models",
}
# the shipped models a learned method uses on the ray-traced sensor's frames
FOR_SENSOR = {("learned", "raytraced"): "perception.learned.shipped:completer_raytraced",
              ("learned_models", "raytraced"):
                  "transgrasp.experiments.depth_eval:completer_raytraced_with_models"}
REGIONS = ("glass", "all")  # the pixels scored: inside the glass objects, or every valid one
METRICS = ("rmse", "rel", "mae", *(f"delta_{k:.2f}" for k in THRESHOLDS), "coverage")


@dataclass(frozen=True)
class DepthEvalConfig(RunConfig):
    """Which completers run on which scenes."""

    seed_start: int = 1000
    methods: tuple[str, ...] = tuple(COMPLETERS)

    def __post_init__(self) -> None:
        super().__post_init__()
        known = (*COMPLETERS, *LEARNED_COMPLETERS)
        unknown = [m for m in self.methods if m not in known and not is_plugin(m)]
        if unknown or not self.methods:
            raise ValueError(f"methods must be among {known} or a depth "
                             f"completer's import path (FILE.py:factory), got {self.methods}")

    @property
    def default_stem(self) -> str:
        methods = ("" if self.methods == tuple(COMPLETERS)
                   else "_" + "_".join(map(method_stem, self.methods)))
        return f"depth{self.stem_suffix}{methods}"


def completer_with_models(sensor: str = "fast"):
    """`perception.depth_from_models.ModelDepthCompleter` with the learned RGB-D detector,
    the thesis's five glass models and the learned completer (`sensor`'s models)."""
    from perception.depth_from_models import ModelDepthCompleter
    from perception.learned.completer import LearnedCompleter
    from perception.learned.segmenter import LearnedSegmenter
    from transgrasp.experiments.detection_eval import glass_models

    suffix = "_raytraced" if sensor == "raytraced" else ""
    return ModelDepthCompleter(LearnedSegmenter(f"segmenter_rgbd{suffix}", models=glass_models()),
                               glass_models(), LearnedCompleter(f"completer{suffix}"))


def completer_raytraced_with_models():
    """`completer_with_models` of the models fine-tuned on ray-traced frames."""
    return completer_with_models("raytraced")


def completer_named(method: str, sensor: str = "fast"):
    """The completer a name (a learned one's model for `sensor`'s frames: `FOR_SENSOR`) or
    import path gives (see `DepthEvalConfig.methods`)."""
    if method in COMPLETERS:
        return COMPLETERS[method]
    return load_method(FOR_SENSOR.get((method, sensor), LEARNED_COMPLETERS.get(method, method)))


def complete(method: str, rgb: np.ndarray, depth: np.ndarray, K: np.ndarray,
             sensor: str = "fast") -> np.ndarray:
    """`method`'s completion of `depth`, checked (a built-in's, the learned one's for
    `sensor`, or a plug-in's)."""
    completer = completer_named(method, sensor)
    return checked_depth(completer(rgb, depth, K), depth.shape, method)


def evaluate_scene(seed: int, config: DepthEvalConfig) -> dict:
    """One scene: each method's errors on the glass pixels and on all, with its time."""
    detection_config = DetectionEvalConfig(scenes=1, seed_start=config.seed_start,
                                           width=config.width, height=config.height,
                                           sensor=config.sensor)
    try:
        frame, band = eval_frame(seed, detection_config)
    except SceneError as exc:
        return {"seed": seed, "skipped": str(exc), "methods": {}}
    truth = frame.ground_truth
    glass = np.isin(truth.object_ids, [i for i, o in enumerate(truth.objects)
                                       if o.optical_class == "glass"])
    record = {"seed": seed, "distance_range": list(band),
              "glass_pixels": int(glass.sum()), "methods": {}}
    for method in config.methods:
        start = time.perf_counter()
        with in_scene(f"scene {seed}"):
            completed = complete(method, frame.rgb, frame.depth, frame.K, config.sensor)
        record["methods"][method] = {
            "glass": depth_errors(completed, truth.ideal_depth, glass),
            "all": depth_errors(completed, truth.ideal_depth),
            "seconds": time.perf_counter() - start}
    return record


def is_whole(record: dict, config: DepthEvalConfig) -> bool:
    """Whether a logged record holds every method's scores this run reports (or a skip)."""
    return "skipped" in record or all(set(REGIONS) <= set(record["methods"][m])
                                      for m in config.methods)


def _mean(records: list[dict], method: str, region: str) -> dict[str, float]:
    """TransCG's averages: each metric's mean over the images that have such pixels."""
    scores = [r["methods"][method][region] for r in records
              if r["methods"][method][region] is not None]
    return {metric: float(np.mean([s[metric] for s in scores if metric in s]))
            if any(metric in s for s in scores) else float("nan") for metric in METRICS} | {
        "images": len(scores)}


def summarise(records: list[dict], config: DepthEvalConfig) -> dict:
    skipped = [r["seed"] for r in records if "skipped" in r]
    records = [r for r in records if "skipped" not in r]
    bands = sorted({tuple(r["distance_range"]) for r in records})
    return {
        "experiment": "depth completion of glass (TransCG's metrics)",
        "methods": {m: {region: _mean(records, m, region) for region in REGIONS}
                    for m in config.methods},
        "by_distance": {"{:.2f}-{:.2f} m".format(*band): {
            m: _mean([r for r in records if tuple(r["distance_range"]) == band], m, "glass")
            for m in config.methods} for band in bands},
        "ms_per_frame": {m: 1e3 * float(np.mean([r["methods"][m]["seconds"] for r in records]))
                         if records else float("nan") for m in config.methods},
        "scenes": len(records), "seeds": sorted(r["seed"] for r in records),
        "skipped_seeds": skipped, "config": asdict(config)}


def markdown_table(summary: dict) -> str:
    """One row per method and region; RMSE, MAE in m; REL and δ as shares; coverage."""
    seeds = summary["seeds"] or [0]
    lines = [f"Depth completion on {summary['scenes']} scenes (seeds {seeds[0]}–{seeds[-1]}),"
             " against the ideal depth:", "",
             "| method | pixels | RMSE (m) | REL | MAE (m) | δ1.05 | δ1.10 | δ1.25 | coverage |",
             "| --- | --- | ---: | ---: | ---: | ---: | ---: | ---: | ---: |"]
    for method, regions in summary["methods"].items():
        for region, row in regions.items():
            lines.append(f"| {method} | {region} | {row['rmse']:.4f} | {row['rel']:.3f} | "
                         f"{row['mae']:.4f} | {row['delta_1.05']:.1%} | {row['delta_1.10']:.1%} | "
                         f"{row['delta_1.25']:.1%} | {row['coverage']:.1%} |")
    lines += ["", "Glass pixels by distance band (RMSE m / δ1.05 / coverage):", "",
              "| band | " + " | ".join(summary["methods"]) + " |",
              "| --- |" + " ---: |" * len(summary["methods"])]
    for band, methods in summary["by_distance"].items():
        cells = [f"{r['rmse']:.4f} / {r['delta_1.05']:.0%} / {r['coverage']:.0%}"
                 for r in methods.values()]
        lines.append(f"| {band} | " + " | ".join(cells) + " |")
    return "\n".join(lines) + "\n"


def run_depth_eval(config: DepthEvalConfig, out: Path,
                   progress: Callable[[int], object] | None = None,
                   workers: Workers = Workers(), restart: bool = False) -> dict:
    """Runs (or resumes) the experiment; writes `out` (JSON) and its markdown table."""
    summary, _ = run_experiment(config, Path(out), evaluate_scene, is_whole, summarise,
                                markdown_table, progress, workers, restart)
    return summary
