"""(ADDED) Known glass objects: a silhouette explained by one or two of them, and split.

Two glass objects that overlap in the image leave a single hole in the depth image, and
neither colour nor depth tells glass from glass. With models of the objects
(`UprightModel`), a silhouette is explained by the model, and the place on the table,
whose silhouette overlaps it best (IoU over all image shifts at once, by template matching
with the silhouette's longer side at `overlap_fit_size` pixels), then by a second model
placed to best explain what is left (and a third, up to `overlap_max_objects`). While an
added object explains the silhouette clearly better (`overlap_min_gain` in IoU) and adds
enough of its own (`overlap_min_exclusive` of its silhouette outside the others), and
does not stand inside one already placed (`overlap_min_separation`), the silhouette is
split: shared pixels go to the nearest object (lowest foot in the image: glass in front),
the others to the object whose silhouette holds them or lies nearest.

A silhouette that the objects do not explain even roughly (IoU under `overlap_min_fit`)
is not made of the known glass objects: the detector rejects it. Tuning:
docs/detection.md.

Shifting a template stands for moving the object along the table; the templates are drawn
where the silhouette's foot is, so the perspective is right where it matters.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import cv2
import numpy as np

from perception.detection.config import DetectionConfig
from perception.detection.table_plane import TablePlane
from perception.detection.upright_models import UprightModel, feet_behind_pixel, silhouette


@dataclass(frozen=True)
class ModelFit:
    """How well known objects explain a silhouette, and the silhouette as their pieces."""

    iou: float  # IoU of the objects' silhouettes together (0: no model could be placed)
    pieces: list[np.ndarray]  # [mask], or one full-frame mask per object (nearest first)


def separate_overlapping(mask: np.ndarray, bbox: tuple[int, int, int, int], plane: TablePlane,
                         K: np.ndarray, models: Sequence[UprightModel], config: DetectionConfig
                         ) -> ModelFit:
    """`mask` (its box `bbox` = x, y, w, h) explained by up to `overlap_max_objects` of
    `models`."""
    x0, y0, w, h = bbox
    if w == 0 or h == 0 or not models:
        return ModelFit(0.0, [mask])
    scale = min(1.0, config.overlap_fit_size / max(w, h))
    crop = mask[y0:y0 + h, x0:x0 + w]
    rows, cols = np.nonzero(crop)
    rows, cols = rows + y0, cols + x0
    small = cv2.resize(crop.astype(np.uint8), None, fx=scale, fy=scale,
                       interpolation=cv2.INTER_NEAREST).astype(bool)
    if not small.any():
        return ModelFit(0.0, [mask])
    base = rows >= rows.max() - 2
    templates = _templates(models, float(cols[base].mean()), float(rows.max()), plane, K,
                           scale)
    if not templates:
        return ModelFit(0.0, [mask])
    shapes = [template for _, template in templates]
    first_iou, first, which = _best_single(small, shapes, config.overlap_min_exclusive)
    placed, explained_iou = [(first, templates[which][0])], first_iou
    while len(placed) < config.overlap_max_objects and 1.0 - explained_iou >= config.overlap_min_gain:
        union = np.logical_or.reduce([p for p, _ in placed])
        next_iou, next_one, which = _best_next(small, union, shapes,
                                               config.overlap_min_exclusive)
        if next_one is None or next_iou - explained_iou < config.overlap_min_gain:
            break
        candidate = (next_one, templates[which][0])
        if not all(_apart(candidate, other, (x0, y0), scale, plane, K,
                          config.overlap_min_separation) for other in placed):
            break  # it would stand inside an object already placed: not a second object
        placed.append(candidate)
        explained_iou = next_iou
    if len(placed) == 1:
        return ModelFit(explained_iou, [mask])
    silhouettes = sorted((p for p, _ in placed),
                         key=lambda s: -np.flatnonzero(s.any(axis=1)).max())  # nearest first
    pieces = [_to_frame(piece, crop, mask.shape, (y0, x0))
              for piece in _assign(crop, [_full(p, crop.shape) for p in silhouettes])]
    if any(np.count_nonzero(p) < config.min_area for p in pieces):
        return ModelFit(first_iou, [mask])
    return ModelFit(explained_iou, pieces)


def _foot_centre(silhouette_: np.ndarray, model: UprightModel, origin: tuple[int, int],
                 scale: float, plane: TablePlane, K: np.ndarray) -> np.ndarray | None:
    """Where on the table (camera frame) a placed silhouette's object stands: below the
    middle of its lowest rows."""
    rows, cols = np.nonzero(silhouette_)
    base = rows >= rows.max() - 1
    u = origin[0] + (float(cols[base].mean()) + 0.5) / scale - 0.5
    v = origin[1] + (float(rows.max()) + 0.5) / scale - 0.5
    feet = feet_behind_pixel(u, v, plane, K, np.array([model.foot_radius]), plane.frame)
    return None if feet is None else feet[0]


def _apart(a: tuple[np.ndarray, UprightModel], b: tuple[np.ndarray, UprightModel],
           origin: tuple[int, int], scale: float, plane: TablePlane, K: np.ndarray,
           fraction: float) -> bool:
    """Whether two placed objects stand at least `fraction` of their widest radii apart
    (solid objects cannot stand inside each other)."""
    feet = [_foot_centre(s, m, origin, scale, plane, K) for s, m in (a, b)]
    if feet[0] is None or feet[1] is None:
        return True
    reach = float(a[1].profile[:, 0].max() + b[1].profile[:, 0].max())
    return float(np.linalg.norm(feet[0] - feet[1])) >= fraction * reach


def _templates(models: Sequence[UprightModel], u: float, v: float, plane: TablePlane,
               K: np.ndarray, scale: float) -> list[tuple[UprightModel, np.ndarray]]:
    """Each model with its silhouette (float32, at `scale`) standing where pixel (u, v) is
    its foot's front."""
    frame = plane.frame
    feet = feet_behind_pixel(u, v, plane, K, np.array([m.foot_radius for m in models]), frame)
    if feet is None:
        return []
    out = []
    for model, foot in zip(models, feet):
        template, _ = silhouette(model, foot, frame, K, scale)
        if template.any():
            out.append((model, template.astype(np.float32)))
    return out


