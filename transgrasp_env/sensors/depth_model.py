"""The Kinect v1 depth model, one documented step a function.

Each step takes the depth image (float32 metres, NaN = no reading) and returns a new one
or a mask; `apply_depth_model` runs them in the sensor's order. Steps that concern a few
pixels (glass, shiny or dark objects, edges, dropouts) work on those pixels only: the
model must cost well under the rendering. All randomness comes from the Generator
handed in.
"""

from __future__ import annotations

from dataclasses import dataclass

import cv2
import numpy as np

from transgrasp_env.objects import OPTICAL_CLASSES
from transgrasp_env.sensors.kinect_config import KinectConfig
from transgrasp_env.sensors.noise_fields import CorrelatedField, standard_normal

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

    rows, cols, cos = inputs.shiny_rows, inputs.shiny_cols, np.nan_to_num(inputs.shiny_cos, nan=1.0)
    chance = field.at(rows, cols)
    glass = cls[rows, cols] == GLASS
    p_hole = config.glass_hole + (config.glass_hole_grazing - config.glass_hole) * (1 - cos) ** 2
    p_hole = np.where(inputs.shiny_thin, np.maximum(p_hole, config.glass_hole_thin), p_hole)
    glass_hole = glass & (chance < p_hole)
    through = glass & ~glass_hole
    depth[rows[through], cols[through]] = (
        inputs.depth_behind_glass[rows[through], cols[through]]
        + config.glass_behind_noise * standard_normal(rng, (int(through.sum()),)))
    mirror = cos > np.cos(np.radians(config.specular_mirror_deg))
    specular_hole = ~glass & (mirror | (chance < config.specular_hole_elsewhere))
    depth[rows[glass_hole | specular_hole], cols[glass_hole | specular_hole]] = np.nan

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
    width = depth_for_projector.shape[1]
    shift = np.fmax(np.float32(fx * config.baseline) / depth_for_projector, 0)  # NaN -> 0
    projector_u = np.arange(width, dtype=np.float32) - shift
    beyond = np.empty_like(projector_u)
    beyond[:, :-1] = np.minimum.accumulate(projector_u[:, :0:-1], axis=1)[:, ::-1]
    beyond[:, -1] = np.inf
    return projector_u > beyond + np.float32(config.shadow_tolerance_px)


def edge_band(depth: np.ndarray, config: KinectConfig, vga_scale: float = 1.0) -> np.ndarray:
    """(H, W) bool, pixels within `edge_width_px` (VGA px) of a depth jump > `edge_jump`·Z."""
    filled = np.fmin(depth, 100.0)  # NaN (nothing there) -> far away
    kernel = np.ones((3, 3), np.uint8)
    near = cv2.erode(filled, kernel)
    jump = cv2.dilate(filled, kernel) - near > np.float32(config.edge_jump) * near
    width = 2 * max(1, round(config.edge_width_px * vga_scale)) + 1
    return cv2.dilate(jump.view(np.uint8), np.ones((width, width), np.uint8)).view(bool)


def edge_dropout(depth: np.ndarray, band: np.ndarray, config: KinectConfig,
                 rng: np.random.Generator) -> np.ndarray:
    """Step 4: readings in the edge band are lost with probability `edge_dropout`."""
    out = depth.copy()
    index = np.flatnonzero(band)
    out.ravel()[index[rng.random(len(index), dtype=np.float32) < config.edge_dropout]] = np.nan
    return out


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
    steps = standard_normal(rng, depth.shape)
    steps *= np.float32(config.disparity_noise_px / step)
    steps += np.float32(focal_baseline / step) / depth  # NaN stays NaN
    steps += np.float32(0.5)  # round half up by truncation below
    steps = np.fmax(steps, 0, out=steps)  # NaN -> 0 steps: no reading
    np.minimum(steps, max_steps, out=steps)
    return readings[steps.astype(np.int32)]


def range_gate(depth: np.ndarray, config: KinectConfig) -> np.ndarray:
    """Step 1: no reading nearer than `min_range` or farther than `max_range`."""
    out = np.array(depth, dtype=np.float32, copy=True)
    with np.errstate(invalid="ignore"):
        out[~((out >= config.min_range) & (out <= config.max_range))] = np.nan
    return out


def apply_depth_model(inputs: SurfaceInputs, config: KinectConfig, rng: np.random.Generator
                      ) -> np.ndarray:
    """The sensor's depth image: float32 metres, NaN where the Kinect gives no reading."""
    if config.ideal:
        return inputs.depth.copy()
    depth = material_response(inputs, config, rng)
    if config.projector_shadow:
        depth[projector_shadow(inputs.depth_behind_glass, inputs.fx, config)] = np.nan
    depth = edge_dropout(depth, edge_band(inputs.depth, config, inputs.vga_scale), config, rng)
    return disparity_quantise(depth, config, rng)
