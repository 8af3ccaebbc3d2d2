"""Thesis §6.2.1 / Table 6.1: recall and precision of transparent-candidate detection.

Seeded scenes hold the thesis's five glass objects and opaque objects that also leave
holes in Kinect depth — dark matte ones (no highlights) and shiny metal ones (with
highlights) — at a spread of distances and lightings. Every method runs on the same
frames. A candidate is correct when its mask overlaps one glass object with IoU ≥ 0.5
(one candidate per object); recall = glass objects retrieved / glass objects in view,
precision = correct candidates / all candidates, as the thesis defines them.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Sequence
from dataclasses import asdict, dataclass
from typing import NamedTuple
from pathlib import Path

import mujoco
import numpy as np

from perception import PoseModel
from perception.detection import Detection, DetectionConfig, detect
from perception.methods import checked_detection
from transgrasp_env.errors import SceneError
from transgrasp.experiments.placement import placement_range
from transgrasp.experiments.results_log import run_experiment
from transgrasp.experiments.run_config import RunConfig
from transgrasp.experiments.workers import Workers
from transgrasp.plugins import in_scene, is_plugin, load_method
from transgrasp_env.objects import THESIS_OBJECTS, glass_pose_models, list_objects
from transgrasp_env.scene import build_scene
from transgrasp_env.sensors import KinectFrame, KinectSensor

PLACEMENT_RANGES = ((0.45, 0.7), (0.6, 0.9), (0.8, 1.2))  # m from the robot, by seed
THESIS_TABLE_6_1 = {"lysenkov": {"recall": 0.8611, "precision": 0.3824},
                    "thesis": {"recall": 0.8611, "precision": 0.9393}}


class EvalMethod(NamedTuple):
    """What one evaluated method runs: detect()'s method, whether it is given the glass
    objects' models, and its settings (None: those tuned for the frames' sensor,
    `DetectionConfig.for_sensor`)."""

    label: str
    detector: str
    with_models: bool
    config: DetectionConfig | None


EVAL_METHODS = {
    "thesis_as_written": EvalMethod("thesis recipe as written (its 0.6 threshold, its GrabCut "
                                    "seed, none of our tests)", "thesis", False,
                                    DetectionConfig.as_written()),
    "thesis": EvalMethod("thesis method (ours, model-free)", "thesis", False, None),
    "thesis_models": EvalMethod("thesis method + known glass objects (ours)", "thesis", True,
                                None),
    "lysenkov": EvalMethod("Lysenkov et al. (baseline)", "lysenkov", False, DetectionConfig()),
}

LEARNED_DETECTORS = {  # trained here (`transgrasp train`), shipped with the package
    "learned_rgb": ("learned, RGB (U-Net, ours)", "perception.learned.shipped:segmenter_rgb"),
    "learned_rgbd": ("learned, RGB-D (U-Net, ours)", "perception.learned.shipped:segmenter_rgbd"),
    "learned_rgb_models": ("learned, RGB + known glass objects (ours)",
                           "transgrasp.experiments.detection_eval:segmenter_rgb_with_models"),
    "learned_rgbd_models": ("learned, RGB-D + known glass objects (ours)",
                            "transgrasp.experiments.detection_eval:segmenter_rgbd_with_models"),
    "lda": ("thesis LDA method (dense SIFT, LDA; RGB)", "perception.learned.shipped:lda"),
}


# the shipped model a learned method uses on another sensor's frames than the fast one's
_SHIPPED, _HERE = "perception.learned.shipped:", "transgrasp.experiments.detection_eval:"
FOR_SENSOR = {("learned_rgb", "raytraced"): _SHIPPED + "segmenter_rgb_raytraced",
              ("learned_rgbd", "raytraced"): _SHIPPED + "segmenter_rgbd_raytraced",
              ("learned_rgb_models", "raytraced"): _HERE + "segmenter_rgb_raytraced_with_models",
              ("learned_rgbd_models", "raytraced"): _HERE + "segmenter_rgbd_raytraced_with_models"}


def glass_models(names: Sequence[str] = THESIS_OBJECTS) -> tuple[PoseModel, ...]:
    """Models of the glass objects a scene may hold."""
    return glass_pose_models(names)


def segmenter_rgb_with_models():
    """The shipped RGB segmenter, its instances explained by the thesis's five glass models."""
    from perception.learned.segmenter import LearnedSegmenter

    return LearnedSegmenter("segmenter_rgb", models=glass_models())


def segmenter_rgbd_with_models():
    """The shipped RGB-D segmenter, its instances explained by the thesis's five glass models."""
    from perception.learned.segmenter import LearnedSegmenter

    return LearnedSegmenter("segmenter_rgbd", models=glass_models())


