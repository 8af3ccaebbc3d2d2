"""GrabCut of one depth hole inside a cropped window around it (thesis §3.1.2).

GrabCut costs roughly in proportion to the pixels it sees, so each region is cut inside its
bounding box grown by a margin, never on the full frame. Two seedings:

- thesis code: the region's bounding box probable foreground, the region definite
  foreground, the rest of the crop background;
- Lysenkov baseline: the eroded region definite foreground, the region probable
  foreground, the dilated region probable background, the rest of the crop background.
"""

from __future__ import annotations

import cv2
import numpy as np

from perception.detection.config import DetectionConfig

GRABCUT_SEED = 0  # OpenCV's global generator is reset to this before every cut

_KERNEL = np.ones((3, 3), np.uint8)
SEEDINGS = ("thesis", "lysenkov")


def crop_box(bbox: tuple[int, int, int, int], shape: tuple[int, int],
             margin: int) -> tuple[int, int, int, int]:
    """(x0, y0, x1, y1) of the box grown by `margin`, clipped to the image."""
    x, y, w, h = bbox
    return (max(0, x - margin), max(0, y - margin),
            min(shape[1], x + w + margin), min(shape[0], y + h + margin))


def seed_trimap(region: np.ndarray, seeding: str, config: DetectionConfig) -> np.ndarray:
    """GrabCut's label image (GC_BGD/FGD/PR_BGD/PR_FGD) for a region inside its crop."""
    region8 = region.astype(np.uint8)
    trimap = np.full(region.shape, cv2.GC_BGD, np.uint8)
    if seeding == "thesis":
        ys, xs = np.nonzero(region)
        trimap[ys.min():ys.max() + 1, xs.min():xs.max() + 1] = cv2.GC_PR_FGD
        trimap[region] = cv2.GC_FGD
    elif seeding == "lysenkov":
        dilated = cv2.dilate(region8, _KERNEL, iterations=config.baseline_dilation_iterations)
        eroded = cv2.erode(region8, _KERNEL, iterations=config.baseline_erosion_iterations)
        trimap[dilated > 0] = cv2.GC_PR_BGD
        trimap[region] = cv2.GC_PR_FGD
        trimap[eroded > 0] = cv2.GC_FGD
    else:
        raise ValueError(f"seeding must be one of {SEEDINGS}, got {seeding!r}")
    return trimap


def grabcut_region(rgb: np.ndarray, region: np.ndarray, bbox: tuple[int, int, int, int],
                   seeding: str, config: DetectionConfig) -> np.ndarray:
    """Full-frame bool silhouette that GrabCut cuts from `region` (full-frame bool)."""
    x0, y0, x1, y1 = crop_box(bbox, region.shape, config.grabcut_margin)
    crop_region = region[y0:y1, x0:x1]
    trimap = seed_trimap(crop_region, seeding, config)
    out = np.zeros(region.shape, bool)
    # labels: GC_BGD 0, GC_FGD 1, GC_PR_BGD 2, GC_PR_FGD 3 -> foreground iff odd
    odd = cv2.countNonZero(trimap & 1)
    has_fg, has_bg = odd > 0, odd < trimap.size
    if not (has_fg and has_bg):  # GrabCut needs both to fit its colour models
        out[y0:y1, x0:x1] = crop_region
        return out
    bgr = np.ascontiguousarray(rgb[y0:y1, x0:x1, ::-1])
    scale = min(1.0, float(np.sqrt(config.grabcut_max_pixels / trimap.size)))
    if scale < 1.0:  # GrabCut's cost grows with the pixels it sees: cut a smaller copy
        size = (max(1, round(bgr.shape[1] * scale)), max(1, round(bgr.shape[0] * scale)))
        small_bgr = cv2.resize(bgr, size, interpolation=cv2.INTER_AREA)
        small = cv2.resize(trimap, size, interpolation=cv2.INTER_NEAREST)
    else:
        small_bgr, small = bgr, trimap.copy()
    bgd, fgd = np.zeros((1, 65), np.float64), np.zeros((1, 65), np.float64)
    # GrabCut seeds its colour models by k-means from OpenCV's global random generator:
    # without a fixed seed, a cut depends on whatever drew from it before
    cv2.setRNGSeed(GRABCUT_SEED)
    cv2.grabCut(small_bgr, small, None, bgd, fgd, config.grabcut_iterations,
                cv2.GC_INIT_WITH_MASK)
    foreground = ((small == cv2.GC_FGD) | (small == cv2.GC_PR_FGD)).astype(np.uint8)
    if scale < 1.0:
        foreground = cv2.resize(foreground, (bgr.shape[1], bgr.shape[0]),
                                interpolation=cv2.INTER_NEAREST)
    fg = (foreground > 0) | (trimap == cv2.GC_FGD)
    fg &= trimap != cv2.GC_BGD
    out[y0:y1, x0:x1] = fg
    return out
