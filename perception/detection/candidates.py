"""Transparent-object candidates: the regions where the Kinect gave no depth (thesis §3.1.1).

Glass returns no structured-light reading, so every hole in the depth image is a candidate:
invalid depth -> morphological opening/closing -> connected components -> drop small ones.

ADDED (off by default; on in the ray-traced sensor's thresholds): where the sensor sees
nothing at all — the band at the image's side that registration leaves, and regions far
larger than any object (a far floor it cannot read) — is no candidate, and a glass's hole
joined to such a region is cut from it where it is narrow (`blind_regions`).
"""

from __future__ import annotations

from dataclasses import dataclass

import cv2
import numpy as np

from perception.detection.config import DetectionConfig

_KERNEL = np.ones((3, 3), np.uint8)


@dataclass(frozen=True)
class DepthHole:
    """One connected region of missing depth: full-frame mask and its box (x, y, w, h)."""

    mask: np.ndarray
    bbox: tuple[int, int, int, int]

    @property
    def area(self) -> int:
        return int(np.count_nonzero(self.mask))


def invalid_depth_mask(depth: np.ndarray) -> np.ndarray:
    """Pixels without a reading: NaN, inf or <= 0 (the 0 = invalid convention)."""
    with np.errstate(invalid="ignore"):
        return ~(np.isfinite(depth) & (depth > 0))


def clean_mask(invalid: np.ndarray, config: DetectionConfig) -> np.ndarray:
    """Opening removes dropout speckle; closing joins a hole broken by stray readings."""
    mask = invalid.astype(np.uint8)
    if config.opening_iterations:
        mask = cv2.morphologyEx(mask, cv2.MORPH_OPEN, _KERNEL,
                                iterations=config.opening_iterations)
    if config.closing_iterations:
        mask = cv2.morphologyEx(mask, cv2.MORPH_CLOSE, _KERNEL,
                                iterations=config.closing_iterations,
                                borderType=cv2.BORDER_CONSTANT, borderValue=0)
    return mask.astype(bool)


def _filled(component: np.ndarray) -> np.ndarray:
    """The component with its interior islands (stray valid readings) filled in."""
    contours, _ = cv2.findContours(component.astype(np.uint8), cv2.RETR_EXTERNAL,
                                   cv2.CHAIN_APPROX_NONE)
    out = np.zeros(component.shape, np.uint8)
    cv2.drawContours(out, contours, -1, 1, thickness=cv2.FILLED)
    return out.astype(bool) | component


def side_bands(invalid: np.ndarray, min_share: float) -> np.ndarray:
    """The columns, from the left and the right border inwards, where at least `min_share`
    of the rows have no reading: the band that registration leaves at the image's side."""
    share = invalid.mean(axis=0)
    band = np.zeros(invalid.shape, bool)
    for columns in (range(invalid.shape[1]), range(invalid.shape[1] - 1, -1, -1)):
        for column in columns:
            if share[column] < min_share:
                break
            band[:, column] = True
    return band


def blind_regions(mask: np.ndarray, config: DetectionConfig) -> np.ndarray:
    """Where the sensor sees nothing: the side bands, and the broad cores of holes far
    larger than any object (`blind_min_share` of the image), so that a narrower hole
    joined to one (a glass standing before a far region without depth) stands apart."""
    blind = (side_bands(mask, config.blind_band_share) if config.blind_band_share
             else np.zeros(mask.shape, bool))
    if not config.blind_min_share:
        return blind
    count, labels, stats, _ = cv2.connectedComponentsWithStats(
        (mask & ~blind).astype(np.uint8), 8)
    big = np.flatnonzero(stats[1:, cv2.CC_STAT_AREA] >= config.blind_min_share * mask.size) + 1
    if len(big):
        side = 2 * int(config.blind_core_fraction * mask.shape[1] / 2) + 1
        kernel = cv2.getStructuringElement(cv2.MORPH_ELLIPSE, (side, side))
        core = cv2.morphologyEx(np.isin(labels, big).astype(np.uint8), cv2.MORPH_OPEN, kernel)
        blind |= cv2.dilate(core, _KERNEL, iterations=2).astype(bool)
    return blind


def depth_holes(depth: np.ndarray, config: DetectionConfig, min_area: int,
                min_contour_points: int = 0, exclude_blind: bool = False) -> list[DepthHole]:
    """Connected regions of missing depth of at least `min_area` px (and contour points);
    with `exclude_blind`, outside the regions where the sensor sees nothing."""
    invalid = invalid_depth_mask(depth)
    if not invalid.any() or invalid.all():
        return []
    mask = clean_mask(invalid, config)
    if exclude_blind and (config.blind_band_share or config.blind_min_share):
        mask &= ~blind_regions(mask, config)
    count, labels, stats, _ = cv2.connectedComponentsWithStats(mask.astype(np.uint8), 8)
    holes: list[DepthHole] = []
    for label in range(1, count):
        x, y, w, h, area = (int(v) for v in stats[label])
        if area < min_area:
            continue
        roi = labels[y:y + h, x:x + w] == label
        if min_contour_points:
            contours, _ = cv2.findContours(roi.astype(np.uint8), cv2.RETR_EXTERNAL,
                                           cv2.CHAIN_APPROX_NONE)
            if max(len(c) for c in contours) < min_contour_points:
                continue
        if config.fill_holes:
            roi = _filled(roi)
        full = np.zeros(depth.shape, bool)
        full[y:y + h, x:x + w] = roi
        holes.append(DepthHole(mask=full, bbox=(x, y, w, h)))
    return holes