def segmenter_rgb_raytraced_with_models():
    """The RGB segmenter fine-tuned on ray-traced frames, with the five glass models."""
    from perception.learned.segmenter import LearnedSegmenter

    return LearnedSegmenter("segmenter_rgb_raytraced", models=glass_models())


def segmenter_rgbd_raytraced_with_models():
    """The RGB-D segmenter fine-tuned on ray-traced frames, with the five glass models."""
    from perception.learned.segmenter import LearnedSegmenter

    return LearnedSegmenter("segmenter_rgbd_raytraced", models=glass_models())


def method_label(method: str) -> str:
    """A method's name in tables and plots: a built-in's label, else its import path."""
    if method in LEARNED_DETECTORS:
        return LEARNED_DETECTORS[method][0]
    return EVAL_METHODS[method].label if method in EVAL_METHODS else method


def method_stem(method: str) -> str:
    """A method's part of a default file name: a built-in's name, a plug-in's file or
    module and factory (`hole_detector-make_detector`)."""
    if not is_plugin(method):
        return method
    where, _, name = method.rpartition(":")
    return f"{Path(where).stem if where.endswith('.py') else where.replace('.', '-')}-{name}"


def detector_named(method: str, sensor: str = "fast"):
    """The `perception.Detector` a learned method's name (its model for `sensor`'s frames
    where one was trained on them: `FOR_SENSOR`) or an import path gives."""
    if method in LEARNED_DETECTORS:
        return load_method(FOR_SENSOR.get((method, sensor), LEARNED_DETECTORS[method][1]))
    return load_method(method)


def run_method(method: str, rgb: np.ndarray, depth: np.ndarray, K: np.ndarray,
               models: Sequence[PoseModel] | None = None, sensor: str = "fast") -> Detection:
    """Detection by one of `EVAL_METHODS` (with the thesis's five glass models unless
    `models` are given, for the methods that use them; ours with the thresholds tuned for
    `sensor`), by one of `LEARNED_DETECTORS` (pip install 'transgrasp[learn]'), or by a
    `perception.Detector` named by its import path (`FILE.py:factory`, `module:factory`),
    its result checked."""
    if is_plugin(method) or method in LEARNED_DETECTORS:
        return checked_detection(detector_named(method, sensor)(rgb, depth, K), depth.shape,
                                 method)
    spec = EVAL_METHODS[method]
    chosen = (glass_models() if models is None else tuple(models)) if spec.with_models else ()
    config = spec.config or DetectionConfig.for_sensor(sensor)
    return detect(rgb, depth, K, method=spec.detector, config=config, models=chosen)


@dataclass(frozen=True)
class DetectionEvalConfig(RunConfig):
    """What the experiment runs on."""

    seed_start: int = 1000
    methods: tuple[str, ...] = tuple(EVAL_METHODS)
    iou_threshold: float = 0.5
    min_visible_px: int = 200  # at 640×480; glass objects smaller than this are not counted
    dark_distractors: int = 2
    shiny_distractors: int = 2

    def __post_init__(self) -> None:
        super().__post_init__()
        known = (*EVAL_METHODS, *LEARNED_DETECTORS)
        unknown = {m for m in self.methods if m not in known and not is_plugin(m)}
        if unknown or not self.methods:
            raise ValueError(f"methods must be among {known} or a detector's "
                             f"import path (FILE.py:factory, module:factory), got {self.methods}")
        if not 0 < self.iou_threshold <= 1:
            raise ValueError(f"iou_threshold must be in (0, 1], got {self.iou_threshold}")

    @property
    def default_stem(self) -> str:
        """The results' file name without its suffix, naming each setting the command line
        sets where it is not the default: a run resumes only its own log."""
        methods = ("" if self.methods == tuple(EVAL_METHODS)
                   else "_" + "_".join(map(method_stem, self.methods)))
        return f"detection{self.stem_suffix}{methods}"


@dataclass
class MethodCounts:
    """The counts behind one method's recall and precision."""

    candidates: int = 0
    correct: int = 0
    glass_in_view: int = 0
    glass_retrieved: int = 0
    on_opaque_objects: int = 0
    elsewhere: int = 0
    seconds: float = 0.0

    def add(self, other: dict) -> None:
        for key, value in other.items():
            setattr(self, key, getattr(self, key) + value)

    def summary(self, scenes: int) -> dict:
        recall = self.glass_retrieved / self.glass_in_view if self.glass_in_view else float("nan")
        precision = self.correct / self.candidates if self.candidates else float("nan")
        return {"recall": recall, "precision": precision, **asdict(self),
                "ms_per_frame": 1e3 * self.seconds / max(scenes, 1)}


