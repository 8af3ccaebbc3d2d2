"""Depth registered from the IR camera to the colour camera beside it, as a Kinect's
firmware does: every reading moved to where the colour camera sees that point (onto the
two pixels it falls between), the nearest kept. The colour camera sees a little around the side of near things that the IR
camera cannot: those pixels get no reading (the thin holes along occlusion edges)."""

from __future__ import annotations

import numpy as np


def register_depth(depth_ir: np.ndarray, K_ir: np.ndarray, K_colour: np.ndarray,
                   colour_from_ir: np.ndarray, shape: tuple[int, int]) -> np.ndarray:
    """(H, W) float32 depth in the colour camera (NaN: no reading) from IR-camera depth."""
    rows, cols = np.nonzero(np.isfinite(depth_ir))
    z = depth_ir[rows, cols].astype(np.float64)
    points = (np.linalg.inv(K_ir) @ np.vstack([cols, rows, np.ones(len(z))])) * z
    moved = colour_from_ir[:3, :3] @ points + colour_from_ir[:3, 3:4]
    ahead = moved[2] > 1e-6
    pixels = K_colour @ moved[:, ahead]
    # each reading covers the two columns either side of where it lands (a reading falls
    # between pixels: rounding to one would leave gaps wherever the shift is near ½ px)
    column = pixels[0] / pixels[2]
    u = np.concatenate([np.floor(column), np.ceil(column)]).astype(np.intp)
    v = np.tile(np.rint(pixels[1] / pixels[2]).astype(np.intp), 2)
    z = np.tile(moved[2, ahead], 2)
    height, width = shape
    inside = (u >= 0) & (u < width) & (v >= 0) & (v < height)
    out = np.full(height * width, np.inf)
    np.minimum.at(out, v[inside] * width + u[inside], z[inside])
    out[np.isinf(out)] = np.nan
    return out.reshape(shape).astype(np.float32)
