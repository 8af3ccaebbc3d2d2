"""The Kinect v1 depth model, one documented step a function.

Each step takes the depth image (float32 metres, NaN = no reading) and returns a new one
or a mask; `apply_depth_model` runs them in the sensor's order. Steps that concern a few
pixels (glass, shiny or dark objects, edges, dropouts) work on those pixels only: the
model must cost well under the rendering. All randomness comes from the Generator
handed in.
"""

from __future__ import annotations

from concurrent.futures import Future
from dataclasses import dataclass

import cv2
import numpy as np
from numba import njit

from transgrasp_env.objects import OPTICAL_CLASSES
from transgrasp_env.sensors.kinect_config import KinectConfig
from transgrasp_env.sensors.noise_fields import (NORMAL_QUANTILES, CorrelatedField, normal_draws,
                                                 standard_normal)

GLASS, ABSORBER, SPECULAR, DIFFUSE = (OPTICAL_CLASSES.index(c) for c in
                                      ("glass", "absorber", "specular", "diffuse"))
NO_SURFACE = 255  # optical-class code of pixels that see nothing


@dataclass(frozen=True)
class SurfaceInputs:
    """What the depth model needs to know about one frame."""

    depth: np.ndarray  # (H, W) float32 m, first surface incl. glass, NaN = nothing
    depth_behind_glass: np.ndarray  # (H, W) float32 m, first non-glass surface
    optical_class: np.ndarray  # (H, W) uint8 codes (index into OPTICAL_CLASSES, 255 = none)
    shiny_rows: np.ndarray  # (N,) pixels of glass and specular surfaces ...
    shiny_cols: np.ndarray
    shiny_cos: np.ndarray  # (N,) ... |cos| of view ray vs normal there (NaN: unknown)
    shiny_thin: np.ndarray  # (N,) bool: glass with a wall of at most config.thin_wall
    fx: float  # px, focal length of the rendered image (the projector's geometry)
    vga_scale: float = 1.0  # rendered width / 640: pixel sizes in the config are VGA pixels


_KEEP, _HOLE, _THROUGH = 0, 1, 2


@njit(cache=True, nogil=True, error_model="numpy")
def _shiny_outcome(cls, rows, cols, shiny_cos, thin, chance, glass_code, glass_hole,
                   glass_hole_grazing, glass_hole_thin, mirror_cos, specular_hole_elsewhere):
    """Per shiny pixel: _KEEP, _HOLE (no reading) or _THROUGH (glass: reads what is behind)."""
    state = np.zeros(len(rows), np.uint8)
    for i in range(len(rows)):
        cos = shiny_cos[i]
        if np.isnan(cos):
            cos = 1.0
        if cls[rows[i], cols[i]] == glass_code:
            p_hole = glass_hole + (glass_hole_grazing - glass_hole) * (1.0 - cos) ** 2
            if thin[i] and p_hole < glass_hole_thin:
                p_hole = glass_hole_thin
            state[i] = _HOLE if chance[i] < p_hole else _THROUGH
        elif cos > mirror_cos or chance[i] < specular_hole_elsewhere:
            state[i] = _HOLE
    return state


@njit(cache=True, nogil=True, error_model="numpy")
def _apply_shiny(depth, behind, rows, cols, state, noise, noise_sigma):
    """Writes the shiny pixels' outcomes into `depth` (noise: one draw per _THROUGH pixel)."""
    k = 0
    for i in range(len(rows)):
        if state[i] == _HOLE:
            depth[rows[i], cols[i]] = np.nan
        elif state[i] == _THROUGH:
            depth[rows[i], cols[i]] = behind[rows[i], cols[i]] + noise_sigma * noise[k]
            k += 1


def material_response(inputs: SurfaceInputs, config: KinectConfig, rng: np.random.Generator
                      ) -> np.ndarray:
    """Step 5: what each optical class returns.

    glass: no reading with a probability rising from `glass_hole` at normal incidence to
    `glass_hole_grazing` at grazing incidence (at least `glass_hole_thin` for thin walls);
    the other pixels read the surface behind the glass, with noise. absorber: no reading
    (low IR return). specular: no reading within `specular_mirror_deg` of the mirror
    direction (the projector sits next to the camera), rarely elsewhere. diffuse: valid,
    but for a rare random dropout. Holes come in blobs (`blob_px`).
    """
    depth = inputs.depth.copy()
    cls = inputs.optical_class
    field = CorrelatedField(depth.shape, max(2, round(config.blob_px * inputs.vga_scale)), rng)

    rows, cols = inputs.shiny_rows, inputs.shiny_cols
    chance = field.at(rows, cols)
    state = _shiny_outcome(cls, rows, cols, inputs.shiny_cos, inputs.shiny_thin, chance,
                           GLASS, config.glass_hole, config.glass_hole_grazing,
                           config.glass_hole_thin,
                           float(np.cos(np.radians(config.specular_mirror_deg))),
                           config.specular_hole_elsewhere)
    noise = standard_normal(rng, (int(np.count_nonzero(state == _THROUGH)),))
    _apply_shiny(depth, inputs.depth_behind_glass, rows, cols, state, noise,
                 config.glass_behind_noise)

    dark_rows, dark_cols = np.divmod(np.flatnonzero(cls == ABSORBER), depth.shape[1])
    dark_hole = field.at(dark_rows, dark_cols) < config.absorber_hole
    depth[dark_rows[dark_hole], dark_cols[dark_hole]] = np.nan

    # iid dropout on diffuse surfaces: draw the lost pixels rather than a coin per pixel
    lost = rng.integers(0, depth.size, rng.binomial(depth.size, config.diffuse_dropout))
    lost = lost[cls.ravel()[lost] == DIFFUSE]
    depth.ravel()[lost] = np.nan
    return depth


