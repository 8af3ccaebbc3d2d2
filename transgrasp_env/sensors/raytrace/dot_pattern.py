"""The projector's fixed pseudo-random dot pattern, in the IR camera's pixel grid."""

from __future__ import annotations

import numpy as np


def dot_pixels(width: int, height: int, spacing: float, seed: int,
               margin_left: float, margin_right: float) -> np.ndarray:
    """(N, 2) dot centres (u, v) in pixels, uniformly random (no row or column repeats, so
    a window's dots match in one place only), one per `spacing`² pixels on average, over
    [−margin_left, width + margin_right) × [−spacing, height + spacing), fixed by `seed`."""
    rng = np.random.default_rng(seed)
    low = np.array([-margin_left, -spacing])
    high = np.array([width + margin_right, height + spacing])
    count = int(np.prod(high - low) / spacing ** 2)
    return rng.uniform(low, high, (count, 2)) - 0.5
