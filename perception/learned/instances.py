"""Glass instances from a segmenter's two maps: where glass is, and where two glass objects
meet in the image (one in front of the other, or side by side). The contacts split glass
that touches; each glass pixel then joins the nearest piece. Contacts, not whole outlines:
a goblet's stem or a far test tube is all outline, and would be cut apart. Numpy, OpenCV
and scipy only."""

from __future__ import annotations

import cv2
import numpy as np
from scipy import ndimage


def instance_labels(glass: np.ndarray, contact: np.ndarray, min_area: int) -> np.ndarray:
    """int32 labels (0 = no glass, 1…n) from bool maps `glass` and `contact`: the pieces of
    glass off the contacts, each grown over the glass pixels nearest it; pieces smaller than
    `min_area` px, grown, are dropped."""
    glass = np.asarray(glass, bool)
    cores = glass & ~np.asarray(contact, bool)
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


def contacts_of(labels: np.ndarray, width: int = 1) -> np.ndarray:
    """bool: the pixels of each labelled object within `width` px of another labelled object
    (training targets for the contact map)."""
    labels = np.asarray(labels)
    size = 2 * width + 1
    highest = ndimage.maximum_filter(labels, size=size, mode="nearest")
    lowest = ndimage.minimum_filter(np.where(labels > 0, labels, np.iinfo(labels.dtype).max),
                                    size=size, mode="nearest")
    return (labels > 0) & ((highest != labels) | (lowest != labels))