def projector_shadow(depth_for_projector: np.ndarray, fx: float, config: KinectConfig
                     ) -> np.ndarray:
    """Step 3: (H, W) bool, pixels the projector cannot light.

    The projector sits `baseline` along the camera's +x with rows aligned, so a point at
    column u and depth Z lands on projector column u − fx·b/Z. Warping every pixel so
    builds the projector's depth view; a pixel is in shadow where a point to its right
    lands on or before its projector column — nearer, it blocks the pattern. Glass lets
    the pattern through, so the depth handed in is the depth behind the glass.
    """
    shadow = np.empty(depth_for_projector.shape, np.bool_)
    _projector_shadow_rows(depth_for_projector, np.float32(fx * config.baseline),
                           np.float32(config.shadow_tolerance_px), shadow)
    return shadow


@njit(cache=True, nogil=True, error_model="numpy")
def _projector_shadow_rows(depth, focal_baseline, tolerance, shadow):
    """Row by row from the right, with a running minimum of the projector columns seen."""
    height, width = depth.shape
    projector_u = np.empty(width, np.float32)
    for y in range(height):
        row = depth[y]
        for u in range(width):  # (vectorises: no dependence between columns)
            shift = focal_baseline / row[u]
            projector_u[u] = np.float32(u) - (shift if shift > 0 else np.float32(0))  # NaN -> 0
        beyond = np.float32(np.inf)  # min projector column of the pixels right of u
        for u in range(width - 1, -1, -1):
            shadow[y, u] = projector_u[u] > beyond + tolerance
            beyond = projector_u[u] if projector_u[u] < beyond else beyond

def edge_band(depth: np.ndarray, config: KinectConfig, vga_scale: float = 1.0) -> np.ndarray:
    """(H, W) bool, pixels within `edge_width_px` (VGA px) of a depth jump > `edge_jump`·Z."""
    jump = _depth_jumps(depth, np.float32(config.edge_jump))
    width = 2 * max(1, round(config.edge_width_px * vga_scale)) + 1
    return cv2.dilate(jump, np.ones((width, width), np.uint8)).view(bool)


@njit(cache=True, nogil=True, error_model="numpy")
def _depth_jumps(depth, edge_jump):
    """(H, W) uint8, 1 where the 3×3 max − min of the depth exceeds edge_jump · min.

    NaN (nothing there) counts as far away (100 m); the window is cut at the image border
    (clamping the indices repeats a border pixel, which leaves a min or max unchanged).
    """
    height, width = depth.shape
    far_z = np.float32(100.0)
    # 3-tap min and max along each row, kept for three rows at a time (ring buffer)
    row_min = np.empty((3, width), np.float32)
    row_max = np.empty((3, width), np.float32)
    jump = np.empty((height, width), np.uint8)
    for y in range(-1, height):
        if y + 1 < height:
            row, lo, hi = depth[y + 1], row_min[(y + 1) % 3], row_max[(y + 1) % 3]
            b = row[0] if row[0] <= far_z else far_z  # NaN or beyond -> far away
            c = b
            for x in range(width):
                a = b
                b = c
                c = row[min(x + 1, width - 1)]
                c = c if c <= far_z else far_z
                ab_lo, ab_hi = (a, b) if a < b else (b, a)
                lo[x] = ab_lo if ab_lo < c else c
                hi[x] = ab_hi if ab_hi > c else c
        if y < 0:
            continue
        y0, y1 = max(y - 1, 0) % 3, min(y + 1, height - 1) % 3
        lo0, lo1, lo2 = row_min[y0], row_min[y % 3], row_min[y1]
        hi0, hi1, hi2 = row_max[y0], row_max[y % 3], row_max[y1]
        out = jump[y]
        for x in range(width):
            lo = lo0[x] if lo0[x] < lo1[x] else lo1[x]
            lo = lo if lo < lo2[x] else lo2[x]
            hi = hi0[x] if hi0[x] > hi1[x] else hi1[x]
            hi = hi if hi > hi2[x] else hi2[x]
            out[x] = hi - lo > edge_jump * lo
    return jump