def match_to_glass(masks: Sequence[np.ndarray], object_ids: np.ndarray,
                   glass_objects: Sequence[int], iou_threshold: float) -> dict[int, int]:
    """Candidate index -> glass object index, one to one: greedy on mask IoU (>= threshold)."""
    glass_masks = {g: object_ids == g for g in glass_objects}
    pairs = []
    for c, mask in enumerate(masks):
        for g, truth in glass_masks.items():
            union = np.count_nonzero(mask | truth)
            if union:
                iou = np.count_nonzero(mask & truth) / union
                if iou >= iou_threshold:
                    pairs.append((iou, c, g))
    matched: dict[int, int] = {}
    for _, c, g in sorted(pairs, reverse=True):
        if c not in matched and g not in matched.values():
            matched[c] = g
    return matched


def match_candidates(masks: Sequence[np.ndarray], object_ids: np.ndarray,
                     glass_objects: Sequence[int], opaque_objects: Sequence[int],
                     iou_threshold: float) -> dict:
    """Counts for one frame: candidates matched one to one to glass objects, and where the
    others lie (on an opaque object, or elsewhere)."""
    matched = match_to_glass(masks, object_ids, glass_objects, iou_threshold)
    on_opaque = 0
    for c, mask in enumerate(masks):
        if c in matched:
            continue
        owners = object_ids[mask]
        owners = owners[owners >= 0]
        if owners.size and np.isin(np.bincount(owners).argmax(), opaque_objects):
            on_opaque += 1
    return {"candidates": len(masks), "correct": len(matched),
            "glass_in_view": len(glass_objects), "glass_retrieved": len(matched),
            "on_opaque_objects": on_opaque,
            "elsewhere": len(masks) - len(matched) - on_opaque}


def _scene_for(seed: int, config: DetectionEvalConfig):
    rng = np.random.default_rng([seed, 61])  # distractor choice: its own stream of the seed
    dark = list(rng.choice(list_objects("absorber"), config.dark_distractors, replace=False))
    shiny = list(rng.choice(list_objects("specular"), config.shiny_distractors, replace=False))
    band = placement_range(seed, PLACEMENT_RANGES)
    return build_scene(seed, objects=THESIS_OBJECTS, distractors=dark + shiny,
                       distance_range=band), band


def eval_frame(seed: int, config: DetectionEvalConfig) -> tuple[KinectFrame, tuple]:
    """The Kinect frame of the experiment's scene `seed`, and its distance band (m)."""
    scene, band = _scene_for(seed, config)
    data = mujoco.MjData(scene.model)
    scene.reset(data)
    with KinectSensor(scene, config.width, config.height, model=config.sensor) as kinect:
        return kinect.capture(data, np.random.default_rng(seed)), band


def glass_in_view(frame: KinectFrame, config: DetectionEvalConfig) -> list[int]:
    """Indices of the glass objects that show at least `min_visible_px` pixels (at 640×480;
    scaled to the frame's size): the ones a method is scored on."""
    truth = frame.ground_truth
    pixels = np.bincount(truth.object_ids[truth.object_ids >= 0].ravel(),
                         minlength=len(truth.objects))
    min_px = config.min_visible_px * frame.width * frame.height / (640 * 480)
    return [i for i, o in enumerate(truth.objects)
            if o.optical_class == "glass" and pixels[i] >= min_px]


def evaluate_scene(seed: int, config: DetectionEvalConfig) -> dict:
    """One scene: its frame, every method's candidates, and the counts behind the metrics.

    A seed whose objects cannot all be placed is recorded as skipped, with the reason.
    """
    try:
        frame, band = eval_frame(seed, config)
    except SceneError as exc:
        return {"seed": seed, "skipped": str(exc), "methods": {m: {} for m in config.methods}}
    truth = frame.ground_truth
    glass = glass_in_view(frame, config)
    opaque = [i for i, o in enumerate(truth.objects) if o.optical_class != "glass"]
    record = {"seed": seed, "distance_range": list(band),
              "objects": [o.name for o in truth.objects],
              "hole_fraction": float(np.isnan(frame.depth).mean()), "methods": {}}
    for method in config.methods:
        start = time.perf_counter()
        with in_scene(f"scene {seed}"):
            detection = run_method(method, frame.rgb, frame.depth, frame.K,
                                   sensor=config.sensor)
        counts = match_candidates([c.mask for c in detection.candidates], truth.object_ids,
                                  glass, opaque, config.iou_threshold)
        counts["seconds"] = time.perf_counter() - start
        record["methods"][method] = counts
    return record


