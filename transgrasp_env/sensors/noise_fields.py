"""Spatially correlated random fields: real Kinect holes come in blobs, not salt and pepper."""

from __future__ import annotations

import numpy as np
from scipy.special import ndtr, ndtri

# The standard normal CDF on [−8, 8] in steps of 1/512, interpolated linearly (error < 2e-7).
# The depth model's hole decisions are made on these values, so they are what a frame of a
# given seed is: keep the table and its interpolation as they are.
_CDF_STEPS_PER_SIGMA = 512
_CDF_RANGE = 8
_CDF_TABLE = ndtr(np.arange(-_CDF_RANGE * _CDF_STEPS_PER_SIGMA,
                            _CDF_RANGE * _CDF_STEPS_PER_SIGMA + 2) / _CDF_STEPS_PER_SIGMA)


def normal_cdf(value: np.ndarray) -> np.ndarray:
    """Φ(value), float64, from the table interpolated linearly; 0 or 1 beyond ±8σ, NaN stays NaN."""
    position = np.asarray(value, np.float64) + float(_CDF_RANGE)
    position *= float(_CDF_STEPS_PER_SIGMA)
    end = 2 * _CDF_RANGE * _CDF_STEPS_PER_SIGMA
    outside = ~(position > 0.0)
    outside |= position >= end
    any_outside = bool(outside.any())  # (rare: beyond ±8σ, or NaN)
    at = np.where(outside, 0.0, position) if any_outside else position
    k = at.astype(np.intp)
    t = at - k
    below = _CDF_TABLE[k]
    k += 1
    cdf = _CDF_TABLE[k]
    cdf -= below
    cdf *= t
    cdf += below
    if any_outside:
        cdf[position <= 0.0] = 0.0
        cdf[position >= end] = 1.0
        cdf[np.isnan(position)] = np.nan
    return cdf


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
        # the bilinear weights are products of a row and a column factor, and so is the
        # rescaling (√(w00² + w01² + w10² + w11²) = √((1−fr)² + fr²) · √((1−fc)² + fc²)):
        # both tabulated per position within a grid cell
        self._period = int(blob_px)
        self._frac = np.arange(self._period) / self._blob
        self._norm = 1.0 / np.sqrt((1.0 - self._frac) ** 2 + self._frac ** 2)

    def at(self, rows: np.ndarray, cols: np.ndarray) -> np.ndarray:
        """(N,) float32 field values at pixels (rows, cols)."""
        rows, cols = np.asarray(rows, np.intp), np.asarray(cols, np.intp)
        period, grid_width = self._period, self._grid.shape[1]
        r0, c0 = rows // period, cols // period
        rk, ck = rows - r0 * period, cols - c0 * period  # (np.divmod is ten times slower)
        grid = self._grid.ravel()
        corner = r0 * grid_width
        corner += c0
        fr, fc = self._frac[rk], self._frac[ck]
        gc = 1.0 - fc
        top = gc * grid[corner] + fc * grid[corner + 1]
        corner += grid_width
        bottom = gc * grid[corner] + fc * grid[corner + 1]
        value = (1.0 - fr) * top
        value += fr * bottom
        value *= self._norm[rk] * self._norm[ck]
        return normal_cdf(value).astype(np.float32)


# Inverse-CDF table: a uniform 16-bit draw picks a standard-normal quantile. Four times
# cheaper than Generator.standard_normal for a frame's worth of noise; tails end at ±4.3σ.
NORMAL_QUANTILES = ndtri((np.arange(65536) + 0.5) / 65536).astype(np.float32)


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
