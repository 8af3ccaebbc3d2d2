"""Recognition and pose estimation of the glass objects (thesis ch. 4), against ground truth.

Table 6.1's scenes (the thesis's five glass objects among dark and shiny distractors, one
Kinect frame each). Detection runs once a frame (the thesis method with the glass models,
or the `detector` named), and both estimators work on its candidates. Each glass object in view is matched to at most one
candidate (mask IoU ≥ 0.5, greedy, as in the detection experiment) and scored: detected,
identity right (among the models given: the five thesis objects, or all eight glass
objects of the library), position error of the object-frame origin (bottom centre), axis
tilt, and the share within Lysenkov's 2 cm criterion; by distance band and by object.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Sequence
from dataclasses import asdict, dataclass
from pathlib import Path

import numpy as np

from perception import detect, estimate_poses
from perception.detection import DetectionConfig
from perception.pose import METHODS as POSE_METHODS
from perception.methods import checked_detection, checked_estimates
from transgrasp.experiments.detection_eval import (LEARNED_DETECTORS, DetectionEvalConfig,
                                                   detector_named, eval_frame, glass_in_view,
                                                   match_to_glass, method_stem)
from transgrasp.experiments.results_log import run_experiment
from transgrasp.experiments.run_config import RunConfig
from transgrasp.experiments.workers import Workers
from transgrasp.plugins import in_scene, is_plugin, load_method
from transgrasp_env.errors import SceneError
from transgrasp_env.objects import THESIS_OBJECTS, glass_pose_models
from transgrasp_env.poses import invert_pose

MODEL_SETS = {"thesis": THESIS_OBJECTS, "all-glass": "all"}
DISTANCE_BANDS = ((0.45, 0.7), (0.7, 1.0), (1.0, 1.25))  # m from the robot, for reporting
TARGET_RANGE = (0.45, 1.0)  # m: the objects the targets speak of
LYSENKOV_CM = 0.02  # m: a pose is right within this translation error


@dataclass(frozen=True)
class PoseEvalConfig(RunConfig):
    """What the experiment runs on."""

    seed_start: int = 1000
    objects: str = "all-glass"  # the models recognition chooses among: "thesis" or "all-glass"
    methods: tuple[str, ...] = POSE_METHODS
    # the candidates' detector: "" the thesis method with the models, else a learned one
    # (`LEARNED_DETECTORS`, its model for the sensor) or a Detector's import path
    detector: str = ""

    def __post_init__(self) -> None:
        super().__post_init__()
        if self.detector and self.detector not in LEARNED_DETECTORS and not is_plugin(self.detector):
            raise ValueError(f"detector must be one of {tuple(LEARNED_DETECTORS)} or a "
                             f"Detector's import path (FILE.py:factory), got {self.detector!r}")
        if self.objects not in MODEL_SETS:
            raise ValueError(f"objects must be one of {tuple(MODEL_SETS)}, got {self.objects!r}")
        if not self.methods or {m for m in self.methods
                                if m not in POSE_METHODS and not is_plugin(m)}:
            raise ValueError(f"methods must be among {POSE_METHODS} or a pose estimator's "
                             f"import path (FILE.py:factory), got {self.methods}")

    @property
    def default_stem(self) -> str:
        """The results' file name without its suffix (as `DetectionEvalConfig`'s)."""
        methods = ("" if self.methods == POSE_METHODS
                   else "_" + "_".join(map(method_stem, self.methods)))
        objects = "" if self.objects == "all-glass" else f"_{self.objects}_models"
        detector = f"_detector_{method_stem(self.detector)}" if self.detector else ""
        return f"pose{self.stem_suffix}{objects}{methods}{detector}"

    def detection_config(self) -> DetectionEvalConfig:
        return DetectionEvalConfig(scenes=self.scenes, seed_start=self.seed_start,
                                   width=self.width, height=self.height, sensor=self.sensor)


def pose_errors(estimate: np.ndarray, truth: np.ndarray) -> tuple[float, float]:
    """(m, deg): distance between the two object-frame origins, angle between their z axes."""
    tilt = np.degrees(np.arccos(np.clip(estimate[:3, 2] @ truth[:3, 2], -1.0, 1.0)))
    return float(np.linalg.norm(estimate[:3, 3] - truth[:3, 3])), float(tilt)


def evaluate_scene(seed: int, config: PoseEvalConfig) -> dict:
    """One scene: detection with the models, every method's estimates, matched to truth."""
    detection_config = config.detection_config()
    try:
        frame, band = eval_frame(seed, detection_config)
    except SceneError as exc:
        return {"seed": seed, "skipped": str(exc), "objects": [], "detection": {}}
    models = glass_pose_models(MODEL_SETS[config.objects])
    truth = frame.ground_truth
    glass = glass_in_view(frame, detection_config)
    start = time.perf_counter()
    if config.detector:
        with in_scene(f"scene {seed}"):
            detection = checked_detection(detector_named(config.detector, config.sensor)(
                frame.rgb, frame.depth, frame.K), frame.depth.shape, config.detector)
    else:
        detection = detect(frame.rgb, frame.depth, frame.K, models=models,
                           config=DetectionConfig.for_sensor(config.sensor))
    detect_seconds = time.perf_counter() - start
    masks = [c.mask for c in detection.candidates]
    matched = match_to_glass(masks, truth.object_ids, glass, detection_config.iou_threshold)
    camera_from_world = invert_pose(frame.world_from_camera)
    record = {"seed": seed, "distance_range": list(band),
              "detection": {"candidates": len(masks), "correct": len(matched),
                            "glass_in_view": len(glass), "seconds": detect_seconds},
              "objects": []}
    by_candidate = dict(matched)
    results: dict[str, dict[int, object]] = {}
    for method in config.methods:
        start = time.perf_counter()
        if is_plugin(method):  # its own detection: its estimates matched by their masks
            with in_scene(f"scene {seed}"):
                estimates = checked_estimates(
                    load_method(method)(frame.rgb, frame.depth, frame.K, models),
                    frame.depth.shape, models, method)
            record["detection"][f"{method}_seconds"] = time.perf_counter() - start
            own = match_to_glass([e.mask for e in estimates], truth.object_ids, glass,
                                 detection_config.iou_threshold)
            results[method] = {g: estimates[e] for e, g in own.items()}
            continue
        estimates = estimate_poses(frame.rgb, frame.depth, frame.K, models, method=method,
                                   detection=detection)
        record["detection"][f"{method}_seconds"] = time.perf_counter() - start
        by_mask = {id(e.mask): e for e in estimates}
        results[method] = {}
        for c, candidate in enumerate(detection.candidates):
            estimate = by_mask.get(id(candidate.mask))
            if c in by_candidate and estimate is not None:
                results[method][by_candidate[c]] = estimate
    for g in glass:
        obj = truth.objects[g]
        true_pose = camera_from_world @ obj.pose
        distance = float(np.hypot(*obj.pose[:2, 3]))  # from the robot's base centre
        entry = {"object": obj.kind, "distance": round(distance, 4),
                 "detected": g in by_candidate.values(), "methods": {}}
        for method in config.methods:
            estimate = results[method].get(g)
            if estimate is None:
                continue
            error, tilt = pose_errors(estimate.camera_from_object, true_pose)
            entry["methods"][method] = {
                "model": estimate.model, "identity_right": estimate.model == obj.kind,
                "position_error": round(error, 5), "tilt_deg": round(tilt, 3),
                "score": round(estimate.score, 4),
                "alternatives": [[name, round(score, 4)] for name, score in estimate.alternatives]}
        record["objects"].append(entry)
    return record


