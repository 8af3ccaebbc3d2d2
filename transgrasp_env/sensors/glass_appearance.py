"""Glass as a camera sees it: Fresnel reflection and saturating lamp highlights.

MuJoCo's renderer blends a transparent geom's whole colour by its alpha, specular
included, so its glass highlights come out dim. On real glass the surface reflection does
not depend on how transparent the body is: it follows Fresnel's law (≈4 % head-on, rising
to total at grazing incidence) and a lamp's mirror image is far brighter than anything
diffuse in the room, so it saturates the sensor. This module adds that reflection to the
rendered colour at glass pixels, from the surface normals and the scene's lamps.
"""

from __future__ import annotations

import numpy as np
from transgrasp_env.sensors import kernels
from transgrasp_env.sensors.kinect_config import KinectConfig

# What glass mirrors, by the elevation of the reflected ray: the bench and floor below,
# the room's walls at the horizon, the lit ceiling (light panels, brighter than any
# diffuse white) above. Grey levels; the ceiling's exceed 255 as real light panels do.
ENVIRONMENT_ELEVATION = np.array([-1.0, -0.2, 0.2, 1.0], np.float32)
ENVIRONMENT_RADIANCE = np.array([110.0, 150.0, 170.0, 500.0], np.float32)


def fresnel_schlick(cos_theta: np.ndarray, index: float) -> np.ndarray:
    """Reflectance of a dielectric surface at incidence cos θ (Schlick's approximation)."""
    f0 = ((index - 1.0) / (index + 1.0)) ** 2
    return f0 + (1.0 - f0) * (1.0 - np.clip(cos_theta, 0.0, 1.0)) ** 5


def glass_reflections(rgb: np.ndarray, points: np.ndarray, normals: np.ndarray,
                      lamp_positions: np.ndarray, lamp_specular: np.ndarray, up: np.ndarray,
                      config: KinectConfig) -> np.ndarray:
    """New colours (N, 3) uint8 of glass pixels whose rendered colours are `rgb` (N, 3).

    `points`, `normals` (N, 3) are camera-frame (optical); `lamp_positions` (L, 3) in the
    same frame, `lamp_specular` (L, 3) the lamps' specular colours in [0, 1]; `up` (3,) the
    world's up direction in the camera frame.
    """
    out = np.array(rgb, dtype=np.uint8, copy=True)
    reflect_glass_pixels(out, np.arange(len(out)), points, normals, np.arange(len(out)),
                         lamp_positions, lamp_specular, up, config)
    return out


def reflect_glass_pixels(image: np.ndarray, pixels: np.ndarray, points: np.ndarray,
                         normals: np.ndarray, which: np.ndarray, lamp_positions: np.ndarray,
                         lamp_specular: np.ndarray, up: np.ndarray, config: KinectConfig) -> None:
    """`glass_reflections` in place: image (P, 3) uint8, pixel `pixels[i]` has point
    `points[i]` and normal `normals[i]`; only the entries i in `which` are glass."""
    f0 = ((config.glass_index - 1.0) / (config.glass_index + 1.0)) ** 2
    cutoff = 1e-3 ** (1.0 / config.glass_highlight_exponent)
    kernels.glass_reflections(image, pixels, points, normals, which, lamp_positions,
                              lamp_specular, up, f0, config.glass_highlight_exponent,
                              config.glass_highlight_gain, cutoff, ENVIRONMENT_ELEVATION,
                              ENVIRONMENT_RADIANCE)
