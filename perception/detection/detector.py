"""Transparent-object detection on one RGB-D frame: the thesis's method and Lysenkov's.

thesis   : depth holes -> (ADDED) opaque neighbours cut off each hole -> keep those
           holding a highlight -> GrabCut (CHANGED: eroded hole definite FG, hole probable
           FG, dilated ring probable BG; the silhouette is the cut united with the hole) ->
           transparency score (CS, SD, HL) > threshold, and (ADDED) the depth readings
           inside lie on the table plane (see-through), the silhouette is not much
           darker than its surroundings, and its base is over the table -> (ADDED)
           touching silhouettes joined -> (ADDED, only when given models of the glass
           objects) a silhouette no model fits is rejected, one that two overlapping
           objects explain better than one is split between them; a hole without
           highlight goes on when it is not dark, sees through to the table and fits a
           model closely (it then skips the score, whose HL term it lacks); one with no
           reading inside to see through (a thin tube, all hole) when a model fits it
           closer still.
lysenkov : depth holes -> keep those whose centroid lies over the table plane ->
           GrabCut (eroded / region / dilated seed); every survivor is accepted.
"""

from __future__ import annotations

import time
from collections.abc import Sequence
from dataclasses import dataclass, field

import cv2
import numpy as np
from scipy.sparse.csgraph import connected_components

from perception.detection.candidates import DepthHole, depth_holes, invalid_depth_mask
from perception.detection.config import DetectionConfig
from perception.detection.grabcut import grabcut_region
from perception.detection.highlights import highlight_mask
from perception.detection.hole_split import split_holes
from perception.detection.model_fit import ModelFit, Placement, explain_silhouette
from perception.detection.table_plane import TablePlane, fit_table_plane
from perception.detection.transparency import (_bounds, boundary_window, darkening,
                                               holds_highlight, local_highlight, ring_window,
                                               see_through_fraction,
                                               transparency_scores)
from perception.pose_model import PoseModel, checked_models
from perception.frame_check import check_rgbd

METHODS = ("thesis", "lysenkov")


@dataclass(frozen=True)
class Candidate:
    """One silhouette: full-frame mask, its box (x, y, w, h), outer contour, what decided it."""

    mask: np.ndarray = field(repr=False)
    bbox: tuple[int, int, int, int]
    contour: np.ndarray = field(repr=False)  # (N, 2) int32 x, y
    scores: dict[str, float]
    placement: Placement | None = None  # with models: the known object fitted to it

    @property
    def area(self) -> int:
        return int(np.count_nonzero(self.mask))


@dataclass(frozen=True)
class Detection:
    """Accepted candidates, rejected ones with the reason, and seconds per stage."""

    candidates: tuple[Candidate, ...]
    rejected: tuple[tuple[Candidate, str], ...]
    timings: dict[str, float]
    table: TablePlane | None = None  # the table plane the thesis method fitted, if any


def make_candidate(mask: np.ndarray, scores: dict[str, float],
                   placement: Placement | None = None) -> Candidate:
    """A Candidate from a full-frame bool mask: box and largest outer contour computed here."""
    bounds = _bounds(mask)
    if bounds is None:
        return Candidate(mask=mask, bbox=(0, 0, 0, 0), contour=np.zeros((0, 2), np.int32),
                         scores=dict(scores, area=0.0), placement=placement)
    y0, y1, x0, x1 = bounds
    w, h = x1 - x0, y1 - y0
    crop = mask[y0:y1, x0:x1].astype(np.uint8)
    contours, _ = cv2.findContours(crop, cv2.RETR_EXTERNAL, cv2.CHAIN_APPROX_NONE,
                                   offset=(x0, y0))
    contour = max(contours, key=len).reshape(-1, 2).astype(np.int32)
    return Candidate(mask=mask, bbox=(x0, y0, w, h), contour=contour,
                     scores=dict(scores, area=float(cv2.countNonZero(crop))),
                     placement=placement)


def _hole_candidate(hole: DepthHole, **scores: float) -> Candidate:
    return make_candidate(hole.mask, scores)


def window_local_highlight(grey: np.ndarray, mask: np.ndarray, readings: np.ndarray,
                            config: DetectionConfig) -> float:
    """local_highlight(grey, mask, config) against the ring's pixels that have a depth
    reading (the table, not a dark neighbour without depth that would make any table pixel
    a "highlight"), computed inside the window that holds the ring."""
    if config.local_highlight_contrast <= 0:
        return 0.0
    rows, cols, _, ring_c = ring_window(mask)
    read = ring_c & readings[rows, cols]
    return local_highlight(grey[rows, cols], mask[rows, cols], config,
                           read if np.count_nonzero(read) >= 20 else ring_c)


