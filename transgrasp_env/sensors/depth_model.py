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

from transgrasp_env.objects import OPTICAL_CLASSES
from transgrasp_env.sensors.kernels import disparity_readings, projector_shadow_rows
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


def _shiny_outcome(shiny_class: np.ndarray, shiny_cos: np.ndarray, thin: np.ndarray,
                   chance: np.ndarray, config: KinectConfig) -> np.ndarray:
    """(N,) per shiny pixel: _KEEP, _HOLE (no reading) or _THROUGH (glass: reads what is behind).

    `shiny_class` the pixels' optical classes, `chance` their correlated-field values.
    """
    cos = np.where(np.isnan(shiny_cos), 1.0, shiny_cos.astype(np.float64))  # unknown: head-on
    chance = chance.astype(np.float64)
    p_hole = config.glass_hole + (config.glass_hole_grazing - config.glass_hole) * (1.0 - cos) ** 2
    p_hole = np.where(thin & (p_hole < config.glass_hole_thin), config.glass_hole_thin, p_hole)
    glass = shiny_class == GLASS
    mirror_cos = float(np.cos(np.radians(config.specular_mirror_deg)))
    hole = np.where(glass, chance < p_hole,
                    (cos > mirror_cos) | (chance < config.specular_hole_elsewhere))
    state = np.where(glass, np.uint8(_THROUGH), np.uint8(_KEEP))
    state[hole] = _HOLE
    return state


def material_response(inputs: SurfaceInputs, config: KinectConfig, rng: np.random.Generator
                      ) -> np.ndarray:
    """Step 5: what each optical class returns.

    glass: no reading with a probability rising from `glass_hole` at normal incidence to
    `glass_hole_grazing` at grazing incidence (at least `glass_hole_thin` for thin walls);
    the other pixels read the surface behind the glass, with noise. absorber: no reading
    (low IR return). specular: no reading where the surface normal is within
    `specular_mirror_deg` of the viewing ray (with the projector beside the camera, that
    is where the projector's light mirrors back into the camera), rarely elsewhere.
    diffuse: valid, but for a rare random dropout. Holes come in blobs (`blob_px`).
    """
    depth = inputs.depth.copy()
    width = depth.shape[1]
    cls, flat_depth = inputs.optical_class.ravel(), depth.ravel()  # (flat indices are cheaper)
    field = CorrelatedField(depth.shape, max(2, round(config.blob_px * inputs.vga_scale)), rng)

    rows, cols = inputs.shiny_rows, inputs.shiny_cols
    shiny = rows * width + cols
    state = _shiny_outcome(cls[shiny], inputs.shiny_cos, inputs.shiny_thin,
                           field.at(rows, cols), config)
    flat_depth[shiny[state == _HOLE]] = np.nan
    through = shiny[state == _THROUGH]
    noise = standard_normal(rng, (len(through),))
    flat_depth[through] = (inputs.depth_behind_glass.ravel()[through].astype(np.float64)
                           + config.glass_behind_noise * noise.astype(np.float64))

    dark = np.flatnonzero(cls == ABSORBER)
    dark_rows = dark // width
    dark_hole = field.at(dark_rows, dark - dark_rows * width) < config.absorber_hole
    flat_depth[dark[dark_hole]] = np.nan

    # iid dropout on diffuse surfaces: draw the lost pixels rather than a coin per pixel
    lost = rng.integers(0, depth.size, rng.binomial(depth.size, config.diffuse_dropout))
    lost = lost[cls[lost] == DIFFUSE]
    flat_depth[lost] = np.nan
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
    return projector_shadow_rows(depth_for_projector, np.float32(fx * config.baseline),
                                 np.float32(config.shadow_tolerance_px))


def edge_band(depth: np.ndarray, config: KinectConfig, vga_scale: float = 1.0) -> np.ndarray:
    """(H, W) bool, pixels within `edge_width_px` (VGA px) of a depth jump > `edge_jump`·Z."""
    jump = depth_jumps(depth, config.edge_jump)
    width = 2 * max(1, round(config.edge_width_px * vga_scale)) + 1
    return cv2.dilate(jump, np.ones((width, width), np.uint8)).view(bool)


FAR_Z = np.float32(100.0)  # m: what "nothing there" (NaN) counts as when looking for jumps


def depth_jumps(depth: np.ndarray, edge_jump: float) -> np.ndarray:
    """(H, W) uint8, 1 where the 3×3 max − min of the depth exceeds edge_jump · min.

    NaN (nothing there) and depths beyond FAR_Z count as FAR_Z; the window is cut at the
    image border.
    """
    far = np.minimum(np.asarray(depth, np.float32), FAR_Z)
    cv2.patchNaNs(far, float(FAR_Z))
    window = np.ones((3, 3), np.uint8)  # cv2's default border leaves the window cut
    low, high = cv2.erode(far, window), cv2.dilate(far, window)
    high -= low
    low *= np.float32(edge_jump)
    return np.greater(high, low).view(np.uint8)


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
    return disparity_readings(depth, draws, NORMAL_QUANTILES,
                              np.float32(config.disparity_noise_px / step),
                              np.float32(focal_baseline / step), max_steps, readings)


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
