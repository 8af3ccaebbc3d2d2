"""The protocols anyone's method implements to run through the experiments, and the checks
that its results are well formed (a method that returns garbage stops a run, named).

A `Detector` finds transparent objects in one frame; a `PoseEstimator` recognises them and
gives each a pose; a `DepthCompleter` fills the depth the sensor could not read. The
project's own methods implement them; `transgrasp eval ... --method(s) FILE.py:factory` or
`package.module:factory` runs yours.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Protocol, runtime_checkable

import numpy as np

from perception.detection import Detection
from perception.pose import ObjectEstimate
from perception.pose_model import PoseModel


class MethodError(ValueError):
    """A method's result is malformed: the message names the method and what is wrong."""


@runtime_checkable
class Detector(Protocol):
    """rgb (H, W, 3) uint8, depth (H, W) float32 m (NaN = no reading), K (3, 3) → a
    `Detection` whose candidates carry full-frame bool masks."""

    def __call__(self, rgb: np.ndarray, depth: np.ndarray, K: np.ndarray) -> Detection: ...


@runtime_checkable
class PoseEstimator(Protocol):
    """rgb, depth, K and the glass models that may be in view → one `ObjectEstimate` per
    object found (model name, camera_from_object, score, mask)."""

    def __call__(self, rgb: np.ndarray, depth: np.ndarray, K: np.ndarray,
                 models: Sequence[PoseModel]) -> list[ObjectEstimate]: ...


@runtime_checkable
class DepthCompleter(Protocol):
    """rgb, depth (NaN = no reading), K → depth (H, W) float m with the holes filled (NaN
    where it gives no value)."""

    def __call__(self, rgb: np.ndarray, depth: np.ndarray, K: np.ndarray) -> np.ndarray: ...


def checked_detection(result: object, shape: tuple[int, int], name: str) -> Detection:
    """`result` if it is a Detection whose masks are (H, W) bool of the frame's `shape`."""
    if not isinstance(result, Detection):
        raise MethodError(f"detector {name} returned {type(result).__name__}, not a Detection")
    for index, candidate in enumerate(result.candidates):
        mask = np.asarray(candidate.mask)
        if mask.shape != tuple(shape) or mask.dtype != bool:
            raise MethodError(f"detector {name}: candidate {index}'s mask is {mask.dtype} "
                              f"{mask.shape}, the frame is bool {tuple(shape)}")
    return result


def checked_depth(result: object, shape: tuple[int, int], name: str) -> np.ndarray:
    """`result` as float32 metres if it is an (H, W) array of non-negative depths or NaN."""
    depth = np.asarray(result)
    if depth.shape != tuple(shape) or not np.issubdtype(depth.dtype, np.floating):
        raise MethodError(f"depth completer {name} returned {depth.dtype} {depth.shape}, "
                          f"expected float {tuple(shape)} metres")
    if np.isinf(depth).any() or (depth[np.isfinite(depth)] < 0).any():
        raise MethodError(f"depth completer {name} returned infinite or negative depths")
    return depth.astype(np.float32)


def checked_estimates(result: object, shape: tuple[int, int], models: Sequence[PoseModel],
                      name: str) -> list[ObjectEstimate]:
    """`result` as a list if every item is an ObjectEstimate of one of `models`, with a
    finite rigid 4×4 pose and a bool mask of the frame's `shape`."""
    if not isinstance(result, (list, tuple)):
        raise MethodError(f"pose estimator {name} returned {type(result).__name__}, not a list")
    known = {m.name for m in models}
    for index, estimate in enumerate(result):
        if not isinstance(estimate, ObjectEstimate):
            raise MethodError(f"pose estimator {name}: item {index} is "
                              f"{type(estimate).__name__}, not an ObjectEstimate")
        pose = np.asarray(estimate.camera_from_object, dtype=float)
        if pose.shape != (4, 4) or not np.isfinite(pose).all():
            raise MethodError(f"pose estimator {name}: estimate {index}'s pose is not a finite "
                              f"4x4 matrix")
        if estimate.model not in known:
            raise MethodError(f"pose estimator {name}: estimate {index} names model "
                              f"{estimate.model!r}, not one of {sorted(known)}")
        mask = np.asarray(estimate.mask)
        if mask.shape != tuple(shape) or mask.dtype != bool:
            raise MethodError(f"pose estimator {name}: estimate {index}'s mask is {mask.dtype} "
                              f"{mask.shape}, the frame is bool {tuple(shape)}")
    return list(result)
