"""Spatially correlated random fields: real Kinect holes come in blobs, not salt and pepper."""

from __future__ import annotations

import numpy as np
from scipy.special import ndtr, ndtri


class CorrelatedField:
    """A uniform-on-[0, 1] random field correlated over ~`blob_px` pixels, sampled where asked.

    A coarse grid of standard normals is interpolated bilinearly and rescaled to unit
    variance at every pixel, so thresholding it at p marks a fraction p of the pixels,
    in blobs. Only the pixels asked for are computed.
    """

    def __init__(self, shape: tuple[int, int], blob_px: int, rng: np.random.Generator) -> None:
        height, width = shape
        self._blob = float(blob_px)
        self._grid = rng.standard_normal((height // blob_px + 2, width // blob_px + 2),
                                         dtype=np.float32)

    def at(self, rows: np.ndarray, cols: np.ndarray) -> np.ndarray:
        r = rows.astype(np.float32) / self._blob
        c = cols.astype(np.float32) / self._blob
        r0, c0 = r.astype(np.int32), c.astype(np.int32)
        fr, fc = r - r0, c - c0
        g = self._grid
        w00, w01, w10, w11 = (1 - fr) * (1 - fc), (1 - fr) * fc, fr * (1 - fc), fr * fc
        value = (w00 * g[r0, c0] + w01 * g[r0, c0 + 1] + w10 * g[r0 + 1, c0]
                 + w11 * g[r0 + 1, c0 + 1])
        value /= np.sqrt(w00 ** 2 + w01 ** 2 + w10 ** 2 + w11 ** 2)
        return ndtr(value).astype(np.float32)


# Inverse-CDF table: a uniform 16-bit draw picks a standard-normal quantile. Four times
# cheaper than Generator.standard_normal for a frame's worth of noise; tails end at ±4.3σ.
_NORMAL_QUANTILES = ndtri((np.arange(65536) + 0.5) / 65536).astype(np.float32)


def standard_normal(rng: np.random.Generator, shape: tuple[int, ...]) -> np.ndarray:
    """float32 standard-normal noise of `shape`, drawn from `rng`."""
    count = int(np.prod(shape))
    draws = np.frombuffer(rng.bytes(2 * count), dtype=np.uint16)
    return _NORMAL_QUANTILES[draws].reshape(shape)