def window_scores(grey: np.ndarray, hsv: np.ndarray, highlights: np.ndarray, cut: np.ndarray,
                   config: DetectionConfig) -> tuple[dict[str, float], np.ndarray, slice, slice]:
    """transparency_scores of `cut` computed inside the window that holds its ring (the
    same values as on the full frame: every crop the scores take, the cut's box grown by
    the boundary window or the highlight dilation, lies inside that window, or is clipped
    by the image where the window is); the ring inside the window and the window."""
    rows, cols, margin, ring_c = ring_window(cut)
    cut_c = cut[rows, cols]
    side = boundary_window(int(np.count_nonzero(cut_c)), config)
    if margin < max(side, config.highlight_dilation):  # never with the default config
        ring = np.zeros(cut.shape, bool)
        ring[rows, cols] = ring_c
        return transparency_scores(grey, hsv, highlights, cut, config, ring), ring_c, rows, cols
    scores = transparency_scores(grey[rows, cols], hsv[rows, cols], highlights[rows, cols],
                                 cut_c, config, ring_c)
    return scores, ring_c, rows, cols


def _detect_thesis(rgb: np.ndarray, depth: np.ndarray, K: np.ndarray, config: DetectionConfig,
                   models: tuple[PoseModel, ...], timings: dict[str, float]) -> Detection:
    """The thesis method, stage by stage (each timed): depth holes, the table, hole
    splitting, highlights, GrabCut, the transparency score, and with models the fit."""
    clock = time.perf_counter()
    holes = depth_holes(depth, config, config.min_area, config.min_contour_points,
                        exclude_blind=True)
    timings["candidates"] = time.perf_counter() - clock

    clock = time.perf_counter()
    plane = fit_table_plane(depth, K, config) if holes else None
    timings["plane"] = time.perf_counter() - clock

    clock = time.perf_counter()
    height = plane.height_map(depth, K) if plane is not None else None
    holes = split_holes(holes, rgb, height, config)
    timings["split"] = time.perf_counter() - clock

    clock = time.perf_counter()
    grey = cv2.cvtColor(rgb, cv2.COLOR_RGB2GRAY)
    highlights, threshold = highlight_mask(grey, config)
    lit, n_lit, rejected = _by_highlight(holes, grey, depth, K, plane, models, highlights,
                                         threshold, config)
    timings["highlights"] = time.perf_counter() - clock

    clock = time.perf_counter()
    # GrabCut may grow a hole (to the glass rims), never shrink it
    cuts = [grabcut_region(rgb, hole.mask, hole.bbox, config.thesis_seeding, config)
            for hole in lit]
    if config.grabcut_grows_only:
        cuts = [cut | hole.mask for cut, hole in zip(cuts, lit)]
    timings["grabcut"] = time.perf_counter() - clock

    clock = time.perf_counter()
    accepted, unseen = _classified(cuts, lit, n_lit, rgb, grey, depth, K, plane, highlights,
                                   threshold, config, rejected)
    if config.join_touching:
        accepted = _joined_when_touching(accepted)
    timings["classification"] = time.perf_counter() - clock

    if models and plane is not None:
        clock = time.perf_counter()
        accepted, rejected = _explained_by_models(accepted, unseen, rejected, plane, K, models,
                                                  config)
        timings["models"] = time.perf_counter() - clock
    return Detection(candidates=tuple(accepted), rejected=tuple(rejected), timings=timings,
                     table=plane)


def _by_highlight(holes: list[DepthHole], grey: np.ndarray, depth: np.ndarray, K: np.ndarray,
                  plane: TablePlane | None, models: tuple[PoseModel, ...],
                  highlights: np.ndarray, threshold: float, config: DetectionConfig
                  ) -> tuple[list[DepthHole], int, list[tuple[Candidate, str]]]:
    """The holes that go on to GrabCut — those holding a highlight first (their count is
    returned), then with models those without one but shaped like a known glass — and the
    rejected rest."""
    readings = ~invalid_depth_mask(depth)
    rejected: list[tuple[Candidate, str]] = []
    lit: list[DepthHole] = []
    unlit: list[DepthHole] = []  # with models: no highlight, but shaped like a known glass
    for hole in holes:
        if (holds_highlight(highlights, hole.mask, config)
                or window_local_highlight(grey, hole.mask, readings, config)):
            lit.append(hole)
        elif models and _unlit_glass(hole, grey, depth, K, plane, models, config):
            unlit.append(hole)
        else:
            rejected.append((_hole_candidate(hole, highlight=0.0,
                                             highlight_threshold=float(threshold)),
                             "no highlight"))
    return lit + unlit, len(lit), rejected


