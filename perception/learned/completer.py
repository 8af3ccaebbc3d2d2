"""The learned depth completer (a `perception.DepthCompleter`, of ClearGrasp's and DFNet's
kind): a U-Net given colour and the Kinect's depth, inpainted, predicts where glass is and
a correction to that depth; the glass and the holes take the corrected depth, every other
pixel keeps its reading."""

from __future__ import annotations

from pathlib import Path

import cv2
import numpy as np
import torch

from perception.learned.frames import DEPTH_CENTRE, channels, downsampled
from perception.learned.weights import load_model


class LearnedCompleter:
    """`weights`: a model file from `transgrasp train completer`, or "completer" (shipped)."""

    def __init__(self, weights: str | Path = "completer") -> None:
        self.model, self.inputs, self.meta = load_model(weights, "completer")

    def predict(self, rgb: np.ndarray, depth: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """The completed depth (m) and the glass probability at the network's 320×240."""
        small_rgb, small_depth = downsampled(rgb, depth)
        x = channels(small_rgb, small_depth, self.inputs)
        with torch.inference_mode():
            correction, glass = self.model(torch.from_numpy(x)[None])[0].numpy()
        completed = x[3] + DEPTH_CENTRE + correction
        return np.maximum(completed, 0.0), 1.0 / (1.0 + np.exp(-glass))

    def __call__(self, rgb: np.ndarray, depth: np.ndarray, K: np.ndarray) -> np.ndarray:
        depth = np.asarray(depth, np.float32)
        completed, glass = self.predict(rgb, depth)
        height, width = depth.shape
        completed = cv2.resize(completed, (width, height), interpolation=cv2.INTER_LINEAR)
        glass = cv2.resize(glass, (width, height), interpolation=cv2.INTER_LINEAR) > 0.5
        holes = ~np.isfinite(depth) | (depth <= 0)
        return np.where(holes | glass, completed, depth).astype(np.float32)
