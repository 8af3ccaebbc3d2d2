"""Is a silhouette transparent? The thesis's three cues (§3.1.3, as its code scores them).

- CS, colour similarity: glass shows the colour of what lies behind it, so the hue
  histogram inside the region resembles that of a ring around it of about the same area;
  CS = 1 - Euclidean distance of the two normalised 36-bin hue histograms.
- SD, boundary consistency: across a glass boundary the intensity barely changes, so the
  grey-level standard deviation in small windows along the boundary is small;
  SD = (20 - s) / 20 with s the mean of those deviations, capped at 20.
- HL: 1 if the region holds a highlight pixel (glass under a lamp always has one).

The score is their mean; a region is transparent if the score exceeds the threshold.
"""

from __future__ import annotations

import cv2
import numpy as np

from perception.camera_geometry import back_project
from perception.detection.config import DetectionConfig


def _bounds(mask: np.ndarray) -> tuple[int, int, int, int] | None:
    """(y0, y1, x0, x1) of the True pixels of a 2-D bool mask (exclusive ends); None if none.
    cv2.boundingRect scans in C: far cheaper than np.nonzero on a full frame."""
    if mask.dtype == np.bool_ and mask.ndim == 2:
        x, y, w, h = cv2.boundingRect(mask.view(np.uint8))
        if w == 0:
            return None
        return y, y + h, x, x + w
    ys, xs = np.nonzero(mask)
    if len(ys) == 0:
        return None
    return int(ys.min()), int(ys.max()) + 1, int(xs.min()), int(xs.max()) + 1


def _crop(mask: np.ndarray, margin: int) -> tuple[slice, slice]:
    bounds = _bounds(mask)
    if bounds is None:  # an empty mask has no crop: raise as .min() of nothing does
        ys, xs = np.nonzero(mask)
        ys.min(), xs.min()
    y0, y1, x0, x1 = bounds
    return (slice(max(0, y0 - margin), min(mask.shape[0], y1 + margin)),
            slice(max(0, x0 - margin), min(mask.shape[1], x1 + margin)))


def _masked(values: np.ndarray, mask: np.ndarray) -> np.ndarray:
    """values[mask] (same elements, same order), indexing only the mask's bounding box."""
    bounds = _bounds(mask) if mask.dtype == np.bool_ else None
    if bounds is None:
        return values[mask]
    y0, y1, x0, x1 = bounds
    return values[y0:y1, x0:x1][mask[y0:y1, x0:x1]]


def ring_window(mask: np.ndarray) -> tuple[slice, slice, int, np.ndarray]:
    """(rows, cols, margin, ring): the window around `mask` that holds its surrounding ring
    (the mask's box grown by `margin`, clipped to the image) and the ring inside it."""
    bounds = _bounds(mask)
    if bounds is None:  # an empty mask: raise as np.ptp of nothing does
        np.ptp(np.nonzero(mask)[0])
    y0, y1, x0, x1 = bounds
    margin = int(0.3 * max(y1 - 1 - y0, x1 - 1 - x0)) + 3  # equal-area ring of a disc: 0.21 D
    rows = slice(max(0, y0 - margin), min(mask.shape[0], y1 + margin))
    cols = slice(max(0, x0 - margin), min(mask.shape[1], x1 + margin))
    inside = mask[rows, cols]
    area = int(np.count_nonzero(inside))
    outside = (~inside).astype(np.uint8)
    distance = cv2.distanceTransform(outside, cv2.DIST_L2, 3)
    values = distance[outside > 0]
    if values.size == 0:
        return rows, cols, margin, np.zeros(inside.shape, bool)
    k = min(area, values.size) - 1  # the k-th smallest distance (as a full sort gives it)
    width = np.partition(values, k)[k]
    return rows, cols, margin, (outside > 0) & (distance <= width)


def surrounding_ring(mask: np.ndarray) -> np.ndarray:
    """Pixels just outside `mask` (same shape), as many as the mask holds where possible."""
    rows, cols, _, window = ring_window(mask)
    ring = np.zeros(mask.shape, bool)
    ring[rows, cols] = window
    return ring