def _padding(template: np.ndarray, overlap: float) -> tuple[int, int]:
    """How far (rows, cols) a template may stick out of the image: placements that keep at
    least `overlap` of its height and width over the image."""
    # (at least half the template, so that the padded image always holds the template)
    return tuple(int(np.ceil(max(1.0 - overlap, 0.5) * n)) for n in template.shape)


def _match(image: np.ndarray, template: np.ndarray, overlap: float) -> np.ndarray:
    """Σ image·template at every placement (see `_padding`); placement (i, j) puts the
    template's top-left at (i − pad_rows, j − pad_cols) of the image."""
    pr, pc = _padding(template, overlap)
    padded = np.zeros((image.shape[0] + 2 * pr, image.shape[1] + 2 * pc), np.float32)
    padded[pr:pr + image.shape[0], pc:pc + image.shape[1]] = image
    return cv2.matchTemplate(padded, template, cv2.TM_CCORR)


def _placed(template: np.ndarray, at: tuple[int, int], shape: tuple[int, int],
            overlap: float) -> np.ndarray:
    """bool image of `shape` with `template` at placement `at` (see `_match`)."""
    pr, pc = _padding(template, overlap)
    th, tw = template.shape
    out = np.zeros((shape[0] + 2 * pr + th, shape[1] + 2 * pc + tw), bool)
    out[at[0]:at[0] + th, at[1]:at[1] + tw] = template > 0
    return out[pr:pr + shape[0], pc:pc + shape[1]]


def _best_single(small: np.ndarray, templates: list[np.ndarray], overlap: float
                 ) -> tuple[float, np.ndarray, int]:
    """The best IoU of one placed template with the silhouette, that placement, and which
    template it is."""
    area = float(np.count_nonzero(small))
    best_iou, best, which = -1.0, None, -1
    for index, template in enumerate(templates):
        inter = _match(small, template, overlap)
        iou = inter / (area + float(template.sum()) - inter)
        at = np.unravel_index(int(np.argmax(iou)), iou.shape)
        if iou[at] > best_iou:
            best_iou, best = float(iou[at]), _placed(template, at, small.shape, overlap)
            which = index
    return best_iou, best, which


def _best_next(small: np.ndarray, placed: np.ndarray, templates: list[np.ndarray],
               min_exclusive: float) -> tuple[float, np.ndarray | None, int]:
    """The best IoU of (placed ∪ one more placed template) with the silhouette, the new one
    covering at least `min_exclusive` of its own area where `placed` leaves silhouette."""
    left = small & ~placed
    either = small | placed
    covered, union = float(np.count_nonzero(small & placed)), float(np.count_nonzero(either))
    best_iou, best, which = -1.0, None, -1
    for index, template in enumerate(templates):
        area = float(template.sum())
        gained = _match(left, template, min_exclusive)
        outside = area - _match(either, template, min_exclusive)  # beyond both
        iou = np.where(gained >= min_exclusive * area,
                       (covered + gained) / (union + outside), -1.0)
        at = np.unravel_index(int(np.argmax(iou)), iou.shape)
        if iou[at] > best_iou:
            best_iou, best = float(iou[at]), _placed(template, at, small.shape,
                                                     min_exclusive)
            which = index
    return best_iou, (best if best_iou >= 0 else None), which


def _full(small_piece: np.ndarray, shape: tuple[int, int]) -> np.ndarray:
    return cv2.resize(small_piece.astype(np.uint8), (shape[1], shape[0]),
                      interpolation=cv2.INTER_NEAREST).astype(bool)


def _assign(crop: np.ndarray, silhouettes: list[np.ndarray]) -> list[np.ndarray]:
    """The silhouette's pixels split between the objects (nearest first): a pixel goes to
    the nearest object whose silhouette holds it; pixels of none to the nearest silhouette."""
    pieces, taken = [], np.zeros(crop.shape, bool)
    for silhouette_ in silhouettes:
        pieces.append(crop & silhouette_ & ~taken)
        taken |= silhouette_
    rest = crop & ~taken
    if rest.any():
        distances = np.stack([cv2.distanceTransform((~s).astype(np.uint8), cv2.DIST_L2, 3)
                              for s in silhouettes])
        nearest = np.argmin(distances, axis=0)  # ties: the nearer object
        for i, piece in enumerate(pieces):
            piece |= rest & (nearest == i)
    return pieces


def _to_frame(piece: np.ndarray, crop: np.ndarray, shape: tuple[int, int],
              origin: tuple[int, int]) -> np.ndarray:
    out = np.zeros(shape, bool)
    out[origin[0]:origin[0] + crop.shape[0], origin[1]:origin[1] + crop.shape[1]] = piece
    return out
