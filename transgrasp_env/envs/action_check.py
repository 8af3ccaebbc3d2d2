"""Bad actions, treated as Gymnasium's conventions ask: NaN/inf is an error, out of bounds
is clipped to the action space (one compiled pass: it runs at every step)."""

from __future__ import annotations

import numpy as np
from numba import njit


@njit(cache=True, nogil=True)
def clipped_if_finite(action, low, high):
    """(`action` clipped to [low, high], True), or (undefined, False) if any entry is NaN/inf."""
    out = np.empty_like(action)
    for i in range(len(action)):
        value = action[i]
        if not np.isfinite(value):
            return out, False
        out[i] = min(max(value, low[i]), high[i])
    return out, True
