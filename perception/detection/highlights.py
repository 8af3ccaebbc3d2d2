"""Highlight threshold from the perimeter-vs-threshold curve (thesis §3.1.1, after [2]).

For each grey threshold k the perimeter of (grey > k) is counted. Towards 255 only the few
specular highlights remain and the curve flattens into a line; a straight line is fitted
to perimeter(k) over k in [i, 254] for every i, and scanning down from 254 the threshold is
the first k at which the fit's residual jumps: below it, the curve stops being "highlights
only". Pixels brighter than the threshold are highlights.

Speed: the perimeter of (grey > k) counts pixels p with grey(p) > k that have a 4-neighbour
<= k, i.e. min4(p) <= k < grey(p), with min4 the grey erosion by a cross. So
perimeter(k) = #{min4 <= k} - #{grey <= k}: two histograms give the whole curve at once,
instead of 255 thresholdings and Canny runs.
"""

from __future__ import annotations

import cv2
import numpy as np

from perception.detection.config import DetectionConfig

_CROSS = cv2.getStructuringElement(cv2.MORPH_CROSS, (3, 3))
NO_HIGHLIGHT = 255  # a threshold that no uint8 pixel exceeds


def perimeter_curve(grey: np.ndarray) -> np.ndarray:
    """(256,) float: perimeter(k) = boundary pixels of (grey > k), for k = 0..255."""
    if grey.dtype != np.uint8 or grey.ndim != 2:
        raise TypeError(f"grey must be a 2-D uint8 image, got {grey.dtype} {grey.shape}")
    eroded = cv2.erode(grey, _CROSS, borderType=cv2.BORDER_REPLICATE)
    below_min = np.cumsum(np.bincount(eroded.ravel(), minlength=256))
    below_self = np.cumsum(np.bincount(grey.ravel(), minlength=256))
    return (below_min - below_self).astype(np.float64)


def line_fit_residuals(curve: np.ndarray, top: int = 254) -> np.ndarray:
    """residual[i] = sum of squared errors of the least-squares line through curve[i..top]."""
    k = np.arange(top + 1, dtype=np.float64)
    p = curve[:top + 1]

    def suffix(v: np.ndarray) -> np.ndarray:
        return np.cumsum(v[::-1])[::-1]

    n, sk, skk = suffix(np.ones_like(k)), suffix(k), suffix(k * k)
    sp, spp, skp = suffix(p), suffix(p * p), suffix(k * p)
    var_k = skk - sk * sk / n
    cov = skp - sk * sp / n
    var_p = spp - sp * sp / n
    with np.errstate(invalid="ignore", divide="ignore"):
        residual = var_p - np.where(var_k > 0, cov * cov / var_k, 0.0)
    return np.maximum(residual, 0.0)


def highlight_threshold(grey: np.ndarray, config: DetectionConfig) -> int:
    """The grey level above which pixels are highlights; 255 when there are none."""
    residual = line_fit_residuals(perimeter_curve(grey))
    for k in range(253, config.highlight_min_threshold - 1, -1):
        if residual[k] - residual[k + 1] > config.highlight_residual_jump:
            return k
    return NO_HIGHLIGHT


def highlight_mask(grey: np.ndarray, config: DetectionConfig) -> tuple[np.ndarray, int]:
    """Boolean highlight image and the threshold that made it."""
    threshold = highlight_threshold(grey, config)
    return grey > threshold, threshold