def _classified(cuts: list[np.ndarray], holes: list[DepthHole], n_lit: int, rgb: np.ndarray,
                grey: np.ndarray, depth: np.ndarray, K: np.ndarray, plane: TablePlane | None,
                highlights: np.ndarray, threshold: float, config: DetectionConfig,
                rejected: list[tuple[Candidate, str]]
                ) -> tuple[list[Candidate], list[Candidate]]:
    """The GrabCut regions that score as glass, and those that passed all but the
    see-through test for want of readings inside; the rest go to `rejected` with a reason."""
    hsv = cv2.cvtColor(rgb, cv2.COLOR_RGB2HSV)
    accepted: list[Candidate] = []
    unseen: list[Candidate] = []  # passed all but the see-through test, for want of readings
    for index, cut in enumerate(cuts):
        if not cut.any():  # GrabCut may shrink a hole to nothing (the thesis's own seeding)
            rejected.append((_hole_candidate(holes[index]), "empty after GrabCut"))
            continue
        scores, ring_c, rows, cols = window_scores(grey, hsv, highlights, cut, config)
        scores["highlight_threshold"] = float(threshold)
        reason = None
        score = scores["transparency"]
        if index >= n_lit:  # no highlight: its score lacks the HL term; the model fit decides
            scores["unlit"] = 1.0
        elif score <= config.transparency_threshold:
            reason = f"score {score:.2f} <= {config.transparency_threshold}"
        if config.see_through:
            dark = darkening(grey[rows, cols], cut[rows, cols], ring_c)
            scores["darkening"] = dark
            if plane is None:
                fraction, count = 0.0, 0
            else:
                fraction, count = see_through_fraction(depth, K, plane.normal, plane.offset,
                                                       cut, config)
            scores["see_through"], scores["depth_readings"] = fraction, float(count)
            if reason is None and fraction < config.min_see_through:
                reason = f"see-through {fraction:.2f} < {config.min_see_through}"
            if reason is None and dark > config.max_darkening:
                reason = f"darker than surroundings by {dark:.0f} > {config.max_darkening}"
        if (reason is None and config.base_on_table and plane is not None
                and not _stands_on(plane, cut, K)):
            reason = "base off the table"
        candidate = make_candidate(cut, scores)
        if reason is None:
            accepted.append(candidate)
        else:
            rejected.append((candidate, reason))
            if (plane is not None and reason.startswith("see-through")
                    and count < config.min_see_through_readings
                    and dark <= config.max_darkening and _stands_on(plane, cut, K)):
                unseen.append(candidate)  # no reading inside: no evidence either way
    return accepted, unseen


def _explained_by_models(accepted: list[Candidate], unseen: list[Candidate],
                         rejected: list[tuple[Candidate, str]], plane: TablePlane,
                         K: np.ndarray, models: tuple[PoseModel, ...], config: DetectionConfig
                         ) -> tuple[list[Candidate], list[tuple[Candidate, str]]]:
    """The accepted silhouettes explained by the known glass objects: joined where parts of
    one, split where several overlap, rejected where none fits; unseen ones a model fits
    taken in."""
    fits = [explain_silhouette(c.mask, c.bbox, plane, K, models, config) for c in accepted]
    if config.join_parts:
        accepted, fits, joined = joined_parts(accepted, fits, plane, K, models, config,
                                              unseen if config.join_unseen else ())
        unseen = [c for c in unseen if not any(c is j for j in joined)]
    else:
        joined = []
    for candidate in unseen:  # no reading inside, but a known glass object's shape
        fit = explain_silhouette(candidate.mask, candidate.bbox, plane, K, models, config)
        if fit.iou >= config.unseen_min_fit and len(fit.pieces) == 1:
            accepted.append(make_candidate(candidate.mask, dict(candidate.scores, unseen=1.0)))
            fits.append(fit)
            joined.append(candidate)
    rejected = [(c, why) for c, why in rejected if not any(c is j for j in joined)]
    explained: list[Candidate] = []
    for candidate, fit in zip(accepted, fits):
        needed = (config.unlit_min_fit if candidate.scores.get("unlit")
                  else config.overlap_min_fit)
        pieces, why = split_by_fit(candidate, fit, needed)
        explained += pieces
        rejected += [why] if why else []
    return explained, rejected


