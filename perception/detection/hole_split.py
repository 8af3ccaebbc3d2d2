"""Cutting the opaque neighbours off a glass hole (ADDED to the thesis method).

A glass object standing next to a dark or shiny one in the image shares one depth hole with
it: dark objects return no depth at all, metal none near the mirror angle. The thesis takes
the whole hole as one candidate, which then matches neither object. Two cues tell the parts
apart without any learning:

- colour: glass shows the table through it, so its pixels keep roughly the brightness of
  the table around the hole; a dark (or bright metal) surface does not. Pixels whose
  lightness, median-filtered, differs from the surrounding table's by more than
  `split_lightness` are cut off.
- depth: metal leaves readings on its own surface, above the table, beside its hole, while
  the few readings around and inside a glass hole lie on the table (see-through). Each hole
  pixel goes to the nearer kind of reading; those nearer a surface at least
  `split_surface_height` above the table plane are cut off.

What remains of a hole, opened and split into its connected parts of at least `min_area`,
replaces it. A hole with less than `split_min_fraction` cut off is kept whole.
"""

from __future__ import annotations

import cv2
import numpy as np

from perception.detection.candidates import DepthHole
from perception.detection.config import DetectionConfig

_KERNEL = np.ones((3, 3), np.uint8)
_RING_ITERATIONS = 8  # px of table around a hole that set its reference lightness
_MARGIN = 20  # px around a hole's box: the window every step works in


def split_holes(holes: list[DepthHole], rgb: np.ndarray, height: np.ndarray | None,
                config: DetectionConfig) -> list[DepthHole]:
    """Each hole with its opaque parts cut off (see the module docstring).

    `height` (H, W) is each valid reading's height above the table plane in metres (NaN
    where there is no reading); None when no plane was found, and then only colour is used.
    """
    if config.split_lightness <= 0 and config.split_surface_height <= 0:
        return holes
    out: list[DepthHole] = []
    image_h, image_w = rgb.shape[:2]
    for hole in holes:
        x, y, w, h = hole.bbox
        rows = slice(max(0, y - _MARGIN), min(image_h, y + h + _MARGIN))
        cols = slice(max(0, x - _MARGIN), min(image_w, x + w + _MARGIN))
        inside = hole.mask[rows, cols]
        window_height = None if height is None else height[rows, cols]
        opaque = opaque_pixels(rgb[rows, cols], inside, window_height, config)
        if np.count_nonzero(opaque) < config.split_min_fraction * np.count_nonzero(inside):
            out.append(hole)
            continue
        rest = cv2.morphologyEx((inside & ~opaque).astype(np.uint8), cv2.MORPH_OPEN, _KERNEL,
                                iterations=2)
        count, labels, stats, _ = cv2.connectedComponentsWithStats(rest, connectivity=8)
        for label in range(1, count):
            px, py, pw, ph, area = (int(v) for v in stats[label])
            if area < config.min_area:
                continue
            mask = np.zeros(hole.mask.shape, bool)
            mask[rows, cols] = labels == label
            out.append(DepthHole(mask=mask, bbox=(px + cols.start, py + rows.start, pw, ph)))
    return out


def opaque_pixels(rgb: np.ndarray, inside: np.ndarray, height: np.ndarray | None,
                  config: DetectionConfig) -> np.ndarray:
    """The pixels of the hole `inside` (a window's bool mask) that belong to an opaque object."""
    opaque = np.zeros(inside.shape, bool)
    readings = np.isfinite(height) if height is not None else None
    ring = (cv2.dilate(inside.astype(np.uint8), _KERNEL, iterations=_RING_ITERATIONS) > 0) & ~inside
    if readings is not None:
        ring &= readings
    if config.split_lightness > 0 and np.count_nonzero(ring) >= 20:
        lightness = cv2.cvtColor(np.ascontiguousarray(rgb), cv2.COLOR_RGB2LAB)[..., 0]
        reference = np.full(lightness.shape, int(np.median(lightness[ring])), np.uint8)
        difference = cv2.medianBlur(cv2.absdiff(lightness, reference), config.split_median_px)
        opaque |= inside & (difference > config.split_lightness)
    if config.split_surface_height > 0 and readings is not None:
        surface = readings & (height > config.split_surface_height)
        table = readings & ~surface
        if config.split_surface_opening:  # a surface is a patch of readings, not the
            # scattered wrong ones that refracting glass gives
            surface = cv2.morphologyEx(surface.astype(np.uint8), cv2.MORPH_OPEN, _KERNEL,
                                       iterations=config.split_surface_opening).astype(bool)
        if np.count_nonzero(surface) >= 10 and np.count_nonzero(table) >= 10:
            to_surface = cv2.distanceTransform((~surface).astype(np.uint8), cv2.DIST_L2, 3)
            to_table = cv2.distanceTransform((~table).astype(np.uint8), cv2.DIST_L2, 3)
            opaque |= inside & (to_surface < to_table)
    return opaque