def is_whole(record: dict, config: DetectionEvalConfig) -> bool:
    """Whether a logged record holds every method's counts this run reports (or a skip)."""
    if "skipped" in record:
        return True
    counts = set(MethodCounts.__dataclass_fields__)
    return (len(record["distance_range"]) == 2
            and all(counts <= set(record["methods"][m]) for m in config.methods))


def summarise(records: Sequence[dict], config: DetectionEvalConfig) -> dict:
    """The experiment's result: per method recall, precision and their counts; the seeds."""
    totals = {m: MethodCounts() for m in config.methods}
    by_band: dict[str, dict[str, MethodCounts]] = {}
    skipped = [r["seed"] for r in records if "skipped" in r]
    records = [r for r in records if "skipped" not in r]
    for record in records:
        band = "{:.2f}-{:.2f} m".format(*record["distance_range"])
        for method in config.methods:
            totals[method].add(record["methods"][method])
            by_band.setdefault(band, {m: MethodCounts() for m in config.methods})[method].add(
                record["methods"][method])
    return {
        "experiment": "thesis §6.2.1, Table 6.1: transparent-candidate detection",
        "methods": {m: totals[m].summary(len(records)) for m in config.methods},
        "by_distance": {band: {m: c.summary(len(records)) for m, c in counts.items()}
                        for band, counts in sorted(by_band.items())},
        "thesis_table_6_1": THESIS_TABLE_6_1,
        "scenes": len(records),
        "seeds": sorted(r["seed"] for r in records),
        "skipped_seeds": skipped,
        "config": asdict(config),
    }


def markdown_table(summary: dict) -> str:
    """Table 6.1's shape, with the thesis's figures beside ours."""
    lines = ["| method | recall | precision | candidates | thesis recall | thesis precision |",
             "| --- | ---: | ---: | ---: | ---: | ---: |"]
    for method, result in summary["methods"].items():
        if method in EVAL_METHODS:
            paper = THESIS_TABLE_6_1[EVAL_METHODS[method].detector]
            thesis = f"{paper['recall']:.2%} | {paper['precision']:.2%}"
        else:
            thesis = "— | —"
        lines.append(f"| {method_label(method)} | {result['recall']:.2%} | "
                     f"{result['precision']:.2%} | {result['candidates']} | {thesis} |")
    return (f"Transparent-candidate detection on {summary['scenes']} seeded scenes "
            f"(seeds {summary['seeds'][0]}–{summary['seeds'][-1]}):\n\n" + "\n".join(lines) + "\n")


def detection_plot(summary: dict, path: Path) -> None:
    """Recall and precision of each method by distance band, beside the thesis's Table 6.1
    figures for its method and for the baseline (over all its distances: flat lines)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    bands = list(summary["by_distance"])
    figure, axes = plt.subplots(1, 2, figsize=(9, 4.2), dpi=120, sharey=True)
    for axis, measure in zip(axes, ("recall", "precision")):
        for method in summary["methods"]:
            values = [100 * summary["by_distance"][b][method][measure] for b in bands]
            axis.plot(range(len(bands)), values, "o-", label=method_label(method))
        for detector, style in (("thesis", "k--"), ("lysenkov", "k:")):
            axis.plot([0, len(bands) - 1], [100 * THESIS_TABLE_6_1[detector][measure]] * 2, style,
                      linewidth=1, label=f"Table 6.1, {detector}")
        axis.set_xticks(range(len(bands)), bands)
        axis.set_title(measure, fontsize=9)
        axis.set_ylim(0, 100)
        axis.grid(True, alpha=0.3)
    axes[0].set_ylabel("%")
    handles, labels = axes[0].get_legend_handles_labels()
    figure.legend(handles, labels, loc="lower center", ncol=2, fontsize=7)
    figure.tight_layout(rect=(0, 0.2, 1, 1))
    figure.savefig(path)
    plt.close(figure)


def run_detection_eval(config: DetectionEvalConfig, out: Path,
                       progress: Callable[[int], object] | None = None,
                       workers: Workers = Workers(), restart: bool = False) -> dict:
    """Runs (or resumes) the experiment on `workers`; writes `out` (JSON), `out` with .md and
    the plot by distance (`out` with .png) beside it."""
    summary, _ = run_experiment(config, out, evaluate_scene, is_whole, summarise,
                                markdown_table, progress, workers, restart)
    if summary["scenes"]:
        detection_plot(summary, Path(out).with_suffix(".png"))
    return summary
