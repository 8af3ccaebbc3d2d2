"""The learned glass detector (a `perception.Detector`): a U-Net finds glass, and where two
glass objects meet, from colour (or colour and the Kinect's depth); the contacts split
touching glass into instances, each a candidate. Given the known glass objects' models,
each instance is explained by them as the thesis method's silhouettes are: split where
several stand together, rejected where none fits."""

from __future__ import annotations

import time
from collections.abc import Sequence
from pathlib import Path

import cv2
import numpy as np
import torch

from perception.detection import Candidate, Detection, fit_table_plane, make_candidate
from perception.detection.config import DetectionConfig
from perception.detection.detector import split_by_fit
from perception.detection.model_fit import explain_silhouette
from perception.detection.table_plane import TablePlane
from perception.learned.frames import channels, downsampled
from perception.learned.instances import instance_labels
from perception.learned.weights import load_model
from perception.pose_model import PoseModel, checked_models


# (glass threshold, contact threshold, smallest object in px at 640×480) per shipped model,
# chosen on the learned methods' tuning seeds 16000–16119 (Table 6.1's scenes); the
# ray-traced ones' on the ray-traced sensor's tuning seeds 9000–9019
TUNED = {"segmenter_rgb": (0.7, 0.1, 240), "segmenter_rgbd": (0.8, 0.1, 400),
         "segmenter_rgb_raytraced": (0.7, 0.1, 400), "segmenter_rgbd_raytraced": (0.5, 0.1, 400)}


class LearnedSegmenter:
    """`weights`: a model file from `transgrasp train segmenter`, or a shipped model's name
    ("segmenter_rgb", "segmenter_rgbd"). A pixel is glass where its probability exceeds
    `threshold`, and where two glass objects meet where the contact probability exceeds
    `contact_threshold` (the contact head, trained on 1-px lines, rarely rises above 0.2);
    an instance needs `min_area` px of a 640×480 frame (scaled to the frame). Unset, they
    are the shipped model's `TUNED` values (the RGB model's for a file). The table plane is
    fitted to the depth where it reads (for pose estimation, and for `models`: with them
    an instance is split among the objects that explain it, or rejected where none fits
    `DetectionConfig.overlap_min_fit`, as the thesis method with models does)."""

    def __init__(self, weights: str | Path = "segmenter_rgb", threshold: float | None = None,
                 contact_threshold: float | None = None, min_area: int | None = None,
                 models: Sequence[PoseModel] = ()) -> None:
        tuned = TUNED.get(str(weights), TUNED["segmenter_rgb"])
        threshold = tuned[0] if threshold is None else threshold
        contact_threshold = tuned[1] if contact_threshold is None else contact_threshold
        for name, value in (("threshold", threshold), ("contact_threshold", contact_threshold)):
            if not 0 < value < 1:
                raise ValueError(f"{name} must be in (0, 1), got {value}")
        self.model, self.inputs, self.meta = load_model(weights, "segmenter")
        self.threshold, self.contact_threshold = threshold, contact_threshold
        self.min_area = tuned[2] if min_area is None else min_area
        self.table_config = DetectionConfig()
        self.models = checked_models(models)

    def probabilities(self, rgb: np.ndarray, depth: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Glass and glass-contact probabilities at the network's 320×240."""
        small_rgb, small_depth = downsampled(rgb, depth)
        x = torch.from_numpy(channels(small_rgb, small_depth, self.inputs))[None]
        with torch.inference_mode():
            glass, contact = torch.sigmoid(self.model(x))[0].numpy()
        return glass, contact

    def __call__(self, rgb: np.ndarray, depth: np.ndarray, K: np.ndarray) -> Detection:
        clock = time.perf_counter()
        glass, contact = self.probabilities(rgb, depth)
        timings = {"network": time.perf_counter() - clock}
        clock = time.perf_counter()
        height, width = depth.shape
        scale = (width * height) / (glass.shape[0] * glass.shape[1])
        labels = instance_labels(glass > self.threshold, contact > self.contact_threshold,
                                 max(1, round(self.min_area * 640 * 480 / (width * height)
                                              / scale)))
        full = cv2.resize(labels.astype(np.int16), (width, height),
                          interpolation=cv2.INTER_NEAREST)
        candidates = []
        for label in range(1, int(labels.max()) + 1):
            inside = labels == label
            candidates.append(make_candidate(full == label, {
                "glass_probability": float(glass[inside].mean())}))
        timings["instances"] = time.perf_counter() - clock
        clock = time.perf_counter()
        table = fit_table_plane(np.where(depth > 0, depth, np.nan).astype(np.float32),
                                np.asarray(K, np.float64), self.table_config)
        timings["table"] = time.perf_counter() - clock
        rejected: list[tuple[Candidate, str]] = []
        if self.models and table is not None:
            clock = time.perf_counter()
            candidates, rejected = self._explained(candidates, table, np.asarray(K, np.float64))
            timings["models"] = time.perf_counter() - clock
        return Detection(candidates=tuple(candidates), rejected=tuple(rejected),
                         timings=timings, table=table)

    def _explained(self, candidates: list[Candidate], table: TablePlane, K: np.ndarray
                   ) -> tuple[list[Candidate], list[tuple[Candidate, str]]]:
        """Each instance explained by `models`: split where several fit together, rejected
        where none fits `overlap_min_fit`, kept whole (with its placement) otherwise."""
        config = self.table_config
        explained: list[Candidate] = []
        rejected: list[tuple[Candidate, str]] = []
        for candidate in candidates:
            fit = explain_silhouette(candidate.mask, candidate.bbox, table, K, self.models, config)
            pieces, why = split_by_fit(candidate, fit, config.overlap_min_fit)
            explained += pieces
            rejected += [why] if why else []
        return explained, rejected
