"""The test silhouette as the estimator sees it: its crop, contour and distance maps at two
resolutions."""

from __future__ import annotations

from dataclasses import dataclass

import cv2
import numpy as np

from perception.pose.config import PoseConfig
from perception.pose.thesis.geometry import normalise_contour, outer_contour, resample_contour

@dataclass(frozen=True)
class Level:
    """Distance transforms for LM-ICP at one resolution, in a crop of the frame."""

    scale: float  # level pixels per frame pixel
    distances: np.ndarray  # (h, w, 2) float32: DT of the silhouette's contour, of the edges
    gradients: np.ndarray  # (h, w, 4) float32: their d/dx, d/dy (silhouette, then edges)
    outlier: float  # residual of a point off the crop: its diagonal


@dataclass(frozen=True)
class View:
    """The test silhouette: its crop, normalised contour and distance transforms."""

    origin: np.ndarray  # (x, y) of the crop's (0, 0) in the frame
    size: tuple[int, int]  # crop (h, w)
    centre: np.ndarray  # (2,) contour centroid, frame px
    radius: float  # contour RMS radius, px
    contour_dt: np.ndarray  # (h, w) float32 distance to the test contour, full resolution
    nearest: np.ndarray  # (h, w, 2) float (x, y) crop px of the nearest test contour pixel
    levels: tuple[Level, ...]  # half resolution, then full


def distance_maps(*features: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(h, w, F) float32 distances to the nonzero pixels of each feature image, and
    (h, w, 2F) their x and y derivatives (3 × 3 Sobel, normalised), feature by feature."""
    distances, gradients = [], []
    for feature in features:
        dt = cv2.distanceTransform(np.where(feature > 0, 0, 255).astype(np.uint8),
                                   cv2.DIST_L2, cv2.DIST_MASK_PRECISE)
        distances.append(dt)
        gradients += [cv2.Sobel(dt, cv2.CV_32F, 1, 0, ksize=3, scale=0.125),
                      cv2.Sobel(dt, cv2.CV_32F, 0, 1, ksize=3, scale=0.125)]
    return (np.ascontiguousarray(np.stack(distances, axis=-1), np.float32),
            np.ascontiguousarray(np.stack(gradients, axis=-1), np.float32))


def make_level(mask: np.ndarray, grey: np.ndarray, config: PoseConfig, scale: float) -> Level:
    if scale != 1.0:
        size = (mask.shape[1] // 2, mask.shape[0] // 2)
        mask = (cv2.resize(mask.astype(np.float32), size, interpolation=cv2.INTER_AREA)
                >= 0.5).astype(np.uint8)
        grey = cv2.resize(grey, size, interpolation=cv2.INTER_AREA)
    contours, _ = cv2.findContours(mask, cv2.RETR_LIST, cv2.CHAIN_APPROX_NONE)
    contour_image = np.zeros_like(mask)
    cv2.drawContours(contour_image, contours, -1, 1)
    edges = cv2.Canny(grey, config.canny_low, config.canny_high)
    dilation = max(1, int(round(config.edge_mask_dilation * scale)))
    edges[cv2.dilate(mask, None, iterations=dilation) == 0] = 0
    edges[contour_image > 0] = 255  # the glass contour is an edge too (Lysenkov)
    h, w = mask.shape
    return Level(scale, *distance_maps(contour_image, edges), float(np.hypot(h, w)))


def make_view(mask: np.ndarray, grey: np.ndarray, config: PoseConfig) -> View | None:
    rows, cols = np.nonzero(mask)
    if len(rows) < 3:
        return None
    r0, r1, c0, c1 = rows.min(), rows.max() + 1, cols.min(), cols.max() + 1
    margin = max(16, int(0.5 * max(r1 - r0, c1 - c0)))
    r0, c0 = max(0, r0 - margin), max(0, c0 - margin)
    r1, c1 = min(mask.shape[0], r1 + margin), min(mask.shape[1], c1 + margin)
    r1 -= (r1 - r0) % 2  # even sizes: the half level is exactly half
    c1 -= (c1 - c0) % 2
    crop = mask[r0:r1, c0:c1].astype(np.uint8)
    grey_crop = np.ascontiguousarray(grey[r0:r1, c0:c1])
    contour = outer_contour(crop)
    if contour is None:
        return None
    origin = np.array([c0, r0], float)
    _, centre, radius = normalise_contour(resample_contour(contour, config.contour_points))
    contour_image = np.full(crop.shape, 255, np.uint8)
    contour_image[contour[:, 1].astype(int), contour[:, 0].astype(int)] = 0
    _, labels = cv2.distanceTransformWithLabels(
        contour_image, cv2.DIST_L2, 5, labelType=cv2.DIST_LABEL_PIXEL)
    zr, zc = np.nonzero(contour_image == 0)
    coordinates = np.zeros((labels.max() + 1, 2))
    coordinates[labels[zr, zc]] = np.column_stack([zc, zr])
    precise_dt = cv2.distanceTransform(contour_image, cv2.DIST_L2, cv2.DIST_MASK_PRECISE)
    levels = (make_level(crop, grey_crop, config, 0.5), make_level(crop, grey_crop, config, 1.0))
    return View(origin, crop.shape, centre + origin, radius, precise_dt,
                 coordinates[labels], levels)


def sample_bilinear(image: np.ndarray, xy: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Bilinear samples of a float32 (h, w[, c <= 4]) image at (x, y) points (edge values
    outside), and which points lay inside."""
    h, w = image.shape[:2]
    inside = (xy[:, 0] >= 0) & (xy[:, 1] >= 0) & (xy[:, 0] <= w - 1) & (xy[:, 1] <= h - 1)
    where = xy.astype(np.float32).reshape(1, -1, 2)
    values = cv2.remap(image, where, None, cv2.INTER_LINEAR, borderMode=cv2.BORDER_REPLICATE)
    return values.reshape(len(xy), -1) if image.ndim == 3 else values.ravel(), inside
