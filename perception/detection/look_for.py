"""Look for one known glass object the detection did not find: glass hidden in another's
silhouette, which a task that names the object says is on the table."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from perception.detection.config import DetectionConfig
from perception.detection.detector import Detection, make_candidate
from perception.detection.model_fit import explain_with
from perception.pose_model import PoseModel


def look_for(detection: Detection, K: np.ndarray, models: Sequence[PoseModel], name: str,
             config: DetectionConfig | None = None) -> Detection:
    """`detection` (made with `models`) with an object `name` split off the accepted
    silhouette whose objects explain it best with one (`model_fit.explain_with`: for a
    smaller gain than detection asks of glass nothing named), where no candidate was
    fitted as `name`. The same `detection` where one was, or no silhouette hides one."""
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
        return detection
    index, fit = best
    scores = dict(detection.candidates[index].scores, model_fit=fit.iou,
                  overlap_pieces=float(len(fit.pieces)), looked_for=1.0)
    pieces = tuple(make_candidate(piece, scores, placement)
                   for piece, placement in zip(fit.pieces, fit.placements))
    candidates = detection.candidates[:index] + pieces + detection.candidates[index + 1:]
    return Detection(candidates=candidates, rejected=detection.rejected,
                     timings=detection.timings, table=plane)
