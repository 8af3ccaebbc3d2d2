"""The Kinect's IR camera and projector: the dot pattern's image, traced through the scene."""

from __future__ import annotations

from types import ModuleType
from typing import NamedTuple

import numpy as np

from transgrasp_env.sensors.raytrace.dot_pattern import dot_pixels
from transgrasp_env.sensors.raytrace.light_transport import (DotFootprints, SurfaceHits,
                                                              dot_footprints, gather_dots,
                                                              pixel_rays, trace_to_surfaces)
from transgrasp_env.sensors.raytrace.raytrace_config import RaytraceConfig


REFERENCE_PEAK = 240.0  # grey level of a dot's peak in the reference image


class TracedView(NamedTuple):
    """Where the dots landed, where the camera's rays (`pixel`: each one's flat pixel) did,
    and the dots' footprints there."""

    dots: SurfaceHits
    seen: SurfaceHits
    pixel: np.ndarray
    footprints: DotFootprints


class InfraredCamera:
    """IR camera with intrinsics `K` and the projector `baseline` m along its optical +x,
    both looking the same way; the projector casts the fixed dot pattern."""

    def __init__(self, K: np.ndarray, width: int, height: int, baseline: float,
                 min_range: float, config: RaytraceConfig) -> None:
        self.K, self.width, self.height = K, width, height
        self.baseline, self.config = baseline, config
        reach = float(K[0, 0]) * baseline / min_range + config.window_px
        self.dots = dot_pixels(width, height, config.dot_spacing_px, config.pattern_seed,
                               margin_left=reach, margin_right=config.window_px)
        rays = np.linalg.inv(K) @ np.vstack([self.dots.T, np.ones(len(self.dots))])
        self._dot_directions = (rays / np.linalg.norm(rays, axis=0)).T
        self.dot_sigma_rad = config.dot_sigma_px / float(K[0, 0])
        # a dot's peak on a white wall 1 m ahead is 1: Φ / (2π σ²) · 1/π = 1
        self._dot_power = 2 * np.pi ** 2 * self.dot_sigma_rad ** 2 / config.beams_per_dot

    def trace(self, mi: ModuleType, scene, world_from_ir: np.ndarray,
              rng: np.random.Generator) -> TracedView:
        """Traces the dots and the camera's rays (all of the IR's Mitsuba work, every core);
        all of the frame's IR randomness but the noise is drawn here."""
        config = self.config
        rotation, origin = world_from_ir[:3, :3], world_from_ir[:3, 3]
        beams = np.repeat(self._dot_directions, config.beams_per_dot, axis=0) @ rotation.T
        projector = origin + rotation[:, 0] * self.baseline
        dots = trace_to_surfaces(mi, scene, np.broadcast_to(projector, beams.shape), beams, rng,
                                 config.max_bounces)
        directions, pixel = pixel_rays(self.K, self.width, self.height, config.ir_samples, rng)
        directions = directions @ rotation.T
        seen = trace_to_surfaces(mi, scene, np.broadcast_to(origin, directions.shape),
                                 directions, rng, config.max_bounces)
        return TracedView(dots, seen, pixel,
                          dot_footprints(mi, scene, seen, dots, self.dot_sigma_rad))

    def gather(self, traced: TracedView) -> np.ndarray:
        """(H, W) float32 IR radiance of a traced view, 1 = a dot's peak on a white wall at
        1 m (numpy alone: it runs beside another render)."""
        dots, seen, pixel, footprints = traced
        power = self._dot_power * dots.throughput
        radiance = gather_dots(seen, dots, power, footprints) * seen.throughput
        image = np.bincount(pixel[seen.ray], weights=radiance, minlength=self.width * self.height)
        samples = len(pixel) // (self.width * self.height)
        return (image / samples).reshape(self.height, self.width).astype(np.float32)

    def radiance(self, mi: ModuleType, scene, world_from_ir: np.ndarray,
                 rng: np.random.Generator) -> np.ndarray:
        """(H, W) float32 IR radiance: `trace`, then `gather`."""
        return self.gather(self.trace(mi, scene, world_from_ir, rng))

    def noise(self, rng: np.random.Generator) -> np.ndarray:
        """(2, H, W) standard normals for `exposed`: photon and read noise."""
        return rng.standard_normal((2, self.height, self.width)).astype(np.float32)

    def exposed(self, radiance: np.ndarray, rng: np.random.Generator | np.ndarray | None,
                gain: float | None = None) -> np.ndarray:
        """The 8-bit IR image: `gain` (default `ir_gain`), photon and read noise (drawn from
        `rng`, or `noise` already drawn; none if None), clipping."""
        config = self.config
        grey = radiance * np.float32(config.ir_gain if gain is None else gain)
        if rng is not None:
            noise = self.noise(rng) if isinstance(rng, np.random.Generator) else rng
            grey = (grey + np.sqrt(config.ir_shot_noise * grey) * noise[0]
                    + np.float32(config.ir_read_noise) * noise[1])
        return np.clip(np.rint(grey), 0, 255).astype(np.uint8)

    def reference(self, mi: ModuleType) -> np.ndarray:
        """The pattern's 8-bit image on a white wall `reference_distance` ahead, noise-free
        and exposed so that a dot's peak is `REFERENCE_PEAK` whatever the camera's gain
        (what a Kinect stores at calibration: never saturated)."""
        distance, half = self.config.reference_distance, 20.0
        wall = {"type": "rectangle", "to_world": mi.ScalarTransform4f().translate(
                    [0.0, 0.0, distance]).scale([half, half, 1.0]),
                "bsdf": {"type": "twosided", "bsdf": {"type": "diffuse", "reflectance": {"type": "rgb", "value": [1.0] * 3}}}}
        scene = mi.load_dict({"type": "scene", "wall": wall})
        radiance = self.radiance(mi, scene, np.eye(4), np.random.default_rng(0))
        return self.exposed(radiance, None, REFERENCE_PEAK * distance ** 2)
