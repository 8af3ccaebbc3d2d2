"""Depth from the IR image the way a Kinect v1 makes it: each window of the IR image
correlated with the pattern's reference image along the (horizontal) epipolar line, the
disparity refined below a pixel and quantised to 1/8 px.

The score is zero-mean normalised cross-correlation (ZNCC) over `window`² pixels. A pixel
gets no reading where its best score is weak (< `min_score`), where a second peak (three or
more disparities away) comes within `uniqueness` of it, or where the window holds no
pattern (too dark). Disparity is relative to the reference wall at Z₀:
d = f·b·(1/Z − 1/Z₀).
"""

from __future__ import annotations

import cv2
import numpy as np

DISPARITY_STEP = 1.0 / 8.0  # px, the Kinect v1's sub-pixel step
MIN_CONTRAST = 4.0  # grey levels: a window whose σ is below this holds no dots


def disparity_range(fx: float, baseline: float, reference: float, near: float, far: float
                    ) -> tuple[int, int]:
    """(lowest, highest) whole disparity for depths near…far."""
    low = int(np.floor(fx * baseline * (1 / far - 1 / reference))) - 1
    high = int(np.ceil(fx * baseline * (1 / near - 1 / reference))) + 1
    return low, high


def _window_stats(image: np.ndarray, window: int) -> tuple[np.ndarray, np.ndarray]:
    mean = cv2.boxFilter(image, -1, (window, window), borderType=cv2.BORDER_CONSTANT)
    square = cv2.boxFilter(image * image, -1, (window, window), borderType=cv2.BORDER_CONSTANT)
    return mean, np.sqrt(np.maximum(square - mean * mean, 0.0))


def correlation_volume(ir: np.ndarray, reference: np.ndarray, low: int, high: int,
                       window: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(D, H, W) ZNCC of each IR window with the reference window `d` px to its left, for
    d = low…high (−1 where the reference window is off the image or blank), the IR
    windows' contrast (H, W), and each pixel's best slot (H, W: the first highest score,
    found on the way, which is what `argmax` of the volume gives where the contrast is
    above `MIN_CONTRAST`)."""
    ir = ir.astype(np.float32)
    reference = reference.astype(np.float32)
    height, width = ir.shape
    ir_mean, ir_sigma = _window_stats(ir, window)
    ref_mean, ref_sigma = _window_stats(reference, window)
    volume = np.full((high - low + 1, height, width), -1.0, np.float32)
    best = np.zeros((height, width), np.intp)
    best_score = np.full((height, width), -np.inf, np.float32)
    shifted, mean, sigma = (np.zeros_like(reference) for _ in range(3))
    numerator, denominator = np.empty_like(reference), np.empty_like(reference)
    higher = np.empty((height, width), bool)
    for slot, d in enumerate(range(low, high + 1)):
        # the IR pixel u against the reference pixel u − d
        first, last = max(0, d), min(width, width + d)
        if last > first:
            for buffer, source in ((shifted, reference), (mean, ref_mean), (sigma, ref_sigma)):
                buffer[:, :first] = 0.0
                buffer[:, last:] = 0.0
                buffer[:, first:last] = source[:, first - d:last - d]
            product = cv2.boxFilter(ir * shifted, -1, (window, window),
                                    borderType=cv2.BORDER_CONSTANT)
            np.multiply(ir_mean, mean, out=numerator)
            np.subtract(product, numerator, out=numerator)
            np.multiply(ir_sigma, sigma, out=denominator)
            with np.errstate(divide="ignore", invalid="ignore"):
                np.divide(numerator, denominator, out=numerator)
            np.copyto(volume[slot], numerator, where=sigma > MIN_CONTRAST)
        np.greater(volume[slot], best_score, out=higher)
        best[higher] = slot
        np.copyto(best_score, volume[slot], where=higher)
    return volume, ir_sigma, best


def _subpixel_peak(before: np.ndarray, score: np.ndarray, after: np.ndarray
                   ) -> tuple[np.ndarray, np.ndarray]:
    """The peak's offset (px, within ±½) from the best whole disparity and its height: a
    Gaussian through the three scores (a parabola through their logarithms), which leans
    less towards whole pixels than a parabola through the scores."""
    floor = np.float32(1e-3)
    logs = [np.log(np.maximum(s, floor)) for s in (before, score, after)]
    curvature = logs[0] - 2 * logs[1] + logs[2]
    with np.errstate(divide="ignore", invalid="ignore"):
        offset = np.where(curvature < 0, 0.5 * (logs[0] - logs[2]) / curvature, 0.0)
    offset = np.clip(offset, -0.5, 0.5)
    # the peak's height between the samples (a half-pixel off the peak scores much lower)
    peak = np.exp(logs[1] - 0.25 * (logs[0] - logs[2]) * offset)
    return offset, peak


def depth_from_ir(ir: np.ndarray, reference: np.ndarray, fx: float, baseline: float,
                  reference_distance: float, near: float, far: float, window: int,
                  min_score: float, uniqueness: float) -> np.ndarray:
    """(H, W) float32 depth in m along the IR camera's axis, NaN where no match."""
    low, high = disparity_range(fx, baseline, reference_distance, near, far)
    volume, contrast, best = correlation_volume(ir, reference, low, high, window)
    rows, cols = np.indices(best.shape)
    score = volume[best, rows, cols]
    # the second peak: the best score three or more disparities away from the best (the
    # peak itself is about two disparities wide); the five around the best count as −1
    second = np.full(best.shape, -1.0, np.float32)
    for slot in range(len(volume)):
        far_off = np.abs(best - slot) > 2
        np.maximum(second, volume[slot], out=second, where=far_off)
    # a parabola through the best score and its neighbours: the sub-pixel disparity
    before = volume[np.clip(best - 1, 0, len(volume) - 1), rows, cols]
    after = volume[np.clip(best + 1, 0, len(volume) - 1), rows, cols]
    offset, peak = _subpixel_peak(before, score, after)
    disparity = low + best + offset
    disparity = np.round(disparity / DISPARITY_STEP) * DISPARITY_STEP
    valid = ((peak >= min_score) & (second < uniqueness * peak) & (contrast > MIN_CONTRAST)
             & (best > 0) & (best < len(volume) - 1))
    with np.errstate(divide="ignore"):
        depth = fx * baseline / (disparity + fx * baseline / reference_distance)
    depth = np.where(valid & (depth >= near) & (depth <= far), depth, np.nan)
    return depth.astype(np.float32)
