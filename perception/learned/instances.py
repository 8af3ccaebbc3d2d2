"""Glass instances from a segmenter's two maps: where glass is, and where a glass object's
outline runs. The outline splits glass that touches in the image; each glass pixel then
joins the nearest piece. Numpy, OpenCV and scipy only."""

from __future__ import annotations

import cv2
import numpy as np
from scipy import ndimage


def instance_labels(glass: np.ndarray, outline: np.ndarray, min_area: int) -> np.ndarray:
    """int32 labels (0 = no glass, 1…n) from bool maps `glass` and `outline`: the pieces of
    glass off the outline, each grown over the glass pixels nearest it; pieces smaller than
    `min_area` px, grown, are dropped."""
    glass = np.asarray(glass, bool)
    cores = glass & ~np.asarray(outline, bool)
    count, labels = cv2.connectedComponents(cores.astype(np.uint8), connectivity=4)
    if count <= 1:
        return np.zeros(glass.shape, np.int32)
    _, (rows, cols) = ndimage.distance_transform_edt(labels == 0, return_indices=True)
    grown = np.where(glass, labels[rows, cols], 0).astype(np.int32)
    areas = np.bincount(grown.ravel(), minlength=count)
    keep = np.zeros(count, np.int32)
    kept = [k for k in range(1, count) if areas[k] >= min_area]
    keep[kept] = np.arange(1, len(kept) + 1)
    return keep[grown]


def outline_of(labels: np.ndarray, width: int = 1) -> np.ndarray:
    """bool: the pixels of each labelled object within `width` px of its edge (training
    targets for the outline map)."""
    labels = np.asarray(labels)
    kernel = np.ones((2 * width + 1, 2 * width + 1), np.uint8)
    outline = np.zeros(labels.shape, bool)
    for label in np.unique(labels[labels > 0]):
        inside = (labels == label).astype(np.uint8)
        outline |= (inside > 0) & (cv2.erode(inside, kernel, borderType=cv2.BORDER_CONSTANT,
                                             borderValue=0) == 0)
    return outline