def split_by_fit(candidate: Candidate, fit: ModelFit, needed: float
                 ) -> tuple[list[Candidate], tuple[Candidate, str] | None]:
    """A silhouette after the known objects' fit: its pieces, one an object (or itself
    whole), each with its placement; or none and the silhouette rejected, with the reason,
    where the fit's IoU is under `needed`."""
    scores = dict(candidate.scores, model_fit=fit.iou)
    if fit.iou < needed:
        return [], (make_candidate(candidate.mask, scores),
                    f"no glass model fits (IoU {fit.iou:.2f})")
    if len(fit.pieces) == 1:
        return [make_candidate(candidate.mask, scores,
                               fit.placements[0] if fit.placements else None)], None
    pieces = dict(scores, overlap_pieces=float(len(fit.pieces)))
    return [make_candidate(piece, pieces, placement)
            for piece, placement in zip(fit.pieces, fit.placements)], None


def joined_parts(candidates: list[Candidate], fits: list, plane: TablePlane, K: np.ndarray,
                  models: tuple[PoseModel, ...], config: DetectionConfig,
                  unseen: Sequence[Candidate] = ()
                  ) -> tuple[list[Candidate], list, list[Candidate]]:
    """A silhouette no known object fits, joined to the accepted one above or below it when
    one object explains the two together: the sensor can see a goblet's bowl and its foot
    as holes but not the thin stem between them. It may also join one of `unseen` (pieces
    rejected only for want of a reading to see through: a thin test tube's upper part,
    its hole broken by the readings through its middle). A silhouette fitted less well
    than `join_weak_fit` joins where one object explains the two better than either
    alone. Also returns the `unseen` pieces it used."""
    candidates, fits, spare, used = list(candidates), list(fits), list(unseen), []
    changed = True
    while changed:
        changed = False
        for i, fit in enumerate(fits):
            if fit.iou >= max(config.overlap_min_fit, config.join_weak_fit):
                continue
            for j in range(len(candidates) + len(spare)):
                other = candidates[j] if j < len(candidates) else spare[j - len(candidates)]
                if j == i or not _stacked(candidates[i].bbox, other.bbox):
                    continue
                union = candidates[i].mask | other.mask
                base = candidates[j] if j < len(candidates) else candidates[i]
                joined = make_candidate(union, dict(base.scores,
                                                    pieces=base.scores.get("pieces", 1.0) + 1.0))
                joined_fit = explain_silhouette(union, joined.bbox, plane, K, models, config)
                alone = max(fit.iou, fits[j].iou if j < len(candidates) else 0.0)
                better = fit.iou < config.overlap_min_fit or joined_fit.iou > alone
                if (joined_fit.iou >= config.overlap_min_fit and len(joined_fit.pieces) == 1
                        and better):
                    keep = [k for k in range(len(candidates)) if k not in (i, j)]
                    candidates = [candidates[k] for k in keep] + [joined]
                    fits = [fits[k] for k in keep] + [joined_fit]
                    if any(other is c for c in spare):
                        spare = [c for c in spare if c is not other]
                        used.append(other)
                    changed = True
                    break
            if changed:
                break
    return candidates, fits, used


def _stacked(a: tuple[int, int, int, int], b: tuple[int, int, int, int]) -> bool:
    """Whether two boxes (x, y, w, h) stand one above the other: their columns overlap by a
    quarter of the narrower one's width (a foot seen from the side sits off its bowl) and
    the gap between them is under the taller's height."""
    overlap = min(a[0] + a[2], b[0] + b[2]) - max(a[0], b[0])
    gap = max(a[1], b[1]) - min(a[1] + a[3], b[1] + b[3])
    return overlap >= 0.25 * min(a[2], b[2]) and gap <= max(a[3], b[3])


def _unlit_glass(hole: DepthHole, grey: np.ndarray, depth: np.ndarray, K: np.ndarray,
                 plane: TablePlane | None, models: tuple[PoseModel, ...],
                 config: DetectionConfig) -> bool:
    """Whether a hole without highlight may still be glass: not darker than its
    surroundings, its readings on the table behind, and a known glass object's shape (the
    cheap tests first: GrabCut is not spent on the holes of dark objects)."""
    if plane is None:
        return False
    rows, cols, _, ring_c = ring_window(hole.mask)
    if darkening(grey[rows, cols], hole.mask[rows, cols], ring_c) > config.max_darkening:
        return False
    fraction, _ = see_through_fraction(depth, K, plane.normal, plane.offset, hole.mask, config)
    if fraction < config.min_see_through:
        return False
    fit = explain_silhouette(hole.mask, hole.bbox, plane, K, models, config)
    return fit.iou >= config.unlit_min_fit


