"""The BOP benchmark's pose errors: MSSD (mm, in 3-D) and MSPD (px, in the image), each the
smallest over the object's symmetries of the largest vertex displacement, and recall at the
BOP thresholds (their mean: AR_MSSD, AR_MSPD).

A continuous symmetry (an axis and an offset, as `models_info.json` lists it) is taken in
steps small enough that the farthest vertex moves at most 1 % of the diameter between two;
discrete symmetries (4×4, mm) combine with it.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from scipy.spatial.transform import Rotation

MSSD_THRESHOLDS = np.arange(0.05, 0.51, 0.05)  # of the object's diameter
MSPD_THRESHOLDS = np.arange(5, 51, 5)  # px at 640 wide, scaled with the image width


def symmetries(info: dict, vertices: np.ndarray) -> np.ndarray:
    """(S, 4, 4) transforms (mm) under which the model looks the same, identity first."""
    discrete = [np.eye(4)] + [np.asarray(m, float).reshape(4, 4)
                              for m in info.get("symmetries_discrete", [])]
    continuous = [np.eye(4)]
    radius = float(np.max(np.linalg.norm(vertices, axis=1))) or 1.0
    for symmetry in info.get("symmetries_continuous", []):
        axis = np.asarray(symmetry["axis"], float)
        offset = np.asarray(symmetry.get("offset", [0, 0, 0]), float)
        step = 0.01 * float(info["diameter"]) / radius
        steps = int(np.ceil(2 * np.pi / step))
        for angle in np.arange(1, steps) * 2 * np.pi / steps:
            transform = np.eye(4)
            transform[:3, :3] = Rotation.from_rotvec(axis / np.linalg.norm(axis)
                                                     * angle).as_matrix()
            transform[:3, 3] = offset - transform[:3, :3] @ offset
            continuous.append(transform)
    return np.array([d @ c for d in discrete for c in continuous])


def mssd(estimate: np.ndarray, truth: np.ndarray, vertices: np.ndarray,
         syms: np.ndarray) -> float:
    """Maximum symmetry-aware surface distance (mm) between two 4×4 model-to-camera poses
    (translations in mm) over the model's `vertices` (mm)."""
    moved = vertices @ estimate[:3, :3].T + estimate[:3, 3]
    best = np.inf
    for symmetry in syms:
        pose = truth @ symmetry
        best = min(best, float(np.max(np.linalg.norm(
            moved - (vertices @ pose[:3, :3].T + pose[:3, 3]), axis=1))))
    return best


def mspd(estimate: np.ndarray, truth: np.ndarray, vertices: np.ndarray, syms: np.ndarray,
         K: np.ndarray) -> float:
    """Maximum symmetry-aware projection distance (px) of the two poses' vertices."""
    def project(pose: np.ndarray) -> np.ndarray:
        points = vertices @ pose[:3, :3].T + pose[:3, 3]
        pixels = points @ np.asarray(K, float).T
        return pixels[:, :2] / pixels[:, 2:]

    seen = project(estimate)
    return min(float(np.max(np.linalg.norm(seen - project(truth @ s), axis=1))) for s in syms)


def recall_curve(errors: Sequence[Sequence[tuple[float, float]]], n_truth: int,
                 thresholds: np.ndarray) -> np.ndarray:
    """Recall at each threshold: per image and object, the estimates (score, error against
    each true instance) matched greedily by score to the true instance with the smallest
    error under the threshold, each instance once; `errors` holds, per (image, object), a
    list of (score, errors to its instances) pairs, of which the `len(instances)` best scored
    count (BOP's top N). Divided by `n_truth` instances."""
    matched = np.zeros(len(thresholds))
    for group in errors:
        instances = len(group[0][1]) if group else 0
        ranked = sorted(group, key=lambda item: -item[0])[:instances]  # BOP: the top N
        for k, threshold in enumerate(thresholds):
            taken: set[int] = set()
            for _, to_truth in ranked:
                free = [(e, j) for j, e in enumerate(to_truth) if j not in taken and e < threshold]
                if free:
                    taken.add(min(free)[1])
            matched[k] += len(taken)
    return matched / max(n_truth, 1)
