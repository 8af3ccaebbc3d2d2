"""Spatially correlated random fields: real Kinect holes come in blobs, not salt and pepper."""

from __future__ import annotations

import numpy as np
from numba import njit
from scipy.special import ndtr, ndtri

# The standard normal CDF on [−8, 8] in steps of 1/512, interpolated linearly (error < 2e-7):
# a table look-up is several times cheaper than erfc per pixel.
_CDF_STEPS_PER_SIGMA = 512
_CDF_RANGE = 8
_CDF_TABLE = ndtr(np.arange(-_CDF_RANGE * _CDF_STEPS_PER_SIGMA,
                            _CDF_RANGE * _CDF_STEPS_PER_SIGMA + 2) / _CDF_STEPS_PER_SIGMA)


@njit(cache=True, nogil=True, error_model="numpy")
def _normal_cdf(value, table, steps_per_sigma, sigma_range):
    """Φ(value) from the table (linear interpolation), 0 or 1 beyond ±sigma_range."""
    position = (value + sigma_range) * steps_per_sigma
    if not position > 0.0:  # NaN stays NaN, as with Φ itself
        return 0.0 if position <= 0.0 else np.nan
    if position >= 2 * sigma_range * steps_per_sigma:
        return 1.0
    k = int(position)
    t = position - k
    return table[k] + t * (table[k + 1] - table[k])


@njit(cache=True, nogil=True, error_model="numpy")
def _field_at(grid: np.ndarray, blob: float, rows: np.ndarray, cols: np.ndarray,
              cdf_table: np.ndarray, steps_per_sigma: float, sigma_range: float) -> np.ndarray:
    """Bilinear interpolation of `grid` at (rows, cols) / blob, rescaled to unit variance,
    mapped through the normal CDF.

    The weights are products of a row and a column factor, and so is the rescaling
    (√(w00² + w01² + w10² + w11²) = √((1−fr)² + fr²) · √((1−fc)² + fc²)): both are
    tabulated per grid row and column position once.
    """
    period = int(blob)
    frac = np.arange(period) / blob
    norm = 1.0 / np.sqrt((1.0 - frac) ** 2 + frac ** 2)
    out = np.empty(len(rows), np.float32)
    for i in range(len(rows)):
        r0, rk = divmod(rows[i], period)
        c0, ck = divmod(cols[i], period)
        fr, fc = frac[rk], frac[ck]
        top = (1.0 - fc) * grid[r0, c0] + fc * grid[r0, c0 + 1]
        bottom = (1.0 - fc) * grid[r0 + 1, c0] + fc * grid[r0 + 1, c0 + 1]
        value = ((1.0 - fr) * top + fr * bottom) * (norm[rk] * norm[ck])
        out[i] = _normal_cdf(value, cdf_table, steps_per_sigma, sigma_range)
    return out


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
        return _field_at(self._grid, self._blob, np.ascontiguousarray(rows),
                         np.ascontiguousarray(cols), _CDF_TABLE, float(_CDF_STEPS_PER_SIGMA),
                         float(_CDF_RANGE))


# Inverse-CDF table: a uniform 16-bit draw picks a standard-normal quantile. Four times
# cheaper than Generator.standard_normal for a frame's worth of noise; tails end at ±4.3σ.
NORMAL_QUANTILES = ndtri((np.arange(65536) + 0.5) / 65536).astype(np.float32)
_NORMAL_QUANTILES = NORMAL_QUANTILES


def normal_draws(rng: np.random.Generator, count: int) -> np.ndarray:
    """(count,) uint16 uniform draws from `rng`; NORMAL_QUANTILES[draws] is standard normal.

    Kernels that consume a frame's worth of noise look the quantiles up themselves, which
    spares a full-frame float32 temporary.
    """
    return np.frombuffer(rng.bytes(2 * count), dtype=np.uint16)


def standard_normal(rng: np.random.Generator, shape: tuple[int, ...]) -> np.ndarray:
    """float32 standard-normal noise of `shape`, drawn from `rng`."""
    count = int(np.prod(shape))
    return NORMAL_QUANTILES[normal_draws(rng, count)].reshape(shape)