def _stands_on(plane: TablePlane, mask: np.ndarray, K: np.ndarray) -> bool:
    """Whether the silhouette's base (the middle of its lowest rows) is over the table: the
    baseline's test, at the point where an upright object meets the table."""
    rows, cols = np.nonzero(mask)
    base = rows >= rows.max() - 2
    return plane.contains_pixel(float(cols[base].mean()), float(rows.max()), K)


def _joined_when_touching(candidates: list[Candidate]) -> list[Candidate]:
    """Accepted silhouettes that touch joined into one: GrabCut grows each piece of a glass
    object whose hole the sensor broke (a goblet's bowl and base) out to the same rims."""
    if not candidates:
        return []
    grown = [cv2.dilate(c.mask.astype(np.uint8), _JOIN_KERNEL) > 0 for c in candidates]
    n = len(candidates)
    touching = np.zeros((n, n), bool)  # the kernel is symmetric: i's grown mask meets j iff
    for i in range(n):  # j's meets i, so one triangle is enough
        for j in range(i + 1, n):
            touching[i, j] = np.any(grown[i] & candidates[j].mask)
    _, group = connected_components(touching, directed=False)
    members: dict[int, list[Candidate]] = {}
    for i, candidate in enumerate(candidates):  # groups in the order of their first member
        members.setdefault(int(group[i]), []).append(candidate)
    out = []
    for joined in members.values():
        if len(joined) == 1:
            out.append(joined[0])
            continue
        largest = max(joined, key=lambda c: c.area)
        out.append(make_candidate(np.logical_or.reduce([c.mask for c in joined]),
                                  dict(largest.scores, pieces=float(len(joined)))))
    return out


_JOIN_KERNEL = np.ones((7, 7), np.uint8)  # pieces within 3 px of each other touch


def _detect_lysenkov(rgb: np.ndarray, depth: np.ndarray, K: np.ndarray,
                     config: DetectionConfig, timings: dict[str, float]) -> Detection:
    clock = time.perf_counter()
    holes = depth_holes(depth, config, config.baseline_min_area)
    timings["candidates"] = time.perf_counter() - clock

    clock = time.perf_counter()
    plane = fit_table_plane(depth, K, config) if holes else None
    rejected: list[tuple[Candidate, str]] = []
    on_table: list[DepthHole] = []
    for hole in holes:
        x0, y0, w, h = hole.bbox
        ys, xs = np.nonzero(hole.mask[y0:y0 + h, x0:x0 + w])
        ys, xs = ys + y0, xs + x0  # the same pixels, in the same order, as on the full frame
        if plane is not None and plane.contains_pixel(float(xs.mean()), float(ys.mean()), K):
            on_table.append(hole)
        else:
            rejected.append((_hole_candidate(hole), "off the table"))
    timings["plane"] = time.perf_counter() - clock

    clock = time.perf_counter()
    accepted: list[Candidate] = []
    for hole in on_table:
        cut = grabcut_region(rgb, hole.mask, hole.bbox, "lysenkov", config)
        if cut.any():
            accepted.append(make_candidate(cut, {}))
        else:
            rejected.append((_hole_candidate(hole), "empty after GrabCut"))
    timings["grabcut"] = time.perf_counter() - clock
    return Detection(candidates=tuple(accepted), rejected=tuple(rejected), timings=timings,
                     table=plane)


def detect(rgb: np.ndarray, depth: np.ndarray, K: np.ndarray, method: str = "thesis",
           config: DetectionConfig | None = None,
           models: Sequence[PoseModel] = ()) -> Detection:
    """Transparent objects in one RGB-D frame by `method` ("thesis" or "lysenkov").

    `models`: upright models of the glass objects that may be on the table; with them the
    thesis method splits silhouettes of overlapping glass (`model_fit.py`). Without,
    detection is model-free, as in the thesis.
    """
    if method not in METHODS:
        raise ValueError(f"method must be one of {METHODS}, got {method!r}")
    if config is not None and not isinstance(config, DetectionConfig):
        raise TypeError(f"config must be a DetectionConfig, got {type(config).__name__}")
    check_rgbd(rgb, depth, K)
    config = config or DetectionConfig()
    models = checked_models(models)
    K = np.asarray(K, dtype=np.float64)
    start = time.perf_counter()
    timings: dict[str, float] = {}
    if method == "thesis":
        result = _detect_thesis(rgb, depth, K, config, models, timings)
    else:
        result = _detect_lysenkov(rgb, depth, K, config, timings)
    timings["total"] = time.perf_counter() - start
    return result