def is_whole(record: dict, config: PoseEvalConfig) -> bool:
    """Whether a logged record holds this run's methods and its objects' outcomes (or a skip)."""
    if "skipped" in record:
        return True
    detection = record["detection"]
    return (all(f"{m}_seconds" in detection for m in config.methods)
            and {"candidates", "correct", "seconds"} <= set(detection)
            and all({"object", "distance", "detected", "methods"} <= set(e)
                    for e in record["objects"]))


def _method_summary(entries: list[dict], method: str) -> dict:
    detected = [e for e in entries if method in e["methods"]]  # (a plug-in detects itself)
    found = [e["methods"][method] for e in detected]
    errors = np.array([f["position_error"] for f in found])
    tilts = np.array([f["tilt_deg"] for f in found])
    right = sum(f["identity_right"] for f in found)
    return {"glass_in_view": len(entries), "detected": len(detected),
            "identity_right": right,
            "identity_rate": right / len(found) if found else float("nan"),
            "recognised_recall": right / len(entries) if entries else float("nan"),
            "position_error_median_m": float(np.median(errors)) if found else float("nan"),
            "position_error_p90_m": float(np.percentile(errors, 90)) if found else float("nan"),
            "within_2cm": float(np.mean(errors < LYSENKOV_CM)) if found else float("nan"),
            "tilt_median_deg": float(np.median(tilts)) if found else float("nan")}