def hue_histogram(hue: np.ndarray, bins: int) -> np.ndarray:
    """Normalised histogram of OpenCV hue values (0..179)."""
    hist = np.bincount((hue.astype(np.int32) * bins) // 180, minlength=bins)[:bins]
    total = hist.sum()
    return hist / total if total else hist.astype(np.float64)


def colour_similarity(hsv: np.ndarray, mask: np.ndarray, config: DetectionConfig,
                      ring: np.ndarray | None = None) -> float:
    """CS = 1 - ||hist(region) - hist(ring)||_2 of the hue histograms, in [0, 1]."""
    ring = surrounding_ring(mask) if ring is None else ring
    if not ring.any():
        return 0.0
    hue = hsv[..., 0]
    inside = hue_histogram(_masked(hue, mask), config.hue_bins)
    around = hue_histogram(_masked(hue, ring), config.hue_bins)
    return float(np.clip(1.0 - np.linalg.norm(inside - around), 0.0, 1.0))


def boundary_window(area: int, config: DetectionConfig) -> int:
    """Odd window side ~ sqrt(0.001 * area), at least 3."""
    side = int(round(np.sqrt(config.sd_window_fraction * area)))
    return max(3, side | 1)


def boundary_consistency(grey: np.ndarray, mask: np.ndarray,
                         config: DetectionConfig) -> tuple[float, float]:
    """(SD, s): s = mean grey std in small windows along the boundary, SD = (cap - s)/cap."""
    rows, cols = _crop(mask, 0)
    area = int(np.count_nonzero(mask[rows, cols]))
    side = boundary_window(area, config)
    rows, cols = _crop(mask, side)
    sub_mask = mask[rows, cols].astype(np.uint8)
    contours, _ = cv2.findContours(sub_mask, cv2.RETR_EXTERNAL, cv2.CHAIN_APPROX_NONE)
    if not contours:
        return 0.0, config.sd_cap
    points = np.concatenate([c.reshape(-1, 2) for c in contours])
    sub = grey[rows, cols].astype(np.float32)
    mean = cv2.boxFilter(sub, -1, (side, side), borderType=cv2.BORDER_REFLECT)
    mean_sq = cv2.boxFilter(sub * sub, -1, (side, side), borderType=cv2.BORDER_REFLECT)
    std = np.sqrt(np.maximum(mean_sq - mean * mean, 0.0))
    s = float(min(std[points[:, 1], points[:, 0]].mean(), config.sd_cap))
    return (config.sd_cap - s) / config.sd_cap, s


def holds_highlight(highlights: np.ndarray, mask: np.ndarray, config: DetectionConfig) -> float:
    """HL = 1.0 if the mask (grown by a few px, for highlights on the rim) has a highlight."""
    rows, cols = _crop(mask, config.highlight_dilation)
    sub = mask[rows, cols].astype(np.uint8)
    if config.highlight_dilation:
        sub = cv2.dilate(sub, np.ones((3, 3), np.uint8), iterations=config.highlight_dilation)
    return float(np.any(highlights[rows, cols] & (sub > 0)))


def local_highlight(grey: np.ndarray, mask: np.ndarray, config: DetectionConfig,
                    ring: np.ndarray | None = None) -> float:
    """1.0 if the region's brightest pixels outshine its surroundings' median grey by
    `local_highlight_contrast`: a lamp's glint on glass that the global threshold misses
    because it does not saturate."""
    if config.local_highlight_contrast <= 0:
        return 0.0
    ring = surrounding_ring(mask) if ring is None else ring
    values = _masked(grey, mask)
    if not ring.any() or values.size == 0:
        return 0.0
    count = min(values.size, config.local_highlight_pixels)
    brightest = np.partition(values, values.size - count)[values.size - count:].mean()
    return float(brightest - np.median(_masked(grey, ring)) >= config.local_highlight_contrast)


def transparency_scores(grey: np.ndarray, hsv: np.ndarray, highlights: np.ndarray,
                        mask: np.ndarray, config: DetectionConfig,
                        ring: np.ndarray | None = None) -> dict[str, float]:
    """CS, SD (and s), HL and their mean, the transparency score, for one silhouette."""
    ring = surrounding_ring(mask) if ring is None else ring
    cs = colour_similarity(hsv, mask, config, ring)
    sd, s = boundary_consistency(grey, mask, config)
    hl = max(holds_highlight(highlights, mask, config),
             local_highlight(grey, mask, config, ring))
    return {"colour_similarity": cs, "boundary_consistency": sd, "boundary_std": s,
            "highlight": hl, "transparency": (cs + sd + hl) / 3.0}


def see_through_fraction(depth: np.ndarray, K: np.ndarray, normal: np.ndarray, offset: float,
                         mask: np.ndarray, config: DetectionConfig) -> tuple[float, int]:
    """(fraction, count): of the `count` valid depth readings inside `mask`, the fraction
    within `see_through_tolerance` of the plane n.x + d = 0 (the table seen through glass).
    Fraction is 0.0 when there are fewer than `min_see_through_readings` readings."""
    rows, cols = _crop(mask, 0)
    sub = depth[rows, cols]
    with np.errstate(invalid="ignore"):
        inside = mask[rows, cols] & np.isfinite(sub) & (sub > 0)
    vs, us = np.nonzero(inside)
    count = len(vs)
    if count < max(1, config.min_see_through_readings):
        return 0.0, count
    z = sub[vs, us].astype(np.float64)
    us = us + cols.start
    vs = vs + rows.start
    points = back_project(us, vs, z, K)
    distance = np.abs(points @ normal + offset)
    return float(np.mean(distance < config.see_through_tolerance)), count


def darkening(grey: np.ndarray, mask: np.ndarray, ring: np.ndarray | None = None) -> float:
    """Mean grey of the ring around `mask` minus the mean grey inside (> 0: darker inside)."""
    ring = surrounding_ring(mask) if ring is None else ring
    if not ring.any() or not mask.any():
        return 0.0
    return float(_masked(grey, ring).mean() - _masked(grey, mask).mean())
