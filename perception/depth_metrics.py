"""Depth-completion scores as TransCG defines them: per image over the pixels where the
ground truth is valid (optionally inside a mask), RMSE and MAE in metres, REL, and the
share of pixels within a ratio threshold δ of the truth."""

from __future__ import annotations

import numpy as np

THRESHOLDS = (1.05, 1.10, 1.25)


def depth_errors(prediction: np.ndarray, truth: np.ndarray, mask: np.ndarray | None = None
                 ) -> dict[str, float] | None:
    """RMSE, REL, MAE, δ1.05/δ1.10/δ1.25 (shares) and coverage over the pixels where the
    truth is valid (> 0 and finite) and `mask` holds; the prediction is scored where it
    gives a value (coverage: that share of those pixels). None where no pixel counts."""
    truth = np.asarray(truth, np.float64)
    prediction = np.asarray(prediction, np.float64)
    counted = np.isfinite(truth) & (truth > 0)
    if mask is not None:
        counted &= np.asarray(mask, bool)
    if not counted.any():
        return None
    given = counted & np.isfinite(prediction) & (prediction > 0)
    coverage = float(given.sum() / counted.sum())
    if not given.any():
        return {"coverage": 0.0}
    d, t = prediction[given], truth[given]
    ratio = np.maximum(d / t, t / d)
    errors = {"rmse": float(np.sqrt(np.mean((d - t) ** 2))),
              "rel": float(np.mean(np.abs(d - t) / t)), "mae": float(np.mean(np.abs(d - t))),
              "coverage": coverage}
    errors.update({f"delta_{k:.2f}": float(np.mean(ratio < k)) for k in THRESHOLDS})
    return errors