def summarise(records: Sequence[dict], config: PoseEvalConfig) -> dict:
    skipped = [r["seed"] for r in records if "skipped" in r]
    records = [r for r in records if "skipped" not in r]
    entries = [e for r in records for e in r["objects"]]
    in_range = [e for e in entries if TARGET_RANGE[0] <= e["distance"] < TARGET_RANGE[1]]
    methods = {}
    for method in config.methods:
        seconds = sum(r["detection"].get(f"{method}_seconds", 0.0) for r in records)
        estimated = sum(1 for e in entries if method in e["methods"])
        by_band = {}
        for low, high in DISTANCE_BANDS:
            band = [e for e in entries if low <= e["distance"] < high]
            by_band[f"{low:.2f}-{high:.2f} m"] = _method_summary(band, method)
        by_object = {kind: _method_summary([e for e in entries if e["object"] == kind], method)
                     for kind in sorted({e["object"] for e in entries})}
        methods[method] = {**_method_summary(entries, method),
                           "target_range": _method_summary(in_range, method),
                           "by_band": by_band, "by_object": by_object,
                           "ms_per_object": 1e3 * seconds / max(estimated, 1)}
    candidates = sum(r["detection"]["candidates"] for r in records)
    correct = sum(r["detection"]["correct"] for r in records)
    detected = sum(e["detected"] for e in entries)
    return {"experiment": "thesis ch. 4: recognition and pose of the glass objects",
            "models": config.objects,
            "detection": {"recall": detected / len(entries) if entries else float("nan"),
                          "precision": correct / candidates if candidates else float("nan"),
                          "candidates": candidates, "glass_in_view": len(entries),
                          "ms_per_frame": 1e3 * sum(r["detection"]["seconds"] for r in records)
                          / max(len(records), 1)},
            "methods": methods, "scenes": len(records),
            "seeds": sorted(r["seed"] for r in records), "skipped_seeds": skipped,
            "config": asdict(config)}


def markdown_table(summary: dict) -> str:
    """One row per estimator: the targets' figures over 0.45–1.0 m, and all distances."""
    lines = [f"Glass objects in {summary['scenes']} scenes (seeds {summary['seeds'][0]}–"
             f"{summary['seeds'][-1]}), recognition among {summary['models']} models; "
             f"detection with the models: recall {summary['detection']['recall']:.1%}, "
             f"precision {summary['detection']['precision']:.1%}.", "",
             "| estimator | objects detected (0.45–1.0 m) | identity right | position error, "
             "median | within 2 cm | tilt, median | all distances: identity / median / within "
             "2 cm | ms per object |",
             "| --- | ---: | ---: | ---: | ---: | ---: | --- | ---: |"]
    for method, result in summary["methods"].items():
        near = result["target_range"]
        lines.append(
            f"| {method} | {near['detected']} | {near['identity_rate']:.1%} | "
            f"{100 * near['position_error_median_m']:.2f} cm | {near['within_2cm']:.1%} | "
            f"{near['tilt_median_deg']:.2f}° | {result['identity_rate']:.1%} / "
            f"{100 * result['position_error_median_m']:.2f} cm / {result['within_2cm']:.1%} | "
            f"{result['ms_per_object']:.0f} |")
    lines += ["", "| estimator | band | detected | identity right | median error | within 2 cm |",
              "| --- | --- | ---: | ---: | ---: | ---: |"]
    for method, result in summary["methods"].items():
        for band, row in result["by_band"].items():
            lines.append(f"| {method} | {band} | {row['detected']} / {row['glass_in_view']} | "
                         f"{row['identity_rate']:.1%} | {100 * row['position_error_median_m']:.2f}"
                         f" cm | {row['within_2cm']:.1%} |")
    return "\n".join(lines) + "\n"


def error_cdf_plot(records: Sequence[dict], methods: Sequence[str], path: Path) -> None:
    """Cumulative distribution of the position error of every detected object, per method."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    figure, axis = plt.subplots(figsize=(6, 3.6), dpi=120)
    for method in methods:
        errors = np.sort([100 * e["methods"][method]["position_error"] for r in records
                          for e in r.get("objects", []) if method in e["methods"]])
        if len(errors):
            axis.step(errors, np.arange(1, len(errors) + 1) / len(errors), where="post",
                      label=f"{method} ({len(errors)} objects)")
    axis.axvline(100 * LYSENKOV_CM, color="grey", linestyle="--", linewidth=1,
                 label="Lysenkov's 2 cm")
    axis.set_xscale("log")
    axis.set_xlabel("position error of the object's origin (cm)")
    axis.set_ylabel("share of detected objects")
    axis.set_ylim(0, 1)
    axis.grid(True, which="both", alpha=0.3)
    axis.legend(loc="lower right", fontsize=8)
    figure.tight_layout()
    figure.savefig(path)
    plt.close(figure)


def run_pose_eval(config: PoseEvalConfig, out: Path,
                  progress: Callable[[int], object] | None = None,
                  workers: Workers = Workers(), restart: bool = False) -> dict:
    """Runs (or resumes) the experiment; writes `out` (JSON), a markdown table and the error
    CDF (`.cdf.png`) beside it."""
    summary, records = run_experiment(config, out, evaluate_scene, is_whole, summarise,
                                      markdown_table, progress, workers, restart)
    error_cdf_plot(records, config.methods, Path(out).with_suffix(".cdf.png"))
    return summary
