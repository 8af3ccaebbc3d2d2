"""Glass as a camera sees it: Fresnel reflection and saturating lamp highlights.

MuJoCo's renderer blends a transparent geom's whole colour by its alpha, specular
included, so its glass highlights come out dim. On real glass the surface reflection does
not depend on how transparent the body is: it follows Fresnel's law (≈4 % head-on, rising
to total at grazing incidence) and a lamp's mirror image is far brighter than anything
diffuse in the room, so it saturates the sensor. This module adds that reflection to the
rendered colour at glass pixels, from the surface normals and the scene's lamps.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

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
    _glass_reflections(
        image, pixels, np.ascontiguousarray(points, np.float32),
        np.ascontiguousarray(normals, np.float32), which,
        np.ascontiguousarray(lamp_positions, np.float32).reshape(-1, 3),
        np.ascontiguousarray(lamp_specular, np.float32).reshape(-1, 3),
        np.ascontiguousarray(up, np.float32), f0, float(config.glass_highlight_exponent),
        float(config.glass_highlight_gain), cutoff,
        ENVIRONMENT_ELEVATION.astype(np.float64), ENVIRONMENT_RADIANCE.astype(np.float64))


@njit(cache=True, nogil=True, error_model="numpy")
def _schlick(cos_theta, f0):
    c = 1.0 - min(max(cos_theta, 0.0), 1.0)
    c2 = c * c
    return f0 + (1.0 - f0) * (c2 * c2 * c)


@njit(cache=True, nogil=True, error_model="numpy")
def _glass_reflections(image, pixels, points, normals, which, lamp_positions, lamp_specular, up,
                       f0, exponent, gain, cutoff, env_x, env_y):
    """Per glass pixel: Fresnel-weighted environment reflection plus the lamps' highlights
    (the lobe (n·h)^e is below 1e-3 of its peak outside n·h > cutoff: those are skipped)."""
    added = np.empty(3)
    for i in which:
        nx, ny, nz = np.float64(normals[i, 0]), np.float64(normals[i, 1]), np.float64(normals[i, 2])
        if not (np.isfinite(nx) and np.isfinite(ny) and np.isfinite(nz)):
            continue
        px, py, pz = np.float64(points[i, 0]), np.float64(points[i, 1]), np.float64(points[i, 2])
        inv = -1.0 / math.sqrt(px * px + py * py + pz * pz)
        vx, vy, vz = px * inv, py * inv, pz * inv
        cos_view = nx * vx + ny * vy + nz * vz
        reflect = _schlick(cos_view, f0)
        # the ray the camera sees by reflection, and what the room shows along it
        elevation = ((2.0 * cos_view * nx - vx) * up[0] + (2.0 * cos_view * ny - vy) * up[1]
                     + (2.0 * cos_view * nz - vz) * up[2])
        if elevation <= env_x[0]:
            radiance = env_y[0]
        elif elevation >= env_x[-1]:
            radiance = env_y[-1]
        else:
            k = 0
            while elevation > env_x[k + 1]:
                k += 1
            t = (elevation - env_x[k]) / (env_x[k + 1] - env_x[k])
            radiance = env_y[k] + t * (env_y[k + 1] - env_y[k])
        added[:] = reflect * radiance
        for lamp in range(len(lamp_positions)):
            hx = lamp_positions[lamp, 0] - px
            hy = lamp_positions[lamp, 1] - py
            hz = lamp_positions[lamp, 2] - pz
            inv = 1.0 / math.sqrt(hx * hx + hy * hy + hz * hz)
            hx, hy, hz = hx * inv + vx, hy * inv + vy, hz * inv + vz
            inv = 1.0 / math.sqrt(hx * hx + hy * hy + hz * hz)
            hx, hy, hz = hx * inv, hy * inv, hz * inv
            alignment = nx * hx + ny * hy + nz * hz
            if alignment > cutoff:
                strength = gain * alignment ** exponent * _schlick(
                    hx * vx + hy * vy + hz * vz, f0)
                for c in range(3):
                    added[c] += 255.0 * strength * lamp_specular[lamp, c]
        pixel = pixels[i]
        for c in range(3):
            value = image[pixel, c] * (1.0 - reflect) + added[c]
            image[pixel, c] = np.uint8(min(max(value, 0.0), 255.0)) if value == value else 0