def edge_dropout(depth: np.ndarray, band: np.ndarray, config: KinectConfig,
                 rng: np.random.Generator) -> np.ndarray:
    """Step 4: readings in the edge band are lost with probability `edge_dropout`."""
    out = depth.copy()
    _drop_in_band(out, band, config, rng)
    return out


def _drop_in_band(depth: np.ndarray, band: np.ndarray, config: KinectConfig,
                  rng: np.random.Generator) -> None:
    """`edge_dropout` in place (depth C-contiguous)."""
    index = np.flatnonzero(band)
    depth.ravel()[index[rng.random(len(index), dtype=np.float32) < config.edge_dropout]] = np.nan


def disparity_quantise(depth: np.ndarray, config: KinectConfig, rng: np.random.Generator
                       ) -> np.ndarray:
    """Step 2: noise and 1/8-px quantisation in the disparity domain (step grows as Z²).

    The disparity d = f·b / Z gets Gaussian noise and is rounded to a whole number of
    steps k; the reading is f·b / (k · step). Step 1, the range gate, is folded into the
    table of readings per k.
    """
    focal_baseline = config.ir_focal_px * config.baseline
    step = config.disparity_step_px
    max_steps = int(np.ceil(focal_baseline / (config.min_range * step))) + 2
    with np.errstate(divide="ignore"):
        readings = range_gate(np.float32(focal_baseline / step)
                              / np.arange(max_steps + 1, dtype=np.float32), config)
    draws = normal_draws(rng, depth.size)
    out = np.empty(depth.shape, np.float32)
    _disparity_readings(np.ascontiguousarray(depth, np.float32).ravel(), draws,
                        NORMAL_QUANTILES, np.float32(config.disparity_noise_px / step),
                        np.float32(focal_baseline / step), max_steps, readings, out.ravel())
    return out


@njit(cache=True, nogil=True, error_model="numpy")
def _disparity_readings(depth, draws, quantiles, noise_steps, focal_baseline_steps, max_steps,
                        readings, out):
    """Per pixel: k = ⌊d/step + noise + ½⌋ clipped to [0, max_steps]; out = readings[k]."""
    half = np.float32(0.5)
    top = np.float32(max_steps)
    for i in range(depth.size):
        steps = quantiles[draws[i]] * noise_steps + focal_baseline_steps / depth[i] + half
        if not steps > 0:  # NaN (no reading) -> 0 steps: no reading
            steps = np.float32(0)
        if steps > top:
            steps = top
        out[i] = readings[int(steps)]

def range_gate(depth: np.ndarray, config: KinectConfig) -> np.ndarray:
    """Step 1: no reading nearer than `min_range` or farther than `max_range`."""
    out = np.array(depth, dtype=np.float32, copy=True)
    with np.errstate(invalid="ignore"):
        out[~((out >= config.min_range) & (out <= config.max_range))] = np.nan
    return out


@dataclass(frozen=True)
class GeometricMasks:
    """Where the frame's geometry alone decides about readings (steps 3 and 4, no randomness)."""

    shadow: np.ndarray | None  # (H, W) bool, projector shadow; None when switched off
    edge_band: np.ndarray  # (H, W) bool, near depth jumps, where edge dropout may strike


def geometric_masks(depth: np.ndarray, depth_behind_glass: np.ndarray, fx: float,
                    config: KinectConfig, vga_scale: float = 1.0) -> GeometricMasks:
    """The projector shadow (of the depth behind glass) and the edge band of one frame.

    Needs only the rendered depths (see `SurfaceInputs`), so it can start as soon as the
    frame is rendered.
    """
    shadow = (projector_shadow(depth_behind_glass, fx, config)
              if config.projector_shadow else None)
    return GeometricMasks(shadow, edge_band(depth, config, vga_scale))


def apply_depth_model(inputs: SurfaceInputs, config: KinectConfig, rng: np.random.Generator,
                      masks: GeometricMasks | Future | None = None) -> np.ndarray:
    """The sensor's depth image: float32 metres, NaN where the Kinect gives no reading.

    `masks` (or a Future of them, so they can be computed on another thread while the
    material response is drawn) are `geometric_masks` of the inputs, computed here if None.
    """
    if config.ideal:
        return inputs.depth.copy()
    depth = material_response(inputs, config, rng)
    if masks is None:
        masks = geometric_masks(inputs.depth, inputs.depth_behind_glass, inputs.fx, config,
                                inputs.vga_scale)
    elif isinstance(masks, Future):
        masks = masks.result()
    if masks.shadow is not None:
        depth[masks.shadow] = np.nan
    # step 4, edge_dropout, in place: `depth` is already this function's own copy
    _drop_in_band(depth, masks.edge_band, config, rng)
    return disparity_quantise(depth, config, rng)
