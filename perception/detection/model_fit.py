"""Explain a silhouette by known objects standing on the table: which, where, and split.

One piece of code for the detector (two glass objects that overlap in the image leave one
hole, which colour and depth cannot divide; a silhouette no known object fits is not the
known glass) and for pose estimation (its first guess of which object stands where).

Each `PoseModel` is drawn standing on the fitted table plane with its foot's front where
the silhouette's lowest pixel is (perspective right where it matters), at the silhouette's
size scaled so that its longer side is `overlap_fit_size` pixels; shifting a template over
the silhouette stands for moving the object along the table, so one template match gives
the IoU at every place at once. A model that is not a solid of revolution is tried at
`ASYMMETRIC_YAWS` yaws. The best single placement explains the silhouette first; then a
second (and a third, up to `overlap_max_objects`) is added while it explains the
silhouette clearly better (`overlap_min_gain` in IoU) and adds enough of its own
(`overlap_min_exclusive` of its area outside the others), or explains nearly all the
others leave (`overlap_min_residual`, with `overlap_residual_exclusive` of its own: a thin
tube whose foot is hidden behind a goblet adds little IoU; one in front, whose foot shows
below the goblet's, only where the two explain the silhouette well, `overlap_front_*`),
and does not stand inside one already placed (`overlap_min_separation`). Where that
leaves the silhouette explained less than `overlap_min_gain` short of whole, the same is tried from each other model's best
single placement that fits at least `overlap_other_first` as well, and wins where it
explains more, by `overlap_other_gain` for each object it uses beyond the first try's (a beaker with a tube behind it may be fitted best by a
wider goblet alone, to which nothing adds). Shared pixels go to the nearest object (lowest
foot in the image: glass in front), the rest to the object whose silhouette holds them or
lies nearest.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field

import cv2
import numpy as np

from perception.detection.config import DetectionConfig
from perception.detection.table_plane import TableFrame, TablePlane
from perception.pose_model import PoseModel, silhouette, upright_pose

ASYMMETRIC_YAWS = 12  # yaws tried for a model that is not a solid of revolution


@dataclass(frozen=True)
class Placement:
    """A model standing on the table: its pose (camera frame, bottom centre, z up) and how
    well it alone explains the silhouette it was fitted to (IoU at the fit's scale)."""

    model: PoseModel
    camera_from_object: np.ndarray = field(repr=False)
    iou: float


@dataclass(frozen=True)
class ModelFit:
    """How well known objects explain a silhouette, and the silhouette as their pieces."""

    iou: float  # IoU of the objects' silhouettes together (0: no model could be placed)
    pieces: list[np.ndarray]  # [mask], or one full-frame mask per object (nearest first)
    placements: list[Placement] = field(default_factory=list)  # one per piece


def feet_behind_pixel(u: float, v: float, plane: TablePlane, K: np.ndarray,
                      radii: np.ndarray, frame: TableFrame) -> np.ndarray | None:
    """(N, 3) centres (camera frame) of feet of `radii` whose nearest point is seen at pixel
    (u, v) — the lowest pixel of an upright object's silhouette is the front of its foot —
    or None when that pixel does not look at the table."""
    ray = np.array([(u - K[0, 2] - K[0, 1] * (v - K[1, 2]) / K[1, 1]) / K[0, 0],
                    (v - K[1, 2]) / K[1, 1], 1.0])
    denom = float(plane.normal @ ray)
    if abs(denom) < 1e-9:
        return None
    point = (-plane.offset / denom) * ray
    if point[2] <= 0:
        return None
    away = point - (point @ frame.up) * frame.up  # from the camera, along the table
    return point + np.asarray(radii, dtype=float)[:, None] * (away / np.linalg.norm(away))


@dataclass(frozen=True)
class _Template:
    model: PoseModel
    yaw: float
    shape: np.ndarray  # float32 silhouette at the fit's scale


def _yaws(model: PoseModel) -> np.ndarray:
    if model.symmetric:
        return np.zeros(1)
    return np.linspace(0.0, 2 * np.pi, ASYMMETRIC_YAWS, endpoint=False)


def _templates(models: Sequence[PoseModel], u: float, v: float, plane: TablePlane,
               K: np.ndarray, scale: float) -> list[_Template]:
    """Each model (at each of its yaws) drawn standing where pixel (u, v) is its foot's front."""
    frame = plane.frame
    feet = feet_behind_pixel(u, v, plane, K, np.array([m.foot_radius for m in models]), frame)
    if feet is None:
        return []
    out = []
    for model, foot in zip(models, feet):
        for yaw in _yaws(model):
            shape, _ = silhouette(model, upright_pose(foot, frame, yaw), K, scale)
            if shape.any():
                out.append(_Template(model, float(yaw), shape.astype(np.float32)))
    return out


@dataclass(frozen=True)
class _Crop:
    """A silhouette reduced for the fit: its box, the scale and the reduced mask."""

    mask: np.ndarray
    bbox: tuple[int, int, int, int]
    scale: float
    small: np.ndarray
    base: tuple[float, float]  # (u, v) of the middle of its lowest rows, full frame

    @property
    def crop(self) -> np.ndarray:
        x0, y0, w, h = self.bbox
        return self.mask[y0:y0 + h, x0:x0 + w]


def _reduce(mask: np.ndarray, bbox: tuple[int, int, int, int], config: DetectionConfig
            ) -> _Crop | None:
    x0, y0, w, h = bbox
    if w == 0 or h == 0:
        return None
    scale = min(1.0, config.overlap_fit_size / max(w, h))
    crop = mask[y0:y0 + h, x0:x0 + w]
    small = cv2.resize(crop.astype(np.uint8), None, fx=scale, fy=scale,
                       interpolation=cv2.INTER_NEAREST).astype(bool)
    if not small.any():
        return None
    rows, cols = np.nonzero(crop)
    rows, cols = rows + y0, cols + x0
    base = rows >= rows.max() - 2
    return _Crop(mask, bbox, scale, small, (float(cols[base].mean()), float(rows.max())))


def rank_models(mask: np.ndarray, bbox: tuple[int, int, int, int], plane: TablePlane,
                K: np.ndarray, models: Sequence[PoseModel], config: DetectionConfig
                ) -> list[Placement]:
    """Every model's best single placement explaining `mask` (box `bbox`), best first."""
    reduced = _reduce(mask, bbox, config)
    if reduced is None:
        return []
    best: dict[str, tuple[float, np.ndarray, _Template]] = {}
    for template in _templates(models, *reduced.base, plane, K, reduced.scale):
        iou, placed, _ = _best_single(reduced.small, [template.shape],
                                      config.overlap_min_exclusive)
        name = template.model.name
        if name not in best or iou > best[name][0]:
            best[name] = (iou, placed, template)
    ranked = [_placement(placed, template, iou, reduced, plane, K)
              for iou, placed, template in best.values()]
    return sorted((p for p in ranked if p is not None), key=lambda p: -p.iou)


def explain_silhouette(mask: np.ndarray, bbox: tuple[int, int, int, int], plane: TablePlane,
                       K: np.ndarray, models: Sequence[PoseModel], config: DetectionConfig
                       ) -> ModelFit:
    """`mask` (its box `bbox` = x, y, w, h) explained by up to `overlap_max_objects` of
    `models` standing on the table, and split between them."""
    reduced = _reduce(mask, bbox, config) if models else None
    templates = _templates(models, *reduced.base, plane, K, reduced.scale) if reduced else []
    if not templates:
        return ModelFit(0.0, [mask])
    placed, explained_iou, alone = _explained(reduced, templates, plane, K, config)
    return _split(mask, reduced, placed, explained_iou, plane, K, config) or alone


def explain_with(mask: np.ndarray, bbox: tuple[int, int, int, int], plane: TablePlane,
                 K: np.ndarray, models: Sequence[PoseModel], model: PoseModel,
                 config: DetectionConfig) -> ModelFit | None:
    """`mask` explained as `explain_silhouette` does, with one `model` added to its objects
    where they lack it, adding `overlap_min_exclusive` of its own and standing apart from
    them; split where that explains the silhouette `look_for_min_gain` better than without
    it (and at least `look_for_min_fit` in all). Where a `model` is known to stand on the
    table and none was found, a thin tube mostly hidden in a goblet's silhouette is worth
    a smaller gain than glass nothing asked for. (A piece of a split silhouette, explained
    alone, may show the `model` among its objects: split so where that gains as much over
    the best single object.) None where it does not."""
    reduced = _reduce(mask, bbox, config)
    templates = _templates(models, *reduced.base, plane, K, reduced.scale) if reduced else []
    own = [t for t in templates if t.model.name == model.name]
    if not own:
        return None
    placed, explained_iou, alone = _explained(reduced, templates, plane, K, config)
    if any(t.model.name == model.name for _, t in placed):
        with_iou, without_iou = explained_iou, alone.iou
    elif len(placed) < config.overlap_max_objects:
        union = np.logical_or.reduce([shape for shape, _ in placed])
        with_iou, added, which = _best_next(reduced.small, union, [t.shape for t in own],
                                            config.overlap_min_exclusive)
        if added is None or not all(_apart((added, own[which]), other, reduced, plane, K,
                                           config.overlap_min_separation) for other in placed):
            return None
        placed, without_iou = placed + [(added, own[which])], explained_iou
    else:
        return None
    if with_iou - without_iou < config.look_for_min_gain or with_iou < config.look_for_min_fit:
        return None
    return _split(mask, reduced, placed, with_iou, plane, K, config)


def _explained(reduced: _Crop, templates: list[_Template], plane: TablePlane, K: np.ndarray,
               config: DetectionConfig
               ) -> tuple[list[tuple[np.ndarray, _Template]], float, ModelFit]:
    """The objects placed to explain the silhouette, their IoU together, and the fit of the
    best single object alone (the whole silhouette its piece)."""
    shapes = [t.shape for t in templates]
    first_iou, first, which = _best_single(reduced.small, shapes, config.overlap_min_exclusive)
    placed, explained_iou = _added_to((first, templates[which]), first_iou, reduced, templates,
                                      plane, K, config)
    if 1.0 - explained_iou >= config.overlap_min_gain:  # another first object may do better
        for start, start_iou in _other_firsts(reduced.small, templates, placed[0][1].model,
                                              config.overlap_min_exclusive):
            if start_iou < config.overlap_other_first * first_iou:
                continue  # not a first object: a thin tube alone fits a wide silhouette poorly
            others, others_iou = _added_to(start, start_iou, reduced, templates, plane, K,
                                           config)
            extra = max(len(others) - len(placed), 0)  # each extra object must earn its gain
            if others_iou > explained_iou + extra * config.overlap_other_gain:
                placed, explained_iou = others, others_iou
    single = _placement(first, templates[which], first_iou, reduced, plane, K)
    alone = ModelFit(explained_iou if len(placed) == 1 else first_iou, [reduced.mask],
                     [single] if single else [])
    return placed, explained_iou, alone


def _split(mask: np.ndarray, reduced: _Crop, placed: list[tuple[np.ndarray, _Template]],
           explained_iou: float, plane: TablePlane, K: np.ndarray, config: DetectionConfig
           ) -> ModelFit | None:
    """The silhouette split between the placed objects (nearest first); None where there is
    one, or a piece would be under `min_area` or stand off the table."""
    if len(placed) == 1:
        return None
    # nearest first: the silhouette whose foot is lowest in the image stands in front
    placed = sorted(placed, key=lambda p: -np.flatnonzero(p[0].any(axis=1)).max())
    crop = reduced.crop
    x0, y0 = reduced.bbox[:2]
    pieces = [_to_frame(piece, crop, mask.shape, (y0, x0))
              for piece in _assign(crop, [_full(shape, crop.shape) for shape, _ in placed])]
    if any(np.count_nonzero(p) < config.min_area for p in pieces):
        return None
    placements = [_placement(shape, template, explained_iou, reduced, plane, K)
                  for shape, template in placed]
    if any(p is None for p in placements):
        return None
    return ModelFit(explained_iou, pieces, placements)


def _added_to(start: tuple[np.ndarray, _Template], start_iou: float, reduced: _Crop,
              templates: list[_Template], plane: TablePlane, K: np.ndarray,
              config: DetectionConfig) -> tuple[list[tuple[np.ndarray, _Template]], float]:
    """From one placed object, objects added while each explains the silhouette clearly
    better (or covers what the others leave) and stands apart from those placed."""
    shapes = [t.shape for t in templates]
    placed, explained_iou = [start], start_iou
    while (len(placed) < config.overlap_max_objects
           and 1.0 - explained_iou >= config.overlap_min_gain):
        union = np.logical_or.reduce([shape for shape, _ in placed])
        next_iou, next_one, which = _best_next(reduced.small, union, shapes,
                                               config.overlap_min_exclusive)
        if next_one is None or next_iou - explained_iou < config.overlap_min_gain:
            next_iou, next_one, which, in_front = _best_residual(
                reduced.small, union, shapes, config.overlap_residual_exclusive,
                config.overlap_min_residual, config.min_area * reduced.scale ** 2)
            if next_one is None:
                break
            if in_front and (next_iou < config.overlap_front_min_fit
                             or next_iou - explained_iou < config.overlap_front_min_gain):
                break  # more often a part of the placed object's that its fit missed
        candidate = (next_one, templates[which])
        if not all(_apart(candidate, other, reduced, plane, K, config.overlap_min_separation)
                   for other in placed):
            break  # it would stand inside an object already placed: not a second object
        placed.append(candidate)
        explained_iou = next_iou
    return placed, explained_iou


def _other_firsts(small: np.ndarray, templates: list[_Template], but: PoseModel,
                  overlap: float) -> list[tuple[tuple[np.ndarray, _Template], float]]:
    """Each other model's best single placement (over its yaws), with its IoU."""
    best: dict[str, tuple[tuple[np.ndarray, _Template], float]] = {}
    for template in templates:
        if template.model.name == but.name:
            continue
        iou, placed, _ = _best_single(small, [template.shape], overlap)
        if template.model.name not in best or iou > best[template.model.name][1]:
            best[template.model.name] = ((placed, template), iou)
    return list(best.values())


def _foot_centre(placed: np.ndarray, model: PoseModel, reduced: _Crop, plane: TablePlane,
                 K: np.ndarray) -> np.ndarray | None:
    """Where on the table (camera frame) a placed silhouette's object stands: below the
    middle of its lowest rows."""
    rows, cols = np.nonzero(placed)
    base = rows >= rows.max() - 1
    x0, y0 = reduced.bbox[:2]
    u = x0 + (float(cols[base].mean()) + 0.5) / reduced.scale - 0.5
    v = y0 + (float(rows.max()) + 0.5) / reduced.scale - 0.5
    feet = feet_behind_pixel(u, v, plane, K, np.array([model.foot_radius]), plane.frame)
    return None if feet is None else feet[0]


def _placement(placed: np.ndarray, template: _Template, iou: float, reduced: _Crop,
               plane: TablePlane, K: np.ndarray) -> Placement | None:
    foot = _foot_centre(placed, template.model, reduced, plane, K)
    if foot is None:
        return None
    return Placement(template.model, upright_pose(foot, plane.frame, template.yaw), float(iou))


def _apart(a: tuple[np.ndarray, _Template], b: tuple[np.ndarray, _Template], reduced: _Crop,
           plane: TablePlane, K: np.ndarray, fraction: float) -> bool:
    """Whether two placed objects stand at least `fraction` of their widest radii apart
    (solid objects cannot stand inside each other)."""
    feet = [_foot_centre(shape, template.model, reduced, plane, K) for shape, template in (a, b)]
    if feet[0] is None or feet[1] is None:
        return True
    reach = a[1].model.max_radius + b[1].model.max_radius
    return float(np.linalg.norm(feet[0] - feet[1])) >= fraction * reach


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
    # Both are 0/1 masks, so each sum is a pixel count; OpenCV computes large ones by DFT,
    # whose last bits differ between CPUs: rounded, every later comparison and tie is exact.
    return np.rint(cv2.matchTemplate(padded, template, cv2.TM_CCORR))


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


def _best_residual(small: np.ndarray, placed: np.ndarray, templates: list[np.ndarray],
                   min_exclusive: float, min_share: float, min_left: float
                   ) -> tuple[float, np.ndarray | None, int, bool]:
    """The placed template that covers the most of the silhouette `placed` leaves, at least
    `min_share` of it (which is at least `min_left` px), with at least `min_exclusive` of its
    own area there (of placements that cover as much, the one whose union fits best: a thin
    tube behind a beaker covers what the beaker leaves from many heights, and only its own
    hides its foot inside the beaker); the IoU of the union, it, which template it is, and
    whether it stands in front. Only where most of what is left rises above the placed objects (an object standing
    behind shows above them) or lies below them (a thin object in front shows its foot below
    theirs); what is left beside them is a part of theirs the fit missed."""
    left = small & ~placed
    left_area = float(np.count_nonzero(left))
    rows = np.flatnonzero(placed.any(axis=1))
    above = np.count_nonzero(left[:rows[0]])
    below = np.count_nonzero(left[rows[-1] + 1:])
    if left_area < max(min_left, 1.0) or max(above, below) < 0.5 * left_area:
        return -1.0, None, -1, False
    either = small | placed
    covered, union = float(np.count_nonzero(small & placed)), float(np.count_nonzero(either))
    best_gain, best, best_iou, which = -1.0, None, -1.0, -1
    for index, template in enumerate(templates):
        area = float(template.sum())
        gained = _match(left, template, min_exclusive)
        valid = (gained >= min_exclusive * area) & (gained >= min_share * left_area)
        if not valid.any():
            continue
        most = float(gained[valid].max())
        outside = area - _match(either, template, min_exclusive)
        iou = (covered + gained) / (union + outside)
        at = np.unravel_index(int(np.argmax(np.where(valid & (gained == most), iou, -1.0))),
                              gained.shape)
        if (most, iou[at]) > (best_gain, best_iou):
            best_gain, best_iou = most, float(iou[at])
            best, which = _placed(template, at, small.shape, min_exclusive), index
    return float(best_iou), best, which, below > above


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
