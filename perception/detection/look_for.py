"""Look for one known glass object the detection did not find: glass hidden in another's
silhouette, which a task that names the object says is on the table."""

from __future__ import annotations

import itertools
from collections.abc import Sequence

import numpy as np

from perception.detection.config import DetectionConfig
from perception.detection.detector import Candidate, Detection, _stacked, make_candidate
from perception.detection.model_fit import explain_with, rank_models
from perception.detection.table_plane import TablePlane
from perception.pose_model import PoseModel

MAX_JOINED = 3  # pieces joined at most


def look_for(detection: Detection, K: np.ndarray, models: Sequence[PoseModel], name: str,
             config: DetectionConfig | None = None) -> Detection:
    """`detection` (made with `models`) with an object `name` split off the accepted
    silhouette whose objects explain it best with one (`model_fit.explain_with`: for a
    smaller gain than detection asks of glass nothing named), where no candidate was
    fitted as `name`; where none hides one, with the pieces it may be broken into joined
    (`_joined_as`). The same `detection` where one was found, or nothing shows one."""
    config = config or DetectionConfig()
    models = tuple(models)
    wanted = [m for m in models if m.name == name]
    if not wanted:
        raise ValueError(f"{name!r} is not among the models {[m.name for m in models]}")
    plane = detection.table
    if plane is None or any(c.placement is not None and c.placement.model.name == name
                            for c in detection.candidates):
        return detection
    K = np.asarray(K, dtype=np.float64)
    best = None
    for index, candidate in enumerate(detection.candidates):
        fit = explain_with(candidate.mask, candidate.bbox, plane, K, models, wanted[0], config)
        if fit is not None and (best is None or fit.iou > best[1].iou):
            best = (index, fit)
    if best is None:
        return _joined_as(detection, plane, K, models, wanted[0], config)
    index, fit = best
    scores = dict(detection.candidates[index].scores, model_fit=fit.iou,
                  overlap_pieces=float(len(fit.pieces)), looked_for=1.0)
    pieces = tuple(make_candidate(piece, scores, placement)
                   for piece, placement in zip(fit.pieces, fit.placements))
    candidates = detection.candidates[:index] + pieces + detection.candidates[index + 1:]
    return Detection(candidates=candidates, rejected=detection.rejected,
                     timings=detection.timings, table=plane)


def _joined_as(detection: Detection, plane: TablePlane, K: np.ndarray,
               models: tuple[PoseModel, ...], model: PoseModel, config: DetectionConfig
               ) -> Detection:
    """`detection` with the pieces `model` is seen broken into joined into one candidate
    fitted as it: up to `MAX_JOINED` silhouettes, accepted or rejected, each standing above
    or below another, whose union `model` fits best of all `models` and with IoU at least
    `look_for_join_min_fit` (the best such union). The Kinect breaks a thin tube's hole,
    or a graduated cylinder's before a steel flask, into pieces each too small or too
    unlike any model to pass alone. The same `detection` where no pieces join so."""
    pieces: list[Candidate] = [c for c in detection.candidates]
    pieces += [c for c, _ in detection.rejected]
    pieces = [c for c in pieces if c.area >= config.baseline_min_area]  # not speckle
    best = None
    for size in range(2, MAX_JOINED + 1):
        for group in itertools.combinations(pieces, size):
            if not all(any(_stacked(a.bbox, b.bbox) for b in group if b is not a)
                       for a in group):
                continue
            union = np.logical_or.reduce([c.mask for c in group])
            joined = make_candidate(union, {})
            ranked = rank_models(union, joined.bbox, plane, K, models, config)
            if (ranked and ranked[0].model.name == model.name
                    and ranked[0].iou >= config.look_for_join_min_fit
                    and (best is None or ranked[0].iou > best[2].iou)):
                best = (group, union, ranked[0])
    if best is None:
        return detection
    group, union, placement = best
    scores = dict(model_fit=placement.iou, pieces=float(len(group)), looked_for=1.0)
    candidates = tuple(c for c in detection.candidates if not any(c is g for g in group))
    rejected = tuple((c, why) for c, why in detection.rejected if not any(c is g for g in group))
    return Detection(candidates=candidates + (make_candidate(union, scores, placement),),
                     rejected=rejected, timings=detection.timings, table=plane)
